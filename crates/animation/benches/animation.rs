//! Animated-frame benchmark (issue 11's workload).
//!
//! 100 000 nodes of a 4-ary tree, each with translation, rotation and scale channels,
//! LINEAR, 8 keys each at uneven times (every channel its own times). Cases, all in the
//! same run, one thread:
//! * `ideal`: the baseline, a plain loop over flat arrays: per node, binary-search each
//!   channel's key, lerp/slerp, compose TRS, multiply by the parent's world matrix,
//!   normal matrix (`armature_math::normal_matrix`);
//! * `frame`: the player's whole frame — `advance` + `evaluate` (sample with cursors,
//!   blend) + `apply` (write every local through `Scene::set_local`) — plus
//!   `Scene::update()` with normal matrices;
//! * `evaluate`, `apply`, `update`: the parts of `frame`, timed separately;
//! * `evaluate_random_seek`: `evaluate` after a seek to a random time every frame, so the
//!   per-channel cursors miss and every key is found by binary search.
//!
//! A table at the end prints ns/node and the ratio to `ideal` (means over all timed
//! iterations). Run: `cargo bench -p armature-animation --bench animation`.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::hint::black_box;
use std::time::{Duration, Instant};

use armature_animation::Player;
use criterion::{Criterion, criterion_group};
use glam::{Affine3A, Mat3A};

mod common;
use common::{DT, NODES, Rng, build, ideal};

type Results = BTreeMap<&'static str, (Duration, u64)>;

thread_local! {
    static RESULTS: RefCell<Results> = const { RefCell::new(BTreeMap::new()) };
}

fn timed(case: &'static str, iters: u64, mut f: impl FnMut() -> Duration) -> Duration {
    let total: Duration = (0..iters).map(|_| f()).sum();
    RESULTS.with(|r| {
        let mut r = r.borrow_mut();
        let e = r.entry(case).or_insert((Duration::ZERO, 0));
        e.0 += total;
        e.1 += iters;
    });
    total
}

fn bench_animation(c: &mut Criterion) {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let (mut scene, parent, tracks, clip) = build();
    let duration = clip.duration();
    let mut player = Player::new(&scene, vec![clip]).unwrap();
    let layer = player.add_layer(0).unwrap();

    let mut g = c.benchmark_group("tree4_100k_trs");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(2));
    g.warm_up_time(Duration::from_millis(300));

    let mut world = vec![Affine3A::IDENTITY; NODES];
    let mut normal = vec![Mat3A::IDENTITY; NODES];
    let mut t = 0.0f32;
    g.bench_function("ideal", |b| {
        b.iter_custom(|iters| {
            timed("ideal", iters, || {
                t = (t + DT) % duration;
                let start = Instant::now();
                ideal(
                    black_box(&parent),
                    black_box(&tracks),
                    t,
                    &mut world,
                    &mut normal,
                );
                start.elapsed()
            })
        })
    });
    black_box((&world, &normal));

    g.bench_function("frame", |b| {
        b.iter_custom(|iters| {
            timed("frame", iters, || {
                one.install(|| {
                    let start = Instant::now();
                    player.update(&mut scene, DT).unwrap();
                    black_box(scene.update());
                    start.elapsed()
                })
            })
        })
    });
    g.bench_function("evaluate", |b| {
        b.iter_custom(|iters| {
            timed("evaluate", iters, || {
                player.advance(DT).unwrap();
                let start = Instant::now();
                player.evaluate();
                start.elapsed()
            })
        })
    });
    // Every frame at an unrelated time: the cursors miss and every key is found by
    // binary search, which shows what the cursors save in `evaluate`.
    let mut jump = Rng(7);
    g.bench_function("evaluate_random_seek", |b| {
        b.iter_custom(|iters| {
            timed("evaluate_random_seek", iters, || {
                player.seek(layer, jump.range(0.0, duration)).unwrap();
                let start = Instant::now();
                player.evaluate();
                start.elapsed()
            })
        })
    });
    g.bench_function("apply", |b| {
        b.iter_custom(|iters| {
            timed("apply", iters, || {
                let start = Instant::now();
                player.apply(&mut scene).unwrap();
                start.elapsed()
            })
        })
    });
    g.bench_function("update", |b| {
        b.iter_custom(|iters| {
            timed("update", iters, || {
                one.install(|| {
                    player.apply(&mut scene).unwrap();
                    let start = Instant::now();
                    black_box(scene.update());
                    start.elapsed()
                })
            })
        })
    });
    g.finish();
}

fn print_table() {
    RESULTS.with(|r| {
        let r = r.borrow();
        let mean = |case: &str| r.get(case).map(|(d, it)| d.as_secs_f64() / *it as f64);
        let Some(ideal) = mean("ideal") else { return };
        println!(
            "\n| case (tree4_100k, T+R+S LINEAR, 8 keys) | time/frame | ns/node | ratio to ideal |"
        );
        println!("|---|---:|---:|---:|");
        for case in [
            "ideal",
            "frame",
            "evaluate",
            "evaluate_random_seek",
            "apply",
            "update",
        ] {
            if let Some(t) = mean(case) {
                println!(
                    "| {case} | {:.2} ms | {:.1} | {:.2}× |",
                    t * 1e3,
                    t * 1e9 / NODES as f64,
                    t / ideal
                );
            }
        }
    });
}

criterion_group!(benches, bench_animation);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    print_table();
}
