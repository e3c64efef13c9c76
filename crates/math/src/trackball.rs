//! The virtual trackball: mouse drags in a window become rotations.
//!
//! A sphere is put around the object. A window point `(x, y)` (pixels, `y` down, origin
//! top left) is mapped to view coordinates (`x` right, `y` up, `z` towards the viewer,
//! centred, the sphere's radius = `radius` × half the *shorter* window side, so the
//! sphere is round on screen whatever the aspect ratio) and lifted onto the sphere with
//! `z = √(1 − x² − y²)`. A drag from `p1` to `p2` rotates about `r = p1 × p2` by the angle
//! between `p1` and `p2`.
//!
//! Outside the sphere's silhouette there is no `z`; [`OutsideMode`] selects what happens:
//!
//! * [`OutsideMode::ReflectToBack`] (the default): the point is mirrored at the circle
//!   back inwards (distance `d` from the centre becomes `2 − d`) and put on the **back**
//!   of the sphere (`z < 0`). Continuous at the rim; beyond `d = 2` it stays at the back
//!   pole `(0, 0, −1)`. Dragging around the rim rotates about the view axis.
//! * [`OutsideMode::Hyperbolic`] (Bell's trackball): inside `d² ≤ ½` the sphere, outside the
//!   hyperbolic sheet `z = 1/(2d)`, which meets the sphere smoothly; the point is then
//!   normalised onto the sphere. Far drags approach rotations about the view axis.
//!
//! Beyond the classic trackball: a [`Spin`] keeps rotating after release with the last
//! angular velocity, damped exponentially, advanced by explicit time steps (no clock is
//! read here); [`Trackball::with_lock`] restricts rotations to exactly the x, y or z axis.
//!
//! ```
//! use armature_math::trackball::Trackball;
//! use glam::{Vec2, Vec3};
//! // 800×600 window: the sphere has radius 300 px around (400, 300).
//! let tb = Trackball::new(800.0, 600.0).unwrap();
//! // Drag right along the equator from the centre by half the radius: 30° about +y.
//! let d = tb.drag(Vec2::new(400.0, 300.0), Vec2::new(550.0, 300.0)).unwrap();
//! assert!(d.axis.abs_diff_eq(Vec3::Y, 1e-6));
//! assert!((d.angle.to_degrees() - 30.0).abs() < 1e-4);
//! ```

use glam::{Quat, Vec2, Vec3};

use super::error::{MathError, ensure_finite};
use super::euler::Axis;

/// What happens when the mouse leaves the sphere's silhouette.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OutsideMode {
    /// Mirror inwards at the circle and use the back of the sphere (the default rule).
    #[default]
    ReflectToBack,
    /// Bell's hyperbolic sheet `z = 1/(2d)` outside `d² = ½`.
    Hyperbolic,
}

/// A virtual trackball over a window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trackball {
    width: f32,
    height: f32,
    radius: f32,
    mode: OutsideMode,
    lock: Option<Axis>,
}

/// The rotation of one drag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DragRotation {
    /// Start point on the unit sphere (view coordinates).
    pub from: Vec3,
    /// End point on the unit sphere.
    pub to: Vec3,
    /// Unit rotation axis (view coordinates): `p1 × p2` normalised, `Vec3::Z` when the
    /// angle is 0, exactly the lock axis when locked.
    pub axis: Vec3,
    /// Rotation angle in radians: in `[0, π]` when free; signed, in `(−π, π]`, about the
    /// lock axis when locked.
    pub angle: f32,
    /// The rotation as a quaternion.
    pub rotation: Quat,
}

fn positive(name: &'static str, value: f32) -> Result<f32, MathError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(MathError::InvalidParameter {
            name,
            value,
            expected: "a finite number > 0",
        })
    }
}

impl Trackball {
    /// A trackball over a `width × height` pixel window, sphere radius = half the shorter
    /// side, [`OutsideMode::ReflectToBack`], no axis lock.
    ///
    /// # Errors
    /// [`MathError::InvalidParameter`] unless both sizes are finite and positive.
    pub fn new(width: f32, height: f32) -> Result<Self, MathError> {
        Ok(Self {
            width: positive("window width", width)?,
            height: positive("window height", height)?,
            radius: 1.0,
            mode: OutsideMode::ReflectToBack,
            lock: None,
        })
    }

