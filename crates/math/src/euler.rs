//! Euler angles in all 12 axis orders, intrinsic and extrinsic, in radians or degrees.
//!
//! Three angles `(α, β, γ)` about the axes `(a, b, c)` of an [`EulerOrder`]:
//!
//! * **intrinsic** (body-fixed, "rotating frame"): first rotate by `α` about `a`, then by
//!   `β` about the *rotated* `b`, then by `γ` about the twice-rotated `c`. The matrix is
//!   `R = R_a(α) · R_b(β) · R_c(γ)`.
//! * **extrinsic** (space-fixed, "static frame"): first rotate by `α` about the fixed `a`,
//!   then by `β` about the fixed `b`, then by `γ` about the fixed `c`. The matrix is
//!   `R = R_c(γ) · R_b(β) · R_a(α)`, so extrinsic `a-b-c` equals intrinsic `c-b-a` with
//!   the angles reversed.
//!
//! The 12 orders are the six Tait–Bryan orders with three different axes (`XYZ`, `XZY`,
//! `YXZ`, `YZX`, `ZXY`, `ZYX`) and the six proper Euler orders whose first and last axis
//! agree (`XYX`, `XZX`, `YXY`, `YZY`, `ZXZ`, `ZYZ`); with both frames that is the 24
//! sequences of [`EulerOrder::ALL`], which map one to one onto glam's [`EulerRot`].
//!
//! **Conversion back** returns `α, γ ∈ [−π, π]` and `β ∈ [−π/2, π/2]` (Tait–Bryan) or
//! `β ∈ [0, π]` (proper Euler). At **gimbal lock** (`β = ±π/2`, resp. `β ∈ {0, π}`) only
//! the sum or difference of `α` and `γ` is determined; the result then has the last
//! intrinsic angle set to 0 (for extrinsic orders: the first angle `α`), and still
//! reproduces the rotation exactly. Close to gimbal lock the outer angles are computed so
//! that they stay consistent with each other (the second and third angle are re-derived
//! from full-magnitude matrix entries after removing the first), so round trips stay
//! accurate to `f32` precision there too, where the textbook `atan2` formulas lose digits.
//!
//! ```
//! use armature_math::{Axis, EulerAngles, EulerOrder, Frame};
//! use glam::{Mat3, Vec3};
//! // Intrinsic Z-Y-X (yaw, pitch, roll), in degrees.
//! let order = EulerOrder::new(Axis::Z, Axis::Y, Axis::X, Frame::Intrinsic).unwrap();
//! let e = EulerAngles::from_degrees(order, [90.0, 0.0, 0.0]).unwrap();
//! assert!((e.to_mat3() * Vec3::X).abs_diff_eq(Vec3::Y, 1e-6));
//! // Round trip through a quaternion.
//! let e = EulerAngles::from_degrees(order, [30.0, -20.0, 10.0]).unwrap();
//! let back = EulerAngles::from_quat(e.to_quat(), order).unwrap();
//! let d = back.to_degrees();
//! assert!((d[0] - 30.0).abs() < 1e-3 && (d[1] + 20.0).abs() < 1e-3 && (d[2] - 10.0).abs() < 1e-3);
//! ```

use core::fmt;

use glam::{DMat3, DVec3, EulerRot, Mat3, Quat, Vec3};

use super::axis_angle::AxisAngle;
use super::error::{MathError, ensure_finite};
use super::{quat, rotation};

/// A coordinate axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The x axis, `(1, 0, 0)`.
    X,
    /// The y axis, `(0, 1, 0)`.
    Y,
    /// The z axis, `(0, 0, 1)`.
    Z,
}

impl Axis {
    /// The three axes in order.
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    /// The unit vector along the axis.
    #[must_use]
    pub const fn unit(self) -> Vec3 {
        match self {
            Axis::X => Vec3::X,
            Axis::Y => Vec3::Y,
            Axis::Z => Vec3::Z,
        }
    }

