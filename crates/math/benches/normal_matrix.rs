//! `normal_matrix` throughput: the per-node cost it adds to propagation.
//!
//! 4096 random 3×3 matrices (rotation · non-uniform scale · shear, scales 0.1..10, a few
//! mirrored), each turned into its normal matrix; the reported time is per 4096 calls.
//! Then the same matrices scaled by 1e7, which take the rescaled (cold) path.
//! Run: `cargo bench -p armature-math --bench normal_matrix`.

use std::hint::black_box;

use armature_math::normal_matrix;
use criterion::{Criterion, criterion_group, criterion_main};
use glam::{Mat3A, Quat, Vec3, Vec3A};

/// A tiny deterministic generator (xorshift), so every run measures the same matrices.
struct Rng(u64);
impl Rng {
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 40) as f32 / (1u64 << 24) as f32)
    }
}

fn matrices(n: usize) -> Vec<Mat3A> {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    (0..n)
        .map(|i| {
            let axis = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 1.0).normalize();
            let r = Mat3A::from_quat(Quat::from_axis_angle(axis, rng.range(-3.0, 3.0)));
            let sign = if i % 7 == 0 { -1.0 } else { 1.0 };
            let s = Vec3::new(
                sign * rng.range(0.1, 10.0),
                rng.range(0.1, 10.0),
                rng.range(0.1, 10.0),
            );
            let shear = Mat3A::from_cols(
                Vec3A::X,
                Vec3A::new(rng.range(-0.5, 0.5), 1.0, 0.0),
                Vec3A::Z,
            );
            r * shear * Mat3A::from_diagonal(s)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let ms = matrices(4096);
    c.bench_function("normal_matrix x4096", |b| {
        b.iter(|| {
            for m in &ms {
                black_box(normal_matrix(black_box(*m)));
            }
        });
    });
    // The same matrices scaled by 1e7: outside the direct range, the rescaled cold path.
    let huge: Vec<Mat3A> = ms.iter().map(|m| *m * 1e7).collect();
    c.bench_function("normal_matrix scaled 1e7 x4096", |b| {
        b.iter(|| {
            for m in &huge {
                black_box(normal_matrix(black_box(*m)));
            }
        });
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
