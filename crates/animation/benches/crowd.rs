//! Crowds (issue 26): 1 000 characters of a 67-joint skeleton, one clip each, every
//! joint's rotation animated (LINEAR, 8 uneven keys), over one scene.
//!
//! CPU frame = sample + write + propagate (normals on) + joint matrices (the scene's
//! `SkinPoses`: `world · inverse bind` per joint); no upload. Cases:
//! * `flat`: the baseline, a flat loop over flat arrays computing the same joint
//!   matrices (per joint: binary search, slerp in closed form with libm, compose with the
//!   rest translation, parent multiply, normal matrix, `Mat4 · inverse bind`);
//! * `flat_fast_slerp`: the same loop with the library's trigonometry-free slerp;
//! * `players`: today's way, each character's `Player::update` one after the other, then
//!   `Scene::update()` and `SkinPoses::update`;
//! * `crowd`: `Crowd::update` (players sampled in parallel ranges, written in dense
//!   order), `Scene::update()`, `SkinPoses::update`;
//! * `crowd_sample`, `crowd_write`, `skin_poses`: the crowd frame's three parts alone
//!   (`crowd_write` = `Crowd::apply` + `Scene::update()`; on two threads `Crowd::apply`
//!   writes every character in one parallel pass, `PoseWriter::set_sparse_par`);
//! * `…_2t`: on a rayon pool of two threads (the others on a pool of one).
//!
//! Paired, interleaved rounds as in the `frame` bench. Run:
//! `cargo bench -p armature-animation --bench crowd -- --warm-up-time 1 --measurement-time 3`
//! (`FRAME_ROUNDS` sets the number of paired rounds, default 40).

use std::hint::black_box;
use std::time::{Duration, Instant};

use armature_animation::parallel::work_split;
use armature_animation::{Channel, Clip, Crowd, Interpolation, Player, Property, Sampler};
use armature_math::normal_matrix;
use armature_scenegraph::{NodeId, Scene, Skin, SkinPoses, Transform};
use criterion::{Criterion, criterion_group};
use glam::{Affine3A, Mat3A, Mat4, Quat, Vec3};

mod common;
use common::{DT, KEYS, Rng, segment};

const CHARACTERS: usize = 1_000;
const JOINTS: usize = 67;

/// The parent of joint `j` in the ternary skeleton (`usize::MAX`: the root joint).
fn joint_parent(j: usize) -> usize {
    if j == 0 { usize::MAX } else { (j - 1) / 3 }
}

struct Flat {
    /// Per joint (character-major): key times and rotations.
    times: Vec<[f32; KEYS]>,
    keys: Vec<[Quat; KEYS]>,
    rest_t: Vec<Vec3>,
    root_world: Vec<Affine3A>,
    ibm: Vec<Mat4>,
    world: Vec<Affine3A>,
    normal: Vec<Mat3A>,
    joint: Vec<Mat4>,
}