    /// `0`, `1` or `2`.
    #[must_use]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The elementary rotation matrix by `angle` radians about this axis.
    #[must_use]
    pub fn rotation(self, angle: f32) -> Mat3 {
        match self {
            Axis::X => Mat3::from_rotation_x(angle),
            Axis::Y => Mat3::from_rotation_y(angle),
            Axis::Z => Mat3::from_rotation_z(angle),
        }
    }

    fn dunit(self) -> DVec3 {
        self.unit().as_dvec3()
    }

    fn letter(self) -> char {
        match self {
            Axis::X => 'X',
            Axis::Y => 'Y',
            Axis::Z => 'Z',
        }
    }
}

/// Whether the Euler rotations are about the moving body axes or the fixed world axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Frame {
    /// About the rotating (body) axes: `R = R_a(α)·R_b(β)·R_c(γ)`.
    Intrinsic,
    /// About the fixed (world) axes: `R = R_c(γ)·R_b(β)·R_a(α)`.
    Extrinsic,
}

/// An Euler-angle sequence: three axes, consecutive ones different, and a [`Frame`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct EulerOrder {
    axes: [Axis; 3],
    frame: Frame,
}

const fn order(a: Axis, b: Axis, c: Axis, frame: Frame) -> EulerOrder {
    EulerOrder {
        axes: [a, b, c],
        frame,
    }
}

impl EulerOrder {
    /// All 24 sequences: the 12 axis orders, each intrinsic and extrinsic.
    pub const ALL: [EulerOrder; 24] = {
        use Axis::{X, Y, Z};
        use Frame::{Extrinsic as E, Intrinsic as I};
        [
            order(X, Y, Z, I),
            order(X, Z, Y, I),
            order(Y, X, Z, I),
            order(Y, Z, X, I),
            order(Z, X, Y, I),
            order(Z, Y, X, I),
            order(X, Y, X, I),
            order(X, Z, X, I),
            order(Y, X, Y, I),
            order(Y, Z, Y, I),
            order(Z, X, Z, I),
            order(Z, Y, Z, I),
            order(X, Y, Z, E),
            order(X, Z, Y, E),
            order(Y, X, Z, E),
            order(Y, Z, X, E),
            order(Z, X, Y, E),
            order(Z, Y, X, E),
            order(X, Y, X, E),
            order(X, Z, X, E),
            order(Y, X, Y, E),
            order(Y, Z, Y, E),
            order(Z, X, Z, E),
            order(Z, Y, Z, E),
        ]
    };

    /// The sequence `a`, `b`, `c` in `frame`.
    ///
    /// # Errors
    /// [`MathError::RepeatedEulerAxis`] when `a == b` or `b == c` (such a sequence loses a
    /// degree of freedom).
    pub fn new(a: Axis, b: Axis, c: Axis, frame: Frame) -> Result<Self, MathError> {
        if a == b || b == c {
            return Err(MathError::RepeatedEulerAxis {
                first: a,
                second: b,
                third: c,
            });
        }
        Ok(order(a, b, c, frame))
    }

    /// The three axes in the order the angles refer to them.
    #[must_use]
    pub const fn axes(self) -> [Axis; 3] {
        self.axes
    }

    /// Intrinsic or extrinsic.
    #[must_use]
    pub const fn frame(self) -> Frame {
        self.frame
    }

    /// `true` for the Tait–Bryan orders (three different axes, e.g. `XYZ`), `false` for
    /// proper Euler orders (first axis = last axis, e.g. `ZXZ`).
    #[must_use]
    pub fn is_tait_bryan(self) -> bool {
        self.axes[0] != self.axes[2]
    }

    /// The same rotation sequence seen from the other frame: extrinsic `a-b-c` is
    /// intrinsic `c-b-a` (with the angles reversed, see [`EulerAngles::to_other_frame`]).
    #[must_use]
    pub fn reversed(self) -> Self {
        let [a, b, c] = self.axes;
        order(
            c,
            b,
            a,
            match self.frame {
                Frame::Intrinsic => Frame::Extrinsic,
                Frame::Extrinsic => Frame::Intrinsic,
            },
        )
    }