    /// The same trackball with another outside-the-sphere rule.
    #[must_use]
    pub fn with_mode(mut self, mode: OutsideMode) -> Self {
        self.mode = mode;
        self
    }

    /// The same trackball with rotations locked to exactly one view axis (or unlocked
    /// with `None`).
    #[must_use]
    pub fn with_lock(mut self, lock: Option<Axis>) -> Self {
        self.lock = lock;
        self
    }

    /// The same trackball with the sphere's radius as a fraction of half the shorter
    /// window side (`1.0` by default; `0.8` leaves a rim for rotating about the view axis).
    ///
    /// # Errors
    /// [`MathError::InvalidParameter`] unless `radius` is finite and positive.
    pub fn with_radius(mut self, radius: f32) -> Result<Self, MathError> {
        self.radius = positive("trackball radius", radius)?;
        Ok(self)
    }

    /// Adapts to a resized window.
    ///
    /// # Errors
    /// As [`Trackball::new`]; the trackball is unchanged then.
    pub fn resize(&mut self, width: f32, height: f32) -> Result<(), MathError> {
        let w = positive("window width", width)?;
        self.height = positive("window height", height)?;
        self.width = w;
        Ok(())
    }

    /// The outside-the-sphere rule.
    #[must_use]
    pub fn mode(&self) -> OutsideMode {
        self.mode
    }

    /// The axis lock, if any.
    #[must_use]
    pub fn lock(&self) -> Option<Axis> {
        self.lock
    }

    /// The window point `pixel` (y down) in view units: centred, y up, the sphere's
    /// silhouette is the unit circle.
    ///
    /// # Errors
    /// [`MathError::NonFinite`] for a non-finite pixel position.
    pub fn to_view(&self, pixel: Vec2) -> Result<Vec2, MathError> {
        ensure_finite("window position", &pixel.to_array())?;
        let s = 0.5 * self.width.min(self.height) * self.radius;
        Ok(Vec2::new(
            (pixel.x - 0.5 * self.width) / s,
            (0.5 * self.height - pixel.y) / s,
        ))
    }

    /// The point of the unit sphere for the window point `pixel` (see [`OutsideMode`]).
    ///
    /// # Errors
    /// [`MathError::NonFinite`] for a non-finite pixel position.
    pub fn project(&self, pixel: Vec2) -> Result<Vec3, MathError> {
        Ok(sphere_point(self.to_view(pixel)?, self.mode))
    }

    /// The rotation of a drag from `from` to `to` (window pixels).
    ///
    /// # Errors
    /// [`MathError::NonFinite`] for non-finite pixel positions.
    pub fn drag(&self, from: Vec2, to: Vec2) -> Result<DragRotation, MathError> {
        let (v1, v2) = (self.to_view(from)?, self.to_view(to)?);
        let (p1, p2) = (sphere_point(v1, self.mode), sphere_point(v2, self.mode));
        let (axis, angle) = match self.lock {
            None => free_axis_angle(p1, p2, v2 - v1),
            Some(lock) => locked_axis_angle(p1, p2, lock.unit()),
        };
        Ok(DragRotation {
            from: p1,
            to: p2,
            axis,
            angle,
            rotation: Quat::from_axis_angle(axis, angle),
        })
    }

    /// The orientation after dragging from `from` to `to`: `drag · orientation`, since the
    /// drag rotates in view space (renormalised against drift).
    ///
    /// # Errors
    /// As [`Trackball::drag`]; [`MathError::ZeroQuaternion`] for a zero orientation.
    pub fn apply(&self, orientation: Quat, from: Vec2, to: Vec2) -> Result<Quat, MathError> {
        let r = self.drag(from, to)?.rotation;
        super::quat::normalize(r * orientation)
    }
}

/// Lifts a view-space point onto the unit sphere.
fn sphere_point(v: Vec2, mode: OutsideMode) -> Vec3 {
    let d2 = v.length_squared();
    match mode {
        OutsideMode::ReflectToBack => {
            if d2 <= 1.0 {
                v.extend((1.0 - d2).sqrt())
            } else {
                let d = d2.sqrt();
                let back = (2.0 - d).max(0.0); // mirrored distance, clamped at the back pole
                let xy = v * (back / d);
                xy.extend(-(1.0 - back * back).max(0.0).sqrt())
            }
        }
        OutsideMode::Hyperbolic => {
            let p = if d2 <= 0.5 {
                v.extend((1.0 - d2).sqrt())
            } else {
                v.extend(0.5 / d2.sqrt())
            };
            p.normalize()
        }
    }
}

