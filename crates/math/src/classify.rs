//! Classifying transformations: which class of the hierarchy (rigid, similarity, affine,
//! projective …) a matrix is in, and
//! what it preserves.
//!
//! The hierarchy (each class contains the ones listed under it):
//!
//! ```text
//! Projective            keeps collinearity and the cross ratio
//! └ Affine              + parallelism, ratios along a line
//!   ├ Linear            (origin fixed)
//!   │ ├ Scaling (axis-aligned, non-uniform)  ⊃ UniformScaling
//!   │ ├ Shear    (I + u·vᵀ, u ⟂ v)
//!   │ ├ Reflection (orthogonal, det −1)
//!   │ └ Rotation
//!   └ Similarity        + angles, ratios of lengths
//!     ├ UniformScaling  (s·I, s > 0, s ≠ 1)
//!     ├ Reflection
//!     └ Rigid (Euclidean: rotation + translation)  + lengths
//!       ├ Rotation
//!       └ Translation
//!                Identity (in all of them)
//! ```
//!
//! [`classify_3d`] (4×4, 3-D homogeneous) and [`classify_2d`] (3×3, 2-D homogeneous)
//! return the **most specific** class. Where a matrix is in two classes that do not
//! contain each other (a rotation combined with a uniform scale is linear *and* a
//! similarity) the more informative one is reported (similarity, which preserves angles).
//! A mirroring isometry with a translation (a glide reflection) is reported as
//! [`TransformClass::Similarity`]: [`TransformClass::Rigid`] means proper (det +1) motions,
//! and [`TransformClass::Reflection`] fixes the origin. [`Classification::preserves`] is
//! computed from the matrix itself, so it is exact for every input (a glide reflection
//! does preserve lengths).
//!
//! Matrices act on column vectors (glam's convention); the translation is the last column
//! and the projective part the last row. Homogeneous matrices are defined up to a factor,
//! so the matrix is divided by its bottom-right entry first when it is affine. `tolerance`
//! is absolute on the normalised entries of the linear part (relative to its scale where
//! a scale is compared) and on the translation.
//!
//! ```
//! use armature_math::classify::{TransformClass, classify_3d};
//! use glam::{Mat4, Quat, Vec3};
//! let m = Mat4::from_scale_rotation_translation(Vec3::splat(2.0), Quat::from_rotation_y(1.0), Vec3::X);
//! let c = classify_3d(m, 1e-5).unwrap();
//! assert_eq!(c.class, TransformClass::Similarity);
//! assert!(c.preserves.angles && !c.preserves.lengths && c.preserves.parallelism);
//! let shear = Mat4::from_cols_array(&[1.0, 0.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
//! assert_eq!(classify_3d(shear, 1e-5).unwrap().class, TransformClass::Shear);
//! ```

use core::fmt;

use glam::{Mat3, Mat4};

use super::error::MathError;

/// A class of the transformation hierarchy (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TransformClass {
    /// The identity.
    Identity,
    /// A pure translation.
    Translation,
    /// A rotation about the origin (det +1).
    Rotation,
    /// Rotation + translation (proper Euclidean motion).
    Rigid,
    /// `s·I` with `s > 0`, `s ≠ 1`.
    UniformScaling,
    /// Uniform scale ∘ isometry (proper or mirroring) ∘ translation, not in a smaller class.
    Similarity,
    /// Axis-aligned scaling with different factors (negative factors allowed).
    Scaling,
    /// `I + u·vᵀ` with `u ⟂ v` (a shear along `u` proportional to the `v` coordinate).
    Shear,
    /// An orthogonal map with det −1 fixing the origin (mirror, or in 3-D a rotoreflection).
    Reflection,
    /// Any other invertible linear map.
    Linear,
    /// Any other invertible affine map (last row `0 … 0 1`).
    Affine,
    /// An invertible map with a non-trivial projective row.
    Projective,
}

impl TransformClass {
    /// All twelve classes.
    pub const ALL: [TransformClass; 12] = [
        TransformClass::Identity,
        TransformClass::Translation,
        TransformClass::Rotation,
        TransformClass::Rigid,
        TransformClass::UniformScaling,
        TransformClass::Similarity,
        TransformClass::Scaling,
        TransformClass::Shear,
        TransformClass::Reflection,
        TransformClass::Linear,
        TransformClass::Affine,
        TransformClass::Projective,
    ];

