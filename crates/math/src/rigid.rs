//! Rigid-body (Euclidean) transforms: a rotation and a translation, nothing else.
//!
//! A rigid transform keeps lengths and angles; objects move but are not deformed. Its
//! general form is `M = T_t·R = [R t; 0ᵀ 1]`, mapping `p ↦ R·p + t`, and its inverse needs
//! no general matrix inverse: `M⁻¹ = R⁻¹·T_t⁻¹ = Rᵀ·T_{−t} = [Rᵀ −Rᵀt; 0ᵀ 1]`.
//!
//! **Order matters** (the "anatomy" of a rigid transformation matrix):
//!
//! * "first rotate, then translate": `M = T·R = [R T; 0 1]`, `p ↦ R·p + T`
//!   ([`RigidTransform::rotate_then_translate`]). The translation column is `T` itself.
//! * "first translate, then rotate": `M = R·T = [R R·T; 0 1]`, `p ↦ R·(p + T) = R·p + R·T`
//!   ([`RigidTransform::translate_then_rotate`]). The translation column is `R·T`, not `T`.
//!
//! Internally both are stored in the first form (rotation, translation applied after it).
//!
//! ```
//! use armature_math::RigidTransform;
//! use glam::{Quat, Vec3};
//! let r = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
//! let t = Vec3::new(1.0, 0.0, 0.0);
//! let tr = RigidTransform::rotate_then_translate(r, t).unwrap();
//! let rt = RigidTransform::translate_then_rotate(t, r).unwrap();
//! // x: rotated to y, then moved by +x  vs  moved to 2x, then rotated to 2y.
//! assert!(tr.transform_point(Vec3::X).abs_diff_eq(Vec3::new(1.0, 1.0, 0.0), 1e-6));
//! assert!(rt.transform_point(Vec3::X).abs_diff_eq(Vec3::new(0.0, 2.0, 0.0), 1e-6));
//! // The inverse undoes it.
//! let p = Vec3::new(0.3, -2.0, 5.0);
//! assert!(tr.inverse().transform_point(tr.transform_point(p)).abs_diff_eq(p, 1e-5));
//! ```

use core::ops::Mul;

use glam::{Affine3A, Mat3, Mat4, Quat, Vec3, Vec4};

use super::error::{MathError, ensure_finite};
use super::{quat, rotation};

/// A rotation followed by a translation: `p ↦ R·p + t`, i.e. the matrix `T·R`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidTransform {
    rotation: Quat,
    translation: Vec3,
}

impl Default for RigidTransform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl RigidTransform {
    /// The identity.
    pub const IDENTITY: Self = Self {
        rotation: Quat::IDENTITY,
        translation: Vec3::ZERO,
    };

    /// "First rotate, then translate": `M = T·R`, `p ↦ R·p + t`. The rotation is
    /// normalised.
    ///
    /// # Errors
    /// [`MathError::ZeroQuaternion`] for a zero/non-finite rotation;
    /// [`MathError::NonFinite`] for a non-finite translation.
    pub fn rotate_then_translate(rotation: Quat, translation: Vec3) -> Result<Self, MathError> {
        ensure_finite("translation", &translation.to_array())?;
        Ok(Self {
            rotation: quat::normalize(rotation)?,
            translation,
        })
    }

    /// "First translate, then rotate": `M = R·T`, `p ↦ R·(p + t) = R·p + R·t`.
    ///
    /// # Errors
    /// As [`RigidTransform::rotate_then_translate`].
    pub fn translate_then_rotate(translation: Vec3, rotation: Quat) -> Result<Self, MathError> {
        ensure_finite("translation", &translation.to_array())?;
        let rotation = quat::normalize(rotation)?;
        Ok(Self {
            rotation,
            translation: rotation * translation,
        })
    }

    /// A pure translation.
    ///
    /// # Errors
    /// [`MathError::NonFinite`] for a non-finite translation.
    pub fn from_translation(translation: Vec3) -> Result<Self, MathError> {
        Self::rotate_then_translate(Quat::IDENTITY, translation)
    }

    /// A pure rotation (normalised).
    ///
    /// # Errors
    /// [`MathError::ZeroQuaternion`] for a zero/non-finite rotation.
    pub fn from_rotation(rotation: Quat) -> Result<Self, MathError> {
        Self::rotate_then_translate(rotation, Vec3::ZERO)
    }

    /// The unit rotation quaternion `R`.
    #[must_use]
    pub fn rotation(&self) -> Quat {
        self.rotation
    }