/// Axis `p1 × p2` and the angle between `p1` and `p2`.
fn free_axis_angle(p1: Vec3, p2: Vec3, drag: Vec2) -> (Vec3, f32) {
    let c = p1.cross(p2);
    let s = c.length();
    let angle = s.atan2(p1.dot(p2));
    if s > 1e-7 {
        return (c / s, angle);
    }
    if p1.dot(p2) > 0.0 {
        return (Vec3::Z, 0.0);
    }
    // Opposite points (a drag to the back pole): rotate about the axis perpendicular to
    // the drag direction on screen, as a slightly shorter drag would.
    let side = Vec3::new(-drag.y, drag.x, 0.0);
    let side = side - p1 * side.dot(p1);
    let axis = if side.length() > 1e-7 {
        side.normalize()
    } else {
        p1.any_orthonormal_vector()
    };
    (axis, std::f32::consts::PI)
}

/// Rotation about exactly `axis` that best matches the drag: the angle between the
/// projections of `p1` and `p2` onto the plane ⊥ `axis`. Zero when a point lies on the
/// axis (its projection has no direction).
fn locked_axis_angle(p1: Vec3, p2: Vec3, axis: Vec3) -> (Vec3, f32) {
    let u1 = p1 - axis * p1.dot(axis);
    let u2 = p2 - axis * p2.dot(axis);
    if u1.length_squared() < 1e-12 || u2.length_squared() < 1e-12 {
        return (axis, 0.0);
    }
    let angle = axis.dot(u1.cross(u2)).atan2(u1.dot(u2));
    (axis, angle)
}

/// A trackball that keeps spinning after release: rotation about `axis` at `speed`
/// radians per second, decaying as `speed·e^(−damping·t)`.
///
/// [`Spin::advance`] integrates that exactly over a time step, so the motion does not
/// depend on how the time is split into frames. Pure values; the caller supplies the
/// time steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spin {
    axis: Vec3,
    speed: f32,
    damping: f32,
}

impl Spin {
    /// No rotation.
    pub const STOPPED: Spin = Spin {
        axis: Vec3::Z,
        speed: 0.0,
        damping: 0.0,
    };

    /// A spin about `axis` (normalised here) at `speed` rad/s (negative spins the other
    /// way), losing speed at the rate `damping` per second (`0` spins forever).
    ///
    /// # Errors
    /// [`MathError::DegenerateAxis`] for a zero/non-finite axis;
    /// [`MathError::InvalidParameter`] for a negative or non-finite damping or a non-finite
    /// speed.
    pub fn new(axis: Vec3, speed: f32, damping: f32) -> Result<Self, MathError> {
        let axis = super::axis_angle::unit_axis(axis)?;
        if !speed.is_finite() {
            return Err(MathError::InvalidParameter {
                name: "spin speed",
                value: speed,
                expected: "a finite angular speed in rad/s",
            });
        }
        if !(damping.is_finite() && damping >= 0.0) {
            return Err(MathError::InvalidParameter {
                name: "spin damping",
                value: damping,
                expected: "a finite rate >= 0 per second",
            });
        }
        Ok(Self {
            axis,
            speed,
            damping,
        })
    }

    /// The spin that continues the last drag step: `rotation` happened during `dt`
    /// seconds just before release.
    ///
    /// # Errors
    /// [`MathError::InvalidParameter`] for a non-positive/non-finite `dt` or a bad
    /// damping; [`MathError::ZeroQuaternion`] for a zero rotation quaternion.
    pub fn from_drag(rotation: Quat, dt: f32, damping: f32) -> Result<Self, MathError> {
        let dt = positive("drag time step", dt)?;
        let aa = super::axis_angle::AxisAngle::from_quat(rotation)?;
        Self::new(aa.axis(), aa.angle() / dt, damping)
    }

