//! Axis–angle rotations and their conversion to and from quaternions and matrices.
//!
//! A rotation by `φ` about the unit axis `r` is the quaternion
//! `q = (cos φ/2, sin φ/2 · r)`. Back: `φ = 2·acos(w)`, `r = (a, b, c)/√(1 − w²)`. That
//! formula breaks down at its edges, which [`AxisAngle::from_quat`] handles:
//!
//! * `φ = 0` (`w = 1`, `√(1 − w²) = 0`): the axis is arbitrary; the result is
//!   `(Vec3::X, 0.0)`, documented, never NaN.
//! * `w` slightly outside `[−1, 1]` (a quaternion that drifted from unit length): `acos`
//!   would be NaN. The quaternion is normalised and the angle is computed as
//!   `2·atan2(|v|, w)`, which equals `2·acos(w)` for unit quaternions and is accurate near
//!   `φ = 0` where `acos` loses half the digits.
//! * `φ = π` (`w = 0`): the axis is `v` itself; of the two equal answers `(r, π)` and
//!   `(−r, π)` the one with `v`'s sign is returned.
//! * `w < 0` (`φ > π`): `q` and `−q` are the same rotation, so the result is the shorter
//!   one, with `φ ∈ [0, π]`.
//!
//! ```
//! use armature_math::AxisAngle;
//! use glam::{Quat, Vec3};
//! let aa = AxisAngle::from_degrees(Vec3::new(0.0, 0.0, 2.0), 90.0).unwrap();
//! assert_eq!(aa.axis(), Vec3::Z); // normalised for you
//! let q = aa.to_quat();
//! let h = std::f32::consts::FRAC_1_SQRT_2;
//! assert!(q.abs_diff_eq(Quat::from_xyzw(0.0, 0.0, h, h), 1e-6));
//! let back = AxisAngle::from_quat(q).unwrap();
//! assert!((back.angle_degrees() - 90.0).abs() < 1e-4);
//! ```

use glam::{Mat3, Quat, Vec3};

use super::error::{MathError, ensure_finite};
use super::{quat, rotation};

/// A rotation by [`angle`](Self::angle) radians (right-handed) about the unit vector
/// [`axis`](Self::axis).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisAngle {
    axis: Vec3,
    angle: f32,
}

impl AxisAngle {
    /// The identity rotation, expressed as `(Vec3::X, 0)`.
    pub const IDENTITY: Self = Self {
        axis: Vec3::X,
        angle: 0.0,
    };

    /// A rotation by `angle` radians about `axis` (normalised here; any length works).
    ///
    /// # Errors
    /// [`MathError::DegenerateAxis`] for a zero, tiny or non-finite axis;
    /// [`MathError::NonFinite`] for a non-finite angle.
    pub fn new(axis: Vec3, angle: f32) -> Result<Self, MathError> {
        ensure_finite("rotation angle", &[angle])?;
        Ok(Self {
            axis: unit_axis(axis)?,
            angle,
        })
    }

    /// A rotation by `degrees` about `axis`.
    ///
    /// # Errors
    /// As [`AxisAngle::new`].
    pub fn from_degrees(axis: Vec3, degrees: f32) -> Result<Self, MathError> {
        Self::new(axis, degrees.to_radians())
    }

    /// The unit rotation axis.
    #[must_use]
    pub fn axis(&self) -> Vec3 {
        self.axis
    }

    /// The rotation angle in radians (as given, or in `[0, π]` when converted from a
    /// quaternion or matrix).
    #[must_use]
    pub fn angle(&self) -> f32 {
        self.angle
    }

    /// The rotation angle in degrees.
    #[must_use]
    pub fn angle_degrees(&self) -> f32 {
        self.angle.to_degrees()
    }

    /// The quaternion `(cos φ/2, sin φ/2 · r)`.
    #[must_use]
    pub fn to_quat(self) -> Quat {
        Quat::from_axis_angle(self.axis, self.angle)
    }