    /// The translation `t` (applied after the rotation).
    #[must_use]
    pub fn translation(&self) -> Vec3 {
        self.translation
    }

    /// The inverse `(Rᵀ, −Rᵀ·t)`: no matrix inversion, exact up to rounding.
    #[must_use]
    pub fn inverse(self) -> Self {
        let inv = self.rotation.conjugate();
        Self {
            rotation: inv,
            translation: -(inv * self.translation),
        }
    }

    /// `self ∘ other`: first `other`, then `self` (the matrix product `self · other`):
    /// `(R1·R2, R1·t2 + t1)`.
    #[must_use]
    pub fn compose(self, other: Self) -> Self {
        Self {
            rotation: (self.rotation * other.rotation).normalize(),
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// `R·p + t`.
    #[must_use]
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        self.rotation * p + self.translation
    }

    /// `R·v` (directions are not translated).
    #[must_use]
    pub fn transform_vector(&self, v: Vec3) -> Vec3 {
        self.rotation * v
    }

    /// The 4×4 matrix `[R t; 0ᵀ 1]`.
    #[must_use]
    pub fn to_mat4(&self) -> Mat4 {
        Mat4::from_rotation_translation(self.rotation, self.translation)
    }

    /// The affine transform.
    #[must_use]
    pub fn to_affine3a(&self) -> Affine3A {
        Affine3A::from_rotation_translation(self.rotation, self.translation)
    }

    /// The inverse as a matrix, `[Rᵀ −Rᵀt; 0ᵀ 1]`.
    #[must_use]
    pub fn inverse_matrix(&self) -> Mat4 {
        self.inverse().to_mat4()
    }

    /// The rigid transform of a 4×4 matrix `[R t; 0ᵀ 1]`.
    ///
    /// # Errors
    /// [`MathError::NotAffine`] if the last row is not `0 0 0 1`;
    /// [`MathError::NotARotation`] if the 3×3 part is not a rotation within `tolerance`
    /// (scale, shear, mirror); [`MathError::NonFinite`] for NaN/infinite entries.
    pub fn from_mat4(m: Mat4, tolerance: f32) -> Result<Self, MathError> {
        ensure_finite("matrix entry", &m.to_cols_array())?;
        let row = m.row(3);
        if !row.abs_diff_eq(Vec4::W, tolerance) {
            return Err(MathError::NotAffine {
                row: row.to_array(),
            });
        }
        let r = rotation::quat_from_matrix(Mat3::from_mat4(m), tolerance)?;
        Ok(Self {
            rotation: r,
            translation: m.w_axis.truncate(),
        })
    }
}

impl Mul for RigidTransform {
    type Output = RigidTransform;
    /// [`RigidTransform::compose`]: `a * b` applies `b` first, like matrices.
    fn mul(self, rhs: Self) -> Self {
        self.compose(rhs)
    }
}

impl From<RigidTransform> for Mat4 {
    fn from(r: RigidTransform) -> Mat4 {
        r.to_mat4()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f32::consts::FRAC_PI_2;

    #[test]
    fn tr_and_rt_matrices_by_hand() {
        let r = Quat::from_rotation_z(FRAC_PI_2);
        let t = Vec3::new(1.0, 2.0, 3.0);
        let rm = Mat4::from_quat(r);
        let tm = Mat4::from_translation(t);
        // TR = [R T; 0 1]: translation column is T.
        let tr = RigidTransform::rotate_then_translate(r, t)
            .unwrap()
            .to_mat4();
        assert!(tr.abs_diff_eq(tm * rm, 1e-6));
        assert!(tr.w_axis.abs_diff_eq(Vec4::new(1.0, 2.0, 3.0, 1.0), 1e-6));
        // RT = [R R·T; 0 1]: R·T = (−2, 1, 3) for 90° about z.
        let rt = RigidTransform::translate_then_rotate(t, r)
            .unwrap()
            .to_mat4();
        assert!(rt.abs_diff_eq(rm * tm, 1e-6));
        assert!(rt.w_axis.abs_diff_eq(Vec4::new(-2.0, 1.0, 3.0, 1.0), 1e-6));
        // Same 3×3 part.
        assert!(Mat3::from_mat4(tr).abs_diff_eq(Mat3::from_mat4(rt), 1e-7));
    }

    #[test]
    fn inverse_by_hand() {
        let r = Quat::from_rotation_z(FRAC_PI_2);
        let m = RigidTransform::rotate_then_translate(r, Vec3::new(1.0, 2.0, 3.0)).unwrap();
        let inv = m.inverse();
        // −Rᵀt = −(2, −1, 3).
        assert!(
            inv.translation()
                .abs_diff_eq(Vec3::new(-2.0, 1.0, -3.0), 1e-6)
        );
        assert!(m.inverse_matrix().abs_diff_eq(m.to_mat4().inverse(), 1e-6));
    }

    #[test]
    fn from_mat4_checks() {
        let m =
            RigidTransform::rotate_then_translate(Quat::from_rotation_x(0.4), Vec3::ONE).unwrap();
        let back = RigidTransform::from_mat4(m.to_mat4(), 1e-5).unwrap();
        assert!(back.rotation().abs_diff_eq(m.rotation(), 1e-6));
        assert_eq!(back.translation(), Vec3::ONE);
        let scaled = m.to_mat4() * Mat4::from_scale(Vec3::splat(2.0));
        assert!(matches!(
            RigidTransform::from_mat4(scaled, 1e-5),
            Err(MathError::NotARotation { .. })
        ));
        // A perspective matrix: last row (0, 0, −1, 0).
        let mut proj = Mat4::IDENTITY;
        proj.z_axis.w = -1.0;
        proj.w_axis.w = 0.0;
        assert!(matches!(
            RigidTransform::from_mat4(proj, 1e-5),
            Err(MathError::NotAffine { .. })
        ));
        let nan = Mat4::from_translation(Vec3::new(f32::NAN, 0.0, 0.0));
        assert!(matches!(
            RigidTransform::from_mat4(nan, 1e-5),
            Err(MathError::NonFinite { .. })
        ));
        assert!(RigidTransform::from_rotation(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)).is_err());
        assert!(RigidTransform::from_translation(Vec3::INFINITY).is_err());
        assert_eq!(RigidTransform::default(), RigidTransform::IDENTITY);
    }