    /// The rotation axis.
    #[must_use]
    pub fn axis(&self) -> Vec3 {
        self.axis
    }

    /// The current angular speed in rad/s.
    #[must_use]
    pub fn speed(&self) -> f32 {
        self.speed
    }

    /// The damping rate per second.
    #[must_use]
    pub fn damping(&self) -> f32 {
        self.damping
    }

    /// Whether the speed has fallen to `min_speed` (rad/s) or below.
    #[must_use]
    pub fn is_stopped(&self, min_speed: f32) -> bool {
        self.speed.abs() <= min_speed
    }

    /// The angle the spin still turns in total, `speed/damping` (infinite without
    /// damping, unless stopped).
    #[must_use]
    pub fn remaining_angle(&self) -> f32 {
        if self.speed == 0.0 {
            0.0
        } else {
            self.speed / self.damping
        }
    }

    /// Advances by `dt` seconds: the rotation turned during the step,
    /// `angle = speed·(1 − e^(−damping·dt))/damping`, and the spin afterwards.
    ///
    /// # Errors
    /// [`MathError::InvalidParameter`] for a negative or non-finite `dt`.
    pub fn advance(self, dt: f32) -> Result<(Quat, Spin), MathError> {
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(MathError::InvalidParameter {
                name: "time step",
                value: dt,
                expected: "a finite number of seconds >= 0",
            });
        }
        let k = self.damping;
        let decay = (-k * dt).exp();
        // (1 − e^(−k·dt))/k, with its limit dt for k = 0 (exp_m1 keeps small k·dt exact).
        let travelled = if k == 0.0 {
            dt
        } else {
            -(-k * dt).exp_m1() / k
        };
        // In f64 and reduced to one turn: speed × time may overflow f32 (3e38 rad/s for
        // 10 s), and the rotation of an angle that overflowed would be NaN.
        // (The product of two f32 is exact in f64, so an angle under a turn is as before.)
        let angle = f64::from(self.speed) * f64::from(travelled);
        let angle = if angle.abs() > std::f64::consts::TAU {
            angle % std::f64::consts::TAU
        } else {
            angle
        } as f32;
        let next = Spin {
            speed: self.speed * decay,
            ..self
        };
        Ok((Quat::from_axis_angle(self.axis, angle), next))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quat;

    /// Speed × time overflowing f32 still gives a finite unit rotation.
    #[test]
    fn spin_advance_with_an_overflowing_angle_stays_finite() {
        let spin = Spin::new(Vec3::Z, 3.0e38, 0.0).unwrap();
        let (q, next) = spin.advance(10.0).unwrap();
        assert!(q.is_finite() && (q.length() - 1.0).abs() < 1e-5, "{q:?}");
        assert_eq!(next.speed(), 3.0e38);
        // An angle under a turn is what it was.
        let (q, _) = Spin::new(Vec3::Z, 1.0, 0.0).unwrap().advance(0.5).unwrap();
        assert_eq!(q, Quat::from_axis_angle(Vec3::Z, 0.5));
    }
    use proptest::prelude::*;
    use std::f32::consts::{FRAC_PI_2, PI};

    fn tb() -> Trackball {
        Trackball::new(800.0, 600.0).unwrap()
    }

    const CENTRE: Vec2 = Vec2::new(400.0, 300.0);

    #[test]
    fn pixels_to_view_with_aspect() {
        let t = tb();
        assert_eq!(t.to_view(CENTRE).unwrap(), Vec2::ZERO);
        // y down in pixels, up in view; the radius is 300 px in both directions.
        assert_eq!(
            t.to_view(Vec2::new(400.0, 0.0)).unwrap(),
            Vec2::new(0.0, 1.0)
        );
        assert_eq!(
            t.to_view(Vec2::new(700.0, 300.0)).unwrap(),
            Vec2::new(1.0, 0.0)
        );
        assert_eq!(
            t.to_view(Vec2::new(0.0, 300.0)).unwrap(),
            Vec2::new(-4.0 / 3.0, 0.0)
        );
        // A tall window: the shorter side is now the width.
        let tall = Trackball::new(200.0, 1000.0).unwrap();
        assert_eq!(
            tall.to_view(Vec2::new(200.0, 400.0)).unwrap(),
            Vec2::new(1.0, 1.0)
        );
        assert!(Trackball::new(0.0, 10.0).is_err());
        assert!(Trackball::new(10.0, f32::NAN).is_err());
        assert!(t.with_radius(-1.0).is_err());
        assert!(matches!(
            t.project(Vec2::new(f32::NAN, 0.0)),
            Err(MathError::NonFinite { .. })
        ));
        let mut r = t;
        assert!(r.resize(100.0, -1.0).is_err());
        assert_eq!(r, t);
        r.resize(100.0, 100.0).unwrap();
        assert_eq!(
            r.to_view(Vec2::new(100.0, 50.0)).unwrap(),
            Vec2::new(1.0, 0.0)
        );
    }

