//! Interpolating orientations: slerp, nlerp, and for comparison Euler-angle and naive
//! matrix interpolation, with a sampler of each one's angular speed.
//!
//! * [`slerp`]: `q(t) = sin((1−t)θ)/sin θ · q1 + sin(tθ)/sin θ · q2` with `cos θ = q1·q2`,
//!   along the shorter arc. Constant angular speed; the reference.
//! * [`nlerp`]: `q(t) = normalize((1−t)·q1 + t·q2)`. Same path as slerp, but the chord is
//!   traversed at constant speed, so the arc is not: slower at the ends, faster in the
//!   middle.
//! * [`euler_lerp`]: each Euler angle linearly. Neither constant speed nor the shortest
//!   path: the orientation wanders off the great arc.
//! * [`matrix_lerp`]: `(1−t)·M1 + t·M2` entry by entry. The result is not even a rotation:
//!   it shrinks (determinant `< 1`, for 120° apart down to `cos²(60°) = 1/4` at `t = ½`)
//!   and is not orthogonal.
//!
//! [`angular_velocity`] samples, for any of these, the angular speed (radians per unit
//! `t`), the angle travelled, the determinant and the orthogonality error over
//! `t ∈ [0, 1]`; `examples/interpolation.rs` of the `armature` package plots them.
//!
//! Edge cases of [`slerp`]: quaternions closer than ~1e-4 rad fall back to nlerp (the
//! closed form divides by `sin θ ≈ 0`; the two differ by `O(θ³)` there); `q2 = −q1`
//! (the antipodal quaternion, the *same* rotation) gives a constant `q1`, since the shorter
//! arc between a rotation and itself has length 0; rotations exactly 180° apart
//! (`q1·q2 = 0`) have two equally short arcs and `q2` is used as given.
//!
//! ```
//! use armature_math::interpolate::{Interpolation, angular_velocity, slerp};
//! use glam::Quat;
//! let (a, b) = (Quat::IDENTITY, Quat::from_rotation_z(2.0));
//! assert!(slerp(a, b, 0.25).unwrap().abs_diff_eq(Quat::from_rotation_z(0.5), 1e-6));
//! let samples = angular_velocity(Interpolation::Slerp, a, b, 11).unwrap();
//! assert!(samples.iter().all(|s| (s.angular_speed - 2.0).abs() < 1e-3));
//! ```

use glam::{DQuat, Mat3, Quat};

use super::error::{MathError, ensure_finite};
use super::euler::{EulerAngles, EulerOrder};
use super::{quat, rotation};

/// Below this angle (radians, between the quaternions as 4-D unit vectors) [`slerp`] uses
/// [`nlerp`].
pub const SLERP_NLERP_THRESHOLD: f32 = 1e-4;

/// Normalised linear interpolation along the shorter arc: `normalize((1−t)·a + t·b)`
/// with `b` negated when `a·b < 0`. Inputs are normalised first.
///
/// # Errors
/// [`MathError::ZeroQuaternion`] for zero/non-finite inputs, [`MathError::NonFinite`]
/// for a non-finite `t`.
pub fn nlerp(a: Quat, b: Quat, t: f32) -> Result<Quat, MathError> {
    ensure_finite("interpolation parameter t", &[t])?;
    let (a, b) = shortest(a, b)?;
    // (1−t)a + tb is zero only for b = −a, which `shortest` has flipped to b = a.
    quat::normalize(a * (1.0 - t) + b * t)
}

/// Spherical linear interpolation along the shorter arc, at constant angular speed.
/// See the module docs for the near-parallel and antipodal cases.
///
/// # Errors
/// As [`nlerp`].
pub fn slerp(a: Quat, b: Quat, t: f32) -> Result<Quat, MathError> {
    ensure_finite("interpolation parameter t", &[t])?;
    let (a, b) = shortest(a, b)?;
    // θ robustly (acos of the dot product loses digits near 0).
    let theta = 2.0 * (a - b).length().atan2((a + b).length());
    if theta < SLERP_NLERP_THRESHOLD {
        return quat::normalize(a * (1.0 - t) + b * t);
    }
    let s = theta.sin();
    let wa = ((1.0 - t) * theta).sin() / s;
    let wb = (t * theta).sin() / s;
    quat::normalize(a * wa + b * wb)
}

