//! The animated-frame workload shared by the animation benches: a 100 000-node 4-ary
//! tree with T, R and S LINEAR channels of 8 uneven keys per node, and the plain ideal
//! loop over flat arrays that is their baseline.
#![allow(dead_code, unreachable_pub)]

use armature_animation::{Channel, Clip, Interpolation, Property, Sampler};
use armature_math::interpolate::SLERP_NLERP_THRESHOLD;
use armature_math::normal_matrix;
use armature_scenegraph::{Scene, Transform};
use glam::{Affine3A, Mat3A, Quat, Vec3};

pub const NODES: usize = 100_000;
pub const KEYS: usize = 8;
pub const DT: f32 = 1.0 / 60.0;

/// A tiny deterministic generator (xorshift), so every run measures the same scene.
pub struct Rng(pub u64);
impl Rng {
    pub fn f(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f()
    }
    pub fn vec3(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
    pub fn quat(&mut self) -> Quat {
        let axis = self.vec3(-1.0, 1.0).try_normalize().unwrap_or(Vec3::Y);
        Quat::from_axis_angle(axis, self.range(-3.0, 3.0))
    }
    /// 8 strictly increasing key times with uneven gaps, from 0.
    pub fn times(&mut self) -> [f32; KEYS] {
        let mut t = [0.0; KEYS];
        for k in 1..KEYS {
            t[k] = t[k - 1] + self.range(0.1, 0.9);
        }
        t
    }
}

/// A k-ary tree of n nodes as a parent list in depth-first pre-order (`u32::MAX` roots).
pub fn kary(k: usize, n: usize) -> Vec<u32> {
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
pub struct Tracks {
    pub t_times: [f32; KEYS],
    pub t: [Vec3; KEYS],
    pub r_times: [f32; KEYS],
    pub r: [Quat; KEYS],
    pub s_times: [f32; KEYS],
    pub s: [Vec3; KEYS],
}

pub fn tracks(rng: &mut Rng) -> Tracks {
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
pub fn segment(times: &[f32; KEYS], t: f32) -> (usize, f32) {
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
pub fn lerp3(times: &[f32; KEYS], v: &[Vec3; KEYS], t: f32) -> Vec3 {
    let (k, s) = segment(times, t);
    v[k].lerp(v[k + 1], s)
}

#[inline]
pub fn slerp(times: &[f32; KEYS], v: &[Quat; KEYS], t: f32) -> Quat {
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

/// The ideal loop with the library's trigonometry-free slerp instead of the closed form
/// (the same flat loop, the same slerp arithmetic as the player).
#[inline(never)]
pub fn ideal_fast(
    parent: &[u32],
    tracks: &[Tracks],
    t: f32,
    world: &mut [Affine3A],
    normal: &mut [Mat3A],
) {
    for i in 0..parent.len() {
        let tr = &tracks[i];
        let (k, s) = segment(&tr.r_times, t);
        let r = armature_animation::slerp::slerp(tr.r[k], tr.r[k + 1], s);
        let local = Affine3A::from_scale_rotation_translation(
            lerp3(&tr.s_times, &tr.s, t),
            r,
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

#[inline(never)]
pub fn ideal(
    parent: &[u32],
    tracks: &[Tracks],
    t: f32,
    world: &mut [Affine3A],
    normal: &mut [Mat3A],
) {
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

/// Builds the scene (propagated once), the parent list, the tracks and the clip.
pub fn build() -> (Scene, Vec<u32>, Vec<Tracks>, Clip) {
    build_with(true)
}

/// [`build`], propagating the scene or not.
pub fn build_with(propagate: bool) -> (Scene, Vec<u32>, Vec<Tracks>, Clip) {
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
    if propagate {
        scene.update();
    }
    (scene, parent, all, Clip::new("bench", channels).unwrap())
}
