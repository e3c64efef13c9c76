//! Slerp of unit quaternions without trigonometry, with a documented error bound.
//!
//! glTF's LINEAR rotation is the slerp `q(s) = a·sin((1−s)θ)/sin θ + b·sin(sθ)/sin θ`
//! (`b` negated first when `a·b < 0`, so `θ ∈ [0, π/2]`). Written that way it costs an
//! `atan2` (or `acos`) and three `sin` per channel, which was most of a frame's sampling
//! time. [`slerp`] evaluates the two weights from `x = cos θ = a·b` alone, by the series
//! (D. Eberly, *A Fast and Accurate Algorithm for Computing SLERP*, 2011)
//!
//! ```text
//! sin(sθ)/sin θ = s · (1 + b₁(1 + b₂(1 + … (1 + b_n)))),   b_i = (s² − i²)/(i(2i+1)) · (x − 1)
//! ```
//!
//! truncated after [`TERMS`] terms, the last one scaled by `1 + μ` with `μ` fitted so that
//! the largest error over `x ∈ [0, 1]`, `s ∈ [0, 1]` is smallest (a minimax correction of
//! the truncation). The same polynomial gives the other weight at `1 − s`; both run in
//! the two lanes of one SIMD vector, branch-free (also at `θ → 0`, where the closed form
//! divides by `sin θ ≈ 0` and needs a separate nlerp), and the result is normalised.
//!
//! **Error bound** (tested against the closed form in `f64` by a property test over unit
//! quaternions of every angle and `s ∈ [0, 1]`): each component of the result is within
//! [`SLERP_MAX_ERROR`] (`1e-6`) of the exact slerp; the weights alone are within `7.2e-7`
//! of the exact ones in exact arithmetic, the rest is `f32` rounding. Measured over two
//! million random pairs and times: at most `3.3e-7`, against `2.1e-7` for the closed form
//! with libm's `atan2`/`sin` in `f32`. That is an angle error below `2e-6` rad
//! (0.0001°), far below what an animation can show. The ends are exact up to rounding:
//! `s = 0` gives `a` and `s = 1` gives `b` (the weights are `s·(1 + …)` with `b_i` of
//! the other end vanishing).

use glam::{Quat, Vec4};

/// Terms of the series (each costs one multiply-add pair per weight).
pub const TERMS: usize = 12;

/// The largest difference, per component, between [`slerp`] and the exact slerp (in
/// `f64`) over all unit quaternions and `s ∈ [0, 1]` (see the [module docs](self)).
pub const SLERP_MAX_ERROR: f32 = 1e-6;

/// The fitted correction of the last term (`1 + μ`), minimising the largest weight error
/// over `x, s ∈ [0, 1]` for [`TERMS`] terms.
const ONE_PLUS_MU: f64 = 1.893_912_208_873_577_6;

/// `u_i = 1/(i(2i+1))` and `v_i = i/(2i+1)` for `i = 1..=TERMS` (the last scaled by
/// `1 + μ`), so that `b_i = (u_i·s² − v_i)(x − 1)`.
const COEFFICIENTS: [(f32, f32); TERMS] = {
    let mut c = [(0.0f32, 0.0f32); TERMS];
    let mut i = 1;
    while i <= TERMS {
        let fi = i as f64;
        let mut u = 1.0 / (fi * (2.0 * fi + 1.0));
        let mut v = fi / (2.0 * fi + 1.0);
        if i == TERMS {
            u *= ONE_PLUS_MU;
            v *= ONE_PLUS_MU;
        }
        c[i - 1] = (u as f32, v as f32);
        i += 1;
    }
    c
};