    /// The glam sequence with the same meaning: intrinsic `ABC` is `EulerRot::ABC`,
    /// extrinsic `ABC` is `EulerRot::ABCEx` (angles passed in the order `a, b, c`).
    #[must_use]
    pub fn to_glam(self) -> EulerRot {
        use Axis::{X, Y, Z};
        use EulerRot as R;
        let intrinsic = self.frame == Frame::Intrinsic;
        match (self.axes, intrinsic) {
            ([X, Y, Z], true) => R::XYZ,
            ([X, Z, Y], true) => R::XZY,
            ([Y, X, Z], true) => R::YXZ,
            ([Y, Z, X], true) => R::YZX,
            ([Z, X, Y], true) => R::ZXY,
            ([Z, Y, X], true) => R::ZYX,
            ([X, Y, X], true) => R::XYX,
            ([X, Z, X], true) => R::XZX,
            ([Y, X, Y], true) => R::YXY,
            ([Y, Z, Y], true) => R::YZY,
            ([Z, X, Z], true) => R::ZXZ,
            ([Z, Y, Z], true) => R::ZYZ,
            ([X, Y, Z], false) => R::XYZEx,
            ([X, Z, Y], false) => R::XZYEx,
            ([Y, X, Z], false) => R::YXZEx,
            ([Y, Z, X], false) => R::YZXEx,
            ([Z, X, Y], false) => R::ZXYEx,
            ([Z, Y, X], false) => R::ZYXEx,
            ([X, Y, X], false) => R::XYXEx,
            ([X, Z, X], false) => R::XZXEx,
            ([Y, X, Y], false) => R::YXYEx,
            ([Y, Z, Y], false) => R::YZYEx,
            ([Z, X, Z], false) => R::ZXZEx,
            ([Z, Y, Z], false) => R::ZYZEx,
            // `new` rejects repeated consecutive axes, so these cannot be built.
            _ => unreachable_order(),
        }
    }

    /// The order with the same meaning as glam's `rot` (inverse of [`EulerOrder::to_glam`]).
    #[must_use]
    pub fn from_glam(rot: EulerRot) -> Self {
        Self::ALL
            .into_iter()
            .find(|o| o.to_glam() == rot)
            .unwrap_or(Self::ALL[0])
    }
}

#[cold]
fn unreachable_order() -> EulerRot {
    // Only reachable through a bug in this module; a defined value instead of a panic.
    EulerRot::XYZ
}

impl fmt::Display for EulerOrder {
    /// E.g. `intrinsic Z-Y-X` or `extrinsic X-Y-Z`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c] = self.axes;
        let frame = match self.frame {
            Frame::Intrinsic => "intrinsic",
            Frame::Extrinsic => "extrinsic",
        };
        write!(f, "{frame} {}-{}-{}", a.letter(), b.letter(), c.letter())
    }
}

/// Three angles (radians) about the axes of an [`EulerOrder`], `angles[i]` about
/// `order.axes()[i]`, applied in that order (see the module docs for the frames).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EulerAngles {
    /// The axis sequence and frame.
    pub order: EulerOrder,
    /// The angles in radians, in sequence order.
    pub angles: [f32; 3],
}

impl EulerAngles {
    /// Angles in radians.
    ///
    /// # Errors
    /// [`MathError::NonFinite`] for NaN/infinite angles.
    pub fn new(order: EulerOrder, angles: [f32; 3]) -> Result<Self, MathError> {
        ensure_finite("Euler angle", &angles)?;
        Ok(Self { order, angles })
    }

    /// Angles in degrees.
    ///
    /// # Errors
    /// [`MathError::NonFinite`] for NaN/infinite angles.
    pub fn from_degrees(order: EulerOrder, degrees: [f32; 3]) -> Result<Self, MathError> {
        Self::new(order, degrees.map(f32::to_radians))
    }

