//! Every frame at the speed of a flat loop (issue 26): the animated 100 000-node frame in
//! every order of construction, the dense sampling path, the bulk write, on one and two
//! threads, each against its ideal loop in the same run.
//!
//! Workload (`common`): a 4-ary tree of 100 000 nodes, T, R and S LINEAR channels of 8
//! uneven keys per node (300 000 channels). Cases:
//! * `ideal`: the baseline, the plain loop over flat arrays — per node, binary-search each
//!   channel's key, lerp/slerp (the closed form with libm's `atan2`/`sin`), compose,
//!   multiply by the parent's world, normal matrix (one thread);
//! * `ideal_fast_slerp`: the same loop with the library's trigonometry-free slerp (the
//!   player's own arithmetic: the floor a flat loop reaches with it);
//! * `ideal_kernel`: the ideal *kernel* with normals, reading a dense TRS buffer sampled
//!   beforehand (compose, parent multiply, normal matrix; one thread): the baseline of the
//!   bulk write;
//! * `frame`: `Player::update` + `Scene::update()` with normals, the player built after the
//!   scene's first update;
//! * `frame_early`: the same with a player built *before* the first update, used after a
//!   spawn and a despawn (the orders of construction the fast path used to lose);
//! * `dense_frame`: `DenseClip::sample` + `DenseClip::write` + `Scene::update()`;
//! * `bulk_write`: `DenseClip::write` of the buffer sampled beforehand + `Scene::update()`
//!   (the user's dense buffer handed to `set_range`);
//! * `evaluate`: `Player::evaluate` alone;
//! * `blend`: a frame (`Player::update` + `Scene::update()`) of a player blending two
//!   layers of the clip at weight ½ each, half a clip apart (twice the sampling, the
//!   blend by ranges of slots);
//! * `ideal_sample`: the ideal loop's sampling alone (binary search, lerp, the library's
//!   slerp) over the flat arrays into a dense TRS buffer, and `ideal_sample_2t` the same
//!   loop cut in halves on two threads: the machine's own ceiling for sampling on two
//!   threads (no library code: if this flat loop does not reach 2×, neither can the
//!   player, whose sampling reads more memory per channel);
//! * `ideal_kernel_2t`: the ideal kernel on two threads (the root, then its child subtrees
//!   cut in two halves, each a plain loop): the kernel's own ceiling on two threads,
//!   beside `bulk_write_2t`;
//! * `…_2t`: the same on a rayon pool of two threads (the others run on a pool of one).
//!
//! Measurement: every case through criterion, then **paired, interleaved rounds**: each
//! round runs every case once, in turn, and the table gives per case the median time and
//! the median over rounds of its ratio to the baseline of the same round (what counts on
//! a shared machine). The work split of the parallel sampling is printed per thread
//! count. Run: `cargo bench -p armature-animation --bench frame -- --warm-up-time 1
//! --measurement-time 3` (`FRAME_ROUNDS` sets the number of paired rounds, default 40).

use std::hint::black_box;
use std::time::{Duration, Instant};

use armature_animation::parallel::work_split;
use armature_animation::{DenseClip, Player, dense::Row};
use armature_math::normal_matrix;
use armature_scenegraph::{Scene, Transform};
use criterion::{Criterion, criterion_group};
use glam::{Affine3A, Mat3A};

mod common;
use common::{DT, NODES, Tracks, build_with, ideal, ideal_fast, lerp3, segment};

/// The ideal loop's sampling alone, into a dense TRS buffer (`tracks` and `out` the same
/// length).
#[inline(never)]
fn ideal_sample(tracks: &[Tracks], t: f32, out: &mut [Row]) {
    for (tr, row) in tracks.iter().zip(out) {
        let (k, s) = segment(&tr.r_times, t);
        let r = armature_animation::slerp::slerp(tr.r[k], tr.r[k + 1], s);
        *row = (
            lerp3(&tr.t_times, &tr.t, t),
            r,
            lerp3(&tr.s_times, &tr.s, t),
        );
    }
}

/// [`ideal_sample`] cut into halves down to `NODES / 8` rows, on rayon's pool.
fn ideal_sample_split(tracks: &[Tracks], t: f32, out: &mut [Row]) {
    if tracks.len() <= NODES / 8 {
        ideal_sample(tracks, t, out);
        return;
    }
    let mid = tracks.len() / 2;
    let (tl, tr) = tracks.split_at(mid);
    let (ol, or) = out.split_at_mut(mid);
    rayon::join(
        || ideal_sample_split(tl, t, ol),
        || ideal_sample_split(tr, t, or),
    );
}

