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

use glam::{Mat3A, Vec3A};

/// The normal matrix of a transform, with what is known about how it was obtained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalMatrix {
    /// `(M⁻¹)ᵀ` when `M` is invertible; when it is singular, the cofactor matrix of `M`
    /// (the same up to the factor `det M`), or where that is not representable in `f32`
    /// the cofactor matrix of `M/σ` (`σ` its largest entry magnitude: the same up to a
    /// positive factor). The zero matrix when `M` has a NaN or infinite entry. Always
    /// finite.
    pub matrix: Mat3A,
    /// `det(M)` of the 3×3 part. Negative: the transform mirrors (triangle winding flips).
    /// Saturates at `±f32::MAX` where the true value is beyond `f32`; 0 when `M` is not
    /// finite.
    pub determinant: f32,
    /// `true` when `M` is singular (or too close to it to invert in `f32`: see
    /// [`normal_matrix`]), or not finite; `matrix` is then the unnormalised cofactor matrix,
    /// and renderers should renormalise normals anyway.
    pub singular: bool,
}

/// Relative threshold under which a determinant counts as zero: `|det| <= EPS·|a||b||c|`.
const SINGULAR_EPS: f32 = 1e-7;

/// The normal matrix `(M⁻¹)ᵀ` of the 3×3 matrix `m`, with a defined result when `m` is
/// singular.
///
/// `m` counts as singular when `|det M| <= 1e-7·|a|·|b|·|c|` for its columns `a, b, c`
/// (Hadamard's bound: the ratio is 1 for orthogonal columns and 0 for dependent ones, so
/// the test asks whether the columns are nearly dependent, whatever their lengths), when
/// `(M⁻¹)ᵀ` has an entry near or beyond `f32::MAX`, or when `m` is not finite.
///
/// The test is scale-invariant in `f32`. When `|a|²·|b|²·|c|²` lies in
/// `[1e-23, 1e30]` (uniform scales from about `1.5e-4` to `1e5`: every intermediate is then
/// provably finite and normal) it is evaluated directly, at the cost of the plain
/// cofactor formula plus one range check. Otherwise a cold path evaluates it on
/// `M' = M·D⁻¹`, `D = diag(s_a, s_b, s_c)` the largest entry magnitude of each column
/// (the ratio is the same for `M'` and `M`, and `M'` has columns of length 1 to √3), and
/// assembles `(M⁻¹)ᵀ = (M'⁻¹)ᵀ·D⁻¹`: a uniform scale of `1e20` or `1e-20` is as
/// invertible as the identity.
///
/// ```
/// use armature_math::normal_matrix;
/// use glam::{Mat3A, Vec3, Vec3A};
/// // Non-uniform scale (2, 1, 1): normals scale by (1/2, 1, 1).
/// let n = normal_matrix(Mat3A::from_diagonal(Vec3::new(2.0, 1.0, 1.0)));
/// assert!(!n.singular);
/// assert_eq!(n.matrix * Vec3A::X, Vec3A::new(0.5, 0.0, 0.0));
/// assert_eq!(n.determinant, 2.0);
/// // Scale-invariant: a huge uniform scale is not singular.
/// let n = normal_matrix(Mat3A::from_diagonal(Vec3::splat(1e7)));
/// assert!(!n.singular);
/// assert_eq!(n.matrix.x_axis.x, 1e-7);
/// ```
#[inline]
pub fn normal_matrix(m: Mat3A) -> NormalMatrix {
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    let scale2 = a.length_squared() * b.length_squared() * c.length_squared();
    // Within this range (NaN is outside) every quantity below is finite and normal: det² ≤
    // scale2 (Hadamard), EPS²·scale2 ≥ 1e-37, each cofactor entry ≤ |b||c| ≤
    // √(scale2 / min |a|²) < 1e38, and an accepted (M⁻¹)ᵀ has entries ≤ 1/(EPS·|a|).
    if !(DIRECT_RANGE.0..=DIRECT_RANGE.1).contains(&scale2) {
        return normal_matrix_rescaled(m);
    }
    let bc = b.cross(c);
    let ca = c.cross(a);
    let ab = a.cross(b);
    let det = a.dot(bc);
    // |det| > EPS·|a||b||c|, compared squared (no square roots on the per-node path).
    if det * det > SINGULAR_EPS * SINGULAR_EPS * scale2 {
        let inv = 1.0 / det;
        NormalMatrix {
            matrix: Mat3A::from_cols(bc * inv, ca * inv, ab * inv),
            determinant: det,
            singular: false,
        }
    } else {
        NormalMatrix {
            matrix: Mat3A::from_cols(bc, ca, ab),
            determinant: det,
            singular: true,
        }
    }
}