    /// The angles in degrees.
    #[must_use]
    pub fn to_degrees(&self) -> [f32; 3] {
        self.angles.map(f32::to_degrees)
    }

    /// The rotation as a quaternion.
    #[must_use]
    pub fn to_quat(self) -> Quat {
        let [a, b, c] = self.angles;
        Quat::from_euler(self.order.to_glam(), a, b, c)
    }

    /// The rotation matrix.
    #[must_use]
    pub fn to_mat3(self) -> Mat3 {
        let [a, b, c] = self.angles;
        Mat3::from_euler(self.order.to_glam(), a, b, c)
    }

    /// The rotation as axis and angle.
    #[must_use]
    pub fn to_axis_angle(self) -> AxisAngle {
        // to_quat is a unit quaternion, never zero.
        AxisAngle::from_quat(self.to_quat()).unwrap_or(AxisAngle::IDENTITY)
    }

    /// The angles of the rotation `q` (normalised first) in `order`; see the module docs
    /// for ranges and gimbal lock.
    ///
    /// # Errors
    /// [`MathError::ZeroQuaternion`] for a zero or non-finite quaternion.
    pub fn from_quat(q: Quat, order: EulerOrder) -> Result<Self, MathError> {
        let q = quat::normalize(q)?;
        Ok(Self {
            order,
            angles: extract(DMat3::from_quat(q.as_dquat()), order),
        })
    }

    /// The angles of the rotation matrix `m` in `order`.
    ///
    /// # Errors
    /// [`MathError::NotARotation`] if `m` is not a rotation within `tolerance`;
    /// [`MathError::NonFinite`] for NaN/infinite entries.
    pub fn from_mat3(m: Mat3, order: EulerOrder, tolerance: f32) -> Result<Self, MathError> {
        let q = rotation::quat_from_matrix(m, tolerance)?;
        Self::from_quat(q, order)
    }

    /// The angles of an axis–angle rotation in `order`.
    #[must_use]
    pub fn from_axis_angle(aa: AxisAngle, order: EulerOrder) -> Self {
        Self {
            order,
            angles: extract(DMat3::from_quat(aa.to_quat().as_dquat()), order),
        }
    }

    /// The same rotation in another order.
    #[must_use]
    pub fn convert(self, order: EulerOrder) -> Self {
        Self::from_axis_angle(self.to_axis_angle(), order)
    }

    /// The same rotation and the same angles, read in the other frame: intrinsic
    /// `a-b-c` with `(α, β, γ)` is extrinsic `c-b-a` with `(γ, β, α)`. Exact, no
    /// trigonometry.
    #[must_use]
    pub fn to_other_frame(self) -> Self {
        let [a, b, c] = self.angles;
        Self {
            order: self.order.reversed(),
            angles: [c, b, a],
        }
    }

    /// Whether the middle angle is within `tolerance` radians of gimbal lock (`±π/2` for
    /// Tait–Bryan orders, `0` or `π` for proper Euler orders), where the first and third
    /// axes coincide and one degree of freedom is lost.
    #[must_use]
    pub fn is_gimbal_locked(&self, tolerance: f32) -> bool {
        let beta = self.angles[1];
        if self.order.is_tait_bryan() {
            beta.cos().abs() <= tolerance.sin()
        } else {
            beta.sin().abs() <= tolerance.sin()
        }
    }
}

/// The angle about `n` that takes `p` to `q` (both taken in the plane ⊥ `n`).
fn signed_angle(n: DVec3, p: DVec3, q: DVec3) -> f64 {
    n.dot(p.cross(q)).atan2(p.dot(q))
}

/// `|cos β|` (Tait–Bryan) or `|sin β|` (proper Euler) at or below this counts as gimbal
/// lock: the outer angles are then no longer separable in `f32` input, and setting the last
/// one to 0 changes the rotation by at most `π·LOCK_EPS`.
const LOCK_EPS: f64 = 1e-6;