fn shortest(a: Quat, b: Quat) -> Result<(Quat, Quat), MathError> {
    let a = quat::normalize(a)?;
    let b = quat::normalize(b)?;
    Ok((a, if a.dot(b) < 0.0 { -b } else { b }))
}

/// Component-wise linear interpolation of Euler angles, `(1−t)·a + t·b` per angle, exactly
/// as written (no wrapping to the shorter way round).
///
/// # Errors
/// [`MathError::EulerOrderMismatch`] if `a` and `b` use different orders;
/// [`MathError::NonFinite`] for a non-finite `t`.
pub fn euler_lerp(a: EulerAngles, b: EulerAngles, t: f32) -> Result<EulerAngles, MathError> {
    ensure_finite("interpolation parameter t", &[t])?;
    if a.order != b.order {
        return Err(MathError::EulerOrderMismatch {
            left: a.order,
            right: b.order,
        });
    }
    let mut angles = [0.0; 3];
    for (i, out) in angles.iter_mut().enumerate() {
        *out = (1.0 - t) * a.angles[i] + t * b.angles[i];
    }
    EulerAngles::new(a.order, angles)
}

/// Naive entry-wise interpolation `(1−t)·a + t·b` of two matrices. For two rotations the
/// result is in general **not** a rotation (see the module docs); shown for comparison.
#[must_use]
pub fn matrix_lerp(a: Mat3, b: Mat3, t: f32) -> Mat3 {
    a * (1.0 - t) + b * t
}

/// Which interpolation [`interpolate`] and [`angular_velocity`] use between two
/// orientations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// [`slerp`].
    Slerp,
    /// [`nlerp`].
    Nlerp,
    /// [`euler_lerp`] of both orientations converted to this order.
    EulerLerp(EulerOrder),
    /// [`matrix_lerp`] of both rotation matrices.
    MatrixLerp,
}

/// The interpolated 3×3 matrix at `t` between the orientations `a` and `b` (a rotation for
/// every method but [`Interpolation::MatrixLerp`]).
///
/// # Errors
/// As [`nlerp`] (zero/non-finite inputs).
pub fn interpolate(method: Interpolation, a: Quat, b: Quat, t: f32) -> Result<Mat3, MathError> {
    ensure_finite("interpolation parameter t", &[t])?;
    let (a, b) = (quat::normalize(a)?, quat::normalize(b)?);
    Ok(match method {
        Interpolation::Slerp => Mat3::from_quat(slerp(a, b, t)?),
        Interpolation::Nlerp => Mat3::from_quat(nlerp(a, b, t)?),
        Interpolation::EulerLerp(order) => {
            let ea = EulerAngles::from_quat(a, order)?;
            let eb = EulerAngles::from_quat(b, order)?;
            euler_lerp(ea, eb, t)?.to_mat3()
        }
        Interpolation::MatrixLerp => matrix_lerp(Mat3::from_quat(a), Mat3::from_quat(b), t),
    })
}

/// One sample of [`angular_velocity`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocitySample {
    /// The parameter `t ∈ [0, 1]`.
    pub t: f32,
    /// Angular speed in radians per unit `t` (central difference over `t ± 0.005`, one-sided
    /// at the ends), of the rotation part of the interpolant. `NaN` where the interpolant
    /// has no rotation part anywhere in that difference window (a singular interpolated
    /// matrix): the rotation part jumps there, and a difference across the jump would be a
    /// finite spike (π/0.01 ≈ 314 for a half turn), not a speed. Of the methods, only
    /// [`Interpolation::MatrixLerp`] can be singular, and only at `t = ½` between
    /// rotations 180° apart (see [`angular_velocity`]).
    pub angular_speed: f32,
    /// The angle (radians) of the rotation from the start orientation to the one at `t`
    /// (`NaN` as above).
    pub angle_from_start: f32,
    /// `det M(t)`: 1 for rotations.
    pub determinant: f32,
    /// `|M(t)ᵀM(t) − I|_F`: 0 for rotations.
    pub orthogonality_error: f32,
}

/// The most samples [`angular_velocity`] takes (it allocates one entry per sample).
pub const MAX_SAMPLES: usize = 1_000_000;

/// Half the width of the central difference in [`angular_velocity`].
const SPEED_STEP: f32 = 0.005;