    fn arb_rigid() -> impl Strategy<Value = RigidTransform> {
        (
            proptest::array::uniform4(-1.0f32..1.0),
            proptest::array::uniform3(-10.0f32..10.0),
        )
            .prop_filter_map("short quaternion", |(q, t)| {
                let q = Quat::from_array(q);
                (q.length() > 0.1)
                    .then(|| RigidTransform::rotate_then_translate(q, Vec3::from_array(t)).unwrap())
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn inverse_composes_to_identity(m in arb_rigid(), p in proptest::array::uniform3(-10.0f32..10.0)) {
            let p = Vec3::from_array(p);
            let id = m * m.inverse();
            prop_assert!(quat::same_rotation(id.rotation(), Quat::IDENTITY, 1e-5));
            prop_assert!(id.translation().length() < 1e-4);
            let id = m.inverse() * m;
            prop_assert!(id.translation().length() < 1e-4);
            prop_assert!(m.inverse().transform_point(m.transform_point(p)).abs_diff_eq(p, 1e-4));
            // Equal to the general 4×4 inverse, without computing one.
            prop_assert!(m.inverse_matrix().abs_diff_eq(m.to_mat4().inverse(), 1e-4));
        }

        #[test]
        fn compose_matches_matrix_product(a in arb_rigid(), b in arb_rigid(), p in proptest::array::uniform3(-10.0f32..10.0)) {
            let p = Vec3::from_array(p);
            let c = a * b;
            prop_assert!(c.to_mat4().abs_diff_eq(a.to_mat4() * b.to_mat4(), 1e-4));
            prop_assert!(c.transform_point(p).abs_diff_eq(a.transform_point(b.transform_point(p)), 1e-3));
            prop_assert!(c.to_affine3a().transform_point3(p).abs_diff_eq(c.transform_point(p), 1e-3));
        }

        #[test]
        fn preserves_lengths_and_angles(m in arb_rigid(), u in proptest::array::uniform3(-5.0f32..5.0), v in proptest::array::uniform3(-5.0f32..5.0)) {
            let (u, v) = (Vec3::from_array(u), Vec3::from_array(v));
            let (mu, mv) = (m.transform_point(u), m.transform_point(v));
            prop_assert!(((mu - mv).length() - (u - v).length()).abs() < 1e-3);
            prop_assert!((m.transform_vector(u).dot(m.transform_vector(v)) - u.dot(v)).abs() < 1e-3);
        }
    }
}
