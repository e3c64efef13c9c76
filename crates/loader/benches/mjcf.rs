//! Setting MuJoCo's qpos on an MJCF model and propagating: the DeepMind Control Suite
//! humanoid of `../shared/mjcf-samples` (17 bodies, nq 28: a free joint and 21 hinges,
//! 2-3 per body; skipped with a message when the folder is missing).
//!
//! Cases, all measured in the same run:
//! * `baseline_loop`: the plain loop `world[i] = world[parent[i]] * local[i]` over the
//!   17 bodies with the local matrices already computed: the floor any propagation has;
//! * `set_qpos`: `mjcf::set_qpos` alone (MuJoCo's `mj_kinematics` for body poses in
//!   double precision, then each body node's local transform written);
//! * `set_qpos_update`: `mjcf::set_qpos` and `Scene::update()` (every node's world
//!   matrix, geoms and sites included: 17 bodies, 21 geoms... 40 nodes in all): what a
//!   caller does per frame.
//!
//! After criterion's report a paired measurement (the cases in turns, median over the
//! turns) prints ns per call and the ratio to the baseline. Compare with MuJoCo's own
//! `mj_kinematics` (BENCHMARKS.md, issue 24). Run:
//! `cargo bench -p armature-loader --bench mjcf`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use armature_loader::{LoadOptions, mjcf};
use criterion::{Criterion, criterion_group};
use glam::Affine3A;

/// A humanoid configuration: qpos0 moved a little on every joint (the free joint's
/// quaternion unnormalised, as MuJoCo accepts).
fn qpos(model: &mjcf::MjcfModel, t: f64) -> Vec<f64> {
    let mut q = model.qpos0().to_vec();
    for (i, v) in q.iter_mut().enumerate() {
        *v += 0.1 * ((i as f64) * 0.7 + t).sin();
    }
    q
}

fn bench(c: &mut Criterion) {
    let Some(dir) = armature_testdata::shared_dir("mjcf-samples") else {
        return;
    };
    let path = dir.join("dm_control/suite/humanoid.xml");
    let mut loaded = armature_loader::load(&path, &LoadOptions::default()).expect("humanoid loads");
    let model = mjcf::model(&loaded.scene).unwrap().clone();
    let q = qpos(&model, 0.3);
    // The baseline's flat arrays: parents and locals of the 17 bodies.
    let parents: Vec<usize> = model
        .bodies()
        .iter()
        .map(|b| b.parent.unwrap_or(0))
        .collect();
    mjcf::set_qpos(&mut loaded.scene, &q).unwrap();
    let locals: Vec<Affine3A> = (0..model.bodies().len())
        .map(|i| {
            loaded
                .scene
                .local(model.body_node(i).unwrap())
                .unwrap()
                .to_affine()
        })
        .collect();
    let mut world = vec![Affine3A::IDENTITY; locals.len()];
    let baseline = |world: &mut [Affine3A]| {
        world[0] = locals[0];
        for i in 1..locals.len() {
            world[i] = world[parents[i]] * locals[i];
        }
    };
    let mut g = c.benchmark_group("mjcf_humanoid");
    g.bench_function("baseline_loop", |b| {
        b.iter(|| {
            baseline(black_box(&mut world));
            black_box(&world);
        })
    });
    g.bench_function("set_qpos", |b| {
        b.iter(|| mjcf::set_qpos(&mut loaded.scene, black_box(&q)).unwrap())
    });
    g.bench_function("set_qpos_update", |b| {
        b.iter(|| {
            mjcf::set_qpos(&mut loaded.scene, black_box(&q)).unwrap();
            black_box(loaded.scene.update());
        })
    });
    g.finish();

    // Paired: the three in turns, 64 calls each per turn; medians over 200 turns.
    const CALLS: u32 = 64;
    let mut t: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for _ in 0..200 {
        let s = Instant::now();
        for _ in 0..CALLS {
            baseline(black_box(&mut world));
        }
        t[0].push(per_call(s.elapsed(), CALLS));
        let s = Instant::now();
        for _ in 0..CALLS {
            mjcf::set_qpos(&mut loaded.scene, black_box(&q)).unwrap();
        }
        t[1].push(per_call(s.elapsed(), CALLS));
        let s = Instant::now();
        for _ in 0..CALLS {
            mjcf::set_qpos(&mut loaded.scene, black_box(&q)).unwrap();
            black_box(loaded.scene.update());
        }
        t[2].push(per_call(s.elapsed(), CALLS));
    }
    let med: Vec<f64> = t.iter_mut().map(|v| median(v)).collect();
    println!(
        "\nMJCF humanoid ({} bodies, {} nodes, nq {}), paired medians:",
        model.bodies().len(),
        loaded.scene.node_count(),
        model.nq()
    );
    println!("| case | ns/call | × baseline |\n| --- | ---: | ---: |");
    for (name, m) in ["baseline_loop", "set_qpos", "set_qpos_update"]
        .iter()
        .zip(&med)
    {
        println!("| {name} | {m:.0} | {:.1} |", m / med[0]);
    }
}

fn per_call(d: Duration, calls: u32) -> f64 {
    d.as_nanos() as f64 / calls as f64
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}