    /// Whether every transformation of `self` also belongs to `other` (reflexive).
    #[must_use]
    pub fn is_within(self, other: TransformClass) -> bool {
        use TransformClass as C;
        if self == other || self == C::Identity || other == C::Projective {
            return true;
        }
        match other {
            C::Affine => self != C::Projective,
            C::Linear => matches!(
                self,
                C::Rotation | C::UniformScaling | C::Scaling | C::Shear | C::Reflection
            ),
            C::Similarity => matches!(
                self,
                C::Translation | C::Rotation | C::Rigid | C::UniformScaling | C::Reflection
            ),
            C::Rigid => matches!(self, C::Translation | C::Rotation),
            C::Scaling => self == C::UniformScaling,
            _ => false,
        }
    }

    /// What *every* transformation of the class preserves.
    #[must_use]
    pub fn preserves(self) -> Preserved {
        use TransformClass as C;
        let isometry = matches!(
            self,
            C::Identity | C::Translation | C::Rotation | C::Rigid | C::Reflection
        );
        let similarity = isometry || matches!(self, C::UniformScaling | C::Similarity);
        let affine = self != C::Projective;
        Preserved {
            lengths: isometry,
            angles: similarity,
            length_ratios: similarity,
            parallelism: affine,
            ratios_along_lines: affine,
            collinearity: true,
            cross_ratio: true,
            orientation: matches!(
                self,
                C::Identity
                    | C::Translation
                    | C::Rotation
                    | C::Rigid
                    | C::UniformScaling
                    | C::Shear
            ),
        }
    }
}

impl fmt::Display for TransformClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            TransformClass::Identity => "identity",
            TransformClass::Translation => "translation",
            TransformClass::Rotation => "rotation",
            TransformClass::Rigid => "rigid (Euclidean)",
            TransformClass::UniformScaling => "uniform scaling",
            TransformClass::Similarity => "similarity",
            TransformClass::Scaling => "non-uniform scaling",
            TransformClass::Shear => "shear",
            TransformClass::Reflection => "reflection",
            TransformClass::Linear => "linear",
            TransformClass::Affine => "affine",
            TransformClass::Projective => "projective",
        };
        f.write_str(s)
    }
}

/// Geometric properties a transformation keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Preserved {
    /// Distances between points (isometries).
    pub lengths: bool,
    /// Angles between lines (similarities).
    pub angles: bool,
    /// The ratio of any two lengths (similarities: "Verhältnisse von Strecken").
    pub length_ratios: bool,
    /// Parallel lines stay parallel (affine maps).
    pub parallelism: bool,
    /// Ratios of lengths on one line, e.g. midpoints (affine maps).
    pub ratios_along_lines: bool,
    /// Lines map to lines (all projective maps).
    pub collinearity: bool,
    /// The cross ratio of four collinear points (all projective maps).
    pub cross_ratio: bool,
    /// Handedness (triangle winding): positive determinant of the linear part. `false`
    /// for projective maps, whose orientation behaviour depends on the region.
    pub orientation: bool,
}

/// The result of [`classify_3d`] / [`classify_2d`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Classification {
    /// The most specific class of the whole transformation.
    pub class: TransformClass,
    /// The class of the linear part alone (the translation removed); equals `class` for
    /// maps that fix the origin, [`TransformClass::Projective`] for projective maps.
    pub linear_class: TransformClass,
    /// What this transformation preserves (computed from the matrix, not just the class).
    pub preserves: Preserved,
    /// `s` when the linear part is `s·Q` with `Q` orthogonal (a similarity's scale).
    pub uniform_scale: Option<f32>,
    /// Determinant of the (normalised) linear part; of the whole matrix when projective.
    pub determinant: f32,
}

