//! Propagation's storage of a written local: the packed 40-byte [`Trs`] the dense arrays
//! keep per node written through the pose writer, and the writer's cheap validity check
//! ([`fast_valid`]). A leaf module: the pose writer ([`crate::pose_writer`]) and
//! propagation ([`crate::propagate`]) both build on it, neither on the other for it.

use glam::{Affine3A, Quat, Vec3};

use crate::Transform;

/// A TRS local as the dense arrays keep it: 40 bytes, no enum tag and no padding (the
/// rotation as four floats, so the struct needs no 16-byte alignment; a writer streams
/// one per node to memory, and on large scenes every byte of it is bandwidth).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Trs {
    pub(crate) translation: Vec3,
    pub(crate) rotation: [f32; 4],
    pub(crate) scale: Vec3,
}

impl Trs {
    pub(crate) const IDENTITY: Trs = Trs::new(Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);

    #[inline(always)]
    pub(crate) const fn new(translation: Vec3, rotation: Quat, scale: Vec3) -> Trs {
        Trs {
            translation,
            rotation: rotation.to_array(),
            scale,
        }
    }

    #[inline(always)]
    pub(crate) fn rotation(&self) -> Quat {
        Quat::from_array(self.rotation)
    }

    /// The matrix, exactly as [`Transform::to_affine`] composes it.
    #[inline(always)]
    pub(crate) fn compose(&self) -> Affine3A {
        Affine3A::from_scale_rotation_translation(self.scale, self.rotation(), self.translation)
    }
}

impl From<Trs> for Transform {
    #[inline]
    fn from(t: Trs) -> Transform {
        Transform::from_trs(t.translation, t.rotation(), t.scale)
    }
}

/// The writer's fast check: `rotation` is a unit quaternion within float precision and
/// `local` (composed from it) is finite. `false` sends the value to the full checks.
#[inline(always)]
pub(crate) fn fast_valid(rotation: Quat, local: &Affine3A) -> bool {
    (rotation.length_squared() - 1.0).abs() <= 4.0 * f32::EPSILON && is_finite(local)
}

/// A check at least as strict as [`fast_valid`] that needs no composed matrix (for a
/// pass over many values before any is written): the same unit test of `rotation`, and
/// every component of `translation` and `scale` at most 1e30 in magnitude (NaN fails).
/// The composed matrix then has entries below about 1.000001e30 (a unit rotation's
/// matrix entries are at most 1 + 8ε), so the sum [`is_finite`] takes is finite and
/// `fast_valid` holds.
#[cfg(feature = "parallel")]
#[inline(always)]
pub(crate) fn strict_valid(translation: Vec3, rotation: Quat, scale: Vec3) -> bool {
    const LIMIT: Vec3 = Vec3::splat(1e30);
    (rotation.length_squared() - 1.0).abs() <= 4.0 * f32::EPSILON
        && translation.abs().cmple(LIMIT).all()
        && scale.abs().cmple(LIMIT).all()
}

/// Every entry of `m` is finite, or `false` (also for some huge finite ones: the caller
/// then takes the full checks). An infinite or NaN entry makes the sum of the columns
/// infinite or NaN, and `x - x` is 0 only for a finite `x`.
#[inline(always)]
#[allow(clippy::eq_op)] // `x - x` is the point: it is not 0 for infinities and NaN.
fn is_finite(m: &Affine3A) -> bool {
    let sum = (m.x_axis + m.y_axis) + (m.z_axis + m.translation);
    (sum - sum).cmpeq(glam::Vec3A::ZERO).all()
}
