//! A node's local transform: translation–rotation–scale, or a general affine matrix.

use glam::{Affine3A, Mat4, Quat, Vec3, Vec4};

use crate::{Result, SceneError};

/// A node's transform relative to its parent.
///
/// Either the usual translation · rotation · scale (`T·R·S`: scale first, then rotate,
/// then translate, as glTF defines it), or a general affine matrix. The matrix form
/// exists because a product of TRS transforms is not always TRS again (a non-uniform
/// scale under a rotation gives shear) and glTF files may store such matrices: Armature
/// keeps them exactly instead of decomposing them lossily.
///
/// ```
/// use armature_scenegraph::Transform;
/// use glam::{Quat, Vec3};
/// let t = Transform::from_translation(Vec3::new(0.0, 10.0, 0.0))
///     .with_rotation(Quat::from_rotation_y(90f32.to_radians()));
/// let p = t.to_affine().transform_point3(Vec3::X);
/// assert!(p.abs_diff_eq(Vec3::new(0.0, 10.0, -1.0), 1e-6));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transform {
    /// `T·R·S`.
    Trs {
        /// Translation.
        translation: Vec3,
        /// Rotation, a unit quaternion.
        rotation: Quat,
        /// Scale along the local axes, applied first. Negative values mirror.
        scale: Vec3,
    },
    /// A general affine matrix (may contain shear).
    Matrix(Affine3A),
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl From<Affine3A> for Transform {
    fn from(m: Affine3A) -> Self {
        Transform::Matrix(m)
    }
}

impl Transform {
    /// The identity, as TRS.
    pub const IDENTITY: Transform = Transform::Trs {
        translation: Vec3::ZERO,
        rotation: Quat::IDENTITY,
        scale: Vec3::ONE,
    };

    /// A TRS transform.
    pub fn from_trs(translation: Vec3, rotation: Quat, scale: Vec3) -> Self {
        Transform::Trs {
            translation,
            rotation,
            scale,
        }
    }

    /// A pure translation.
    pub fn from_translation(translation: Vec3) -> Self {
        Self::from_trs(translation, Quat::IDENTITY, Vec3::ONE)
    }

    /// A pure rotation.
    pub fn from_rotation(rotation: Quat) -> Self {
        Self::from_trs(Vec3::ZERO, rotation, Vec3::ONE)
    }

    /// A pure scale.
    pub fn from_scale(scale: Vec3) -> Self {
        Self::from_trs(Vec3::ZERO, Quat::IDENTITY, scale)
    }

    /// A general affine matrix, kept as is.
    pub fn from_affine(m: Affine3A) -> Self {
        Transform::Matrix(m)
    }

    /// A 4×4 matrix, which must be affine (last row `0 0 0 1`, within 1e-6).
    pub fn from_mat4(m: Mat4) -> Result<Self> {
        if !m.is_finite() {
            return Err(invalid("the matrix has NaN or infinite entries"));
        }
        let row = m.row(3);
        if !row.abs_diff_eq(Vec4::W, 1e-6) {
            return Err(invalid(format!(
                "the matrix's last row is {row:?}, not (0, 0, 0, 1): projective matrices are not node transforms"
            )));
        }
        Ok(Transform::Matrix(Affine3A::from_mat4(m)))
    }

    /// Replaces the rotation (a matrix transform is first decomposed, see [`Self::to_trs`]).
    pub fn with_rotation(self, rotation: Quat) -> Self {
        let (translation, _, scale) = self.to_trs();
        Self::from_trs(translation, rotation, scale)
    }

    /// Replaces the translation, keeping a matrix a matrix.
    pub fn with_translation(self, translation: Vec3) -> Self {
        match self {
            Transform::Trs {
                rotation, scale, ..
            } => Self::from_trs(translation, rotation, scale),
            Transform::Matrix(mut m) => {
                m.translation = translation.into();
                Transform::Matrix(m)
            }
        }
    }

    /// Replaces the scale (a matrix transform is first decomposed, see [`Self::to_trs`]).
    pub fn with_scale(self, scale: Vec3) -> Self {
        let (translation, rotation, _) = self.to_trs();
        Self::from_trs(translation, rotation, scale)
    }

    /// The transform as an affine matrix.
    #[inline]
    pub fn to_affine(&self) -> Affine3A {
        match *self {
            Transform::Trs {
                translation,
                rotation,
                scale,
            } => Affine3A::from_scale_rotation_translation(scale, rotation, translation),
            Transform::Matrix(m) => m,
        }
    }

    /// The transform as a 4×4 matrix.
    pub fn to_mat4(&self) -> Mat4 {
        Mat4::from(self.to_affine())
    }

    /// The translation part (exact for both forms).
    pub fn translation(&self) -> Vec3 {
        match *self {
            Transform::Trs { translation, .. } => translation,
            Transform::Matrix(m) => m.translation.into(),
        }
    }

    /// Translation, rotation and scale. Exact for the TRS form; for a matrix it is glam's
    /// decomposition, which cannot represent shear (then `T·R·S` is only the closest TRS).
    pub fn to_trs(&self) -> (Vec3, Quat, Vec3) {
        match *self {
            Transform::Trs {
                translation,
                rotation,
                scale,
            } => (translation, rotation, scale),
            Transform::Matrix(m) => {
                let (s, r, t) = m.to_scale_rotation_translation();
                (t, r, s)
            }
        }
    }