/// The range of `|a|²·|b|²·|c|²` in which [`normal_matrix`] evaluates directly.
const DIRECT_RANGE: (f32, f32) = (1e-23, 1e30);

/// [`normal_matrix`] for matrices outside [`DIRECT_RANGE`] (huge, tiny or non-finite),
/// evaluated on the column-normalised `M'`.
#[cold]
#[inline(never)]
fn normal_matrix_rescaled(m: Mat3A) -> NormalMatrix {
    // Column scales s = max |entry| of each column, vertically on the transpose, kept ≥ the smallest normal float so that 1/s is finite: a
    // zero column stays zero and makes the determinant 0.
    let t = m.transpose();
    let s = t
        .x_axis
        .abs()
        .max(t.y_axis.abs())
        .max(t.z_axis.abs())
        .max(Vec3A::splat(f32::MIN_POSITIVE));
    let inv_s = s.recip();
    // Columns with largest entry magnitude 1: lengths² in [1, 3], so neither the products
    // below nor their squares overflow or underflow. A non-finite M makes a', b' or c'
    // contain NaN (inf·0) or inf, hence `scale2` infinite or NaN.
    let (a, b, c) = (m.x_axis * inv_s.x, m.y_axis * inv_s.y, m.z_axis * inv_s.z);
    let bc = b.cross(c);
    let ca = c.cross(a);
    let ab = a.cross(b);
    let det = a.dot(bc);
    // (M⁻¹)ᵀ = [b'×c', c'×a', a'×b'] / det' · D⁻¹. Cofactor entries of M' are at most 2 in
    // magnitude, so `k` bounded by f32::MAX/2 keeps the matrix finite.
    let k = inv_s * (1.0 / det);
    // |det'| > EPS·|a'||b'||c'|, squared; both tests written so that NaN compares false
    // and counts as singular.
    let scale2 = a.length_squared() * b.length_squared() * c.length_squared();
    let invertible = det * det > SINGULAR_EPS * SINGULAR_EPS * scale2
        && k.abs().cmplt(Vec3A::splat(f32::MAX / 2.0)).all();
    if invertible {
        NormalMatrix {
            matrix: Mat3A::from_cols(bc * k.x, ca * k.y, ab * k.z),
            determinant: invertible_determinant(det, s),
            singular: false,
        }
    } else {
        singular_normal_matrix(m, det, s)
    }
}

/// `det M = det' · s_a·s_b·s_c` of an invertible `M` in `f32`: saturated at `±f32::MAX`,
/// and never rounded to zero (the smallest positive `f32` with the sign of `det'`), so the
/// sign (mirror or not) always survives.
#[inline(always)]
fn invertible_determinant(det: f32, s: Vec3A) -> f32 {
    // In f64: the product of the scale factors alone can overflow or underflow f32
    // (1e20 · 1e19 · 1e-9) while det M itself is representable.
    let d = (f64::from(det) * f64::from(s.x) * f64::from(s.y) * f64::from(s.z))
        .clamp(-f64::from(f32::MAX), f64::from(f32::MAX)) as f32;
    if d == 0.0 {
        f32::from_bits(1).copysign(det)
    } else {
        d
    }
}

/// The cofactor matrix `[b×c, c×a, a×b]` of the matrix with columns `a, b, c`.
fn cofactor(m: Mat3A) -> Mat3A {
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    Mat3A::from_cols(b.cross(c), c.cross(a), a.cross(b))
}