/// Classifies a 3-D homogeneous transform (4×4, column vectors).
///
/// # Errors
/// [`MathError::NonFinite`] for NaN/infinite entries; [`MathError::SingularMatrix`] for
/// a non-invertible matrix (the hierarchy consists of invertible maps);
/// [`MathError::InvalidParameter`] for a negative or non-finite tolerance.
pub fn classify_3d(m: Mat4, tolerance: f32) -> Result<Classification, MathError> {
    let c = m.to_cols_array_2d();
    let mut rows = [[0.0f64; 4]; 4];
    for (col, column) in c.iter().enumerate() {
        for (row, v) in column.iter().enumerate() {
            rows[row][col] = f64::from(*v);
        }
    }
    classify::<3, 4>(rows, tolerance)
}

/// Classifies a 2-D homogeneous transform (3×3, column vectors; translation in the last
/// column).
///
/// # Errors
/// As [`classify_3d`].
pub fn classify_2d(m: Mat3, tolerance: f32) -> Result<Classification, MathError> {
    let c = m.to_cols_array_2d();
    let mut rows = [[0.0f64; 3]; 3];
    for (col, column) in c.iter().enumerate() {
        for (row, v) in column.iter().enumerate() {
            rows[row][col] = f64::from(*v);
        }
    }
    classify::<2, 3>(rows, tolerance)
}

/// Determinant by Gaussian elimination with partial pivoting (any small `N`, `f64`).
pub(crate) fn det<const N: usize>(mut a: [[f64; N]; N]) -> f64 {
    let mut d = 1.0;
    for col in 0..N {
        let pivot = (col..N)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap_or(col);
        if a[pivot][col] == 0.0 {
            return 0.0;
        }
        if pivot != col {
            a.swap(pivot, col);
            d = -d;
        }
        let p = a[col];
        d *= p[col];
        for row in a.iter_mut().skip(col + 1) {
            let f = row[col] / p[col];
            for (x, y) in row.iter_mut().zip(p.iter()).skip(col) {
                *x -= f * y;
            }
        }
    }
    d
}

fn max_abs<const D: usize>(a: &[[f64; D]; D]) -> f64 {
    a.iter().flatten().fold(0.0, |m, v| m.max(v.abs()))
}

fn mul<const D: usize>(a: &[[f64; D]; D], b: &[[f64; D]; D]) -> [[f64; D]; D] {
    let mut out = [[0.0; D]; D];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..D).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

fn transpose<const D: usize>(a: &[[f64; D]; D]) -> [[f64; D]; D] {
    let mut out = [[0.0; D]; D];
    for (i, row) in a.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            out[j][i] = *v;
        }
    }
    out
}

/// Classifies the homogeneous matrix `h` (rows) of dimension `D`, `N = D + 1`.
fn classify<const D: usize, const N: usize>(
    h: [[f64; N]; N],
    tolerance: f32,
) -> Result<Classification, MathError> {
    let (norm, full_det) = checked::<N>(&h, tolerance)?;
    let tol = f64::from(tolerance);
    let w = h[D][D];
    let projective_row = (0..D).map(|c| h[D][c].abs()).fold(0.0, f64::max);
    if w.abs() <= f64::EPSILON * norm || projective_row > tol * w.abs() {
        return Ok(projective(full_det / norm.powi(N as i32)));
    }
    // Affine: normalise to w = 1 and split into linear part L and translation t.
    let mut l = [[0.0f64; D]; D];
    let mut t_max = 0.0f64;
    for r in 0..D {
        for c in 0..D {
            l[r][c] = h[r][c] / w;
        }
        t_max = t_max.max((h[r][D] / w).abs());
    }
    let tests = LinearTests::of(&l, tol);
    let linear_class = tests.class();
    use TransformClass as C;
    let class = if t_max <= tol {
        linear_class
    } else {
        match linear_class {
            C::Identity => C::Translation,
            C::Rotation => C::Rigid,
            C::Reflection | C::UniformScaling | C::Similarity => C::Similarity,
            _ => C::Affine,
        }
    };
    Ok(Classification {
        class,
        linear_class,
        preserves: Preserved {
            lengths: tests.orthogonal,
            angles: tests.conformal,
            length_ratios: tests.conformal,
            parallelism: true,
            ratios_along_lines: true,
            collinearity: true,
            cross_ratio: true,
            orientation: tests.det > 0.0,
        },
        uniform_scale: tests.conformal.then_some(tests.scale as f32),
        determinant: tests.det as f32,
    })
}

