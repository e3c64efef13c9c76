//! Exact world bounds (`Scene::bounds`) of real files against their baseline.
//!
//! Files: Romeo and Panda (URDF with their COLLADA meshes, ../shared/urdf-samples) and
//! 2CylinderEngine (glTF, ../shared/gltf-samples). Cases, in the same run:
//! * `baseline_all_vertices`: the ideal loop of the exact box without any reuse: every
//!   referenced vertex of every drawn node (pre-collected into flat `Vec3A` arrays, the
//!   world matrices pre-read) transformed and folded into a min/max;
//! * `exact_bounds`: `Scene::bounds()` as a caller asking again (framing every frame, a
//!   Python loop) pays it: each mesh's hull points kept in the scene;
//! * `hull_points_once`: building every mesh's `HullPoints` (the one-time cost);
//! * `culling_bounds`: `Scene::culling_bounds()`, the conservative eight-corner box.
//!
//! A table at the end prints each case's mean per call and its ratio to the baseline.
//! Run: `cargo bench -p armature-loader --bench bounds`.

use std::cell::RefCell;
use std::hint::black_box;
use std::time::{Duration, Instant};

use armature_loader::{LoadOptions, load};
use armature_scenegraph::bounds::HullPoints;
use armature_scenegraph::glam::{Affine3A, Vec3A};
use armature_scenegraph::{MeshRef, Scene};
use criterion::{Criterion, criterion_group};

const FILES: &[(&str, &str, &str)] = &[
    (
        "romeo",
        "urdf-samples",
        "romeo/robots/romeo_description/urdf/romeo.urdf",
    ),
    (
        "panda",
        "urdf-samples",
        "panda/robots/panda_description/urdf/panda.urdf",
    ),
    (
        "engine",
        "gltf-samples",
        "glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb",
    ),
];

thread_local! {
    static TIMES: RefCell<Vec<(&'static str, &'static str, Duration, u64)>> = const { RefCell::new(Vec::new()) };
}

fn record(file: &'static str, case: &'static str, d: Duration, iters: u64) {
    TIMES.with(|t| t.borrow_mut().push((file, case, d, iters)));
}

/// Per drawn node: its world matrix and its mesh's referenced vertices.
fn flat(scene: &Scene) -> Vec<(Affine3A, Vec<Vec3A>)> {
    scene
        .iter::<MeshRef>()
        .map(|(id, m)| {
            let mesh = &scene.assets.meshes[m.0];
            let mut pts = Vec::new();
            for p in &mesh.primitives {
                let mut used = vec![p.indices.is_none(); p.positions.len()];
                for &i in p.indices.iter().flatten() {
                    used[i as usize] = true;
                }
                pts.extend(
                    p.positions
                        .iter()
                        .zip(&used)
                        .filter(|(_, u)| **u)
                        .map(|(v, _)| Vec3A::from(*v)),
                );
            }
            (scene.world(id).unwrap(), pts)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    for &(name, shared, file) in FILES {
        let Some(dir) = armature_testdata::shared_dir(shared) else {
            return;
        };
        let mut loaded = load(dir.join(file), &LoadOptions::default()).unwrap();
        loaded.scene.update();
        let scene = loaded.scene;
        let nodes = flat(&scene);
        let vertices: usize = nodes.iter().map(|n| n.1.len()).sum();
        let hull: usize = scene
            .assets
            .meshes
            .values()
            .map(|m| HullPoints::from_mesh(m).len())
            .sum();
        println!(
            "{name}: {} drawn nodes, {vertices} referenced vertices, {hull} hull points",
            nodes.len()
        );
        let mut g = c.benchmark_group(name);
        g.measurement_time(Duration::from_secs(2));
        g.warm_up_time(Duration::from_millis(300));
        g.bench_function("baseline_all_vertices", |b| {
            b.iter_custom(|iters| {
                let t = Instant::now();
                for _ in 0..iters {
                    let (mut lo, mut hi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
                    for (m, pts) in black_box(&nodes) {
                        for p in pts {
                            let q = m.transform_point3a(*p);
                            lo = lo.min(q);
                            hi = hi.max(q);
                        }
                    }
                    black_box((lo, hi));
                }
                let d = t.elapsed();
                record(name, "baseline_all_vertices", d, iters);
                d
            })
        });
        // Warm: the hull points are built by the first two calls.
        let b0 = scene.bounds();
        assert_eq!(scene.bounds(), b0);
        g.bench_function("exact_bounds", |b| {
            b.iter_custom(|iters| {
                let t = Instant::now();
                for _ in 0..iters {
                    black_box(black_box(&scene).bounds());
                }
                let d = t.elapsed();
                record(name, "exact_bounds", d, iters);
                d
            })
        });
        g.bench_function("hull_points_once", |b| {
            b.iter_custom(|iters| {
                let t = Instant::now();
                for _ in 0..iters {
                    for m in black_box(&scene).assets.meshes.values() {
                        black_box(HullPoints::from_mesh(m));
                    }
                }
                let d = t.elapsed();
                record(name, "hull_points_once", d, iters);
                d
            })
        });
        g.bench_function("culling_bounds", |b| {
            b.iter_custom(|iters| {
                let t = Instant::now();
                for _ in 0..iters {
                    black_box(black_box(&scene).culling_bounds());
                }
                let d = t.elapsed();
                record(name, "culling_bounds", d, iters);
                d
            })
        });
        g.finish();
    }
}

fn summary() {
    TIMES.with(|t| {
        let t = t.borrow();
        let mean = |file: &str, case: &str| -> Option<f64> {
            let (d, n) = t
                .iter()
                .filter(|e| e.0 == file && e.1 == case)
                .fold((0.0, 0u64), |(d, n), e| (d + e.2.as_secs_f64(), n + e.3));
            (n > 0).then(|| d / n as f64)
        };
        println!("\nfile     case                    mean/call   ×baseline");
        for &(file, _, _) in FILES {
            let Some(base) = mean(file, "baseline_all_vertices") else {
                continue;
            };
            for case in [
                "baseline_all_vertices",
                "exact_bounds",
                "hull_points_once",
                "culling_bounds",
            ] {
                if let Some(m) = mean(file, case) {
                    println!(
                        "{file:<8} {case:<23} {:>9.1} µs  {:>8.3}",
                        m * 1e6,
                        m / base
                    );
                }
            }
        }
    });
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    summary();
}
