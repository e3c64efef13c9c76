//! The one error type of the math modules.
//!
//! Library code in this crate never panics on bad input. Where an input has no
//! meaningful answer (a zero rotation axis, a singular matrix where an inverse is needed,
//! a `pop` on a stack holding only its base matrix) the function returns a [`MathError`]
//! whose message says what was wrong and what to pass instead. Where a *defined* answer
//! exists (the axis of a zero rotation, the cofactor matrix of a singular transform) it is
//! returned instead and documented at the function.
//!
//! ```
//! use armature_math::{AxisAngle, MathError};
//! use glam::Vec3;
//! let err = AxisAngle::new(Vec3::ZERO, 1.0).unwrap_err();
//! assert!(matches!(err, MathError::DegenerateAxis { .. }));
//! assert!(err.to_string().contains("non-zero"));
//! ```

use thiserror::Error;

/// Why a math operation could not produce a result.
#[derive(Clone, Debug, PartialEq, Error)]
#[non_exhaustive]
pub enum MathError {
    /// A rotation (or locking, or projection) axis has (nearly) zero length or is not finite.
    #[error(
        "rotation axis {axis:?} has zero length or is not finite; pass a finite, non-zero axis (it is normalised for you)"
    )]
    DegenerateAxis {
        /// The axis as given.
        axis: [f32; 3],
    },

    /// An input value (angle, coordinate, time step, matrix entry) is NaN or infinite.
    #[error("{what} is not finite (NaN or infinite); pass finite numbers")]
    NonFinite {
        /// Which input was not finite.
        what: &'static str,
    },

    /// A quaternion has zero (or non-finite) length, so it can neither be normalised nor
    /// inverted.
    #[error(
        "quaternion {quat:?} (x, y, z, w) has zero or non-finite length; it does not describe a rotation and has no inverse"
    )]
    ZeroQuaternion {
        /// The quaternion as `[x, y, z, w]`.
        quat: [f32; 4],
    },

    /// A matrix that must be inverted (or classified) is singular.
    #[error(
        "matrix is singular (determinant {determinant:e}); it collapses space and cannot be inverted or classified"
    )]
    SingularMatrix {
        /// The determinant that was found (of the part that had to be inverted).
        determinant: f32,
    },

    /// A matrix was expected to be a rotation (orthonormal, determinant +1) and is not.
    #[error(
        "matrix is not a rotation: determinant {determinant}, orthogonality error |MᵀM − I| = {orthogonality_error:e}; `nearest_rotation` gives the closest rotation (it removes drift, scale and shear; a mirror has none), or use a general transform"
    )]
    NotARotation {
        /// `det M` of the 3×3 part.
        determinant: f32,
        /// Frobenius norm of `MᵀM − I`.
        orthogonality_error: f32,
    },

    /// A 4×4 matrix was expected to be affine (last row `0 0 0 1`) and is not.
    #[error(
        "matrix is not affine: its last row is {row:?}, expected [0, 0, 0, 1]; projective matrices have no rigid decomposition"
    )]
    NotAffine {
        /// The last row of the matrix.
        row: [f32; 4],
    },

    /// `pop` was called on a matrix stack that holds only its base entry.
    #[error(
        "matrix stack underflow: pop on a stack holding only its base matrix; every pop needs an earlier push"
    )]
    StackUnderflow,

    /// An Euler-angle order names the same axis twice in a row (e.g. `X X Y`).
    #[error(
        "Euler order {first:?}-{second:?}-{third:?} repeats an axis in consecutive positions; consecutive axes must differ (e.g. XYZ or ZXZ)"
    )]
    RepeatedEulerAxis {
        /// First axis.
        first: super::euler::Axis,
        /// Second axis.
        second: super::euler::Axis,
        /// Third axis.
        third: super::euler::Axis,
    },

    /// Two Euler-angle triples with different orders were combined.
    #[error(
        "Euler angles in different orders ({left} and {right}) cannot be interpolated component-wise; convert one of them first"
    )]
    EulerOrderMismatch {
        /// Order of the first operand.
        left: super::euler::EulerOrder,
        /// Order of the second operand.
        right: super::euler::EulerOrder,
    },

    /// A parameter is outside its valid range.
    #[error("{name} = {value} is out of range: {expected}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// The value that was passed.
        value: f32,
        /// What is accepted.
        expected: &'static str,
    },

    /// Two points (or lines) that should span a line (or meet in a point) coincide.
    #[error(
        "the two {what} coincide (their cross product is zero), so they do not determine a unique {result}"
    )]
    Coincident {
        /// `"points"` or `"lines"`.
        what: &'static str,
        /// `"line"` or `"point"`.
        result: &'static str,
    },

    /// Four points that should be collinear (for a cross ratio) are not, or two of them
    /// coincide.
    #[error("{0}")]
    NotCollinear(&'static str),

    /// Five points do not determine a unique conic (four of them are collinear, or two
    /// coincide).
    #[error(
        "the five points do not determine a unique conic (two coincide or four are collinear); pass five points in general position"
    )]
    DegenerateConicPoints,

    /// A homogeneous point lies at infinity and has no Euclidean coordinates.
    #[error("the point {coords:?} lies at infinity (w = 0) and has no Euclidean coordinates")]
    PointAtInfinity {
        /// The homogeneous coordinates `[x, y, w]`.
        coords: [f32; 3],
    },

    /// A point of a degenerate conic where it has no tangent (where its two lines cross,
    /// or any point of a repeated line): `C·x = 0`.
    #[error(
        "the point is a singular point of the degenerate conic (C·x = 0, e.g. where its two lines cross), so it has no polar (tangent) line"
    )]
    NoTangent,

    /// A conic that must be inverted (for the pole of a line) is degenerate: two lines or a
    /// repeated line, whose matrix is singular.
    #[error(
        "the conic is degenerate ({kind:?}: its matrix has rank < 3), so it has no inverse and a line has no pole; use a non-degenerate conic (ellipse, parabola or hyperbola)"
    )]
    DegenerateConic {
        /// What the conic classified as.
        kind: super::projective::ConicKind,
    },

    /// The zero vector or zero matrix was given where a projective object was expected
    /// (it represents no point, line or conic).
    #[error("the zero {what} represents no projective {what}; pass a non-zero one")]
    ZeroHomogeneous {
        /// `"point"`, `"line"` or `"conic"`.
        what: &'static str,
    },
}

/// `Err(NonFinite)` unless every value is finite.
pub(crate) fn ensure_finite(what: &'static str, values: &[f32]) -> Result<(), MathError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(MathError::NonFinite { what })
    }
}