/// The input checks of [`classify`]: a valid tolerance, finite entries, an invertible
/// matrix. Returns the matrix's Frobenius norm and determinant.
fn checked<const N: usize>(h: &[[f64; N]; N], tolerance: f32) -> Result<(f64, f64), MathError> {
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(MathError::InvalidParameter {
            name: "tolerance",
            value: tolerance,
            expected: "a finite number >= 0",
        });
    }
    if h.iter().flatten().any(|v| !v.is_finite()) {
        return Err(MathError::NonFinite {
            what: "matrix entry",
        });
    }
    let norm = h.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    let full_det = det(*h);
    if norm == 0.0 || full_det.abs() <= 1e-12 * norm.powi(N as i32) {
        return Err(MathError::SingularMatrix {
            determinant: full_det as f32,
        });
    }
    Ok((norm, full_det))
}

/// The classification of a projective map with normalised determinant `det`.
fn projective(det: f64) -> Classification {
    Classification {
        class: TransformClass::Projective,
        linear_class: TransformClass::Projective,
        preserves: Preserved {
            orientation: false,
            ..TransformClass::Projective.preserves()
        },
        uniform_scale: None,
        determinant: det as f32,
    }
}

/// What the tests on an affine map's linear part `L` found.
struct LinearTests {
    det: f64,
    /// `LᵀL = s²·I`.
    conformal: bool,
    /// Conformal with `s = 1`.
    orthogonal: bool,
    /// `s` (meaningful when conformal).
    scale: f64,
    identity: bool,
    /// `L = s·I`, `s > 0`.
    uniform: bool,
    diagonal: bool,
    /// `L = I + N` with `N² = 0`, `N ≠ 0`.
    shear: bool,
}

impl LinearTests {
    fn of<const D: usize>(l: &[[f64; D]; D], tol: f64) -> Self {
        let det_l = det(*l);
        let g = mul(&transpose(l), l);
        let s2 = (0..D).map(|i| g[i][i]).sum::<f64>() / D as f64;
        let mut dev = g;
        for (i, row) in dev.iter_mut().enumerate() {
            row[i] -= s2;
        }
        let conformal = max_abs(&dev) <= 2.0 * tol * s2;
        let s = s2.sqrt();
        let near_diagonal = |d: f64, scale: f64| {
            let mut m = 0.0f64;
            for (r, row) in l.iter().enumerate() {
                for (c, v) in row.iter().enumerate() {
                    let e = if r == c { d } else { 0.0 };
                    m = m.max((v - e).abs());
                }
            }
            m <= tol * scale
        };
        let largest = max_abs(l).max(f64::MIN_POSITIVE);
        let diagonal = (0..D).all(|r| (0..D).all(|c| r == c || l[r][c].abs() <= tol * largest));
        let mut n = *l;
        for (i, row) in n.iter_mut().enumerate() {
            row[i] -= 1.0;
        }
        let n_norm = max_abs(&n);
        LinearTests {
            det: det_l,
            conformal,
            orthogonal: conformal && (s - 1.0).abs() <= tol,
            scale: s,
            identity: near_diagonal(1.0, 1.0),
            uniform: conformal && det_l > 0.0 && near_diagonal(s, s),
            diagonal,
            shear: n_norm > tol && max_abs(&mul(&n, &n)) <= tol * n_norm * n_norm.max(1.0),
        }
    }

