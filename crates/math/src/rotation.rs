//! Quaternion ↔ rotation matrix, and telling rotation matrices from other matrices.
//!
//! For a unit quaternion `q = w + ai + bj + ck` the rotation matrix is
//!
//! ```text
//!        ⎛ 1 − 2(b² + c²)   2(ab − wc)       2(ac + wb)     ⎞
//! R(q) = ⎜ 2(ab + wc)       1 − 2(a² + c²)   2(bc − wa)     ⎟
//!        ⎝ 2(ac − wb)       2(bc + wa)       1 − 2(a² + b²) ⎠
//! ```
//!
//! (textbooks also write the diagonal as `w² + a² − b² − c²` etc., equal for `|q| = 1`;
//! the tests here check the formula above
//! against the sandwich product `q·v·q*`). glam's `Mat3::from_quat` and
//! `Quat::from_mat3` do the arithmetic; this module adds the checks glam leaves to the
//! caller: the quaternion is normalised, and a matrix is only converted when it is a
//! rotation (orthonormal with determinant +1) within a tolerance. [`nearest_rotation`]
//! repairs matrices that drifted (the orthonormal polar factor).
//!
//! ```
//! use armature_math::rotation::{quat_from_matrix, rotation_matrix};
//! use glam::{Mat3, Quat};
//! let q = Quat::from_rotation_y(0.5);
//! let m = rotation_matrix(q).unwrap();
//! assert!(m.abs_diff_eq(Mat3::from_rotation_y(0.5), 1e-6));
//! let back = quat_from_matrix(m, 1e-5).unwrap();
//! assert!(back.abs_diff_eq(q, 1e-6));
//! // A scaled matrix is refused, not silently turned into a wrong quaternion.
//! assert!(quat_from_matrix(m * 2.0, 1e-5).is_err());
//! ```

use glam::{DMat3, Mat3, Quat};

use super::error::MathError;
use super::quat;

/// Default tolerance for "is this a rotation": `|MᵀM − I|_F` and `|det M − 1|` at most this.
pub const ROTATION_TOLERANCE: f32 = 1e-4;

/// The rotation matrix of `q` (normalised first, so `q` and `s·q` give the same matrix).
///
/// # Errors
/// [`MathError::ZeroQuaternion`] for a zero or non-finite `q`.
pub fn rotation_matrix(q: Quat) -> Result<Mat3, MathError> {
    Ok(Mat3::from_quat(quat::normalize(q)?))
}

/// `|MᵀM − I|_F`, the Frobenius norm of the deviation from orthogonality (0 for rotations
/// and reflections). Computed in `f64`.
#[must_use]
pub fn orthogonality_error(m: Mat3) -> f32 {
    let d = m.as_dmat3();
    let e = d.transpose() * d - DMat3::IDENTITY;
    frobenius(e) as f32
}