/// The ideal kernel with normals over a dense TRS buffer.
#[inline(never)]
fn ideal_kernel(parent: &[u32], trs: &[Row], world: &mut [Affine3A], normal: &mut [Mat3A]) {
    for i in 0..parent.len() {
        let (t, r, s) = trs[i];
        let local = Affine3A::from_scale_rotation_translation(s, r, t);
        let p = parent[i];
        let w = if p == u32::MAX {
            local
        } else {
            world[p as usize] * local
        };
        world[i] = w;
        normal[i] = normal_matrix(w.matrix3).matrix;
    }
}

/// [`ideal_kernel`] of nodes `base..base + world.len()` (`world` and `normal` hold just
/// those), whose parents are among them or the root (node 0, of world matrix `root`).
#[inline(never)]
fn ideal_kernel_part(
    parent: &[u32],
    trs: &[Row],
    base: usize,
    root: Affine3A,
    world: &mut [Affine3A],
    normal: &mut [Mat3A],
) {
    for k in 0..world.len() {
        let i = base + k;
        let (t, r, s) = trs[i];
        let local = Affine3A::from_scale_rotation_translation(s, r, t);
        let p = parent[i] as usize;
        let w = if p < base {
            root * local
        } else {
            world[p - base] * local
        };
        world[k] = w;
        normal[k] = normal_matrix(w.matrix3).matrix;
    }
}