    /// `true` for the general-matrix form.
    pub fn is_matrix(&self) -> bool {
        matches!(self, Transform::Matrix(_))
    }

    /// [`Transform::validated`] for the local transform of `node`: an
    /// [`SceneError::InvalidTransform`] names the node.
    pub(crate) fn validated_for(self, node: crate::NodeId) -> Result<Self> {
        self.validated().map_err(|e| match e {
            SceneError::InvalidTransform { reason, .. } => SceneError::InvalidTransform {
                node: Some(node),
                reason,
            },
            other => other,
        })
    }

    /// Checks that the transform is usable: finite, with a rotation quaternion of length 1
    /// (within 1e-3; it is then renormalised). Returns the cleaned transform.
    pub fn validated(self) -> Result<Self> {
        match self {
            Transform::Trs {
                translation,
                rotation,
                scale,
            } => {
                if !translation.is_finite() || !rotation.is_finite() || !scale.is_finite() {
                    return Err(invalid(format!(
                        "NaN or infinite value in translation {translation}, rotation {rotation} or scale {scale}"
                    )));
                }
                // Compare squared lengths: no square root for the usual unit quaternion.
                let len2 = rotation.length_squared();
                if (len2 - 1.0).abs() > 2e-3 {
                    return Err(invalid(format!(
                        "rotation quaternion {rotation} has length {}, not 1: normalise it (a zero quaternion is no rotation)",
                        len2.sqrt()
                    )));
                }
                let rotation = if (len2 - 1.0).abs() > 4.0 * f32::EPSILON {
                    rotation / len2.sqrt()
                } else {
                    rotation
                };
                Ok(Transform::Trs {
                    translation,
                    rotation,
                    scale,
                })
            }
            Transform::Matrix(m) => {
                if !m.is_finite() {
                    return Err(invalid("the matrix has NaN or infinite entries"));
                }
                Ok(self)
            }
        }
    }

    /// `true` when [`Transform::validated`] returns the value unchanged for sure: every
    /// component finite and, for TRS, a rotation of unit length to within 4 ulp (as
    /// `validated` keeps it). `false` says nothing: `validated` decides.
    #[inline]
    pub(crate) fn is_valid_as_is(&self) -> bool {
        match self {
            Transform::Trs {
                translation,
                rotation,
                scale,
            } => {
                translation.is_finite()
                    && scale.is_finite()
                    && (rotation.length_squared() - 1.0).abs() <= 4.0 * f32::EPSILON
            }
            Transform::Matrix(m) => m.is_finite(),
        }
    }

    /// The TRS form of `m` if it has one that reproduces `m` to within `tolerance`
    /// (relative to the size of `m`'s columns); otherwise `m` as a matrix. Used when a
    /// solved local transform should stay TRS where that is exact.
    pub fn fit(m: Affine3A, tolerance: f32) -> Self {
        let (scale, rotation, translation) = m.to_scale_rotation_translation();
        let trs = Affine3A::from_scale_rotation_translation(scale, rotation, translation);
        let size =
            m.matrix3.x_axis.length() + m.matrix3.y_axis.length() + m.matrix3.z_axis.length();
        let tol = tolerance * size.max(1e-30);
        let ok = trs.matrix3.abs_diff_eq(m.matrix3, tol)
            && rotation.is_finite()
            && scale.is_finite()
            && m.translation.is_finite();
        if ok {
            Transform::Trs {
                translation,
                rotation: rotation.normalize(),
                scale,
            }
        } else {
            Transform::Matrix(m)
        }
    }
}

fn invalid(reason: impl Into<String>) -> SceneError {
    SceneError::InvalidTransform {
        node: None,
        reason: reason.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trs_order_is_scale_then_rotate_then_translate() {
        let t = Transform::from_trs(
            Vec3::new(1.0, 2.0, 3.0),
            Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            Vec3::new(2.0, 1.0, 1.0),
        );
        // x=1 → scaled (2,0,0) → rotated (0,2,0) → translated (1,4,3).
        let p = t.to_affine().transform_point3(Vec3::X);
        assert!(p.abs_diff_eq(Vec3::new(1.0, 4.0, 3.0), 1e-6), "{p}");
    }

    #[test]
    fn fit_keeps_shear_as_matrix() {
        let shear = Affine3A::from_cols_array(&[
            1.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
        ]);
        assert!(Transform::fit(shear, 1e-5).is_matrix());
        let trs = Affine3A::from_scale_rotation_translation(
            Vec3::new(1.0, 2.0, 3.0),
            Quat::from_rotation_x(0.3),
            Vec3::splat(4.0),
        );
        let fitted = Transform::fit(trs, 1e-5);
        assert!(!fitted.is_matrix());
        assert!(fitted.to_affine().abs_diff_eq(trs, 1e-5));
    }

    #[test]
    fn validation_rejects_nan_zero_quaternion_and_projective() {
        assert!(Transform::from_translation(Vec3::NAN).validated().is_err());
        assert!(
            Transform::from_rotation(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0))
                .validated()
                .is_err()
        );
        let mut m = Mat4::IDENTITY;
        m.x_axis.w = 0.5;
        assert!(Transform::from_mat4(m).is_err());
        let slightly_off = Transform::from_rotation(Quat::from_xyzw(0.0, 0.0, 0.0, 1.0005));
        match slightly_off.validated().unwrap() {
            Transform::Trs { rotation, .. } => assert!((rotation.length() - 1.0).abs() < 1e-6),
            _ => unreachable!(),
        }
    }
}