/// `x` wrapped into `[−π, π]`.
fn wrap_pi(x: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let w = (x + PI).rem_euclid(TAU) - PI;
    if w < -PI { w + TAU } else { w }
}

/// The Euler angles of the rotation matrix `r` (f64) in `order`.
fn extract(r: DMat3, order: EulerOrder) -> [f32; 3] {
    use std::f64::consts::{FRAC_PI_2, PI};
    if order.frame == Frame::Extrinsic {
        // Extrinsic a-b-c (α, β, γ) is intrinsic c-b-a (γ, β, α).
        let [g, b, a] = extract(r, order.reversed());
        return [a, b, g];
    }
    let [a, b, c] = order.axes;
    let (ea, eb, ec) = (a.dunit(), b.dunit(), c.dunit());
    // The first angle from glam (Shoemake's method); then the other two from the residual
    // R_a(α)ᵀ·R = R_b(β)·R_c(γ), using full-magnitude entries, so that all three stay
    // consistent with each other near gimbal lock.
    let (alpha0, _, _) = r.to_euler(order.to_glam());
    let residual = |alpha: f64| DMat3::from_axis_angle(ea, alpha).transpose() * r;
    let (mut alpha, mut beta, mut gamma);
    {
        let res = residual(alpha0);
        alpha = alpha0;
        // R_b(β)·R_c(γ)·e_c = R_b(β)·e_c: the rotation of e_c about b by β.
        beta = signed_angle(eb, ec, res * ec);
        // (R_b(β)·R_c(γ))ᵀ·e_b = R_c(−γ)·e_b: the rotation of e_b about c by −γ.
        gamma = -signed_angle(ec, eb, res.transpose() * eb);
    }
    // Bring β into the documented range with the identities
    // R_a(α)R_b(β)R_c(γ) = R_a(α+π)R_b(π−β)R_c(γ+π)   (Tait–Bryan, |β| > π/2),
    // R_a(α)R_b(β)R_a(γ) = R_a(α+π)R_b(−β)R_a(γ+π)    (proper Euler, β < 0).
    let tait_bryan = order.is_tait_bryan();
    if tait_bryan && beta.abs() > FRAC_PI_2 {
        (alpha, beta, gamma) = (alpha + PI, PI.copysign(beta) - beta, gamma + PI);
    } else if !tait_bryan && beta < 0.0 {
        (alpha, beta, gamma) = (alpha + PI, -beta, gamma + PI);
    }
    let locked = if tait_bryan {
        beta.cos().abs() <= LOCK_EPS
    } else {
        beta.sin().abs() <= LOCK_EPS
    };
    if locked {
        // Only α ± γ is determined. With γ = 0, R·e_b = R_a(α)·R_b(β)·e_b = R_a(α)·e_b.
        gamma = 0.0;
        alpha = signed_angle(ea, eb, r * eb);
        beta = signed_angle(eb, ec, residual(alpha) * ec);
    }
    [wrap_pi(alpha) as f32, beta as f32, wrap_pi(gamma) as f32]
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f32::consts::{FRAC_PI_2, PI};

    /// Composes the elementary rotations by hand, independent of glam's Euler code.
    fn by_hand(e: EulerAngles) -> Mat3 {
        let [a, b, c] = e.order.axes();
        let [x, y, z] = e.angles;
        match e.order.frame() {
            Frame::Intrinsic => a.rotation(x) * b.rotation(y) * c.rotation(z),
            Frame::Extrinsic => c.rotation(z) * b.rotation(y) * a.rotation(x),
        }
    }

    #[test]
    fn twelve_orders_each_frame_distinct_and_valid() {
        let mut seen = std::collections::HashSet::new();
        for o in EulerOrder::ALL {
            let [a, b, c] = o.axes();
            assert!(EulerOrder::new(a, b, c, o.frame()).is_ok());
            assert!(seen.insert(o.to_glam()), "{o} maps to a glam order twice");
            assert_eq!(EulerOrder::from_glam(o.to_glam()), o);
            assert_eq!(o.reversed().reversed(), o);
        }
        assert_eq!(seen.len(), 24);
        assert_eq!(
            EulerOrder::ALL.iter().filter(|o| o.is_tait_bryan()).count(),
            12
        );
        assert!(matches!(
            EulerOrder::new(Axis::X, Axis::X, Axis::Y, Frame::Intrinsic),
            Err(MathError::RepeatedEulerAxis { .. })
        ));
        assert!(EulerOrder::new(Axis::Z, Axis::Y, Axis::Y, Frame::Extrinsic).is_err());
        let zyx = EulerOrder::new(Axis::Z, Axis::Y, Axis::X, Frame::Intrinsic).unwrap();
        assert_eq!(zyx.to_string(), "intrinsic Z-Y-X");
    }

    #[test]
    fn hand_values_intrinsic_vs_extrinsic() {
        // Intrinsic X then Y (90° each): x-rotation first, then about the *new* y, which
        // after the x-rotation points along +z. Extrinsic: about the fixed y.
        let i = EulerAngles::from_degrees(
            EulerOrder::new(Axis::X, Axis::Y, Axis::Z, Frame::Intrinsic).unwrap(),
            [90.0, 90.0, 0.0],
        )
        .unwrap();
        let e = EulerAngles::from_degrees(
            EulerOrder::new(Axis::X, Axis::Y, Axis::Z, Frame::Extrinsic).unwrap(),
            [90.0, 90.0, 0.0],
        )
        .unwrap();
        // Rx(90)·Ry(90): x ↦ Rx(90)(Ry(90) x) = Rx(90)(−z) = y.
        assert!((i.to_mat3() * Vec3::X).abs_diff_eq(Vec3::Y, 1e-6));
        // Ry(90)·Rx(90): x ↦ Ry(90)(x) = −z.
        assert!((e.to_mat3() * Vec3::X).abs_diff_eq(-Vec3::Z, 1e-6));
        // Degrees in, degrees out.
        assert_eq!(i.to_degrees(), [90.0, 90.0, 0.0]);
        assert!(EulerAngles::from_degrees(i.order, [f32::NAN, 0.0, 0.0]).is_err());
    }

    #[test]
    fn glam_matches_hand_composition_all_orders() {
        for o in EulerOrder::ALL {
            for angles in [[0.3, -0.7, 1.1], [2.5, 1.2, -3.0], [-1.0, 0.1, 0.2]] {
                let e = EulerAngles::new(o, angles).unwrap();
                assert!(e.to_mat3().abs_diff_eq(by_hand(e), 1e-5), "{o} {angles:?}");
                let q = e.to_quat();
                assert!(
                    rotation::rotation_matrix(q)
                        .unwrap()
                        .abs_diff_eq(by_hand(e), 1e-5),
                    "{o}"
                );
            }
        }
    }

    #[test]
    fn other_frame_is_the_same_rotation() {
        for o in EulerOrder::ALL {
            let e = EulerAngles::new(o, [0.4, 1.0, -2.0]).unwrap();
            assert!(
                e.to_other_frame().to_mat3().abs_diff_eq(e.to_mat3(), 1e-5),
                "{o}"
            );
        }
    }

    #[test]
    fn gimbal_lock_inputs() {
        for o in EulerOrder::ALL {
            let locks: &[f32] = if o.is_tait_bryan() {
                &[FRAC_PI_2, -FRAC_PI_2]
            } else {
                &[0.0, PI]
            };
            for &beta in locks {
                let e = EulerAngles::new(o, [0.7, beta, -0.4]).unwrap();
                assert!(e.is_gimbal_locked(1e-4), "{o}");
                let back = EulerAngles::from_quat(e.to_quat(), o).unwrap();
                assert!(back.is_gimbal_locked(1e-3), "{o} {back:?}");
                // Reproduces the rotation.
                assert!(
                    back.to_mat3().abs_diff_eq(by_hand(e), 2e-5),
                    "{o} {beta} {back:?}"
                );
                // The documented convention: last intrinsic angle (first extrinsic) is 0.
                let zeroed = match o.frame() {
                    Frame::Intrinsic => back.angles[2],
                    Frame::Extrinsic => back.angles[0],
                };
                assert!(zeroed.abs() < 1e-3, "{o} {back:?}");
            }
            // Near, not at, the lock: still accurate.
            let near = if o.is_tait_bryan() {
                FRAC_PI_2 - 3e-4
            } else {
                3e-4
            };
            let e = EulerAngles::new(o, [0.7, near, -0.4]).unwrap();
            let back = EulerAngles::from_quat(e.to_quat(), o).unwrap();
            assert!(back.to_mat3().abs_diff_eq(by_hand(e), 2e-5), "{o} {back:?}");
        }
        let free = EulerAngles::new(EulerOrder::ALL[0], [0.0, 0.5, 0.0]).unwrap();
        assert!(!free.is_gimbal_locked(1e-3));
    }

    #[test]
    fn extraction_agrees_with_glam_away_from_lock() {
        for o in EulerOrder::ALL {
            let e = EulerAngles::new(o, [0.3, if o.is_tait_bryan() { -0.7 } else { 1.1 }, 1.1])
                .unwrap();
            let ours = EulerAngles::from_quat(e.to_quat(), o).unwrap().angles;
            // glam returns proper-Euler middle angles in [−π, 0]; compare Tait–Bryan only.
            if o.is_tait_bryan() {
                let (a, b, c) = e.to_quat().to_euler(o.to_glam());
                for (x, y) in ours.iter().zip([a, b, c]) {
                    assert!((x - y).abs() < 1e-4, "{o}: {ours:?} vs {:?}", (a, b, c));
                }
            }
            for (x, y) in ours.iter().zip(e.angles) {
                assert!((x - y).abs() < 1e-4, "{o}: {ours:?} vs {:?}", e.angles);
            }
        }
    }

    /// The representations of one rotation, for the all-pairs round trip.
    #[derive(Clone, Copy, Debug)]
    enum Rep {
        Quat(Quat),
        Matrix(Mat3),
        AxisAngle(AxisAngle),
        Euler(EulerAngles),
    }

    #[derive(Clone, Copy, Debug)]
    enum Kind {
        Quat,
        Matrix,
        AxisAngle,
        Euler(EulerOrder),
    }

    fn kinds() -> Vec<Kind> {
        let mut k = vec![Kind::Quat, Kind::Matrix, Kind::AxisAngle];
        k.extend(EulerOrder::ALL.map(Kind::Euler));
        k
    }

    /// Converts with the public API's direct conversion for each pair.
    fn convert(r: Rep, to: Kind) -> Rep {
        const TOL: f32 = 1e-4;
        match (r, to) {
            (Rep::Quat(q), Kind::Quat) => Rep::Quat(q),
            (Rep::Quat(q), Kind::Matrix) => Rep::Matrix(rotation::rotation_matrix(q).unwrap()),
            (Rep::Quat(q), Kind::AxisAngle) => Rep::AxisAngle(AxisAngle::from_quat(q).unwrap()),
            (Rep::Quat(q), Kind::Euler(o)) => Rep::Euler(EulerAngles::from_quat(q, o).unwrap()),
            (Rep::Matrix(m), Kind::Quat) => Rep::Quat(rotation::quat_from_matrix(m, TOL).unwrap()),
            (Rep::Matrix(m), Kind::Matrix) => Rep::Matrix(m),
            (Rep::Matrix(m), Kind::AxisAngle) => {
                Rep::AxisAngle(AxisAngle::from_mat3(m, TOL).unwrap())
            }
            (Rep::Matrix(m), Kind::Euler(o)) => {
                Rep::Euler(EulerAngles::from_mat3(m, o, TOL).unwrap())
            }
            (Rep::AxisAngle(a), Kind::Quat) => Rep::Quat(a.to_quat()),
            (Rep::AxisAngle(a), Kind::Matrix) => Rep::Matrix(a.to_mat3()),
            (Rep::AxisAngle(a), Kind::AxisAngle) => Rep::AxisAngle(a),
            (Rep::AxisAngle(a), Kind::Euler(o)) => Rep::Euler(EulerAngles::from_axis_angle(a, o)),
            (Rep::Euler(e), Kind::Quat) => Rep::Quat(e.to_quat()),
            (Rep::Euler(e), Kind::Matrix) => Rep::Matrix(e.to_mat3()),
            (Rep::Euler(e), Kind::AxisAngle) => Rep::AxisAngle(e.to_axis_angle()),
            (Rep::Euler(e), Kind::Euler(o)) => Rep::Euler(e.convert(o)),
        }
    }

    /// The rotation matrix of a representation by an independent path: hand-composed
    /// elementary rotations for Euler angles, Rodrigues for axis–angle.
    fn matrix_of(r: Rep) -> Mat3 {
        match r {
            Rep::Quat(q) => rotation::rotation_matrix(q).unwrap(),
            Rep::Matrix(m) => m,
            Rep::AxisAngle(a) => {
                Mat3::from_cols(a.rotate(Vec3::X), a.rotate(Vec3::Y), a.rotate(Vec3::Z))
            }
            Rep::Euler(e) => by_hand(e),
        }
    }

    fn arb_rotation() -> impl Strategy<Value = Quat> {
        crate::test_strategies::unit_quat()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// 27 representations × 27 targets on 2000 random rotations: every conversion A→B
        /// and B→A reproduces the rotation (checked by an independent matrix path).
        #[test]
        fn all_pairs_round_trip(q in arb_rotation()) {
            let truth = rotation::rotation_matrix(q).unwrap();
            for from in kinds() {
                let a = convert(Rep::Quat(q), from);
                prop_assert!(matrix_of(a).abs_diff_eq(truth, 1e-4), "{from:?}: {a:?}");
                for to in kinds() {
                    let b = convert(a, to);
                    prop_assert!(matrix_of(b).abs_diff_eq(truth, 1e-4), "{from:?}->{to:?}: {b:?}");
                    let back = convert(b, from);
                    prop_assert!(matrix_of(back).abs_diff_eq(truth, 1e-4), "{from:?}->{to:?}->back: {back:?}");
                }
            }
        }

        #[test]
        fn extracted_angles_in_documented_ranges(q in arb_rotation()) {
            for o in EulerOrder::ALL {
                let e = EulerAngles::from_quat(q, o).unwrap();
                let [a, b, c] = e.angles;
                prop_assert!(a.abs() <= PI + 1e-5 && c.abs() <= PI + 1e-5);
                if o.is_tait_bryan() {
                    prop_assert!(b.abs() <= FRAC_PI_2 + 1e-5, "{o} {b}");
                } else {
                    prop_assert!((-1e-5..=PI + 1e-5).contains(&b), "{o} {b}");
                }
                // q and −q give the same angles.
                let n = EulerAngles::from_quat(-q, o).unwrap();
                prop_assert!(n.to_mat3().abs_diff_eq(e.to_mat3(), 1e-5));
            }
        }

        #[test]
        fn random_angles_round_trip(a in -PI..PI, b in -FRAC_PI_2..FRAC_PI_2, c in -PI..PI) {
            for o in EulerOrder::ALL {
                let e = EulerAngles::new(o, [a, b, c]).unwrap();
                prop_assert!(e.to_mat3().abs_diff_eq(by_hand(e), 1e-5), "{o}");
                let back = EulerAngles::from_quat(e.to_quat(), o).unwrap();
                prop_assert!(back.to_mat3().abs_diff_eq(by_hand(e), 1e-4), "{o} {back:?}");
            }
        }
    }
}