/// Samples `method` between the orientations `a` and `b` at `samples` evenly spaced
/// `t_i = i/(samples−1)`: angular speed, angle travelled, determinant and orthogonality
/// error. For matrix interpolation the rotation part is the nearest rotation (polar
/// factor) of the interpolated matrix. Angles are measured in `f64`.
///
/// Where the rotation part is undefined the speed is `NaN`. For [`Interpolation::MatrixLerp`]
/// between rotations `A` and `B = A·R(θ)`, `det((1−t)·A + t·B) = |(1−t) + t·e^{iθ}|²`
/// (the eigenvalues of `R(θ)` are `1, e^{±iθ}`), which is never negative and is smallest at
/// `t = ½`, where it is `cos²(θ/2)`. So the interpolant is singular only at `t = ½` of a
/// half turn, and every sample whose difference window `[t − 0.005, t + 0.005]` contains
/// `t = ½` then has speed `NaN` (and the sample at `t = ½` itself also angle `NaN`).
///
/// ```
/// use armature_math::interpolate::{Interpolation, angular_velocity};
/// use glam::Quat;
/// let half_turn = Quat::from_rotation_y(std::f32::consts::PI);
/// let s = angular_velocity(Interpolation::MatrixLerp, Quat::IDENTITY, half_turn, 3).unwrap();
/// assert!(s[1].angular_speed.is_nan() && s[1].angle_from_start.is_nan());
/// ```
///
/// # Errors
/// [`MathError::InvalidParameter`] for fewer than 2 or more than [`MAX_SAMPLES`]
/// samples; as [`nlerp`] for bad quaternions.
pub fn angular_velocity(
    method: Interpolation,
    a: Quat,
    b: Quat,
    samples: usize,
) -> Result<Vec<VelocitySample>, MathError> {
    if !(2..=MAX_SAMPLES).contains(&samples) {
        return Err(MathError::InvalidParameter {
            name: "samples",
            value: samples as f32,
            expected: "between 2 (both ends) and 1 000 000",
        });
    }
    let (a, b) = (quat::normalize(a)?, quat::normalize(b)?);
    let rot_at = |t: f32| -> Result<Option<DQuat>, MathError> {
        let m = interpolate(method, a, b, t)?;
        Ok(match method {
            Interpolation::MatrixLerp => rotation::nearest_rotation(m)
                .ok()
                .map(|r| Quat::from_mat3(&r).as_dquat().normalize()),
            _ => Some(Quat::from_mat3(&m).as_dquat().normalize()),
        })
    };
    let start = rot_at(0.0)?;
    // The one place an interpolant can lose its rotation part between samples (see above).
    let singular_at_half = method == Interpolation::MatrixLerp && rot_at(0.5)?.is_none();
    let mut out = Vec::with_capacity(samples);
    for i in 0..samples {
        let t = i as f32 / (samples - 1) as f32;
        let (t0, t1) = ((t - SPEED_STEP).max(0.0), (t + SPEED_STEP).min(1.0));
        let here = rot_at(t)?;
        let jump_inside = singular_at_half && (t0..=t1).contains(&0.5);
        let speed = match (rot_at(t0)?, here, rot_at(t1)?) {
            (Some(p), Some(_), Some(q)) if !jump_inside => {
                (angle_f64(p, q) / f64::from(t1 - t0)) as f32
            }
            _ => f32::NAN,
        };
        let angle = match (start, here) {
            (Some(s), Some(h)) => angle_f64(s, h) as f32,
            _ => f32::NAN,
        };
        let m = interpolate(method, a, b, t)?;
        out.push(VelocitySample {
            t,
            angular_speed: speed,
            angle_from_start: angle,
            determinant: m.as_dmat3().determinant() as f32,
            orthogonality_error: rotation::orthogonality_error(m),
        });
    }
    Ok(out)
}

