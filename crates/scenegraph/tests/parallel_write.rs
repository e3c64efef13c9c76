//! `PoseWriter::set_range_par` on pools of one and two threads gives bit for bit what the
//! serial `set_range` gives: the same stored locals, world and normal matrices, flags,
//! results and errors, and the same scene after the next `update()`.

#![cfg(feature = "parallel")]

mod common;

use armature_scenegraph::glam::{Quat, Vec3};
use armature_scenegraph::{Scene, SceneError, Transform};
use common::{Rng, Row, scene, state};
use proptest::prelude::*;

/// Writes `rows[..head]` with `set_range`, then `rows[head..head + len]` either with
/// `set_range_par` or with `set_range`, then `rows[head + len..]` one by one; returns the
/// range write's result, the state with the writer dropped, and the state after update.
#[allow(clippy::type_complexity)]
fn write(
    s: &mut Scene,
    rows: &[Row],
    head: usize,
    len: usize,
    parallel: bool,
) -> (
    Result<usize, SceneError>,
    Vec<(Transform, [f32; 12], [f32; 9], bool)>,
    Vec<(Transform, [f32; 12], [f32; 9], bool)>,
) {
    let mut w = s.pose_writer(s.frame().order_generation()).unwrap();
    w.set_range(0, rows[..head].iter().copied()).unwrap();
    let range = &rows[head..head + len];
    let result = if parallel {
        w.set_range_par(head, len, |k| range[k])
    } else {
        w.set_range(head, range.iter().copied())
    };
    if result.is_ok() {
        for (k, &(t, r, sc)) in rows.iter().enumerate().skip(head + len) {
            w.set(k, t, r, sc).unwrap();
        }
    }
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
    fn parallel_range_writes_match_serial_bit_for_bit(
        seed in any::<u64>(),
        n in 17_000usize..32_000,
        width in prop_oneof![Just(1usize), 2usize..8, 8usize..200],
        head in 0.0f32..0.3,
        len in 0.5f32..1.0,
        spoil in arb_spoil(),
        threads in 1usize..=2,
    ) {
        let (mut serial, _) = scene(seed, n, width);
        let (mut parallel, _) = scene(seed, n, width);
        let mut rng = Rng(seed ^ 0x9e37_79b9_7f4a_7c15);
        let mut rows: Vec<Row> = (0..n).map(|_| rng.row()).collect();
        let head = (head * n as f32) as usize;
        let len = (((n - head) as f32 * len) as usize).max(1);
        let at = |f: f32| head + ((len - 1) as f32 * f) as usize;
        match spoil {
            Spoil::None => {}
            Spoil::Nan(f) => rows[at(f)].0.y = f32::NAN,
            Spoil::NearlyUnit(f) => rows[at(f)].1 = rows[at(f)].1 * 1.000_05,
        }
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let expected = write(&mut serial, &rows, head, len, false);
        let got = pool.install(|| write(&mut parallel, &rows, head, len, true));
        // The same result (the error names the same node: NodeIds of twin scenes differ
        // only in their scene tag, which `Debug` leaves out).
        prop_assert_eq!(format!("{:?}", got.0), format!("{:?}", expected.0));
        prop_assert!(got.1 == expected.1, "the written state differs");
        prop_assert!(got.2 == expected.2, "the state after update() differs");
    }
}

#[test]
fn a_large_range_takes_the_parallel_plan_and_matches_the_traversal() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        let (mut s, _) = scene(7, 50_000, 4);
        let plan = s.parallel_plan();
        assert!(
            plan.tasks >= 2 && plan.largest_task <= 50_000 / 4,
            "{plan:?}"
        );
        assert_eq!(plan.nodes, 50_000);
        let mut rng = Rng(11);
        let rows: Vec<Row> = (0..50_000).map(|_| rng.row()).collect();
        let mut w = s.pose_writer(s.frame().order_generation()).unwrap();
        assert_eq!(w.set_range_par(0, rows.len(), |k| rows[k]), Ok(50_000));
        drop(w);
        // Streamed as written: the update has nothing left to compute.
        let stats = s.update();
        assert_eq!(stats.recomputed, 50_000);
        // The reference traversal from the written locals gives the same matrices.
        let mut n = 0;
        s.traverse(|id, world, _| {
            assert_eq!(&s.world(id).unwrap(), world, "node {id}");
            let normal = armature_scenegraph::math::normal_matrix(world.matrix3).matrix;
            assert_eq!(s.normal_matrix(id).unwrap(), normal, "normal of {id}");
            n += 1;
        });
        assert_eq!(n, 50_000);
        let frame = s.frame();
        for (i, row) in rows.iter().enumerate().step_by(997) {
            let id = frame.node_id(i).unwrap();
            assert_eq!(
                s.local(id).unwrap(),
                Transform::from_trs(row.0, row.1, row.2)
            );
        }
    });
}