/// The [`NormalMatrix`] of a singular (or non-finite) `m`, given `det'` and the column
/// scales `s` of [`normal_matrix`]: see [`NormalMatrix::matrix`].
#[cold]
fn singular_normal_matrix(m: Mat3A, det: f32, s: Vec3A) -> NormalMatrix {
    if !m.is_finite() {
        return NormalMatrix {
            matrix: Mat3A::ZERO,
            determinant: 0.0,
            singular: true,
        };
    }
    // In f64 the product of three f32 scales neither overflows nor underflows.
    let d = f64::from(det) * f64::from(s.x) * f64::from(s.y) * f64::from(s.z);
    let determinant = d.clamp(-f64::from(f32::MAX), f64::from(f32::MAX)) as f32;
    let cof = cofactor(m);
    let matrix = if cof.is_finite() && cof != Mat3A::ZERO {
        cof
    } else {
        // Overflowed (huge entries) or underflowed (tiny entries): scale M uniformly to a
        // largest entry of 1, which keeps the cofactors' directions. Entries ≤ 2: finite.
        cofactor(m * s.max_element().recip())
    };
    NormalMatrix {
        matrix,
        determinant,
        singular: true,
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
    use glam::{Mat3, Quat, Vec3, Vec3A};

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

            /// Rotation · per-axis scales spanning 1e-20..1e20 (either sign) · a shear: never
            /// singular, and (M⁻¹)ᵀ and det M match the f64 reference column by column.
            #[test]
            fn scale_invariant_over_forty_decades(
                axis in arb_vec(),
                angle in -3.0f32..3.0,
                exps in proptest::array::uniform3(-20.0f32..20.0),
                signs in proptest::array::uniform3(proptest::bool::ANY),
                shear in -1.0f32..1.0,
            ) {
                prop_assume!(axis.length() > 0.1);
                let r = Mat3A::from_quat(Quat::from_axis_angle(Vec3::from(axis.normalize()), angle));
                let sign = |b: bool| if b { -1.0 } else { 1.0 };
                let s = Vec3::new(
                    sign(signs[0]) * 10f32.powf(exps[0]),
                    sign(signs[1]) * 10f32.powf(exps[1]),
                    sign(signs[2]) * 10f32.powf(exps[2]),
                );
                let sh = Mat3A::from_cols(Vec3A::X, Vec3A::new(shear, 1.0, 0.0), Vec3A::Z);
                let m = r * sh * Mat3A::from_diagonal(s);
                let n = normal_matrix(m);
                prop_assert!(!n.singular, "{m:?}");
                let (want, det) = reference(m);
                let got = Mat3::from(n.matrix).as_dmat3();
                for j in 0..3 {
                    let (g, w) = (got.col(j), want.col(j));
                    prop_assert!((g - w).length() <= 1e-5 * w.length(), "column {j}: {g:?} vs {w:?}");
                }
                prop_assert_eq!(n.determinant < 0.0, det < 0.0);
                if det.abs() < f64::from(f32::MAX) && det.abs() > 1e-30 {
                    prop_assert!((f64::from(n.determinant) / det - 1.0).abs() < 1e-4);
                }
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

    /// `(M⁻¹)ᵀ` and `det M` in f64, the independent second path.
    fn reference(m: Mat3A) -> (glam::DMat3, f64) {
        let d = Mat3::from(m).as_dmat3();
        (d.inverse().transpose(), d.determinant())
    }

    #[test]
    fn huge_uniform_scale_is_invertible() {
        // The issue's case: |a|²|b|²|c|² = 1e84 overflowed f32 and made this "singular".
        let n = normal_matrix(Mat3A::from_diagonal(Vec3::splat(1e7)));
        assert!(!n.singular);
        assert_eq!(n.matrix, Mat3A::from_diagonal(Vec3::splat(1e-7)));
        assert_eq!(n.determinant, 1e21);
        // 1e20: det 1e60 is beyond f32 and saturates, the inverse is exact.
        let n = normal_matrix(Mat3A::from_diagonal(Vec3::splat(1e20)));
        assert!(!n.singular);
        assert_eq!(n.matrix, Mat3A::from_diagonal(Vec3::splat(1e-20)));
        assert_eq!(n.determinant, f32::MAX);
    }

    /// The scale factors' product overflows f32 (8e19 · 5e18) while det M (1.3e29) does
    /// not: the determinant must still be det M (found by the forty-decades proptest).
    #[test]
    fn determinant_survives_an_overflowing_scale_product() {
        let m = Mat3A::from_diagonal(Vec3::new(8.13e19, 5.28e18, 2.9e-10));
        let n = normal_matrix(m);
        assert!(!n.singular);
        let want = 8.13e19f64 * 5.28e18 * 2.9e-10;
        assert!(
            (f64::from(n.determinant) / want - 1.0).abs() < 1e-6,
            "{}",
            n.determinant
        );
    }

    #[test]
    fn huge_mirror_is_a_mirror() {
        // Scale (−3e6, 3e6, 3e6): det = −2.7e19, N = diag(−1, 1, 1)/3e6.
        let n = normal_matrix(Mat3A::from_diagonal(Vec3::new(-3e6, 3e6, 3e6)));
        assert!(!n.singular);
        assert!(n.determinant < 0.0);
        assert!(
            (n.determinant / -2.7e19 - 1.0).abs() < 1e-6,
            "{}",
            n.determinant
        );
        let want = Mat3A::from_diagonal(Vec3::new(-1.0, 1.0, 1.0) / 3e6);
        assert!(n.matrix.abs_diff_eq(want, 1e-13), "{:?}", n.matrix);
        assert_eq!(n.matrix * Vec3A::X, Vec3A::new(-1.0 / 3e6, 0.0, 0.0));
    }

    #[test]
    fn tiny_scales_are_invertible() {
        // 1e-8: |a|²|b|²|c|² = 1e-96 underflowed to 0.
        let n = normal_matrix(Mat3A::from_diagonal(Vec3::splat(1e-8)));
        assert!(!n.singular);
        assert_eq!(n.matrix, Mat3A::from_diagonal(Vec3::splat(1e8)));
        assert!((n.determinant / 1e-24 - 1.0).abs() < 1e-6);
        // 1e-20 mirrored: det = −1e-60 is below f32; it keeps its sign (smallest subnormal).
        let n = normal_matrix(Mat3A::from_diagonal(Vec3::new(1e-20, -1e-20, 1e-20)));
        assert!(!n.singular);
        assert_eq!(n.matrix, Mat3A::from_diagonal(Vec3::new(1e20, -1e20, 1e20)));
        assert_eq!(n.determinant, -f32::from_bits(1));
        // Wildly different column scales: diag(1e20, 1e-20, 1) is invertible in f32.
        let n = normal_matrix(Mat3A::from_diagonal(Vec3::new(1e20, 1e-20, 1.0)));
        assert!(!n.singular);
        assert_eq!(n.matrix, Mat3A::from_diagonal(Vec3::new(1e-20, 1e20, 1.0)));
        assert!((n.determinant - 1.0).abs() < 1e-6);
    }

    #[test]
    fn direct_and_rescaled_paths_agree_at_the_boundary() {
        // |a|²|b|²|c|² = s⁶ crosses 1e30 between these uniform scales of a rotation.
        let r = Mat3A::from_quat(Quat::from_axis_angle(Vec3::new(1.0, 2.0, 2.0) / 3.0, 0.9));
        for s in [9.9e4f32, 1.01e5, 1.5e-4, 1.4e-4] {
            let n = normal_matrix(r * s);
            assert!(!n.singular);
            assert!(
                n.matrix.abs_diff_eq(r * (1.0 / s), 1e-6 / s),
                "s {s}: {:?}",
                n.matrix
            );
            assert!((n.determinant / (s * s * s) - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn non_finite_is_singular_with_a_zero_matrix() {
        // A world matrix that overflowed: 1e30 · 1e30 = inf.
        let overflowed =
            Mat3A::from_diagonal(Vec3::splat(1e30)) * Mat3A::from_diagonal(Vec3::splat(1e30));
        assert!(!overflowed.is_finite());
        let nan = Mat3A::from_cols(Vec3A::new(f32::NAN, 0.0, 0.0), Vec3A::Y, Vec3A::Z);
        let inf = Mat3A::from_cols(Vec3A::X, Vec3A::new(0.0, f32::NEG_INFINITY, 0.0), Vec3A::Z);
        for m in [overflowed, nan, inf] {
            let n = normal_matrix(m);
            assert!(n.singular, "{m:?}");
            assert_eq!(n.matrix, Mat3A::ZERO);
            assert_eq!(n.determinant, 0.0);
        }
    }

    #[test]
    fn huge_and_tiny_singular_matrices_keep_a_finite_cofactor_direction() {
        // diag(1e20, 1e20, 0): the cofactor diag(0, 0, 1e40) overflows; the rescaled one is
        // diag(0, 0, 1), the normal of the plane z = 0 that space collapses into.
        let n = normal_matrix(Mat3A::from_diagonal(Vec3::new(1e20, 1e20, 0.0)));
        assert!(n.singular);
        assert_eq!(n.determinant, 0.0);
        assert_eq!(n.matrix, Mat3A::from_diagonal(Vec3::new(0.0, 0.0, 1.0)));
        // diag(1e-30, 2e-30, 0): the cofactor 2e-60 underflows to 0; rescaled by 1/2e-30 it is
        // diag(0, 0, 0.5).
        let n = normal_matrix(Mat3A::from_diagonal(Vec3::new(1e-30, 2e-30, 0.0)));
        assert!(n.singular);
        assert_eq!(n.matrix * Vec3A::Z, Vec3A::new(0.0, 0.0, 0.5));
        // A column below f32's normal range: N_zz = 1e40 has no f32, so it counts as singular.
        let n = normal_matrix(Mat3A::from_diagonal(Vec3::new(1.0, 1.0, 1e-40)));
        assert!(n.singular && n.matrix.is_finite());
        assert!(n.determinant > 0.0);
    }

    #[test]
    fn mirror_has_negative_determinant() {
        let n = normal_matrix(Mat3A::from_diagonal(Vec3::new(-1.0, 1.0, 1.0)));
        assert!(!n.singular);
        assert_eq!(n.determinant, -1.0);
    }
}