    #[test]
    fn sphere_points() {
        let t = tb();
        assert_eq!(t.project(CENTRE).unwrap(), Vec3::Z);
        // (0.6, 0.8) on the rim at z = 0; (0.6, 0) at z = 0.8.
        assert!(
            t.project(Vec2::new(580.0, 300.0))
                .unwrap()
                .abs_diff_eq(Vec3::new(0.6, 0.0, 0.8), 1e-6)
        );
        // Reflect: d = 1.4 → mirrored to 0.6 on the back, z = −0.8.
        let p = t.project(Vec2::new(400.0 + 1.4 * 300.0, 300.0)).unwrap();
        assert!(p.abs_diff_eq(Vec3::new(0.6, 0.0, -0.8), 1e-6), "{p}");
        // Far outside: the back pole.
        assert!(
            t.project(Vec2::new(4000.0, 300.0))
                .unwrap()
                .abs_diff_eq(-Vec3::Z, 1e-6)
        );
        // Hyperbolic: d = 2 → (2, 0, 1/4) normalised.
        let h = t.with_mode(OutsideMode::Hyperbolic);
        let p = h.project(Vec2::new(1000.0, 300.0)).unwrap();
        assert!(
            p.abs_diff_eq(Vec3::new(2.0, 0.0, 0.25).normalize(), 1e-6),
            "{p}"
        );
        // Inside d² ≤ ½ both modes are the sphere.
        let q = Vec2::new(400.0 + 0.5 * 300.0, 300.0 - 0.5 * 300.0);
        assert!(
            h.project(q)
                .unwrap()
                .abs_diff_eq(t.project(q).unwrap(), 1e-6)
        );
        assert!(
            h.project(q)
                .unwrap()
                .abs_diff_eq(Vec3::new(0.5, 0.5, 0.5f32.sqrt()), 1e-6)
        );
    }

    #[test]
    fn equator_drag_rotates_about_vertical() {
        let t = tb();
        // Centre to the rim along the equator: 90° about +y.
        let d = t.drag(CENTRE, Vec2::new(700.0, 300.0)).unwrap();
        assert!(d.axis.abs_diff_eq(Vec3::Y, 1e-6));
        assert!((d.angle - FRAC_PI_2).abs() < 1e-6);
        // The front point (0,0,1) moves to (1,0,0): the object follows the mouse.
        assert!((d.rotation * Vec3::Z).abs_diff_eq(Vec3::X, 1e-6));
        // Between two equator points off-centre: angle difference of their longitudes.
        let a = Vec2::new(400.0 - 0.5 * 300.0, 300.0);
        let b = Vec2::new(400.0 + 0.5 * 300.0, 300.0);
        let d = t.drag(a, b).unwrap();
        assert!(d.axis.abs_diff_eq(Vec3::Y, 1e-6));
        assert!((d.angle.to_degrees() - 60.0).abs() < 1e-4);
        // Up along the meridian: about −x; the front point moves up with the mouse.
        let d = t.drag(CENTRE, Vec2::new(400.0, 150.0)).unwrap();
        assert!(d.axis.abs_diff_eq(-Vec3::X, 1e-6));
        assert!((d.rotation * Vec3::Z).abs_diff_eq(Vec3::new(0.0, 0.5, 0.75f32.sqrt()), 1e-6));
        // No movement, no rotation.
        let d = t.drag(b, b).unwrap();
        assert_eq!(d.angle, 0.0);
        assert_eq!(d.rotation, Quat::IDENTITY);
    }

