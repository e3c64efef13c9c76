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
//!
//! Two fast paths skip the division when the caller knows more about `M`
//! ([`normal_matrix_for`] with a [`LinearKind`], or [`detect_linear_kind`] to find out):
//! for a rigid 3×3 part (`MᵀM = I`: rotations and reflections) `N = M`; for a uniform
//! scale times such a matrix (`M = s·Q`) `N = M / s²`.
//!
//! ```
//! use armature_math::normal::{LinearKind, normal_matrix_for};
//! use glam::{Mat3A, Quat, Vec3, Vec3A};
//! let m = Mat3A::from_quat(Quat::from_rotation_z(0.5)) * 3.0;
//! let n = normal_matrix_for(m, LinearKind::UniformScale { scale: 3.0 });
//! // Same as the general inverse-transpose.
//! assert!(n.matrix.abs_diff_eq(m.inverse().transpose(), 1e-6));
//! ```

use glam::Mat3A;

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
/// use armature_math::normal_matrix;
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
    // |det| <= EPS·|a||b||c|, compared squared to avoid three square roots (this runs for
    // every node in propagation).
    let scale2 = a.length_squared() * b.length_squared() * c.length_squared();
    let singular = !det.is_finite()
        || !scale2.is_finite()
        || det * det <= SINGULAR_EPS * SINGULAR_EPS * scale2;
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

/// What is known about the 3×3 part of a transform, to pick a normal-matrix fast path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LinearKind {
    /// `MᵀM = I` (a rotation, possibly composed with a reflection): `N = M`.
    Rigid,
    /// `M = s·Q` with `Q` rigid and `s > 0`: `N = M / s²`.
    UniformScale {
        /// The scale factor `s`.
        scale: f32,
    },
    /// Anything else: `N = (M⁻¹)ᵀ` by cofactors.
    General,
}

/// Finds the cheapest valid [`LinearKind`] for `m`: [`LinearKind::Rigid`] when
/// `|MᵀM − I|` is within `tolerance` (entry-wise), [`LinearKind::UniformScale`] when
/// `MᵀM = s²·I` within `tolerance·s²`, else [`LinearKind::General`].
#[must_use]
pub fn detect_linear_kind(m: Mat3A, tolerance: f32) -> LinearKind {
    let g = m.transpose() * m;
    let s2 = (g.x_axis.x + g.y_axis.y + g.z_axis.z) / 3.0;
    if !s2.is_finite() || s2 <= 0.0 {
        return LinearKind::General;
    }
    let close = |s2: f32| {
        (g - Mat3A::from_diagonal(glam::Vec3::splat(s2))).abs_diff_eq(Mat3A::ZERO, tolerance * s2)
    };
    if (s2 - 1.0).abs() <= tolerance && close(1.0) {
        LinearKind::Rigid
    } else if close(s2) {
        LinearKind::UniformScale { scale: s2.sqrt() }
    } else {
        LinearKind::General
    }
}