/// [`ideal_kernel`] on two threads: the root, then its child subtrees cut at the child
/// nearest the middle (`mid`), each half a plain loop (the ideal kernel's own ceiling on
/// two threads, beside the pose write's).
fn ideal_kernel_2t(
    parent: &[u32],
    trs: &[Row],
    mid: usize,
    world: &mut [Affine3A],
    normal: &mut [Mat3A],
) {
    let (t, r, s) = trs[0];
    let root = Affine3A::from_scale_rotation_translation(s, r, t);
    world[0] = root;
    normal[0] = normal_matrix(root.matrix3).matrix;
    let (wl, wr) = world[1..].split_at_mut(mid - 1);
    let (nl, nr) = normal[1..].split_at_mut(mid - 1);
    rayon::join(
        || ideal_kernel_part(parent, trs, 1, root, wl, nl),
        || ideal_kernel_part(parent, trs, mid, root, wr, nr),
    );
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Case {
    Ideal,
    IdealFast,
    IdealKernel,
    Frame,
    FrameEarly,
    Frame2t,
    DenseFrame,
    DenseFrame2t,
    BulkWrite,
    BulkWrite2t,
    Evaluate,
    Evaluate2t,
    Blend,
    Blend2t,
    IdealSample,
    IdealSample2t,
    IdealKernel2t,
}

const CASES: [(Case, &str); 17] = [
    (Case::Ideal, "ideal"),
    (Case::IdealFast, "ideal_fast_slerp"),
    (Case::IdealKernel, "ideal_kernel"),
    (Case::Frame, "frame"),
    (Case::FrameEarly, "frame_early"),
    (Case::Frame2t, "frame_2t"),
    (Case::DenseFrame, "dense_frame"),
    (Case::DenseFrame2t, "dense_frame_2t"),
    (Case::BulkWrite, "bulk_write"),
    (Case::BulkWrite2t, "bulk_write_2t"),
    (Case::Evaluate, "evaluate"),
    (Case::Evaluate2t, "evaluate_2t"),
    (Case::Blend, "blend"),
    (Case::Blend2t, "blend_2t"),
    (Case::IdealSample, "ideal_sample"),
    (Case::IdealSample2t, "ideal_sample_2t"),
    (Case::IdealKernel2t, "ideal_kernel_2t"),
];

struct State {
    one: rayon::ThreadPool,
    two: rayon::ThreadPool,
    scene: Scene,
    parent: Vec<u32>,
    tracks: Vec<Tracks>,
    duration: f32,
    t: f32,
    world: Vec<Affine3A>,
    normal: Vec<Mat3A>,
    late: Player,
    early: Player,
    blend: Player,
    dense: DenseClip,
    pose: Vec<Row>,
    /// Sampled once, for the bulk write and the ideal kernel.
    fixed: Vec<Row>,
    /// The root's child nearest the middle of the order (where `ideal_kernel_2t` cuts).
    root_mid: usize,
}

fn setup() -> State {
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    // The early player: built on a scene that was never updated.
    let (mut scene, parent, tracks, clip) = build_with(false);
    let duration = clip.duration();
    let mut early = Player::new(&scene, vec![clip.clone()]).unwrap();
    early.add_layer(0).unwrap();
    early.update(&mut scene, DT).unwrap();
    scene.update();
    // A spawn and a despawn: the same tree, a rebuilt order.
    let root = scene.roots().next().unwrap();
    let extra = scene.spawn(Some(root), Transform::IDENTITY).unwrap();
    scene.update();
    scene.despawn(extra).unwrap();
    scene.update();
    let mut late = Player::new(&scene, vec![clip.clone()]).unwrap();
    late.add_layer(0).unwrap();
    let mut blend = Player::new(&scene, vec![clip.clone()]).unwrap();
    for (k, weight) in [(0.0, 0.5), (0.5, 0.5)] {
        let layer = blend.add_layer(0).unwrap();
        blend.set_weight(layer, weight).unwrap();
        blend.seek(layer, k * duration).unwrap();
    }
    let mut dense = DenseClip::new(&scene, clip).unwrap();
    let mut fixed = dense.rest_pose();
    dense.sample(0.7, &mut fixed).unwrap();
    let pose = dense.rest_pose();
    // Pre-order: the root's children start its subtrees; cut at the one nearest the middle.
    let root_mid = (1..NODES)
        .filter(|&i| parent[i] == 0)
        .min_by_key(|&i| i.abs_diff(NODES / 2))
        .unwrap();
    State {
        one: pool(1),
        two: pool(2),
        scene,
        parent,
        tracks,
        duration,
        t: 0.0,
        world: vec![Affine3A::IDENTITY; NODES],
        normal: vec![Mat3A::IDENTITY; NODES],
        late,
        early,
        blend,
        dense,
        pose,
        fixed,
        root_mid,
    }
}

fn run(case: Case, st: &mut State) -> Duration {
    st.t = (st.t + DT) % st.duration;
    let t = st.t;
    let two = matches!(
        case,
        Case::Frame2t
            | Case::DenseFrame2t
            | Case::BulkWrite2t
            | Case::Evaluate2t
            | Case::Blend2t
            | Case::IdealSample2t
            | Case::IdealKernel2t
    );
    let pool = if two { &st.two } else { &st.one };
    let State {
        scene,
        parent,
        tracks,
        world,
        normal,
        late,
        early,
        blend,
        dense,
        pose,
        fixed,
        root_mid,
        ..
    } = st;
    pool.install(|| match case {
        Case::Ideal => {
            let start = Instant::now();
            ideal(black_box(parent), black_box(tracks), t, world, normal);
            start.elapsed()
        }
        Case::IdealFast => {
            let start = Instant::now();
            ideal_fast(black_box(parent), black_box(tracks), t, world, normal);
            start.elapsed()
        }
        Case::IdealKernel => {
            let start = Instant::now();
            ideal_kernel(black_box(parent), black_box(fixed), world, normal);
            start.elapsed()
        }
        Case::IdealKernel2t => {
            let mid = *root_mid;
            let start = Instant::now();
            ideal_kernel_2t(black_box(parent), black_box(fixed), mid, world, normal);
            start.elapsed()
        }
        Case::IdealSample | Case::IdealSample2t => {
            let start = Instant::now();
            ideal_sample_split(black_box(tracks), t, pose);
            start.elapsed()
        }
        Case::Frame | Case::Frame2t | Case::FrameEarly | Case::Blend | Case::Blend2t => {
            let player = match case {
                Case::FrameEarly => early,
                Case::Blend | Case::Blend2t => blend,
                _ => late,
            };
            let start = Instant::now();
            player.update(scene, DT).unwrap();
            black_box(scene.update());
            start.elapsed()
        }
        Case::DenseFrame | Case::DenseFrame2t => {
            let start = Instant::now();
            dense.sample(t, pose).unwrap();
            let mut writer = scene.pose_writer(dense.order_generation()).unwrap();
            dense.write(&mut writer, pose).unwrap();
            drop(writer);
            black_box(scene.update());
            start.elapsed()
        }
        Case::BulkWrite | Case::BulkWrite2t => {
            let start = Instant::now();
            let mut writer = scene.pose_writer(dense.order_generation()).unwrap();
            dense.write(&mut writer, fixed).unwrap();
            drop(writer);
            black_box(scene.update());
            start.elapsed()
        }
        Case::Evaluate | Case::Evaluate2t => {
            late.advance(DT).unwrap();
            let start = Instant::now();
            late.evaluate();
            start.elapsed()
        }
    })
}

fn bench_frame(c: &mut Criterion) {
    let mut st = setup();
    let mut g = c.benchmark_group("frame_100k");
    g.sample_size(10);
    for (case, name) in CASES {
        g.bench_function(name, |b| {
            b.iter_custom(|iters| (0..iters).map(|_| run(case, &mut st)).sum())
        });
    }
    g.finish();
    // The two-thread ideal kernel computes the one-thread kernel's matrices.
    let State {
        two,
        parent,
        fixed,
        world,
        normal,
        root_mid,
        ..
    } = &mut st;
    ideal_kernel(parent, fixed, world, normal);
    let expected = (world.clone(), normal.clone());
    two.install(|| ideal_kernel_2t(parent, fixed, *root_mid, world, normal));
    assert!(*world == expected.0 && *normal == expected.1);
    // The early player really is on the fast path.
    assert_eq!(
        st.early.last_write(),
        Some(armature_animation::WritePath::Dense)
    );
    paired(&mut st);
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn paired(st: &mut State) {
    let rounds: usize = std::env::var("FRAME_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(40);
    let mut times = vec![Vec::with_capacity(rounds); CASES.len()];
    println!("\nload before the paired rounds: {}", load());
    for _ in 0..rounds {
        for (k, (case, _)) in CASES.iter().enumerate() {
            times[k].push(run(*case, st).as_secs_f64());
        }
    }
    let base = |name: &str| match name {
        "bulk_write" | "bulk_write_2t" | "ideal_kernel_2t" => 2,
        _ => 0,
    };
    println!(
        "\n| case ({NODES} nodes, T+R+S LINEAR, 8 keys; {rounds} paired rounds) | median ms | ns/node | median paired ratio | to | ratio to ideal_fast_slerp |"
    );
    println!("|---|---:|---:|---:|---|---:|");
    let paired_ratio = |k: usize, b: usize| {
        let mut r: Vec<f64> = times[k].iter().zip(&times[b]).map(|(x, y)| x / y).collect();
        median(&mut r)
    };
    for (k, (_, name)) in CASES.iter().enumerate() {
        let b = base(name);
        let m = median(&mut times[k].clone());
        println!(
            "| {name} | {:.2} | {:.1} | {:.2}× | {} | {:.2}× |",
            m * 1e3,
            m * 1e9 / NODES as f64,
            paired_ratio(k, b),
            CASES[b].1,
            paired_ratio(k, 1)
        );
    }
    // Two threads against one, paired.
    for (two, one) in [
        ("frame_2t", "frame"),
        ("dense_frame_2t", "dense_frame"),
        ("bulk_write_2t", "bulk_write"),
        ("evaluate_2t", "evaluate"),
        ("blend_2t", "blend"),
        ("ideal_sample_2t", "ideal_sample"),
        ("ideal_kernel_2t", "ideal_kernel"),
    ] {
        let k = |n: &str| CASES.iter().position(|c| c.1 == n).unwrap();
        let mut r: Vec<f64> = times[k(one)]
            .iter()
            .zip(&times[k(two)])
            .map(|(a, b)| a / b)
            .collect();
        println!(
            "speed-up of {two} over {one}: {:.2}× (median of paired rounds)",
            median(&mut r)
        );
    }
    println!("load after the paired rounds: {}", load());
    work_splits(&st.scene);
}

/// The work split per thread count (tasks × largest task), for checking the scaling claim
/// on a bigger machine (see BENCHMARKS.md).
fn work_splits(scene: &Scene) {
    let plan = scene.parallel_plan();
    println!(
        "\nwork split: propagation and the pose write (whatever the thread count): {} serial spine nodes, then {} tasks of {}–{} nodes ({} nodes)",
        plan.spine, plan.tasks, plan.smallest_task, plan.largest_task, plan.nodes
    );
    println!("work split of sampling and blending (tasks × largest task):");
    for threads in [1, 2, 4, 8, 16] {
        let p = work_split(3 * NODES, threads);
        let d = work_split(NODES, threads);
        // Blending splits the slots (3 per node here) with the same rule.
        println!(
            "  {threads:>2} threads: player sampling {} × {} channels, blending {} × {} slots, dense clip {} × {} rows",
            p.tasks, p.task_items, p.tasks, p.task_items, d.tasks, d.task_items
        );
    }
}

/// The load average (`/proc/loadavg`), to print beside the figures.
fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".to_owned())
}

criterion_group!(benches, bench_frame);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}
