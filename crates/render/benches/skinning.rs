//! Skinning benchmark: 1 000 instances of a generated 67-joint skeleton, every joint
//! rotated by its own LINEAR track (8 keys at uneven times), animated every frame.
//!
//! * `skinning_cpu`: CPU time per frame for sample + write (`Player::update`), propagate
//!   (`Scene::update`), joint matrices (`SkinPoses`, through the renderer's
//!   `Deformation`) and their upload (`queue.write_buffer` of every skin, then a submit
//!   that flushes it). Baseline in the same run: a flat loop over flat arrays computing
//!   the same joint matrices (binary search of each track's keys, slerp, compose,
//!   multiply by the parent's world, multiply by the inverse bind matrix) and uploading
//!   them the same way.
//! * `skinning_gpu_256x192`: whole frames (render and wait) on the software adapter of
//!   the 1 000 skinned meshes in their animated pose; baseline in the same run: the same
//!   meshes drawn unskinned (static, one instanced draw call).
//!
//! A table with ratios prints at the end.
//! Run: `cargo bench -p armature-render --bench skinning`.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::hint::black_box;
use std::time::{Duration, Instant};

use armature_animation::{Channel, Clip, Interpolation, Player, Property, Sampler};
use armature_render::deform::Deformation;
use armature_render::pipeline::Pipelines;
use armature_render::wgpu;
use armature_render::{GpuOptions, HeadlessRenderer, RenderCamera, RendererOptions};
use armature_scenegraph::{Mesh, MeshRef, NodeId, Primitive, Scene, Skin, SkinRef, Transform};
use criterion::{Criterion, criterion_group};
use glam::{Mat4, Quat, Vec3, Vec4};

const JOINTS: usize = 67;
const INSTANCES: usize = 1000;
const KEYS: usize = 8;
const DT: f32 = 1.0 / 60.0;

thread_local! {
    static RESULTS: RefCell<BTreeMap<(String, String), (Duration, u64)>> = const { RefCell::new(BTreeMap::new()) };
}

fn timed(group: &str, case: &str, iters: u64, mut f: impl FnMut() -> Duration) -> Duration {
    let total: Duration = (0..iters).map(|_| f()).sum();
    RESULTS.with(|r| {
        let mut r = r.borrow_mut();
        let e = r
            .entry((group.to_owned(), case.to_owned()))
            .or_insert((Duration::ZERO, 0));
        e.0 += total;
        e.1 += iters;
    });
    total
}

/// The skeleton: joint 0 the root, joint `i` a child of `(i - 1) / 3` (a ternary tree),
/// each 0.3 above its parent.
fn parent(i: usize) -> Option<usize> {
    (i > 0).then(|| (i - 1) / 3)
}

fn bone_offset() -> Vec3 {
    Vec3::new(0.0, 0.3, 0.0)
}

/// The rest world of each joint (translations only).
fn rest_worlds() -> Vec<Mat4> {
    let mut w = vec![Mat4::IDENTITY; JOINTS];
    for i in 0..JOINTS {
        let local = Mat4::from_translation(if i == 0 { Vec3::ZERO } else { bone_offset() });
        w[i] = parent(i).map_or(local, |p| w[p] * local);
    }
    w
}

/// A box of 8 vertices around each joint's rest position, bound half to the joint and
/// half to its parent (two influences).
fn skinned_mesh() -> Mesh {
    let rest = rest_worlds();
    let mut p = Primitive::default();
    let mut indices = Vec::new();
    for (j, w) in rest.iter().enumerate() {
        let c = w.transform_point3(Vec3::ZERO);
        let base = p.positions.len() as u32;
        for k in 0..8 {
            let s = |b: usize| if k & b != 0 { 0.05 } else { -0.05 };
            p.positions.push(c + Vec3::new(s(1), s(2), s(4)));
            p.normals.push(Vec3::new(s(1), s(2), s(4)).normalize());
            let pj = parent(j).unwrap_or(j) as u16;
            p.joints.push([j as u16, pj, 0, 0]);
            p.weights.push(Vec4::new(0.5, 0.5, 0.0, 0.0));
        }
        for f in [
            [0, 2, 1, 1, 2, 3],
            [4, 5, 6, 5, 7, 6],
            [0, 1, 4, 1, 5, 4],
            [2, 6, 3, 3, 6, 7],
            [0, 4, 2, 2, 4, 6],
            [1, 3, 5, 3, 7, 5],
        ] {
            indices.extend(f.iter().map(|&i| base + i));
        }
    }
    p.indices = Some(indices);
    Mesh::from_primitive(Some("skeleton boxes".into()), p)
}