/// The normal matrix of `m`, taking the fast path that `kind` allows:
///
/// * [`LinearKind::Rigid`]: `N = M` (no inverse at all);
/// * [`LinearKind::UniformScale`]: `N = M / s²`; a zero or non-finite `s` falls back to
///   the general path;
/// * [`LinearKind::General`]: the general [`normal_matrix`].
///
/// The caller vouches for `kind` (see [`detect_linear_kind`]); a wrong claim gives a wrong
/// matrix, never a panic. `determinant` is always computed from `m`.
#[must_use]
pub fn normal_matrix_for(m: Mat3A, kind: LinearKind) -> NormalMatrix {
    let det = || m.x_axis.dot(m.y_axis.cross(m.z_axis));
    match kind {
        LinearKind::Rigid => NormalMatrix {
            matrix: m,
            determinant: det(),
            singular: false,
        },
        LinearKind::UniformScale { scale } if scale.is_finite() && scale != 0.0 => NormalMatrix {
            matrix: m * (1.0 / (scale * scale)),
            determinant: det(),
            singular: false,
        },
        _ => normal_matrix(m),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3, Vec3A};

    #[test]
    fn rotation_normal_matrix_is_the_rotation() {
        let r = Mat3A::from_quat(Quat::from_axis_angle(
            Vec3::new(1.0, 2.0, 3.0).normalize(),
            0.7,
        ));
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
        // The cofactor matrix [b×c, c×a, a×b] divided by det, written out by hand.
        let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
        let cof = Mat3A::from_cols(b.cross(c), c.cross(a), a.cross(b));
        assert!((cof * (1.0 / a.dot(b.cross(c)))).abs_diff_eq(n.matrix, 1e-6));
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
    fn using_m_itself_breaks_perpendicularity() {
        // The plane x + y = 0 has normal (1,1,0) and tangent (1,−1,0). Scale x by 2.
        let m = Mat3A::from_diagonal(Vec3::new(2.0, 1.0, 1.0));
        let (n, t) = (Vec3A::new(1.0, 1.0, 0.0), Vec3A::new(1.0, -1.0, 0.0));
        let mt = m * t; // (2, −1, 0)
        assert_eq!(mt.dot(m * n), 3.0); // M·n = (2, 1, 0) is not perpendicular.
        assert_eq!(mt.dot(normal_matrix(m).matrix * n), 0.0); // N·n = (1/2, 1, 0) is.
        // Shear x += y maps the plane x = 0 (normal x, tangent y) to the plane x = y,
        // whose normal is (1, −1, 0).
        let shear = Mat3A::from_cols(Vec3A::X, Vec3A::new(1.0, 1.0, 0.0), Vec3A::Z);
        assert_eq!(
            normal_matrix(shear).matrix * Vec3A::X,
            Vec3A::new(1.0, -1.0, 0.0)
        );
        assert_eq!((shear * Vec3A::Y).dot(shear * Vec3A::X), 1.0);
        assert_eq!(
            (shear * Vec3A::Y).dot(normal_matrix(shear).matrix * Vec3A::X),
            0.0
        );
    }

    #[test]
    fn fast_paths() {
        let r = Mat3A::from_quat(Quat::from_axis_angle(
            Vec3::new(1.0, -1.0, 2.0).normalize(),
            1.3,
        ));
        assert_eq!(detect_linear_kind(r, 1e-5), LinearKind::Rigid);
        let fast = normal_matrix_for(r, LinearKind::Rigid);
        assert_eq!(fast.matrix, r);
        assert!((fast.determinant - 1.0).abs() < 1e-6);
        let mirror = Mat3A::from_diagonal(Vec3::new(1.0, -1.0, 1.0)) * r;
        assert_eq!(detect_linear_kind(mirror, 1e-5), LinearKind::Rigid);
        assert!(normal_matrix_for(mirror, LinearKind::Rigid).determinant < 0.0);
        let scaled = r * 2.5;
        let LinearKind::UniformScale { scale } = detect_linear_kind(scaled, 1e-5) else {
            panic!("not detected as uniform scale");
        };
        assert!((scale - 2.5).abs() < 1e-5);
        let n = normal_matrix_for(scaled, LinearKind::UniformScale { scale });
        assert!(n.matrix.abs_diff_eq(normal_matrix(scaled).matrix, 1e-6));
        assert!(n.matrix.abs_diff_eq(r * 0.4, 1e-6));
        let nonuni = Mat3A::from_diagonal(Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(detect_linear_kind(nonuni, 1e-5), LinearKind::General);
        assert_eq!(detect_linear_kind(Mat3A::ZERO, 1e-5), LinearKind::General);
        // Zero scale falls back to the general (singular) path.
        let z = normal_matrix_for(Mat3A::ZERO, LinearKind::UniformScale { scale: 0.0 });
        assert!(z.singular);
        assert_eq!(
            normal_matrix_for(nonuni, LinearKind::General),
            normal_matrix(nonuni)
        );
    }

    mod props {
        use super::*;
        use proptest::prelude::*;

        fn arb_mat() -> impl Strategy<Value = Mat3A> {
            proptest::array::uniform9(-3.0f32..3.0).prop_map(|a| Mat3A::from_cols_array(&a))
        }

        fn arb_vec() -> impl Strategy<Value = Vec3A> {
            proptest::array::uniform3(-1.0f32..1.0).prop_map(Vec3A::from_array)
        }

        proptest! {
            #![proptest_config(ProptestConfig::with_cases(2000))]

            /// N·n ⟂ M·t whenever n ⟂ t, for any well-conditioned M (scale, shear, ...).
            #[test]
            fn normals_stay_perpendicular(m in arb_mat(), n in arb_vec(), u in arb_vec()) {
                let det = m.determinant();
                prop_assume!(det.abs() > 0.5);
                prop_assume!(n.length() > 0.1);
                let t = n.cross(u); // a tangent ⟂ n
                prop_assume!(t.length() > 0.1);
                let nm = normal_matrix(m);
                prop_assert!(!nm.singular);
                let (tn, nn) = ((m * t).normalize(), (nm.matrix * n).normalize());
                prop_assert!(tn.dot(nn).abs() < 1e-3, "dot = {}", tn.dot(nn));
                prop_assert!((nm.determinant - det).abs() < 1e-3 * det.abs().max(1.0));
            }

            /// Non-uniform scales and shears: M itself fails, N works.
            #[test]
            fn m_itself_fails_under_nonuniform_scale_and_shear(sx in 1.5f32..4.0, sh in 0.5f32..2.0) {
                // Scale: plane x + y = 0, normal (1,1,0), tangent (1,−1,0).
                let m = Mat3A::from_diagonal(Vec3::new(sx, 1.0, 1.0));
                let (n, t) = (Vec3A::new(1.0, 1.0, 0.0), Vec3A::new(1.0, -1.0, 0.0));
                let tn = (m * t).normalize();
                // cos = (sx² − 1)/(sx² + 1) ≥ 0.38 with M itself.
                prop_assert!(tn.dot((m * n).normalize()).abs() > 0.3);
                prop_assert!(tn.dot((normal_matrix(m).matrix * n).normalize()).abs() < 1e-6);
                // Shear x += sh·y: plane x = 0, normal x, tangent y; cos = sh/√(sh²+1) ≥ 0.44.
                let m = Mat3A::from_cols(Vec3A::X, Vec3A::new(sh, 1.0, 0.0), Vec3A::Z);
                let tn = (m * Vec3A::Y).normalize();
                prop_assert!(tn.dot((m * Vec3A::X).normalize()).abs() > 0.4);
                prop_assert!(tn.dot((normal_matrix(m).matrix * Vec3A::X).normalize()).abs() < 1e-6);
            }

            #[test]
            fn fast_paths_match_general(x in -1.0f32..1.0, y in -1.0f32..1.0, z in -1.0f32..1.0, a in -3.0f32..3.0, s in 0.1f32..10.0) {
                let axis = Vec3::new(x, y, z);
                prop_assume!(axis.length() > 0.1);
                let r = Mat3A::from_quat(Quat::from_axis_angle(axis.normalize(), a));
                let rigid = normal_matrix_for(r, detect_linear_kind(r, 1e-4));
                prop_assert!(rigid.matrix.abs_diff_eq(normal_matrix(r).matrix, 1e-5));
                let m = r * s;
                let kind = detect_linear_kind(m, 1e-4);
                let fast_kind = matches!(kind, LinearKind::UniformScale { .. } | LinearKind::Rigid);
                prop_assert!(fast_kind, "{:?}", kind);
                let fast = normal_matrix_for(m, kind);
                prop_assert!(fast.matrix.abs_diff_eq(normal_matrix(m).matrix, 1e-4 / s.min(1.0)));
            }
        }
    }

    #[test]
    fn mirror_has_negative_determinant() {
        let n = normal_matrix(Mat3A::from_diagonal(Vec3::new(-1.0, 1.0, 1.0)));
        assert!(!n.singular);
        assert_eq!(n.determinant, -1.0);
    }
}