    #[test]
    fn rim_drag_rotates_about_view_axis() {
        // Along the rim from 3 o'clock to 12 o'clock (both at z = 0): 90° about +z.
        let t = tb();
        let d = t
            .drag(Vec2::new(700.0, 300.0), Vec2::new(400.0, 0.0))
            .unwrap();
        assert!(d.axis.abs_diff_eq(Vec3::Z, 1e-6));
        assert!((d.angle - FRAC_PI_2).abs() < 1e-6);
        // Drag to the back pole: a half turn about the axis perpendicular to the drag.
        let d = t
            .drag(CENTRE, Vec2::new(400.0 + 2.0 * 300.0, 300.0))
            .unwrap();
        assert!((d.angle - PI).abs() < 1e-6);
        assert!(d.axis.abs_diff_eq(Vec3::Y, 1e-6), "{}", d.axis);
    }

    #[test]
    fn axis_lock_is_exact() {
        let from = Vec2::new(450.0, 320.0);
        let to = Vec2::new(600.0, 200.0);
        for axis in Axis::ALL {
            let t = tb().with_lock(Some(axis));
            assert_eq!(t.lock(), Some(axis));
            let d = t.drag(from, to).unwrap();
            assert_eq!(d.axis, axis.unit());
            let q = d.rotation.to_array();
            for (i, c) in q[..3].iter().enumerate() {
                if i != axis.index() {
                    assert_eq!(*c, 0.0, "{axis:?}: {q:?}");
                }
            }
            assert!(d.angle.abs() > 1e-3);
        }
        // Locked to y, an equator drag gives the same angle as unlocked.
        let a = Vec2::new(300.0, 300.0);
        let b = Vec2::new(500.0, 300.0);
        let free = tb().drag(a, b).unwrap();
        let locked = tb().with_lock(Some(Axis::Y)).drag(a, b).unwrap();
        assert!((free.angle - locked.angle).abs() < 1e-6);
        // Locked to z: dragging through the centre's projection (on the axis) gives 0.
        let d = tb().with_lock(Some(Axis::Z)).drag(CENTRE, b).unwrap();
        assert_eq!(d.angle, 0.0);
    }

