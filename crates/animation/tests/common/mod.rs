//! What several animation tests share.

// Each test file uses only some of these.
#![allow(dead_code)]

use glam::{Quat, Vec3};

/// A small deterministic generator (xorshift).
pub(crate) struct Rng(pub(crate) u64);
impl Rng {
    pub(crate) fn f(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    pub(crate) fn v(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.f(), self.f(), self.f()) * (hi - lo) + Vec3::splat(lo)
    }
    pub(crate) fn q(&mut self) -> Quat {
        let axis = self.v(-1.0, 1.0).try_normalize().unwrap_or(Vec3::Z);
        Quat::from_axis_angle(axis, 6.0 * self.f() - 3.0)
    }
    pub(crate) fn times(&mut self, n: usize) -> Vec<f32> {
        let mut t = vec![0.0];
        for _ in 1..n {
            let last = *t.last().unwrap();
            t.push(last + 0.1 + self.f());
        }
        t
    }
}