    /// The axis and angle of the unit quaternion `q / |q|`, with the angle in `[0, π]`
    /// (see the module docs for the edge cases).
    ///
    /// # Errors
    /// [`MathError::ZeroQuaternion`] for a zero or non-finite `q`.
    pub fn from_quat(q: Quat) -> Result<Self, MathError> {
        let q = quat::canonical(quat::normalize(q)?);
        let v = quat::vector_part(q);
        let s = v.length(); // = sin(φ/2) ≥ 0
        if s == 0.0 {
            return Ok(Self::IDENTITY);
        }
        Ok(Self {
            axis: v / s,
            angle: 2.0 * s.atan2(q.w),
        })
    }

    /// The rotation matrix (Rodrigues' formula, via glam).
    #[must_use]
    pub fn to_mat3(self) -> Mat3 {
        Mat3::from_axis_angle(self.axis, self.angle)
    }

    /// The axis and angle of a rotation matrix.
    ///
    /// # Errors
    /// [`MathError::NotARotation`] if `m` is not a rotation within `tolerance`.
    pub fn from_mat3(m: Mat3, tolerance: f32) -> Result<Self, MathError> {
        Self::from_quat(rotation::quat_from_matrix(m, tolerance)?)
    }

    /// The rotation vector `φ·r` (length = angle, direction = axis).
    #[must_use]
    pub fn to_rotation_vector(self) -> Vec3 {
        self.axis * self.angle
    }

    /// The rotation of angle `|v|` about `v/|v|`; the zero vector gives
    /// [`AxisAngle::IDENTITY`].
    ///
    /// # Errors
    /// [`MathError::NonFinite`] for a non-finite `v`.
    pub fn from_rotation_vector(v: Vec3) -> Result<Self, MathError> {
        ensure_finite("rotation vector", &v.to_array())?;
        let len = v.length();
        if len == 0.0 {
            return Ok(Self::IDENTITY);
        }
        Ok(Self {
            axis: v / len,
            angle: len,
        })
    }

    /// Rotates `v` with Rodrigues' closed form
    /// `v' = v + sin φ · (r × v) + (1 − cos φ) · r × (r × v)`.
    #[must_use]
    pub fn rotate(self, v: Vec3) -> Vec3 {
        let (s, c) = self.angle.sin_cos();
        let rv = self.axis.cross(v);
        v + s * rv + (1.0 - c) * self.axis.cross(rv)
    }
}

impl From<AxisAngle> for Quat {
    fn from(aa: AxisAngle) -> Quat {
        aa.to_quat()
    }
}

