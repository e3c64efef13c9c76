//! Normal matrices: N = (M⁻¹)ᵀ of the 3×3 part of a transform.
//!
//! A surface normal `n` is perpendicular to every tangent `t` of the surface. After a
//! transform `M`, tangents become `M·t`; normals must become `N·n` with
//! `N = (M⁻¹)ᵀ`, because `(M·t)ᵀ(N·n) = tᵀ·Mᵀ·(Mᵀ)⁻¹·n = tᵀn = 0`. For rotations
//! `N = M`; under non-uniform scale or shear they differ.
//!
//! The inverse-transpose is computed from cofactors: if `M` has columns `a, b, c`, then
//! `(M⁻¹)ᵀ = [b×c, c×a, a×b] / det(M)` with `det(M) = a·(b×c)`. That needs three cross
//! products and one division, and it degrades gracefully: for a singular `M` the cofactor
//! matrix itself is still defined (it maps normals of a flattened surface to the normal
//! of the plane it collapsed into), so that is what is returned, with
//! [`NormalMatrix::singular`] set. The result never contains NaN for finite input.

use glam::{Mat3A, Vec3A};

/// The normal matrix of a transform, with what is known about how it was obtained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalMatrix {
    /// `(M⁻¹)ᵀ` when `M` is invertible; the cofactor matrix of `M` (the same up to the
    /// factor `det M`) when it is singular.
    pub matrix: Mat3A,
    /// `det(M)` of the 3×3 part. Negative: the transform mirrors (triangle winding flips).
    pub determinant: f32,
    /// `true` when `M` is singular (or too close to it to invert in `f32`); `matrix` is then
    /// the unnormalised cofactor matrix, and renderers should renormalise normals anyway.
    pub singular: bool,
}

/// Relative threshold under which a determinant counts as zero: `|det| <= EPS·|a||b||c|`.
const SINGULAR_EPS: f32 = 1e-7;

/// The normal matrix `(M⁻¹)ᵀ` of the 3×3 matrix `m`, with a defined result when `m` is
/// singular.
///
/// ```
/// use armature_scenegraph::math::normal_matrix;
/// use glam::{Mat3A, Vec3A};
/// // Non-uniform scale (2, 1, 1): normals scale by (1/2, 1, 1).
/// let n = normal_matrix(Mat3A::from_diagonal(glam::Vec3::new(2.0, 1.0, 1.0)));
/// assert!(!n.singular);
/// assert_eq!(n.matrix * Vec3A::X, Vec3A::new(0.5, 0.0, 0.0));
/// assert_eq!(n.determinant, 2.0);
/// ```
#[inline]
pub fn normal_matrix(m: Mat3A) -> NormalMatrix {
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    let bc = b.cross(c);
    let ca = c.cross(a);
    let ab = a.cross(b);
    let det = a.dot(bc);
    let scale = a.length() * b.length() * c.length();
    let singular = !(det.abs() > SINGULAR_EPS * scale) || !det.is_finite();
    let matrix = if singular {
        Mat3A::from_cols(bc, ca, ab)
    } else {
        let inv = 1.0 / det;
        Mat3A::from_cols(bc * inv, ca * inv, ab * inv)
    };
    NormalMatrix {
        matrix,
        determinant: if det.is_finite() { det } else { 0.0 },
        singular,
    }
}

/// The cofactor columns without the division, for callers that renormalise anyway.
#[inline]
pub(crate) fn cofactor(m: Mat3A) -> (Mat3A, f32) {
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    let bc: Vec3A = b.cross(c);
    (Mat3A::from_cols(bc, c.cross(a), a.cross(b)), a.dot(bc))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};

    #[test]
    fn rotation_normal_matrix_is_the_rotation() {
        let r = Mat3A::from_quat(Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7));
        let n = normal_matrix(r);
        assert!(!n.singular);
        assert!(n.matrix.abs_diff_eq(r, 1e-6));
        assert!((n.determinant - 1.0).abs() < 1e-6);
    }

    #[test]
    fn matches_inverse_transpose() {
        let m = Mat3A::from_cols_array(&[2.0, 0.3, 0.0, -0.5, 1.0, 0.2, 0.1, 0.0, 3.0]);
        let n = normal_matrix(m);
        assert!(n.matrix.abs_diff_eq(m.inverse().transpose(), 1e-6));
        assert!((n.determinant - m.determinant()).abs() < 1e-6);
        let (cof, det) = cofactor(m);
        assert!((cof * (1.0 / det)).abs_diff_eq(n.matrix, 1e-6));
    }

    #[test]
    fn singular_is_flagged_and_finite() {
        // Flatten z: a rank-2 matrix. Cofactor keeps the z normal direction.
        let m = Mat3A::from_diagonal(Vec3::new(2.0, 3.0, 0.0));
        let n = normal_matrix(m);
        assert!(n.singular);
        assert_eq!(n.determinant, 0.0);
        assert_eq!(n.matrix * Vec3A::Z, Vec3A::new(0.0, 0.0, 6.0));
        assert!(n.matrix.is_finite());
        let z = normal_matrix(Mat3A::ZERO);
        assert!(z.singular && z.matrix == Mat3A::ZERO);
    }

    #[test]
    fn mirror_has_negative_determinant() {
        let n = normal_matrix(Mat3A::from_diagonal(Vec3::new(-1.0, 1.0, 1.0)));
        assert!(!n.singular);
        assert_eq!(n.determinant, -1.0);
    }
}