    #[test]
    fn apply_accumulates_orientation() {
        let t = tb();
        let o = t
            .apply(Quat::IDENTITY, CENTRE, Vec2::new(700.0, 300.0))
            .unwrap();
        let o = t.apply(o, CENTRE, Vec2::new(700.0, 300.0)).unwrap();
        assert!(quat::same_rotation(o, Quat::from_rotation_y(PI), 1e-5));
        assert!(
            t.apply(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0), CENTRE, CENTRE)
                .is_err()
        );
    }

    #[test]
    fn spin_decays_and_is_step_independent() {
        let s = Spin::new(Vec3::new(0.0, 2.0, 0.0), 2.0, 0.5).unwrap();
        assert_eq!(s.axis(), Vec3::Y);
        let (r, next) = s.advance(1.0).unwrap();
        // angle = 2·(1 − e^−0.5)/0.5 = 4·(1 − e^−0.5) = 1.5739...
        let expected = 4.0 * (1.0 - (-0.5f32).exp());
        assert!((quat::angle_between(Quat::IDENTITY, r) - expected).abs() < 1e-5);
        assert!((next.speed() - 2.0 * (-0.5f32).exp()).abs() < 1e-6);
        // Two half steps = one full step.
        let (r1, s1) = s.advance(0.5).unwrap();
        let (r2, s2) = s1.advance(0.5).unwrap();
        assert!(quat::same_rotation(r2 * r1, r, 1e-5));
        assert!((s2.speed() - next.speed()).abs() < 1e-6);
        // Total remaining angle is speed/damping = 4 rad, approached after many steps.
        assert!((s.remaining_angle() - 4.0).abs() < 1e-6);
        let mut total = 0.0;
        let mut cur = s;
        for _ in 0..2000 {
            let (r, n) = cur.advance(1.0 / 60.0).unwrap();
            total += AxisAngleExt::signed_angle_about(r, Vec3::Y);
            cur = n;
        }
        assert!(
            (total - 4.0 * (1.0 - (-0.5f32 * 2000.0 / 60.0).exp())).abs() < 1e-3,
            "{total}"
        );
        assert!(cur.is_stopped(1e-6));
        // Undamped: constant speed.
        let free = Spin::new(Vec3::Z, 1.0, 0.0).unwrap();
        let (r, n) = free.advance(0.25).unwrap();
        assert!(r.abs_diff_eq(Quat::from_rotation_z(0.25), 1e-7));
        assert_eq!(n.speed(), 1.0);
        assert!(free.remaining_angle().is_infinite());
        assert_eq!(Spin::STOPPED.remaining_angle(), 0.0);
    }

    /// Signed rotation angle about a known axis, for summing small spin steps.
    struct AxisAngleExt;
    impl AxisAngleExt {
        fn signed_angle_about(q: Quat, axis: Vec3) -> f32 {
            2.0 * quat::vector_part(q).dot(axis).atan2(q.w)
        }
    }

    #[test]
    fn spin_from_drag_and_errors() {
        let step = Quat::from_rotation_x(0.1);
        let s = Spin::from_drag(step, 0.02, 1.0).unwrap();
        assert!(s.axis().abs_diff_eq(Vec3::X, 1e-6));
        assert!((s.speed() - 5.0).abs() < 1e-4);
        assert!(Spin::from_drag(step, 0.0, 1.0).is_err());
        assert!(Spin::new(Vec3::ZERO, 1.0, 1.0).is_err());
        assert!(Spin::new(Vec3::X, 1.0, -1.0).is_err());
        assert!(Spin::new(Vec3::X, f32::NAN, 1.0).is_err());
        assert!(s.advance(-1.0).is_err());
        assert!(s.advance(f32::INFINITY).is_err());
        let (r, same) = s.advance(0.0).unwrap();
        assert_eq!(r, Quat::IDENTITY);
        assert_eq!(same, s);
    }

    fn arb_pixel() -> impl Strategy<Value = Vec2> {
        (-200.0f32..1000.0, -200.0f32..800.0).prop_map(|(x, y)| Vec2::new(x, y))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn projected_points_are_on_the_sphere(p in arb_pixel()) {
            for mode in [OutsideMode::ReflectToBack, OutsideMode::Hyperbolic] {
                let q = tb().with_mode(mode).project(p).unwrap();
                prop_assert!((q.length() - 1.0).abs() < 1e-5);
            }
        }

        /// The drag's rotation angle is the angle between the sphere points, and it moves
        /// the start point onto the end point.
        #[test]
        fn angle_is_angle_between_points(a in arb_pixel(), b in arb_pixel()) {
            for mode in [OutsideMode::ReflectToBack, OutsideMode::Hyperbolic] {
                let d = tb().with_mode(mode).drag(a, b).unwrap();
                let between = d.from.dot(d.to).clamp(-1.0, 1.0).acos();
                prop_assert!((d.angle - between).abs() < 2e-3, "{} vs {}", d.angle, between);
                if d.angle > 1e-3 && d.angle < PI - 1e-2 {
                    prop_assert!((d.rotation * d.from).abs_diff_eq(d.to, 1e-4));
                    prop_assert!(d.axis.dot(d.from).abs() < 1e-4 && d.axis.dot(d.to).abs() < 1e-4);
                }
            }
        }

        #[test]
        fn reversed_drag_is_inverse(a in arb_pixel(), b in arb_pixel()) {
            let t = tb().with_mode(OutsideMode::Hyperbolic);
            let f = t.drag(a, b).unwrap().rotation;
            let r = t.drag(b, a).unwrap().rotation;
            prop_assert!(quat::same_rotation(r * f, Quat::IDENTITY, 1e-4));
        }

        #[test]
        fn spin_steps_compose(dt1 in 0.0f32..0.5, dt2 in 0.0f32..0.5, speed in -5.0f32..5.0, damping in 0.0f32..3.0) {
            let s = Spin::new(Vec3::new(1.0, 1.0, 0.0), speed, damping).unwrap();
            let (r1, s1) = s.advance(dt1).unwrap();
            let (r2, s2) = s1.advance(dt2).unwrap();
            let (r, s12) = s.advance(dt1 + dt2).unwrap();
            prop_assert!(quat::same_rotation(r2 * r1, r, 1e-5));
            prop_assert!((s2.speed() - s12.speed()).abs() < 1e-4);
        }
    }
}