/// Writes `rows[..head]` with `set_range`, then `rows[head..head + len]` either with
/// `set_range_par_each` or, the reference, with `set` for each index in turn going on
/// past refused values, then `rows[head + len..]` one by one; returns the range write's
/// result (the reference's: its first error), the state with the writer dropped, and the
/// state after update.
#[allow(clippy::type_complexity)]
fn write_each(
    s: &mut Scene,
    rows: &[Row],
    head: usize,
    len: usize,
    parallel: bool,
) -> (
    Result<usize, SceneError>,
    Vec<(Transform, [f32; 12], [f32; 9], bool)>,
    Vec<(Transform, [f32; 12], [f32; 9], bool)>,
) {
    let mut w = s.pose_writer(s.frame().order_generation()).unwrap();
    w.set_range(0, rows[..head].iter().copied()).unwrap();
    let range = &rows[head..head + len];
    let result = if parallel {
        w.set_range_par_each(head, len, |k| range[k])
    } else {
        let mut first = None;
        for (k, &(t, r, sc)) in range.iter().enumerate() {
            if let Err(e) = w.set(head + k, t, r, sc) {
                first.get_or_insert(e);
            }
        }
        first.map_or(Ok(len), Err)
    };
    for (k, &(t, r, sc)) in rows.iter().enumerate().skip(head + len) {
        w.set(k, t, r, sc).unwrap();
    }
    drop(w);
    let written = state(s);
    s.update();
    (result, written, state(s))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, ..ProptestConfig::default() })]

    /// The one-pass write (each value checked by the task that writes it) gives bit for
    /// bit what `set` gives index by index, going on past refused values: the same stored
    /// locals (refused nodes keep theirs, nearly unit rotations renormalised, huge finite
    /// values stored), matrices and flags, the first refusal's error, and the same scene
    /// after `update()`; on pools of one and two threads.
    #[test]
    fn one_pass_range_writes_match_set_one_by_one(
        seed in any::<u64>(),
        n in 17_000usize..32_000,
        width in prop_oneof![Just(1usize), 2usize..8, 8usize..200],
        head in 0.0f32..0.3,
        len in 0.5f32..1.0,
        spoils in prop::collection::vec((0u8..4, 0.0f32..1.0), 0..4),
        threads in 1usize..=2,
    ) {
        let (mut serial, _) = scene(seed, n, width);
        let (mut parallel, _) = scene(seed, n, width);
        let mut rng = Rng(seed ^ 0x9e37_79b9_7f4a_7c15);
        let mut rows: Vec<Row> = (0..n).map(|_| rng.row()).collect();
        let head = (head * n as f32) as usize;
        let len = (((n - head) as f32 * len) as usize).max(1);
        for &(kind, f) in &spoils {
            let at = head + ((len - 1) as f32 * f) as usize;
            match kind {
                0 => rows[at].0.y = f32::NAN,
                1 => rows[at].1 *= 1.000_05,
                2 => rows[at].2.x = f32::INFINITY,
                // Finite but past the strict check's 1e30: stored as given.
                _ => rows[at].0.x = 3e31,
            }
        }
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let expected = write_each(&mut serial, &rows, head, len, false);
        let got = pool.install(|| write_each(&mut parallel, &rows, head, len, true));
        prop_assert_eq!(format!("{:?}", got.0), format!("{:?}", expected.0));
        prop_assert!(got.1 == expected.1, "the written state differs");
        prop_assert!(got.2 == expected.2, "the state after update() differs");
    }
}

/// A one-pass write past the end writes what fits and names the first index past it.
#[test]
fn a_one_pass_write_past_the_end_is_refused_by_index() {
    let (mut s, _) = scene(3, 100, 4);
    let rows = vec![(Vec3::X, Quat::IDENTITY, Vec3::ONE); 10];
    let mut w = s.pose_writer(s.frame().order_generation()).unwrap();
    assert_eq!(
        w.set_range_par_each(95, 10, |k| rows[k]),
        Err(SceneError::DenseIndexOutOfRange {
            index: 100,
            len: 100
        })
    );
    drop(w);
    s.update();
    let frame = s.frame();
    let last = frame.node_id(99).unwrap();
    assert_eq!(s.local(last).unwrap(), Transform::from_translation(Vec3::X));
}
