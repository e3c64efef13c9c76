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

use armature_animation::{Channel, Clip, Interpolation, Player, Property, Sampler};
use armature_math::interpolate::SLERP_NLERP_THRESHOLD;
use armature_math::normal_matrix;
use armature_scenegraph::{Scene, Transform};
use criterion::{Criterion, criterion_group};
use glam::{Affine3A, Mat3A, Quat, Vec3};

const NODES: usize = 100_000;
const KEYS: usize = 8;
const DT: f32 = 1.0 / 60.0;

/// A tiny deterministic generator (xorshift), so every run measures the same scene.
struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f()
    }
    fn vec3(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
    fn quat(&mut self) -> Quat {
        let axis = self.vec3(-1.0, 1.0).try_normalize().unwrap_or(Vec3::Y);
        Quat::from_axis_angle(axis, self.range(-3.0, 3.0))
    }
    /// 8 strictly increasing key times with uneven gaps, from 0.
    fn times(&mut self) -> [f32; KEYS] {
        let mut t = [0.0; KEYS];
        for k in 1..KEYS {
            t[k] = t[k - 1] + self.range(0.1, 0.9);
        }
        t
    }
}

/// A k-ary tree of n nodes as a parent list in depth-first pre-order (`u32::MAX` roots).
fn kary(k: usize, n: usize) -> Vec<u32> {
    let mut children = vec![Vec::new(); n];
    for i in 1..n {
        children[(i - 1) / k].push(i);
    }
    let mut order = Vec::with_capacity(n);
    let mut new_index = vec![0u32; n];
    let mut stack = vec![0usize];
    while let Some(i) = stack.pop() {
        new_index[i] = order.len() as u32;
        order.push(i);
        stack.extend(children[i].iter().rev());
    }
    order
        .iter()
        .map(|&i| {
            if i == 0 {
                u32::MAX
            } else {
                new_index[(i - 1) / k]
            }
        })
        .collect()
}

/// One node's tracks in flat arrays, for the ideal loop.
struct Tracks {
    t_times: [f32; KEYS],
    t: [Vec3; KEYS],
    r_times: [f32; KEYS],
    r: [Quat; KEYS],
    s_times: [f32; KEYS],
    s: [Vec3; KEYS],
}

fn tracks(rng: &mut Rng) -> Tracks {
    Tracks {
        t_times: rng.times(),
        t: std::array::from_fn(|_| rng.vec3(-1.0, 1.0)),
        r_times: rng.times(),
        r: std::array::from_fn(|_| rng.quat()),
        s_times: rng.times(),
        s: std::array::from_fn(|_| rng.vec3(0.5, 1.5)),
    }
}

/// `(k, s)`: the segment of `t` by binary search and the fraction in it (clamped ends).
#[inline]
fn segment(times: &[f32; KEYS], t: f32) -> (usize, f32) {
    if t <= times[0] {
        return (0, 0.0);
    }
    if t >= times[KEYS - 1] {
        return (KEYS - 2, 1.0);
    }
    let k = times.partition_point(|&x| x <= t) - 1;
    (k, (t - times[k]) / (times[k + 1] - times[k]))
}

#[inline]
fn lerp3(times: &[f32; KEYS], v: &[Vec3; KEYS], t: f32) -> Vec3 {
    let (k, s) = segment(times, t);
    v[k].lerp(v[k + 1], s)
}

#[inline]
fn slerp(times: &[f32; KEYS], v: &[Quat; KEYS], t: f32) -> Quat {
    let (k, s) = segment(times, t);
    let (a, b) = (v[k], v[k + 1]);
    let b = if a.dot(b) < 0.0 { -b } else { b };
    let theta = 2.0 * (a - b).length().atan2((a + b).length());
    let q = if theta < SLERP_NLERP_THRESHOLD {
        a + (b - a) * s
    } else {
        let inv = 1.0 / theta.sin();
        a * (((1.0 - s) * theta).sin() * inv) + b * ((s * theta).sin() * inv)
    };
    q.normalize()
}

fn ideal(parent: &[u32], tracks: &[Tracks], t: f32, world: &mut [Affine3A], normal: &mut [Mat3A]) {
    for i in 0..parent.len() {
        let tr = &tracks[i];
        let local = Affine3A::from_scale_rotation_translation(
            lerp3(&tr.s_times, &tr.s, t),
            slerp(&tr.r_times, &tr.r, t),
            lerp3(&tr.t_times, &tr.t, t),
        );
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

fn build() -> (Scene, Vec<u32>, Vec<Tracks>, Clip) {
    let parent = kary(4, NODES);
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut scene = Scene::with_capacity(NODES);
    let mut ids = Vec::with_capacity(NODES);
    let mut all = Vec::with_capacity(NODES);
    let mut channels = Vec::with_capacity(3 * NODES);
    for &p in &parent {
        let tr = tracks(&mut rng);
        let parent_id = (p != u32::MAX).then(|| ids[p as usize]);
        let id = scene
            .spawn(parent_id, Transform::from_trs(tr.t[0], tr.r[0], tr.s[0]))
            .unwrap();
        ids.push(id);
        let lin = Interpolation::Linear;
        let t = Sampler::vec3(lin, tr.t_times.to_vec(), &tr.t).unwrap();
        let r = Sampler::quat(lin, tr.r_times.to_vec(), &tr.r).unwrap();
        let s = Sampler::vec3(lin, tr.s_times.to_vec(), &tr.s).unwrap();
        channels.push(Channel::new(id, Property::Translation, t).unwrap());
        channels.push(Channel::new(id, Property::Rotation, r).unwrap());
        channels.push(Channel::new(id, Property::Scale, s).unwrap());
        all.push(tr);
    }
    scene.update();
    (scene, parent, all, Clip::new("bench", channels).unwrap())
}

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