/// The rotation angle between two unit quaternions, in `f64`.
fn angle_f64(a: DQuat, b: DQuat) -> f64 {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    4.0 * (a - b).length().atan2((a + b).length())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::euler::{Axis, Frame};
    use glam::Vec3;
    use proptest::prelude::*;

    /// The lecture's closed form, in f64.
    fn slerp_closed_form(a: Quat, b: Quat, t: f64) -> DQuat {
        let (a, b) = (a.as_dquat(), b.as_dquat());
        let b = if a.dot(b) < 0.0 { -b } else { b };
        let theta = a.dot(b).clamp(-1.0, 1.0).acos();
        (a * ((1.0 - t) * theta).sin() + b * (t * theta).sin()) / theta.sin()
    }

    fn zyx() -> EulerOrder {
        EulerOrder::new(Axis::Z, Axis::Y, Axis::X, Frame::Intrinsic).unwrap()
    }

    #[test]
    fn slerp_hand_values_and_ends() {
        let a = Quat::IDENTITY;
        let b = Quat::from_rotation_y(1.5);
        assert!(slerp(a, b, 0.0).unwrap().abs_diff_eq(a, 1e-7));
        assert!(slerp(a, b, 1.0).unwrap().abs_diff_eq(b, 1e-6));
        assert!(
            slerp(a, b, 1.0 / 3.0)
                .unwrap()
                .abs_diff_eq(Quat::from_rotation_y(0.5), 1e-6)
        );
        // Shortest arc: −b is the same rotation, the path is the same.
        assert!(
            slerp(a, -b, 0.5)
                .unwrap()
                .abs_diff_eq(Quat::from_rotation_y(0.75), 1e-6)
        );
    }

    #[test]
    fn slerp_edge_cases() {
        let a = Quat::from_rotation_x(0.3);
        // Antipodal quaternion = same rotation: constant.
        for t in [0.0, 0.3, 0.5, 1.0] {
            assert!(slerp(a, -a, t).unwrap().abs_diff_eq(a, 1e-6));
        }
        // Near-parallel: fallback, still correct and unit length.
        let b = Quat::from_rotation_x(0.3 + 2e-5);
        let m = slerp(a, b, 0.5).unwrap();
        assert!((m.length() - 1.0).abs() < 1e-6);
        assert!(quat::angle_between(m, Quat::from_rotation_x(0.3 + 1e-5)) < 1e-6);
        // 180° apart (dot = 0 exactly): defined, q2 as given, half-way is +90° about z.
        let c = Quat::from_xyzw(0.0, 0.0, 1.0, 0.0);
        let h = slerp(Quat::IDENTITY, c, 0.5).unwrap();
        assert!(h.abs_diff_eq(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2), 1e-6));
        // Bad input.
        let zero = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
        assert!(matches!(
            slerp(zero, a, 0.5),
            Err(MathError::ZeroQuaternion { .. })
        ));
        assert!(matches!(
            nlerp(a, a, f32::NAN),
            Err(MathError::NonFinite { .. })
        ));
    }

    #[test]
    fn nlerp_same_path_different_speed() {
        let (a, b) = (Quat::IDENTITY, Quat::from_rotation_z(2.0));
        // Midpoint is the same; the quarter point is further along than a quarter of 2 rad:
        // normalize(0.75 + 0.25·q) has angle 2·atan(0.25 sin 1 / (0.75 + 0.25 cos 1)).
        assert!(
            nlerp(a, b, 0.5)
                .unwrap()
                .abs_diff_eq(slerp(a, b, 0.5).unwrap(), 1e-6)
        );
        let q = nlerp(a, b, 0.25).unwrap();
        let expected = 2.0 * (0.25 * 1f32.sin()).atan2(0.75 + 0.25 * 1f32.cos());
        assert!((quat::angle_between(a, q) - expected).abs() < 1e-6);
        assert!(expected < 0.5); // behind slerp's 0.5 rad at t = ¼
    }

    #[test]
    fn slerp_speed_is_constant() {
        for angle in [0.3f32, 2.0, 3.0] {
            let a = Quat::from_axis_angle(Vec3::new(1.0, 2.0, -1.0).normalize(), 0.4);
            let b = Quat::from_axis_angle(Vec3::new(-1.0, 0.5, 1.0).normalize(), angle) * a;
            let theta = f64::from(quat::angle_between(a, b));
            let s = angular_velocity(Interpolation::Slerp, a, b, 101).unwrap();
            for x in &s {
                let rel = (f64::from(x.angular_speed) / theta - 1.0).abs();
                assert!(
                    rel < 1e-4,
                    "angle {angle}: t {} speed {} vs {theta}",
                    x.t,
                    x.angular_speed
                );
                assert!((x.determinant - 1.0).abs() < 1e-5 && x.orthogonality_error < 1e-5);
            }
            // Angle travelled grows linearly.
            let mid = s[50].angle_from_start;
            assert!((f64::from(mid) - theta / 2.0).abs() < 1e-5);
        }
    }

    #[test]
    fn nlerp_is_faster_in_the_middle() {
        let (a, b) = (Quat::IDENTITY, Quat::from_rotation_x(2.5));
        let s = angular_velocity(Interpolation::Nlerp, a, b, 101).unwrap();
        let (start, mid) = (s[0].angular_speed, s[50].angular_speed);
        assert!(mid > start * 1.2, "mid {mid} start {start}");
        // Closed form at the middle: dφ/dt = 2 sin θ/(1 + cos θ)·... with θ = 1.25 half-angle:
        // φ(t) = 2 atan(t sin θ / ((1−t) + t cos θ)), φ'(½) = 4 sin θ / (1 + cos θ).
        let half = 1.25f32;
        let expected = 4.0 * half.sin() / (1.0 + half.cos());
        assert!(
            (mid - expected).abs() / expected < 1e-3,
            "{mid} vs {expected}"
        );
        // φ'(0) = 2 sin θ.
        let expected0 = 2.0 * half.sin();
        assert!(
            (start - expected0).abs() / expected0 < 2e-2,
            "{start} vs {expected0}"
        );
    }

    #[test]
    fn matrix_lerp_is_not_a_rotation() {
        let (a, b) = (
            Quat::IDENTITY,
            Quat::from_rotation_y(2.0 * std::f32::consts::FRAC_PI_3),
        );
        let s = angular_velocity(Interpolation::MatrixLerp, a, b, 11).unwrap();
        // det((I + R)/2) = cos²(θ/2) = 1/4 for θ = 120°.
        assert!(
            (s[5].determinant - 0.25).abs() < 1e-5,
            "{}",
            s[5].determinant
        );
        assert!(s[5].determinant < 1.0 && s[5].orthogonality_error > 0.5);
        assert!((s[0].determinant - 1.0).abs() < 1e-5 && (s[10].determinant - 1.0).abs() < 1e-5);
        // Direct check of the lerped matrix: the y column stays y, x shrinks to length ½.
        let m = matrix_lerp(Mat3::from_quat(a), Mat3::from_quat(b), 0.5);
        assert!((m.x_axis.length() - 0.5).abs() < 1e-6);
        assert!(m.y_axis.abs_diff_eq(Vec3::Y, 1e-6));
        // Its rotation part (polar factor) still moves, but not at constant speed.
        let (lo, hi) = s.iter().fold((f32::MAX, 0f32), |(l, h), x| {
            (l.min(x.angular_speed), h.max(x.angular_speed))
        });
        assert!(hi / lo > 1.5, "{lo} {hi}");
        // Exactly 180° apart the midpoint is singular: NaN speed, not a panic.
        let c = Quat::from_rotation_y(std::f32::consts::PI);
        let s = angular_velocity(Interpolation::MatrixLerp, a, c, 3).unwrap();
        assert!(s[1].determinant.abs() < 1e-6);
        assert!(s[1].angle_from_start.is_nan());
        assert!(s[1].angular_speed.is_nan(), "{}", s[1].angular_speed);
    }

    #[test]
    fn matrix_lerp_through_a_half_turn_has_nan_speed_at_the_jump() {
        // (1−t)·I + t·R_y(π) = diag(1−2t, 1, 1−2t): its rotation part is I for t < ½ and
        // R_y(π) for t > ½ (constant: speed 0), undefined at t = ½. A difference across ½
        // would report π/0.01 ≈ 314.16; the documented answer is NaN.
        let c = Quat::from_rotation_y(std::f32::consts::PI);
        // 101 samples hit t = ½ exactly; 250 samples have t = 124/249 ≈ 0.498 whose window
        // [0.493, 0.503] straddles ½ without any sample being singular.
        for (n, jump) in [(101usize, vec![50usize]), (250, vec![124, 125])] {
            let s = angular_velocity(Interpolation::MatrixLerp, Quat::IDENTITY, c, n).unwrap();
            for (i, x) in s.iter().enumerate() {
                if jump.contains(&i) {
                    assert!(x.angular_speed.is_nan(), "n {n} i {i}: {}", x.angular_speed);
                } else {
                    // Not exactly 0: f32 `π` leaves R_y a few 1e-8 off a half turn.
                    assert!(
                        x.angular_speed.abs() < 1e-2,
                        "n {n} i {i}: {}",
                        x.angular_speed
                    );
                    let expected = if x.t < 0.5 { 0.0 } else { std::f32::consts::PI };
                    assert!((x.angle_from_start - expected).abs() < 1e-3);
                }
            }
        }
        // Just short of a half turn the interpolant stays invertible: a finite speed, large
        // in the middle (the polar factor swings through quickly there).
        let near = Quat::from_rotation_y(std::f32::consts::PI - 0.2);
        let s = angular_velocity(Interpolation::MatrixLerp, Quat::IDENTITY, near, 101).unwrap();
        assert!(s.iter().all(|x| x.angular_speed.is_finite()));
        assert!(s[50].angular_speed > 10.0 * s[0].angular_speed);
    }

    #[test]
    fn euler_lerp_wanders() {
        let o = zyx();
        let a = EulerAngles::from_degrees(o, [0.0, 80.0, 0.0])
            .unwrap()
            .to_quat();
        let b = EulerAngles::from_degrees(o, [90.0, 0.0, 90.0])
            .unwrap()
            .to_quat();
        let s = angular_velocity(Interpolation::EulerLerp(o), a, b, 101).unwrap();
        let (lo, hi) = s.iter().fold((f32::MAX, 0f32), |(l, h), x| {
            (l.min(x.angular_speed), h.max(x.angular_speed))
        });
        assert!(hi / lo > 1.1, "{lo} {hi}");
        // Off the great arc: the midpoint is far from slerp's.
        let mid = interpolate(Interpolation::EulerLerp(o), a, b, 0.5).unwrap();
        let q = rotation::quat_from_matrix(mid, 1e-4).unwrap();
        assert!(quat::angle_between(q, slerp(a, b, 0.5).unwrap()) > 0.1);
        // But it is a rotation and hits both ends.
        assert!(s.iter().all(|x| (x.determinant - 1.0).abs() < 1e-5));
        assert!((s[100].angle_from_start - quat::angle_between(a, b)).abs() < 1e-4);
    }

    #[test]
    fn euler_lerp_by_hand() {
        let o = zyx();
        let a = EulerAngles::new(o, [0.0, 1.0, 2.0]).unwrap();
        let b = EulerAngles::new(o, [1.0, 3.0, -2.0]).unwrap();
        assert_eq!(euler_lerp(a, b, 0.25).unwrap().angles, [0.25, 1.5, 1.0]);
        let other = EulerAngles::new(EulerOrder::ALL[0], [0.0; 3]).unwrap();
        assert!(matches!(
            euler_lerp(a, other, 0.5),
            Err(MathError::EulerOrderMismatch { .. })
        ));
        assert!(angular_velocity(Interpolation::Slerp, Quat::IDENTITY, Quat::IDENTITY, 1).is_err());
        assert!(
            angular_velocity(
                Interpolation::Slerp,
                Quat::IDENTITY,
                Quat::IDENTITY,
                usize::MAX
            )
            .is_err()
        );
    }

    fn arb_unit() -> impl Strategy<Value = Quat> {
        crate::test_strategies::unit_quat()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn slerp_matches_closed_form(a in arb_unit(), b in arb_unit(), t in 0.0f32..1.0) {
            let ours = slerp(a, b, t).unwrap().as_dquat();
            let closed = slerp_closed_form(a, b, f64::from(t));
            prop_assert!(ours.abs_diff_eq(closed, 2e-5), "{ours:?} vs {closed:?}");
            // The angle travelled is t·θ.
            let total = quat::angle_between(a, b);
            prop_assert!((quat::angle_between(a, slerp(a, b, t).unwrap()) - t * total).abs() < 1e-4);
        }

        #[test]
        fn nlerp_and_slerp_agree_on_the_path(a in arb_unit(), b in arb_unit(), t in 0.0f32..1.0) {
            // nlerp(t) lies on slerp's arc, at some other parameter: its angles to a and b
            // add up to the whole angle.
            let n = nlerp(a, b, t).unwrap();
            let sum = quat::angle_between(a, n) + quat::angle_between(n, b);
            prop_assert!((sum - quat::angle_between(a, b)).abs() < 1e-4);
        }
    }
}
