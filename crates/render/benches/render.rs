//! Renderer benchmarks.
//!
//! * `extract_upload_100k`: CPU time per frame for 100 000 drawable nodes of one mesh to
//!   be extracted (the draw-list currency check over every `MeshRef`) and their matrices
//!   converted and uploaded (`InstanceBuffer::sync` plus the queue submit that flushes the
//!   write), without drawing. Baseline in the same run: a plain copy of the same world
//!   matrices into a `Vec`. Cases: every node moved, one node moved, nothing moved.
//! * `fps_1024x768`: whole frames (render and wait for the GPU) at 1024×768 on the
//!   software adapter (Mesa lavapipe, no MSAA), for the lecture robot (the built-in
//!   robot scene's RON file), 2CylinderEngine and a grid of 10 000 cubes; baseline in the
//!   same run: a frame of an empty scene (clear only).
//!
//! A table with ratios (and frames per second) prints at the end.
//! Run: `cargo bench -p armature-render --bench render`.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::hint::black_box;
use std::time::{Duration, Instant};

use armature_render::draw::DrawList;
use armature_render::instances::InstanceBuffer;
use armature_render::{GpuOptions, HeadlessRenderer, RenderCamera, RendererOptions};
use armature_scenegraph::{Mesh, MeshRef, Primitive, Scene, Transform};
use criterion::{Criterion, criterion_group};
use glam::{Affine3A, Quat, Vec3};

thread_local! {
    static RESULTS: RefCell<BTreeMap<(String, String), (Duration, u64)>> = const { RefCell::new(BTreeMap::new()) };
}

fn record(group: &str, case: &str, d: Duration, iters: u64) {
    RESULTS.with(|r| {
        let mut r = r.borrow_mut();
        let e = r
            .entry((group.to_owned(), case.to_owned()))
            .or_insert((Duration::ZERO, 0));
        e.0 += d;
        e.1 += iters;
    });
}

fn timed(group: &str, case: &str, iters: u64, mut f: impl FnMut() -> Duration) -> Duration {
    let total: Duration = (0..iters).map(|_| f()).sum();
    record(group, case, total, iters);
    total
}

fn cube() -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for (n, u, v) in [
        (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    ] {
        let b = positions.len() as u32;
        for (a, c) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            positions.push(0.5 * (n + u * a + v * c));
        }
        indices.extend([b, b + 1, b + 2, b, b + 2, b + 3]);
    }
    Mesh::from_primitive(
        Some("cube".into()),
        Primitive::triangles(positions, indices),
    )
}

/// `n` cubes under 100 parents, on a grid, slightly rotated and scaled.
fn grid(n: usize) -> (Scene, Vec<armature_scenegraph::NodeId>) {
    let mut scene = Scene::with_capacity(n + 100);
    let mesh = scene.assets.meshes.insert(cube());
    let parents: Vec<_> = (0..100)
        .map(|i| {
            scene
                .spawn(
                    None,
                    Transform::from_translation(Vec3::new(0.0, 0.0, -(i as f32) * 2.0)),
                )
                .unwrap()
        })
        .collect();
    let side = (n / 100) as f32;
    let mut nodes = Vec::with_capacity(n);
    for i in 0..n {
        let t =
            Transform::from_translation(Vec3::new((i % (n / 100)) as f32 - side / 2.0, 0.0, 0.0))
                .with_rotation(Quat::from_rotation_y(i as f32 * 0.01))
                .with_scale(Vec3::new(0.5, 0.8, 0.6));
        let id = scene.spawn(Some(parents[i % 100]), t).unwrap();
        scene.insert(id, MeshRef(mesh)).unwrap();
        nodes.push(id);
    }
    scene.update();
    (scene, nodes)
}

fn bench_extract(c: &mut Criterion) {
    let Ok(r) = HeadlessRenderer::new(
        &GpuOptions::software_vulkan(),
        8,
        8,
        RendererOptions::default(),
    ) else {
        eprintln!("skipping: no software adapter (apt-get install mesa-vulkan-drivers)");
        return;
    };
    let (device, queue) = (r.gpu().device.clone(), r.gpu().queue.clone());
    let n = 100_000;
    let group = "extract_upload_100k";
    let (mut scene, nodes) = grid(n);
    let mut instances = InstanceBuffer::new(&device, n as u64 + 100);
    instances.sync(&device, &queue, &scene.frame()).unwrap();
    let list = DrawList::build(&scene, |d| scene.frame().is_mirrored(d));
    assert_eq!(list.groups.len(), 1);
    let mut g = c.benchmark_group(group);
    g.sample_size(20);
    g.measurement_time(Duration::from_secs(3));
    g.warm_up_time(Duration::from_millis(500));

    let mut copy = vec![Affine3A::IDENTITY; scene.frame().world_matrices().len()];
    g.bench_function("copy_baseline", |b| {
        b.iter_custom(|iters| {
            timed(group, "copy_baseline", iters, || {
                let t = Instant::now();
                copy.copy_from_slice(black_box(scene.frame().world_matrices()));
                black_box(&copy);
                t.elapsed()
            })
        })
    });
    let frame = |scene: &Scene, instances: &mut InstanceBuffer| {
        assert!(list.is_current(scene));
        let report = instances.sync(&device, &queue, &scene.frame()).unwrap();
        queue.submit([]);
        report.bytes
    };
    g.bench_function("all_moved", |b| {
        b.iter_custom(|iters| {
            timed(group, "all_moved", iters, || {
                instances.invalidate();
                let t = Instant::now();
                black_box(frame(&scene, &mut instances));
                let e = t.elapsed();
                device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
                e
            })
        })
    });
    let mut k = 0usize;
    g.bench_function("one_moved", |b| {
        b.iter_custom(|iters| {
            timed(group, "one_moved", iters, || {
                k = (k + 7919) % n;
                scene
                    .set_local(
                        nodes[k],
                        Transform::from_translation(Vec3::new(0.0, k as f32 * 1e-3, 0.0)),
                    )
                    .unwrap();
                scene.update();
                let t = Instant::now();
                black_box(frame(&scene, &mut instances));
                t.elapsed()
            })
        })
    });
    g.bench_function("nothing_moved", |b| {
        b.iter_custom(|iters| {
            timed(group, "nothing_moved", iters, || {
                scene.update();
                let t = Instant::now();
                black_box(frame(&scene, &mut instances));
                t.elapsed()
            })
        })
    });
    g.finish();
}