pub(crate) fn frobenius(m: DMat3) -> f64 {
    m.to_cols_array().iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Whether `m` is a rotation: orthonormal (`|MᵀM − I|_F <= tolerance`) with determinant
/// `+1` (within `tolerance`). Reflections (determinant −1) are not rotations.
#[must_use]
pub fn is_rotation(m: Mat3, tolerance: f32) -> bool {
    m.is_finite()
        && orthogonality_error(m) <= tolerance
        && (m.determinant() - 1.0).abs() <= tolerance
}

/// The unit quaternion (with `w >= 0`) of the rotation matrix `m`.
///
/// # Errors
/// [`MathError::NotARotation`] if `m` is not a rotation within `tolerance` (see
/// [`is_rotation`]); [`MathError::NonFinite`] for NaN/infinite entries.
pub fn quat_from_matrix(m: Mat3, tolerance: f32) -> Result<Quat, MathError> {
    if !m.is_finite() {
        return Err(MathError::NonFinite {
            what: "rotation matrix",
        });
    }
    if !is_rotation(m, tolerance) {
        return Err(MathError::NotARotation {
            determinant: m.determinant(),
            orthogonality_error: orthogonality_error(m),
        });
    }
    // glam uses Shepperd's method (largest diagonal term first), stable also at 180°.
    Ok(quat::canonical(Quat::from_mat3(&m).normalize()))
}

/// The rotation closest to `m` in the Frobenius norm: the orthogonal factor `Q` of the
/// polar decomposition `m = Q·P`, computed in `f64` by Newton's iteration
/// `X ← (X + X⁻ᵀ)/2`. Use it to repair a matrix that drifted from orthonormality, or to
/// read the rotation out of an interpolated matrix.
///
/// # Errors
/// [`MathError::SingularMatrix`] if `m` is (numerically) singular;
/// [`MathError::NotARotation`] if `det m < 0` (the nearest orthogonal matrix is then a
/// reflection, not a rotation); [`MathError::NonFinite`] for NaN/infinite entries.
pub fn nearest_rotation(m: Mat3) -> Result<Mat3, MathError> {
    if !m.is_finite() {
        return Err(MathError::NonFinite { what: "matrix" });
    }
    let mut x = m.as_dmat3();
    let scale = frobenius(x);
    let det = x.determinant();
    if scale == 0.0 || det.abs() <= 1e-12 * scale * scale * scale {
        return Err(MathError::SingularMatrix {
            determinant: det as f32,
        });
    }
    if det < 0.0 {
        return Err(MathError::NotARotation {
            determinant: det as f32,
            orthogonality_error: orthogonality_error(m),
        });
    }
    // Scale to unit determinant first: Newton converges faster and stays well scaled.
    x *= 1.0 / det.cbrt();
    for _ in 0..64 {
        let next = (x + x.inverse().transpose()) * 0.5;
        let change = frobenius(next - x);
        x = next;
        if change < 1e-15 {
            break;
        }
    }
    Ok(x.as_mat3())
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use proptest::prelude::*;

    /// The matrix of the module docs, entry by entry (row r, column c).
    fn by_hand(q: Quat) -> Mat3 {
        let (w, a, b, c) = (q.w, q.x, q.y, q.z);
        Mat3::from_cols(
            Vec3::new(
                1.0 - 2.0 * (b * b + c * c),
                2.0 * (a * b + w * c),
                2.0 * (a * c - w * b),
            ),
            Vec3::new(
                2.0 * (a * b - w * c),
                1.0 - 2.0 * (a * a + c * c),
                2.0 * (b * c + w * a),
            ),
            Vec3::new(
                2.0 * (a * c + w * b),
                2.0 * (b * c - w * a),
                1.0 - 2.0 * (a * a + b * b),
            ),
        )
    }

    #[test]
    fn hand_values() {
        // 90° about z maps x to y: columns (0,1,0), (−1,0,0), (0,0,1).
        let m = rotation_matrix(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)).unwrap();
        let expected = Mat3::from_cols(Vec3::Y, -Vec3::X, Vec3::Z);
        assert!(m.abs_diff_eq(expected, 1e-6));
        // Scaled quaternion: same matrix.
        let m2 = rotation_matrix(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2) * 5.0).unwrap();
        assert!(m2.abs_diff_eq(expected, 1e-6));
        assert!(rotation_matrix(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)).is_err());
    }

    #[test]
    fn half_turn_round_trip() {
        // 180° about (1,1,0)/√2: w = 0, where naive trace-based conversion breaks.
        let axis = Vec3::new(1.0, 1.0, 0.0).normalize();
        let q = Quat::from_axis_angle(axis, std::f32::consts::PI);
        let m = rotation_matrix(q).unwrap();
        // By hand: R = 2rrᵀ − I.
        let hand = Mat3::from_cols(Vec3::new(0.0, 1.0, 0.0), Vec3::new(1.0, 0.0, 0.0), -Vec3::Z);
        assert!(m.abs_diff_eq(hand, 1e-6));
        let back = quat_from_matrix(m, 1e-5).unwrap();
        assert!(quat::same_rotation(back, q, 1e-5));
    }

    #[test]
    fn refuses_non_rotations() {
        let mirror = Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0));
        assert!(!is_rotation(mirror, 1e-4));
        assert!(matches!(
            quat_from_matrix(mirror, 1e-4),
            Err(MathError::NotARotation { determinant, .. }) if determinant == -1.0
        ));
        // The message names the repair function that exists.
        let msg = quat_from_matrix(mirror, 1e-4).unwrap_err().to_string();
        assert!(msg.contains("`nearest_rotation`"), "{msg}");
        let shear = Mat3::from_cols(Vec3::X, Vec3::new(0.5, 1.0, 0.0), Vec3::Z);
        assert!(quat_from_matrix(shear, 1e-4).is_err());
        let nan = Mat3::from_diagonal(Vec3::new(f32::NAN, 1.0, 1.0));
        assert!(matches!(
            quat_from_matrix(nan, 1e-4),
            Err(MathError::NonFinite { .. })
        ));
        assert!(orthogonality_error(mirror) == 0.0);
        // diag(2,1,1): MᵀM − I = diag(3,0,0).
        assert!(
            (orthogonality_error(Mat3::from_diagonal(Vec3::new(2.0, 1.0, 1.0))) - 3.0).abs() < 1e-6
        );
    }

    #[test]
    fn nearest_rotation_of_scaled_rotation() {
        let r = Mat3::from_rotation_x(0.7);
        // Q·P with P symmetric positive definite: polar factor is exactly Q.
        let p = Mat3::from_cols(
            Vec3::new(2.0, 0.3, 0.0),
            Vec3::new(0.3, 1.0, 0.1),
            Vec3::new(0.0, 0.1, 1.5),
        );
        let fixed = nearest_rotation(r * p).unwrap();
        assert!(fixed.abs_diff_eq(r, 1e-5));
        assert!(matches!(
            nearest_rotation(Mat3::ZERO),
            Err(MathError::SingularMatrix { .. })
        ));
        assert!(matches!(
            nearest_rotation(Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0))),
            Err(MathError::NotARotation { .. })
        ));
    }

    fn arb_unit() -> impl Strategy<Value = Quat> {
        crate::test_strategies::unit_quat()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(3000))]

        #[test]
        fn glam_matrix_matches_formula_and_sandwich(q in arb_unit(), x in -3.0f32..3.0, y in -3.0f32..3.0, z in -3.0f32..3.0) {
            let m = rotation_matrix(q).unwrap();
            prop_assert!(m.abs_diff_eq(by_hand(q), 1e-5));
            let v = Vec3::new(x, y, z);
            prop_assert!((m * v).abs_diff_eq(quat::rotate(q, v).unwrap(), 1e-4));
            prop_assert!(is_rotation(m, 1e-4));
        }

        #[test]
        fn matrix_round_trip(q in arb_unit()) {
            let back = quat_from_matrix(rotation_matrix(q).unwrap(), 1e-4).unwrap();
            prop_assert!(back.w >= 0.0);
            prop_assert!(quat::same_rotation(back, q, 1e-5));
            // ±q agree.
            prop_assert!(rotation_matrix(-q).unwrap().abs_diff_eq(rotation_matrix(q).unwrap(), 1e-6));
        }
    }
}