/// `axis / |axis|`, or [`MathError::DegenerateAxis`] when that is not a finite unit vector.
pub(crate) fn unit_axis(axis: Vec3) -> Result<Vec3, MathError> {
    let len = axis.length();
    if !len.is_finite() || len < 1e-20 {
        return Err(MathError::DegenerateAxis {
            axis: axis.to_array(),
        });
    }
    Ok(axis / len)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f32::consts::{FRAC_PI_2, PI};

    #[test]
    fn lecture_formula_on_regular_values() {
        // φ = 2 acos(w), r = (a,b,c)/√(1−w²) for a generic rotation.
        let q = Quat::from_axis_angle(Vec3::new(1.0, -2.0, 2.0) / 3.0, 1.2);
        let aa = AxisAngle::from_quat(q).unwrap();
        let phi = 2.0 * q.w.acos();
        let r = quat::vector_part(q) / (1.0 - q.w * q.w).sqrt();
        assert!((aa.angle() - phi).abs() < 1e-6);
        assert!((aa.angle() - 1.2).abs() < 1e-6);
        assert!(aa.axis().abs_diff_eq(r, 1e-6));
        assert!(aa.axis().abs_diff_eq(Vec3::new(1.0, -2.0, 2.0) / 3.0, 1e-6));
    }

    #[test]
    fn edge_cases() {
        // φ = 0: defined axis.
        assert_eq!(
            AxisAngle::from_quat(Quat::IDENTITY).unwrap(),
            AxisAngle::IDENTITY
        );
        // w slightly above 1 (drifted): acos(w) would be NaN.
        let drifted = Quat::from_xyzw(0.0, 1e-4, 0.0, 1.000_000_1);
        assert!(drifted.w.acos().is_nan());
        let aa = AxisAngle::from_quat(drifted).unwrap();
        assert_eq!(aa.axis(), Vec3::Y);
        assert!((aa.angle() - 2e-4).abs() < 1e-9);
        // φ = π.
        let half = AxisAngle::from_quat(Quat::from_xyzw(0.0, 0.0, 1.0, 0.0)).unwrap();
        assert_eq!(half.axis(), Vec3::Z);
        assert_eq!(half.angle(), PI);
        // w < 0: 270° about +x is 90° about −x.
        let q = Quat::from_axis_angle(Vec3::X, 3.0 * FRAC_PI_2);
        let aa = AxisAngle::from_quat(q).unwrap();
        assert!(aa.axis().abs_diff_eq(-Vec3::X, 1e-6));
        assert!((aa.angle() - FRAC_PI_2).abs() < 1e-5);
        // Bad inputs.
        assert!(matches!(
            AxisAngle::new(Vec3::ZERO, 1.0),
            Err(MathError::DegenerateAxis { .. })
        ));
        assert!(AxisAngle::new(Vec3::new(f32::NAN, 0.0, 0.0), 1.0).is_err());
        assert!(matches!(
            AxisAngle::new(Vec3::X, f32::INFINITY),
            Err(MathError::NonFinite { .. })
        ));
        assert!(AxisAngle::from_quat(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)).is_err());
        assert_eq!(
            AxisAngle::from_rotation_vector(Vec3::ZERO).unwrap(),
            AxisAngle::IDENTITY
        );
    }

    #[test]
    fn matrix_and_rotation_vector() {
        let aa = AxisAngle::from_degrees(Vec3::Y, 90.0).unwrap();
        // 90° about y maps z to x.
        assert!((aa.to_mat3() * Vec3::Z).abs_diff_eq(Vec3::X, 1e-6));
        assert!(aa.rotate(Vec3::Z).abs_diff_eq(Vec3::X, 1e-6));
        let v = aa.to_rotation_vector();
        assert!(v.abs_diff_eq(Vec3::new(0.0, FRAC_PI_2, 0.0), 1e-6));
        let back = AxisAngle::from_rotation_vector(v).unwrap();
        assert!(back.axis().abs_diff_eq(Vec3::Y, 1e-6));
        let from_m = AxisAngle::from_mat3(aa.to_mat3(), 1e-5).unwrap();
        assert!((from_m.angle() - FRAC_PI_2).abs() < 1e-5);
        assert!(AxisAngle::from_mat3(Mat3::from_diagonal(Vec3::splat(2.0)), 1e-5).is_err());
    }

    fn arb_axis_angle() -> impl Strategy<Value = AxisAngle> {
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0, 0.0f32..PI).prop_filter_map(
            "short axis",
            |(x, y, z, a)| {
                let v = Vec3::new(x, y, z);
                (v.length() > 0.1).then(|| AxisAngle::new(v, a).unwrap())
            },
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(3000))]

        #[test]
        fn quat_round_trip(aa in arb_axis_angle()) {
            let back = AxisAngle::from_quat(aa.to_quat()).unwrap();
            prop_assert!((back.angle() - aa.angle()).abs() < 1e-4);
            if aa.angle() > 1e-3 && aa.angle() < PI - 1e-3 {
                prop_assert!(back.axis().abs_diff_eq(aa.axis(), 1e-3));
            }
            prop_assert!(quat::same_rotation(back.to_quat(), aa.to_quat(), 1e-5));
        }

        #[test]
        fn rodrigues_matches_quaternion(aa in arb_axis_angle(), x in -3.0f32..3.0, y in -3.0f32..3.0, z in -3.0f32..3.0) {
            let v = Vec3::new(x, y, z);
            prop_assert!(aa.rotate(v).abs_diff_eq(quat::rotate(aa.to_quat(), v).unwrap(), 1e-4));
            prop_assert!((aa.to_mat3() * v).abs_diff_eq(aa.rotate(v), 1e-4));
        }

        #[test]
        fn matrix_round_trip(aa in arb_axis_angle()) {
            let back = AxisAngle::from_mat3(aa.to_mat3(), 1e-4).unwrap();
            prop_assert!(quat::same_rotation(back.to_quat(), aa.to_quat(), 1e-4));
        }
    }
}