/// Uneven key times in [0, 2] and rotations about a joint-dependent axis.
fn track(seed: usize) -> (Vec<f32>, Vec<Quat>) {
    let times: Vec<f32> = (0..KEYS)
        .map(|k| 2.0 * (k as f32 / (KEYS - 1) as f32).powf(1.3))
        .collect();
    let axis = Vec3::new(1.0, (seed % 7) as f32 * 0.3, (seed % 5) as f32 * 0.2).normalize();
    let values = (0..KEYS)
        .map(|k| Quat::from_axis_angle(axis, 0.4 * ((k + seed) as f32).sin()))
        .collect();
    (times, values)
}

struct World {
    scene: Scene,
    player: Player,
}

/// 1 000 skeletons in a grid, each with its own skin and a mesh node drawing the shared
/// mesh; one clip rotating every joint. `skinned: false` draws the mesh statically.
fn world(skinned: bool) -> World {
    let mut scene = Scene::new();
    let mesh = scene.assets.meshes.insert(skinned_mesh());
    let ibm: Vec<Mat4> = rest_worlds().iter().map(Mat4::inverse).collect();
    let side = (INSTANCES as f32).sqrt().ceil() as usize;
    let mut channels = Vec::new();
    for n in 0..INSTANCES {
        let at = Vec3::new((n % side) as f32 * 2.0, 0.0, (n / side) as f32 * 2.0);
        let root = scene.spawn(None, Transform::from_translation(at)).unwrap();
        let mut joints: Vec<NodeId> = Vec::with_capacity(JOINTS);
        for j in 0..JOINTS {
            let (p, t) = match parent(j) {
                Some(p) => (joints[p], bone_offset()),
                None => (root, Vec3::ZERO),
            };
            let id = scene
                .spawn(Some(p), Transform::from_translation(t))
                .unwrap();
            joints.push(id);
            let (times, values) = track(j + n);
            let s = Sampler::quat(Interpolation::Linear, times, &values).unwrap();
            channels.push(Channel::new(id, Property::Rotation, s).unwrap());
        }
        let node = scene.spawn(Some(root), Transform::IDENTITY).unwrap();
        scene.insert(node, MeshRef(mesh)).unwrap();
        if skinned {
            let skin = scene
                .assets
                .skins
                .insert(Skin::new(joints, Some(ibm.clone())));
            scene.insert(node, SkinRef(skin)).unwrap();
        }
    }
    if !skinned {
        let m = &mut scene.assets.meshes[mesh];
        m.primitives[0].joints.clear();
        m.primitives[0].weights.clear();
    }
    let clip = Clip::new("wave", channels).unwrap();
    let mut player = Player::new(&scene, vec![clip]).unwrap();
    player.add_layer(0).unwrap();
    player.update(&mut scene, 0.0).unwrap();
    scene.update();
    World { scene, player }
}

/// The flat baseline: per instance and joint, key search, slerp, compose, parent
/// multiply, inverse bind multiply, into one upload array.
struct Flat {
    times: Vec<f32>,
    values: Vec<Quat>,
    ibm: Vec<Mat4>,
    world: Vec<Mat4>,
    out: Vec<[f32; 16]>,
    roots: Vec<Mat4>,
}

impl Flat {
    fn new() -> Flat {
        let side = (INSTANCES as f32).sqrt().ceil() as usize;
        let mut values = Vec::with_capacity(INSTANCES * JOINTS * KEYS);
        let mut times = Vec::new();
        for n in 0..INSTANCES {
            for j in 0..JOINTS {
                let (t, v) = track(j + n);
                times = t;
                values.extend(v);
            }
        }
        Flat {
            times,
            values,
            ibm: rest_worlds().iter().map(Mat4::inverse).collect(),
            world: vec![Mat4::IDENTITY; JOINTS],
            out: vec![[0.0; 16]; INSTANCES * JOINTS],
            roots: (0..INSTANCES)
                .map(|n| {
                    Mat4::from_translation(Vec3::new(
                        (n % side) as f32 * 2.0,
                        0.0,
                        (n / side) as f32 * 2.0,
                    ))
                })
                .collect(),
        }
    }

    fn frame(&mut self, t: f32) {
        let times = &self.times;
        let k = times.partition_point(|&x| x <= t).clamp(1, KEYS - 1) - 1;
        for n in 0..INSTANCES {
            for j in 0..JOINTS {
                let track = &self.values[(n * JOINTS + j) * KEYS..];
                // The key search per track, as a per-channel sampler does it.
                let k = black_box(k);
                let u = ((t - times[k]) / (times[k + 1] - times[k])).clamp(0.0, 1.0);
                let r = track[k].slerp(track[k + 1], u);
                let offset = if j == 0 { Vec3::ZERO } else { bone_offset() };
                let local = Mat4::from_rotation_translation(r, offset);
                self.world[j] = match parent(j) {
                    Some(p) => self.world[p] * local,
                    None => self.roots[n] * local,
                };
                self.out[n * JOINTS + j] = (self.world[j] * self.ibm[j]).to_cols_array();
            }
        }
    }
}

