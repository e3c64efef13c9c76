//! `PoseWriter::set_sparse_par` (a crowd's write: runs of written nodes between nodes
//! kept as they are) on pools of one and two threads gives bit for bit what `set` of each
//! written value in turn gives: the same stored locals, world and normal matrices, flags,
//! results and errors, and the same scene after the next `update()`.

#![cfg(feature = "parallel")]

mod common;

use armature_scenegraph::{Scene, SceneError};
use common::{Rng, Row, State, scene, state};
use proptest::prelude::*;

/// Writes `rows[..head]` with `set_range`, then the rows `head + gap..head + gap + len` whose
/// `mask` is set, either with `set_sparse_par` or with `set` one by one (the unwritten
/// `gap` nodes before them are kept too); returns the result, the state with the writer
/// dropped, and the state after update.
fn write(
    s: &mut Scene,
    rows: &[Row],
    mask: &[bool],
    (head, gap, len): (usize, usize, usize),
    parallel: bool,
) -> (Result<usize, SceneError>, State, State) {
    let mut w = s.pose_writer(s.frame().order_generation()).unwrap();
    w.set_range(0, rows[..head].iter().copied()).unwrap();
    let first = head + gap;
    let value = |k: usize| mask[first + k].then_some(rows[first + k]);
    let result = if parallel {
        w.set_sparse_par(first, len, value)
    } else {
        let mut written = 0;
        let mut result = Ok(0);
        for k in 0..len {
            if let Some((t, r, sc)) = value(k) {
                if let Err(e) = w.set(first + k, t, r, sc) {
                    result = Err(e);
                    break;
                }
                written += 1;
                result = Ok(written);
            }
        }
        result
    };
    drop(w);
    let written = state(s);
    s.update();
    (result, written, state(s))
}

#[derive(Clone, Copy, Debug)]
enum Spoil {
    None,
    /// A NaN translation at this fraction of the range.
    Nan(f32),
    /// A rotation off unit by 1e-4 (renormalised by the full checks).
    NearlyUnit(f32),
}

fn arb_spoil() -> impl Strategy<Value = Spoil> {
    prop_oneof![
        3 => Just(Spoil::None),
        1 => (0.0f32..1.0).prop_map(Spoil::Nan),
        1 => (0.0f32..1.0).prop_map(Spoil::NearlyUnit),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, ..ProptestConfig::default() })]

    #[test]
    fn sparse_parallel_writes_match_serial_bit_for_bit(
        seed in any::<u64>(),
        n in 17_000usize..30_000,
        width in prop_oneof![Just(1usize), 2usize..8, 8usize..200],
        head in prop_oneof![Just(0.0f32), 0.0f32..0.2],
        gap in 0usize..3,
        every in 1usize..6,
        spoil in arb_spoil(),
        threads in 1usize..=2,
    ) {
        let (mut serial, _) = scene(seed, n, width);
        let (mut parallel, _) = scene(seed, n, width);
        let mut rng = Rng(seed ^ 0x9e37_79b9_7f4a_7c15);
        let mut rows: Vec<Row> = (0..n).map(|_| rng.row()).collect();
        // Kept nodes: every `every`-th, and about one in eight more at random.
        let mask: Vec<bool> = (0..n)
            .map(|i| i % every != 0 && !rng.next().is_multiple_of(8))
            .collect();
        let head = (head * n as f32) as usize;
        let len = n - head - gap;
        let at = |f: f32| head + gap + ((len - 1) as f32 * f) as usize;
        match spoil {
            Spoil::None => {}
            Spoil::Nan(f) => rows[at(f)].0.y = f32::NAN,
            Spoil::NearlyUnit(f) => rows[at(f)].1 = rows[at(f)].1 * 1.000_05,
        }
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let expected = write(&mut serial, &rows, &mask, (head, gap, len), false);
        let got = pool.install(|| write(&mut parallel, &rows, &mask, (head, gap, len), true));
        prop_assert_eq!(format!("{:?}", got.0), format!("{:?}", expected.0));
        // Before the update the states agree when the serial writes streamed the whole
        // range too: no more than 64 unwritten nodes in a row (the writer's gap limit;
        // a crowd's gaps are its roots) and a written last node. Past a longer gap, and
        // after the last write, the serial writer leaves the rest to `update()`, where
        // the parallel pass has already computed it.
        let mut longest = 0;
        let mut current = gap;
        for &m in &mask[head + gap..] {
            current = if m { 0 } else { current + 1 };
            longest = longest.max(current);
        }
        let written = mask[n - 1];
        if longest <= 64 && written {
            prop_assert!(got.1 == expected.1, "the written state differs");
        }
        prop_assert!(got.2 == expected.2, "the state after update() differs");
    }
}