    /// The most specific class of the linear part.
    fn class(&self) -> TransformClass {
        use TransformClass as C;
        if self.identity {
            C::Identity
        } else if self.orthogonal && self.det > 0.0 {
            C::Rotation
        } else if self.orthogonal {
            C::Reflection
        } else if self.uniform {
            C::UniformScaling
        } else if self.conformal {
            C::Similarity
        } else if self.diagonal {
            C::Scaling
        } else if self.shear {
            C::Shear
        } else {
            C::Linear
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use TransformClass as C;
    use glam::{Quat, Vec2, Vec3, Vec4};
    use proptest::prelude::*;

    const TOL: f32 = 1e-5;

    fn class3(m: Mat4) -> TransformClass {
        classify_3d(m, TOL).unwrap().class
    }

    fn class2(m: Mat3) -> TransformClass {
        classify_2d(m, TOL).unwrap().class
    }

    fn rot() -> Quat {
        Quat::from_axis_angle(Vec3::new(1.0, 2.0, 2.0) / 3.0, 0.8)
    }

    #[test]
    fn every_class_in_3d() {
        let t = Vec3::new(1.0, -2.0, 3.0);
        assert_eq!(class3(Mat4::IDENTITY), C::Identity);
        assert_eq!(class3(Mat4::from_translation(t)), C::Translation);
        assert_eq!(class3(Mat4::from_quat(rot())), C::Rotation);
        assert_eq!(class3(Mat4::from_rotation_translation(rot(), t)), C::Rigid);
        assert_eq!(
            class3(Mat4::from_scale(Vec3::splat(2.5))),
            C::UniformScaling
        );
        assert_eq!(
            class3(Mat4::from_scale_rotation_translation(
                Vec3::splat(2.0),
                rot(),
                t
            )),
            C::Similarity
        );
        assert_eq!(
            class3(Mat4::from_scale_rotation_translation(
                Vec3::splat(0.5),
                rot(),
                Vec3::ZERO
            )),
            C::Similarity
        );
        assert_eq!(
            class3(Mat4::from_scale(Vec3::new(1.0, 2.0, 3.0))),
            C::Scaling
        );
        assert_eq!(
            class3(Mat4::from_scale(Vec3::new(-2.0, 1.0, 1.0))),
            C::Scaling
        );
        let shear = Mat4::from_cols(Vec4::X, Vec4::new(0.7, 1.0, 0.0, 0.0), Vec4::Z, Vec4::W);
        assert_eq!(class3(shear), C::Shear);
        // A shear along a non-axis direction: I + u vᵀ with u ⟂ v.
        let (u, v) = (Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.0, 0.0, 2.0));
        let gen_shear = Mat4::from_mat3(
            glam::Mat3::IDENTITY + glam::Mat3::from_cols(u * v.x, u * v.y, u * v.z),
        );
        assert_eq!(class3(gen_shear), C::Shear);
        assert_eq!(
            class3(Mat4::from_scale(Vec3::new(1.0, -1.0, 1.0))),
            C::Reflection
        );
        assert_eq!(class3(Mat4::from_scale(Vec3::splat(-1.0))), C::Reflection); // point inversion
        assert_eq!(
            class3(Mat4::from_quat(rot()) * Mat4::from_scale(Vec3::new(1.0, 2.0, 1.0))),
            C::Linear
        );
        assert_eq!(
            class3(Mat4::from_translation(t) * Mat4::from_scale(Vec3::new(1.0, 2.0, 1.0))),
            C::Affine
        );
        assert_eq!(class3(Mat4::from_translation(t) * shear), C::Affine);
        let mut proj = Mat4::IDENTITY;
        proj.z_axis.w = -1.0;
        proj.w_axis.w = 0.0;
        proj.w_axis.z = -0.2;
        assert_eq!(class3(proj), C::Projective);
        // Glide reflection: isometry, mirrors, translates.
        let glide = classify_3d(
            Mat4::from_translation(t) * Mat4::from_scale(Vec3::new(1.0, 1.0, -1.0)),
            TOL,
        )
        .unwrap();
        assert_eq!(glide.class, C::Similarity);
        assert_eq!(glide.linear_class, C::Reflection);
        assert!(glide.preserves.lengths && !glide.preserves.orientation);
    }

    #[test]
    fn homogeneous_scale_is_ignored() {
        // 2·[R t; 0 1] is the same transformation.
        let m = Mat4::from_rotation_translation(rot(), Vec3::X) * 2.0;
        let c = classify_3d(m, TOL).unwrap();
        assert_eq!(c.class, C::Rigid);
        assert!((c.uniform_scale.unwrap() - 1.0).abs() < 1e-6);
        assert!((c.determinant - 1.0).abs() < 1e-5);
    }

    #[test]
    fn every_class_in_2d() {
        let t = Vec2::new(3.0, -1.0);
        assert_eq!(class2(Mat3::IDENTITY), C::Identity);
        assert_eq!(class2(Mat3::from_translation(t)), C::Translation);
        assert_eq!(class2(Mat3::from_angle(0.5)), C::Rotation);
        // 180° in 2-D is a rotation (det +1), not a reflection.
        assert_eq!(class2(Mat3::from_scale(Vec2::splat(-1.0))), C::Rotation);
        assert_eq!(
            class2(Mat3::from_scale_angle_translation(Vec2::ONE, 0.5, t)),
            C::Rigid
        );
        assert_eq!(
            class2(Mat3::from_scale(Vec2::splat(3.0))),
            C::UniformScaling
        );
        assert_eq!(
            class2(Mat3::from_scale_angle_translation(Vec2::splat(3.0), 0.5, t)),
            C::Similarity
        );
        assert_eq!(class2(Mat3::from_scale(Vec2::new(2.0, 0.5))), C::Scaling);
        assert_eq!(
            class2(Mat3::from_cols(Vec3::X, Vec3::new(1.5, 1.0, 0.0), Vec3::Z)),
            C::Shear
        );
        assert_eq!(
            class2(Mat3::from_scale(Vec2::new(1.0, -1.0))),
            C::Reflection
        );
        let mirror45 = Mat3::from_cols(Vec3::Y, Vec3::X, Vec3::Z); // swap x and y
        assert_eq!(class2(mirror45), C::Reflection);
        assert_eq!(
            class2(Mat3::from_cols(
                Vec3::new(1.0, 2.0, 0.0),
                Vec3::new(3.0, 4.0, 0.0),
                Vec3::Z
            )),
            C::Linear
        );
        assert_eq!(
            class2(Mat3::from_cols(
                Vec3::new(1.0, 2.0, 0.0),
                Vec3::new(3.0, 4.0, 0.0),
                Vec3::new(1.0, 1.0, 1.0)
            )),
            C::Affine
        );
        let homography =
            Mat3::from_cols(Vec3::new(1.0, 0.0, 0.1), Vec3::new(0.0, 1.0, 0.2), Vec3::Z);
        let c = classify_2d(homography, TOL).unwrap();
        assert_eq!(c.class, C::Projective);
        assert!(!c.preserves.parallelism && c.preserves.cross_ratio && c.preserves.collinearity);
    }

    #[test]
    fn tolerance_and_errors() {
        let almost = Mat4::from_scale(Vec3::new(1.0, 1.0 + 1e-7, 1.0));
        assert_eq!(class3(almost), C::Identity);
        assert_eq!(classify_3d(almost, 0.0).unwrap().class, C::Scaling);
        assert!(matches!(
            classify_3d(Mat4::ZERO, TOL),
            Err(MathError::SingularMatrix { .. })
        ));
        assert!(matches!(
            classify_3d(Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0)), TOL),
            Err(MathError::SingularMatrix { .. })
        ));
        assert!(matches!(
            classify_3d(Mat4::from_scale(Vec3::splat(f32::NAN)), TOL),
            Err(MathError::NonFinite { .. })
        ));
        assert!(matches!(
            classify_3d(Mat4::IDENTITY, -1.0),
            Err(MathError::InvalidParameter { .. })
        ));
        assert!(classify_2d(Mat3::ZERO, TOL).is_err());
    }

    #[test]
    fn determinant_by_elimination() {
        // Needs a row swap (zero pivot): det [[0, 2], [3, 4]] = −6.
        assert_eq!(det([[0.0, 2.0], [3.0, 4.0]]), -6.0);
        assert_eq!(
            det([[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 4.0]]),
            24.0
        );
        assert_eq!(det([[1.0, 2.0], [2.0, 4.0]]), 0.0);
        let m = [[1.0, 2.0, 3.0], [0.5, -1.0, 2.0], [4.0, 0.0, 1.0]];
        let glam = glam::DMat3::from_cols_array_2d(&m).determinant(); // transposed: same det
        assert!((det(m) - glam).abs() < 1e-12);
    }

    #[test]
    fn hierarchy_containment() {
        for c in TransformClass::ALL {
            assert!(c.is_within(c));
            assert!(c.is_within(C::Projective));
            assert!(C::Identity.is_within(c));
            // Containment never loses a preserved property.
            for parent in TransformClass::ALL {
                if c.is_within(parent) {
                    let (pc, pp) = (c.preserves(), parent.preserves());
                    assert!(!pp.lengths || pc.lengths, "{c} in {parent}");
                    assert!(!pp.angles || pc.angles, "{c} in {parent}");
                    assert!(!pp.parallelism || pc.parallelism, "{c} in {parent}");
                }
            }
        }
        assert!(C::Rotation.is_within(C::Rigid) && C::Rigid.is_within(C::Similarity));
        assert!(C::Similarity.is_within(C::Affine) && !C::Affine.is_within(C::Similarity));
        assert!(C::Shear.is_within(C::Linear) && !C::Shear.is_within(C::Similarity));
        assert!(C::UniformScaling.is_within(C::Scaling));
        assert!(!C::Translation.is_within(C::Linear));
        assert!(!C::Reflection.is_within(C::Rigid));
        let p = C::Similarity.preserves();
        assert!(p.angles && p.length_ratios && !p.lengths && p.parallelism);
        let p = C::Affine.preserves();
        assert!(!p.angles && p.parallelism && p.ratios_along_lines);
        let p = C::Projective.preserves();
        assert!(!p.parallelism && p.collinearity && p.cross_ratio);
        assert_eq!(C::Rigid.to_string(), "rigid (Euclidean)");
    }

    fn angle(a: Vec3, b: Vec3) -> f32 {
        a.cross(b).length().atan2(a.dot(b))
    }

    fn arb_v() -> impl Strategy<Value = Vec3> {
        proptest::array::uniform3(-3.0f32..3.0).prop_map(Vec3::from_array)
    }

    fn arb_q() -> impl Strategy<Value = Quat> {
        crate::test_strategies::unit_quat()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(1000))]

        /// What the classification says is preserved, is preserved on actual points; what it
        /// says is not, is violated for these random inputs' classes.
        #[test]
        fn claims_hold_on_points(q in arb_q(), t in arb_v(), s in 0.3f32..3.0, sx in 1.5f32..3.0, a in arb_v(), b in arb_v(), c in arb_v()) {
            prop_assume!((a - c).length() > 0.1 && (b - c).length() > 0.1);
            let mats = [
                Mat4::from_rotation_translation(q, t),
                Mat4::from_scale_rotation_translation(Vec3::splat(s), q, t),
                Mat4::from_rotation_translation(q, t) * Mat4::from_scale(Vec3::new(sx, 1.0, 1.0)),
            ];
            for m in mats {
                let cl = classify_3d(m, 1e-4).unwrap();
                let (ma, mb, mc) = (m.transform_point3(a), m.transform_point3(b), m.transform_point3(c));
                if cl.preserves.lengths {
                    prop_assert!(((ma - mb).length() - (a - b).length()).abs() < 1e-3);
                }
                if cl.preserves.angles {
                    prop_assert!((angle(ma - mc, mb - mc) - angle(a - c, b - c)).abs() < 1e-3);
                }
                if cl.preserves.length_ratios {
                    let r0 = (a - c).length() / (b - c).length();
                    let r1 = (ma - mc).length() / (mb - mc).length();
                    prop_assert!((r0 - r1).abs() < 1e-3 * r0.max(1.0));
                }
                // Parallelism and midpoints: affine.
                let d = a - b;
                let m1 = m.transform_vector3(d);
                let m2 = m.transform_point3(c + d) - mc;
                prop_assert!(m1.abs_diff_eq(m2, 1e-3));
                let mid = m.transform_point3((a + b) * 0.5);
                prop_assert!(mid.abs_diff_eq((ma + mb) * 0.5, 1e-3));
                prop_assert_eq!(cl.preserves.orientation, m.determinant() > 0.0);
            }
            prop_assert_eq!(classify_3d(mats[0], 1e-4).unwrap().class, if t.length() > 1e-4 { C::Rigid } else { C::Rotation });
            prop_assert!(classify_3d(mats[1], 1e-4).unwrap().class.is_within(C::Similarity));
            prop_assert!(!classify_3d(mats[2], 1e-4).unwrap().preserves.angles);
        }
    }
}