#[inline(never)]
fn flat(f: &mut Flat, t: f32, fast: bool) {
    for c in 0..CHARACTERS {
        let base = c * JOINTS;
        for j in 0..JOINTS {
            let i = base + j;
            let (k, s) = segment(&f.times[i], t);
            let (a, b) = (f.keys[i][k], f.keys[i][k + 1]);
            let r = if fast {
                armature_animation::slerp::slerp(a, b, s)
            } else {
                common::slerp(&f.times[i], &f.keys[i], t)
            };
            let local = Affine3A::from_rotation_translation(r, f.rest_t[i]);
            let p = joint_parent(j);
            let parent = if p == usize::MAX {
                f.root_world[c]
            } else {
                f.world[base + p]
            };
            let w = parent * local;
            f.world[i] = w;
            f.normal[i] = normal_matrix(w.matrix3).matrix;
            f.joint[i] = Mat4::from(w) * f.ibm[i];
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Case {
    Flat,
    FlatFast,
    Players,
    Crowd,
    Crowd2t,
    CrowdSample,
    CrowdSample2t,
    CrowdWrite,
    CrowdWrite2t,
    SkinPoses,
    SkinPoses2t,
}

const CASES: [(Case, &str); 11] = [
    (Case::Flat, "flat"),
    (Case::FlatFast, "flat_fast_slerp"),
    (Case::Players, "players"),
    (Case::Crowd, "crowd"),
    (Case::Crowd2t, "crowd_2t"),
    (Case::CrowdSample, "crowd_sample"),
    (Case::CrowdSample2t, "crowd_sample_2t"),
    (Case::CrowdWrite, "crowd_write"),
    (Case::CrowdWrite2t, "crowd_write_2t"),
    (Case::SkinPoses, "skin_poses"),
    (Case::SkinPoses2t, "skin_poses_2t"),
];

struct State {
    one: rayon::ThreadPool,
    two: rayon::ThreadPool,
    flat: Flat,
    scene: Scene,
    /// The same characters as separate players (the `players` case) ...
    players: Vec<Player>,
    /// ... and as a crowd (on a second scene, so both see the same work).
    crowd: Crowd,
    crowd_scene: Scene,
    poses: SkinPoses,
    crowd_poses: SkinPoses,
    t: f32,
    duration: f32,
}

fn characters(rng: &mut Rng) -> (Scene, Vec<Clip>, Flat) {
    let mut scene = Scene::with_capacity(CHARACTERS * (JOINTS + 1));
    let mut clips = Vec::with_capacity(CHARACTERS);
    let n = CHARACTERS * JOINTS;
    let mut f = Flat {
        times: Vec::with_capacity(n),
        keys: Vec::with_capacity(n),
        rest_t: Vec::with_capacity(n),
        root_world: Vec::with_capacity(CHARACTERS),
        ibm: Vec::with_capacity(n),
        world: vec![Affine3A::IDENTITY; n],
        normal: vec![Mat3A::IDENTITY; n],
        joint: vec![Mat4::IDENTITY; n],
    };
    let mut skins = Vec::new();
    for c in 0..CHARACTERS {
        let place = Vec3::new((c % 40) as f32, 0.0, (c / 40) as f32);
        let root = scene
            .spawn(None, Transform::from_translation(place))
            .unwrap();
        f.root_world.push(Affine3A::from_translation(place));
        let mut ids: Vec<NodeId> = Vec::with_capacity(JOINTS);
        let mut channels = Vec::with_capacity(JOINTS);
        for j in 0..JOINTS {
            let p = joint_parent(j);
            let parent = if p == usize::MAX { root } else { ids[p] };
            let rest = Vec3::new(0.0, 0.1, 0.02 * (j % 3) as f32);
            let times = rng.times();
            let keys: [Quat; KEYS] = std::array::from_fn(|_| rng.quat());
            let id = scene
                .spawn(Some(parent), Transform::from_trs(rest, keys[0], Vec3::ONE))
                .unwrap();
            ids.push(id);
            let sampler = Sampler::quat(Interpolation::Linear, times.to_vec(), &keys).unwrap();
            channels.push(Channel::new(id, Property::Rotation, sampler).unwrap());
            f.times.push(times);
            f.keys.push(keys);
            f.rest_t.push(rest);
        }
        clips.push(Clip::new(format!("c{c}"), channels).unwrap());
        skins.push(ids);
    }
    scene.update();
    for ids in skins {
        let ibm: Vec<Mat4> = ids
            .iter()
            .map(|&id| Mat4::from(scene.world(id).unwrap()).inverse())
            .collect();
        f.ibm.extend_from_slice(&ibm);
        scene.assets.skins.insert(Skin::new(ids, Some(ibm)));
    }
    scene.update();
    (scene, clips, f)
}

fn setup() -> State {
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let (scene, clips, flat) = characters(&mut Rng(0x5EED_1234_ABCD_0001));
    let (crowd_scene, crowd_clips, _) = characters(&mut Rng(0x5EED_1234_ABCD_0001));
    let duration = clips.iter().map(Clip::duration).fold(0.0, f32::max);
    let player = |scene: &Scene, clip: Clip| {
        let mut p = Player::new(scene, vec![clip]).unwrap();
        p.add_layer(0).unwrap();
        p
    };
    let players = clips.into_iter().map(|c| player(&scene, c)).collect();
    let mut crowd = Crowd::new();
    for c in crowd_clips {
        crowd.push(player(&crowd_scene, c));
    }
    State {
        one: pool(1),
        two: pool(2),
        flat,
        scene,
        players,
        crowd,
        crowd_scene,
        poses: SkinPoses::new(),
        crowd_poses: SkinPoses::new(),
        t: 0.0,
        duration,
    }
}

fn run(case: Case, st: &mut State) -> Duration {
    st.t = (st.t + DT) % st.duration;
    let t = st.t;
    let two = matches!(
        case,
        Case::Crowd2t | Case::CrowdSample2t | Case::CrowdWrite2t | Case::SkinPoses2t
    );
    let pool = if two { &st.two } else { &st.one };
    let State {
        flat: f,
        scene,
        players,
        crowd,
        crowd_scene,
        poses,
        crowd_poses,
        ..
    } = st;
    pool.install(|| match case {
        Case::Flat | Case::FlatFast => {
            let start = Instant::now();
            flat(f, t, case == Case::FlatFast);
            black_box(&f.joint);
            start.elapsed()
        }
        Case::Players => {
            let start = Instant::now();
            for p in players.iter_mut() {
                p.update(scene, DT).unwrap();
            }
            scene.update();
            black_box(poses.update(scene));
            start.elapsed()
        }
        Case::Crowd | Case::Crowd2t => {
            let start = Instant::now();
            crowd.update(crowd_scene, DT).unwrap();
            crowd_scene.update();
            black_box(crowd_poses.update(crowd_scene));
            start.elapsed()
        }
        Case::CrowdSample | Case::CrowdSample2t => {
            let start = Instant::now();
            crowd.evaluate(DT).unwrap();
            start.elapsed()
        }
        Case::CrowdWrite | Case::CrowdWrite2t => {
            let start = Instant::now();
            crowd.apply(crowd_scene).unwrap();
            crowd_scene.update();
            start.elapsed()
        }
        Case::SkinPoses | Case::SkinPoses2t => {
            // Everything moved: the crowd wrote every joint just before.
            crowd.apply(crowd_scene).unwrap();
            crowd_scene.update();
            let start = Instant::now();
            black_box(crowd_poses.update(crowd_scene));
            start.elapsed()
        }
    })
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".to_owned())
}

fn bench_crowd(c: &mut Criterion) {
    let mut st = setup();
    let mut g = c.benchmark_group("crowd_1000x67");
    g.sample_size(10);
    for (case, name) in CASES {
        g.bench_function(name, |b| {
            b.iter_custom(|iters| (0..iters).map(|_| run(case, &mut st)).sum())
        });
    }
    g.finish();
    let rounds: usize = std::env::var("FRAME_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(40);
    println!("\nload before the paired rounds: {}", load());
    let mut times = vec![Vec::with_capacity(rounds); CASES.len()];
    for _ in 0..rounds {
        for (k, (case, _)) in CASES.iter().enumerate() {
            times[k].push(run(*case, &mut st).as_secs_f64());
        }
    }
    println!("load after the paired rounds: {}", load());
    let joints = (CHARACTERS * JOINTS) as f64;
    println!(
        "\n| case ({CHARACTERS} × {JOINTS} joints; {rounds} paired rounds) | median ms | ns/joint | paired ratio to flat | to flat_fast_slerp |"
    );
    println!("|---|---:|---:|---:|---:|");
    let ratio = |k: usize, b: usize| {
        let mut r: Vec<f64> = times[k].iter().zip(&times[b]).map(|(x, y)| x / y).collect();
        median(&mut r)
    };
    for (k, (_, name)) in CASES.iter().enumerate() {
        let m = median(&mut times[k].clone());
        println!(
            "| {name} | {:.2} | {:.1} | {:.2}× | {:.2}× |",
            m * 1e3,
            m * 1e9 / joints,
            ratio(k, 0),
            ratio(k, 1)
        );
    }
    let k = |n: &str| CASES.iter().position(|c| c.1 == n).unwrap();
    for (two, one) in [
        ("crowd_2t", "crowd"),
        ("crowd_sample_2t", "crowd_sample"),
        ("crowd_write_2t", "crowd_write"),
        ("skin_poses_2t", "skin_poses"),
    ] {
        println!(
            "speed-up of {two} over {one}: {:.2}× (median of paired rounds)",
            ratio(k(one), k(two))
        );
    }
    println!("\nwork split of the crowd's sampling (tasks × largest task, in channels):");
    for threads in [1, 2, 4, 8, 16] {
        let s = work_split(CHARACTERS * JOINTS, threads);
        println!("  {threads:>2} threads: {} × {}", s.tasks, s.task_items);
    }
    let plan = st.crowd_scene.parallel_plan();
    println!(
        "work split of the crowd's one-pass write and propagation (any thread count): {} serial spine nodes, {} tasks of {}–{} nodes ({} nodes; whole characters of {} nodes)",
        plan.spine,
        plan.tasks,
        plan.smallest_task,
        plan.largest_task,
        plan.nodes,
        JOINTS + 1
    );
}

criterion_group!(benches, bench_crowd);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}