fn bench_fps(c: &mut Criterion) {
    let (w, h) = (1024, 768);
    let opts = RendererOptions {
        samples: 1,
        ..Default::default()
    };
    let Ok(mut r) = HeadlessRenderer::new(&GpuOptions::software_vulkan(), w, h, opts) else {
        eprintln!("skipping: no software adapter (apt-get install mesa-vulkan-drivers)");
        return;
    };
    let group = "fps_1024x768";
    let mut scenes: Vec<(&str, Scene)> = Vec::new();
    let mut empty = Scene::new();
    empty.update();
    scenes.push(("clear_baseline", empty));
    let engine = armature_testdata::shared_dir("gltf-samples")
        .map(|d| d.join("glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb"));
    if let Some(path) = engine {
        let mut s = armature_loader::load(&path, &armature_loader::LoadOptions::default())
            .expect("2CylinderEngine loads")
            .scene;
        s.update();
        scenes.push(("2CylinderEngine", s));
    }
    let robot =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes/robot.ron");
    if let Ok(text) = std::fs::read_to_string(&robot) {
        let mut s = armature_loader::ron::from_str(&text, robot.parent(), &Default::default())
            .expect("robot.ron loads")
            .scene;
        s.update();
        scenes.push(("robot", s));
    }
    scenes.push(("cubes_10k", grid(10_000).0));
    let mut g = c.benchmark_group(group);
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(4));
    g.warm_up_time(Duration::from_millis(500));
    for (name, scene) in &scenes {
        let camera = RenderCamera::default_for(scene, w as f32 / h as f32);
        r.renderer().clear_cache();
        let stats = r.render_only(scene, &camera).unwrap();
        eprintln!(
            "{name}: {} draw calls, {} instances, {} triangles on {}",
            stats.draw_calls,
            stats.instances,
            stats.triangles,
            r.adapter_info().name
        );
        g.bench_function(*name, |b| {
            b.iter_custom(|iters| {
                timed(group, name, iters, || {
                    let t = Instant::now();
                    black_box(r.render_only(scene, &camera).unwrap());
                    t.elapsed()
                })
            })
        });
    }
    // Where 2CylinderEngine's time goes: the same frame with the cheapest fragment shading
    // (normals view), with the shadow, and at a sixteenth of the pixels.
    if let Some((_, engine)) = scenes.iter().find(|(n, _)| *n == "2CylinderEngine") {
        let camera = RenderCamera::default_for(engine, w as f32 / h as f32);
        r.renderer()
            .set_shading(armature_render::ShadingMode::Normals);
        g.bench_function("2CylinderEngine_normals_view", |b| {
            b.iter_custom(|iters| {
                timed(group, "2CylinderEngine_normals_view", iters, || {
                    let t = Instant::now();
                    black_box(r.render_only(engine, &camera).unwrap());
                    t.elapsed()
                })
            })
        });
        r.renderer().set_shading(armature_render::ShadingMode::Lit);
        // The shadow's cost: the same frame with RendererOptions::shadows (one more
        // depth-only pass of every triangle into a 2048² map, and its 3×3 filter).
        r.renderer().set_shadows(true);
        g.bench_function("2CylinderEngine_shadows", |b| {
            b.iter_custom(|iters| {
                timed(group, "2CylinderEngine_shadows", iters, || {
                    let t = Instant::now();
                    black_box(r.render_only(engine, &camera).unwrap());
                    t.elapsed()
                })
            })
        });
        r.renderer().set_shadows(false);
        r.resize(w / 4, h / 4).unwrap();
        g.bench_function("2CylinderEngine_256x192", |b| {
            b.iter_custom(|iters| {
                timed(group, "2CylinderEngine_256x192", iters, || {
                    let t = Instant::now();
                    black_box(r.render_only(engine, &camera).unwrap());
                    t.elapsed()
                })
            })
        });
    }
    g.finish();
}

fn print_table() {
    RESULTS.with(|r| {
        let r = r.borrow();
        println!("\n| group | case | time/frame | ratio to baseline | frames/s |");
        println!("|---|---|---:|---:|---:|");
        let mut groups: Vec<&String> = r.keys().map(|(g, _)| g).collect();
        groups.dedup();
        for group in groups {
            let mean = |case: &str| {
                r.get(&(group.clone(), case.to_owned()))
                    .map(|(d, it)| d.as_secs_f64() / *it as f64)
            };
            let base = mean("copy_baseline").or(mean("clear_baseline"));
            for ((gname, case), _) in r.iter().filter(|((g, _), _)| g == group) {
                let t = mean(case).unwrap_or(0.0);
                let time = if t >= 1e-3 {
                    format!("{:.2} ms", t * 1e3)
                } else {
                    format!("{:.1} µs", t * 1e6)
                };
                let ratio = base.map_or("-".into(), |b| format!("{:.1}×", t / b));
                println!("| {gname} | {case} | {time} | {ratio} | {:.1} |", 1.0 / t);
            }
        }
    });
}

criterion_group!(benches, bench_extract, bench_fps);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    print_table();
}