/// Slerp of the unit quaternions `a` and `b` along the shorter arc at `s ∈ [0, 1]`,
/// within [`SLERP_MAX_ERROR`] per component of the exact result (see the
/// [module docs](self)); unit length. Inputs must be unit quaternions (a [`Sampler`]'s
/// keys are normalised when it is built) and `s` in `[0, 1]`; outside, the result is
/// still finite for finite inputs but the bound does not hold.
///
/// [`Sampler`]: crate::Sampler
///
/// ```
/// use armature_animation::slerp::{slerp, SLERP_MAX_ERROR};
/// use glam::Quat;
/// let (a, b) = (Quat::IDENTITY, Quat::from_rotation_z(1.5));
/// let q = slerp(a, b, 1.0 / 3.0);
/// assert!(q.abs_diff_eq(Quat::from_rotation_z(0.5), SLERP_MAX_ERROR));
/// ```
#[inline]
pub fn slerp(a: Quat, b: Quat, s: f32) -> Quat {
    let d = a.dot(b);
    let (b, x) = if d < 0.0 { (-b, -d) } else { (b, d) };
    let xm1 = x.min(1.0) - 1.0;
    let r = 1.0 - s;
    // Lane 0: the weight of b (at s), lane 1: the weight of a (at 1 − s).
    let sq = Vec4::new(s * s, r * r, 0.0, 0.0);
    let mut acc = Vec4::ONE;
    let mut i = TERMS;
    while i > 0 {
        let (u, v) = COEFFICIENTS[i - 1];
        acc = Vec4::ONE + (sq * u - Vec4::splat(v)) * (acc * xm1);
        i -= 1;
    }
    let (wb, wa) = (s * acc.x, r * acc.y);
    (a * wa + b * wb).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DQuat, Vec3};
    use proptest::prelude::*;

    /// The closed form in f64 (the reference).
    fn exact(a: Quat, b: Quat, s: f64) -> DQuat {
        let (a, b) = (a.as_dquat(), b.as_dquat());
        let b = if a.dot(b) < 0.0 { -b } else { b };
        let theta = a.dot(b).clamp(-1.0, 1.0).acos();
        if theta < 1e-9 {
            return (a * (1.0 - s) + b * s).normalize();
        }
        ((a * ((1.0 - s) * theta).sin() + b * (s * theta).sin()) / theta.sin()).normalize()
    }

    fn error(a: Quat, b: Quat, s: f32) -> f64 {
        let q = slerp(a, b, s).as_dquat();
        let e = exact(a, b, f64::from(s));
        (q - e)
            .to_array()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
    }

    fn unit(axis: [f32; 3], angle: f32) -> Quat {
        let axis = Vec3::from(axis).try_normalize().unwrap_or(Vec3::Z);
        Quat::from_axis_angle(axis, angle)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4096))]

        /// Within the documented bound for every pair of unit quaternions (every 4-D
        /// angle up to π, so after the sign flip up to π/2) and every s in [0, 1].
        #[test]
        fn within_the_bound_of_the_exact_slerp(
            ax in prop::array::uniform3(-1.0f32..1.0), aa in -7.0f32..7.0,
            bx in prop::array::uniform3(-1.0f32..1.0), ba in -7.0f32..7.0,
            s in 0.0f32..=1.0,
        ) {
            let (a, b) = (unit(ax, aa), unit(bx, ba));
            let e = error(a, b, s);
            prop_assert!(e <= f64::from(SLERP_MAX_ERROR), "error {e:e} at s = {s}");
            prop_assert!((slerp(a, b, s).length() - 1.0).abs() < 1e-6);
        }

        /// Nearly equal keys (the closed form's 0/0 case) interpolate smoothly.
        #[test]
        fn nearly_equal_keys(
            ax in prop::array::uniform3(-1.0f32..1.0), aa in -3.0f32..3.0,
            d in -1e-3f32..1e-3, s in 0.0f32..=1.0,
        ) {
            let (a, b) = (unit(ax, aa), unit(ax, aa + d));
            prop_assert!(error(a, b, s) <= f64::from(SLERP_MAX_ERROR));
        }
    }

    #[test]
    fn the_worst_cases_stay_within_the_bound() {
        // 4-D angle π/2 after the flip (rotations π apart): where the series is slowest.
        let a = Quat::IDENTITY;
        let mut worst = 0.0f64;
        for k in 0..=64 {
            for angle in [std::f32::consts::PI, 3.0, 2.5, 1.0, 1e-4, 0.0] {
                let b = Quat::from_rotation_y(angle);
                let s = k as f32 / 64.0;
                worst = worst.max(error(a, b, s)).max(error(b, a, s));
                worst = worst.max(error(a, -b, s));
            }
        }
        assert!(worst <= f64::from(SLERP_MAX_ERROR), "worst {worst:e}");
    }

    #[test]
    fn ends_and_hand_values() {
        let (a, b) = (Quat::from_rotation_x(0.4), Quat::from_rotation_x(1.6));
        assert!(slerp(a, b, 0.0).abs_diff_eq(a, 1e-7));
        assert!(slerp(a, b, 1.0).abs_diff_eq(b, 1e-7));
        assert!(slerp(a, b, 0.25).abs_diff_eq(Quat::from_rotation_x(0.7), 2e-6));
        // The shorter arc: −b is the same rotation.
        assert!(slerp(a, -b, 0.5).abs_diff_eq(Quat::from_rotation_x(1.0), 2e-6));
    }
}