fn bench_cpu(c: &mut Criterion) {
    let Ok(r) = HeadlessRenderer::new(
        &GpuOptions::software_vulkan(),
        64,
        64,
        RendererOptions::default(),
    ) else {
        eprintln!("skipping: no software adapter (apt-get install mesa-vulkan-drivers)");
        return;
    };
    let gpu = r.gpu();
    let (device, queue) = (&gpu.device, &gpu.queue);
    let pipelines = Pipelines::new(device, wgpu::TextureFormat::Rgba8UnormSrgb, 1);
    let group = "skinning_cpu";
    let mut g = c.benchmark_group(group);
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(5));
    g.warm_up_time(Duration::from_millis(500));

    let mut w = world(true);
    let mut deform = Deformation::new(device);
    deform.update_poses(&w.scene);
    deform.assign(device, queue, &pipelines.deform_layout, &w.scene);
    g.bench_function("armature_frame", |b| {
        b.iter_custom(|iters| {
            timed(group, "armature_frame", iters, || {
                let t = Instant::now();
                w.player.update(&mut w.scene, DT).unwrap();
                let t1 = Instant::now();
                w.scene.update();
                let t2 = Instant::now();
                deform.update_poses(&w.scene);
                let t3 = Instant::now();
                black_box(deform.upload_changes(&w.scene, queue));
                queue.submit([]);
                let t4 = Instant::now();
                for (case, d) in [
                    ("part 1: sample + write", t1 - t),
                    ("part 2: propagate", t2 - t1),
                    ("part 3: joint matrices", t3 - t2),
                    ("part 4: upload", t4 - t3),
                ] {
                    timed(group, case, 1, || d);
                }
                t4 - t
            })
        })
    });

    let mut flat = Flat::new();
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("flat joints"),
        size: (INSTANCES * JOINTS * 64) as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut clock = 0.0f32;
    g.bench_function("flat_baseline", |b| {
        b.iter_custom(|iters| {
            timed(group, "flat_baseline", iters, || {
                let t = Instant::now();
                clock = (clock + DT) % 2.0;
                flat.frame(clock);
                queue.write_buffer(&buffer, 0, bytemuck::cast_slice(&flat.out));
                queue.submit([]);
                t.elapsed()
            })
        })
    });
    g.finish();
}

fn bench_gpu(c: &mut Criterion) {
    let (w, h) = (256, 192);
    let opts = RendererOptions {
        samples: 1,
        ..Default::default()
    };
    let Ok(mut r) = HeadlessRenderer::new(&GpuOptions::software_vulkan(), w, h, opts) else {
        eprintln!("skipping: no software adapter");
        return;
    };
    let group = "skinning_gpu_256x192";
    let mut g = c.benchmark_group(group);
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(5));
    g.warm_up_time(Duration::from_millis(500));
    for (name, skinned) in [("unskinned_baseline", false), ("skinned", true)] {
        let mut world = world(skinned);
        world.player.update(&mut world.scene, 0.7).unwrap();
        world.scene.update();
        let camera = RenderCamera::default_for(&world.scene, w as f32 / h as f32);
        r.renderer().clear_cache();
        let stats = r.render_only(&world.scene, &camera).unwrap();
        eprintln!(
            "{name}: {} draw calls, {} instances, {} deformed, {} triangles on {}",
            stats.draw_calls,
            stats.instances,
            stats.deformed_nodes,
            stats.triangles,
            r.adapter_info().name
        );
        g.bench_function(name, |b| {
            b.iter_custom(|iters| {
                timed(group, name, iters, || {
                    let t = Instant::now();
                    black_box(r.render_only(&world.scene, &camera).unwrap());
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
        println!("\n| group | case | time/frame | ratio to baseline |");
        println!("|---|---|---:|---:|");
        let mut groups: Vec<&String> = r.keys().map(|(g, _)| g).collect();
        groups.dedup();
        for group in groups {
            let mean = |case: &str| {
                r.get(&(group.clone(), case.to_owned()))
                    .map(|(d, it)| d.as_secs_f64() / *it as f64)
            };
            let base = mean("flat_baseline").or(mean("unskinned_baseline"));
            for ((gname, case), _) in r.iter().filter(|((g, _), _)| g == group) {
                let t = mean(case).unwrap_or(0.0);
                let ratio = base.map_or("-".into(), |b| format!("{:.2}×", t / b));
                println!("| {gname} | {case} | {:.2} ms | {ratio} |", t * 1e3);
            }
        }
    });
}

criterion_group!(benches, bench_cpu, bench_gpu);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    print_table();
}
