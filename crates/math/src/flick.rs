//! A trackball flick: what a drag leaves behind when the pointer lets go while still
//! moving. [`Flick`] remembers the drag's last steps (over [`FLICK_WINDOW`] seconds),
//! turns them into a [`Spin`] at their angular velocity on release (none when the pointer
//! rested [`FLICK_HOLD`] seconds first), and slows that spin down exponentially
//! ([`SPIN_DAMPING`]) until it stops ([`SPIN_MIN_SPEED`]). It also holds an axis lock
//! while a lock key is down. Times are seconds on any monotonic clock; rotations are in
//! view space, as [`Trackball::drag`](crate::trackball::Trackball::drag) gives them.
//!
//! ```
//! use armature_math::flick::Flick;
//! use glam::Quat;
//!
//! let mut f = Flick::default();
//! f.press(0.0);
//! for i in 1..=10 {
//!     f.drag(Quat::from_rotation_y(0.02), 0.01 * f64::from(i)); // 2 rad/s
//! }
//! f.release(0.1);
//! let step = f.advance(1.0 / 60.0).expect("still spinning");
//! assert!(step.to_axis_angle().1 > 0.0);
//! ```

use std::collections::VecDeque;

use glam::Quat;

use crate::Axis;
use crate::trackball::Spin;

/// How fast a flick's spin slows down: its speed falls as `e^(−SPIN_DAMPING·t)` (to a
/// fifth in one second).
pub const SPIN_DAMPING: f32 = 1.6;

/// A spin slower than this (rad/s) stops.
pub const SPIN_MIN_SPEED: f32 = 0.05;

/// The pointer's motion over the last this many seconds of a drag sets a flick's speed.
pub const FLICK_WINDOW: f64 = 0.08;

/// A release this long (seconds) after the pointer last moved is a stop, not a flick.
pub const FLICK_HOLD: f64 = 0.05;

/// The trackball's memory between pointer events: the held axis lock, the drag's recent
/// steps, and the spin a flick leaves behind. Times are seconds on any monotonic clock.
#[derive(Clone, Debug)]
pub struct Flick {
    lock: Option<Axis>,
    /// `(time, rotation of the step ending then)`; the first entry is the baseline (its
    /// rotation is not counted).
    steps: VecDeque<(f64, Quat)>,
    spin: Spin,
}

impl Default for Flick {
    fn default() -> Self {
        Flick {
            lock: None,
            steps: VecDeque::new(),
            spin: Spin::STOPPED,
        }
    }
}

impl Flick {
    /// The axis orbiting is locked to, if a lock key is held.
    pub fn lock(&self) -> Option<Axis> {
        self.lock
    }

    /// A lock key went down.
    pub fn hold_axis(&mut self, axis: Axis) {
        self.lock = Some(axis);
    }

    /// A lock key went up: the lock ends if it was that key's.
    pub fn release_axis(&mut self, axis: Axis) {
        if self.lock == Some(axis) {
            self.lock = None;
        }
    }

    /// The pointer went down at `now`: any spin stops, a drag starts.
    pub fn press(&mut self, now: f64) {
        self.spin = Spin::STOPPED;
        self.steps.clear();
        self.steps.push_back((now, Quat::IDENTITY));
    }

    /// The drag turned the scene by `rotation` (view space) in the step ending at `now`.
    pub fn drag(&mut self, rotation: Quat, now: f64) {
        self.steps.push_back((now, rotation));
        while self.steps.len() > 2 && self.steps[1].0 < now - FLICK_WINDOW {
            self.steps.pop_front();
        }
    }

    /// The pointer went up at `now`: a drag still moving then leaves a spin at its
    /// recent angular velocity.
    pub fn release(&mut self, now: f64) {
        self.spin = self.flick_spin(now).unwrap_or(Spin::STOPPED);
        self.steps.clear();
    }

    fn flick_spin(&self, now: f64) -> Option<Spin> {
        let (first, _) = *self.steps.front()?;
        let (last, _) = *self.steps.back()?;
        if self.steps.len() < 2 || now - last > FLICK_HOLD || last <= first {
            return None;
        }
        // Later steps act after earlier ones: total = q_n · … · q_1.
        let total = self
            .steps
            .iter()
            .skip(1)
            .fold(Quat::IDENTITY, |acc, &(_, q)| q * acc);
        let spin = Spin::from_drag(total.normalize(), (last - first) as f32, SPIN_DAMPING).ok()?;
        (!spin.is_stopped(SPIN_MIN_SPEED)).then_some(spin)
    }

    /// Stops spinning (the view was reset).
    pub fn stop(&mut self) {
        self.spin = Spin::STOPPED;
    }

    /// Whether a flick's spin is still turning the view.
    pub fn is_spinning(&self) -> bool {
        !self.spin.is_stopped(SPIN_MIN_SPEED)
    }

    /// The view-space rotation the spin turns during the next `dt` seconds, `None` when
    /// it is not spinning.
    pub fn advance(&mut self, dt: f32) -> Option<Quat> {
        if !self.is_spinning() {
            return None;
        }
        let (q, next) = self.spin.advance(dt).ok()?;
        self.spin = if next.is_stopped(SPIN_MIN_SPEED) {
            Spin::STOPPED
        } else {
            next
        };
        Some(q)
    }
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3};

    use super::*;
    use crate::trackball::Trackball;

    #[test]
    fn a_flick_spins_at_the_drag_speed_and_slows_down() {
        let mut f = Flick::default();
        f.press(0.0);
        // 0.02 rad about y every 10 ms: 2 rad/s.
        for i in 1..=20 {
            f.drag(Quat::from_rotation_y(0.02), 0.01 * i as f64);
        }
        f.release(0.2 + 0.01);
        assert!(f.is_spinning());
        let q = f.advance(0.01).unwrap();
        let (axis, angle) = q.to_axis_angle();
        assert!(axis.abs_diff_eq(Vec3::Y, 1e-4), "{axis}");
        // ∫ 2·e^(−k t) dt over 10 ms.
        let expected = 2.0 * (1.0 - (-SPIN_DAMPING * 0.01f32).exp()) / SPIN_DAMPING;
        assert!((angle - expected).abs() < 1e-4, "{angle} vs {expected}");
        // It slows down and stops by itself.
        let first = angle;
        let later = f.advance(0.01).unwrap().to_axis_angle().1;
        assert!(later < first);
        let mut steps = 0;
        while f.advance(0.1).is_some() {
            steps += 1;
            assert!(steps < 1000, "the spin never stopped");
        }
        assert!(!f.is_spinning());
        // ln(2/0.05)/1.6 ≈ 2.3 s.
        assert!((20..=30).contains(&steps), "{steps}");
    }

    #[test]
    fn a_drag_that_stopped_before_release_does_not_spin_and_a_press_stops_a_spin() {
        let mut f = Flick::default();
        f.press(0.0);
        f.drag(Quat::from_rotation_x(0.1), 0.01);
        f.release(0.01 + FLICK_HOLD + 0.01);
        assert!(!f.is_spinning());
        assert_eq!(f.advance(0.1), None);
        f.press(1.0);
        f.drag(Quat::from_rotation_x(0.1), 1.01);
        f.release(1.01);
        assert!(f.is_spinning());
        f.press(1.2);
        assert!(!f.is_spinning());
        // Only the last FLICK_WINDOW counts: a fast start then a slow end spins slowly.
        f.press(2.0);
        f.drag(Quat::from_rotation_z(1.0), 2.01);
        for i in 2..=20 {
            f.drag(Quat::from_rotation_z(0.001), 2.0 + 0.01 * i as f64);
        }
        f.release(2.2);
        let q = f.advance(0.001).unwrap();
        // 0.1 rad/s ⇒ ~1e-4 rad in 1 ms.
        assert!(q.to_axis_angle().1 < 2e-4, "{q}");
        f.stop();
        assert!(!f.is_spinning());
    }

    #[test]
    fn holding_an_axis_locks_until_that_key_is_released() {
        let mut f = Flick::default();
        assert_eq!(f.lock(), None);
        f.hold_axis(Axis::Y);
        assert_eq!(f.lock(), Some(Axis::Y));
        f.hold_axis(Axis::X);
        f.release_axis(Axis::Y);
        assert_eq!(
            f.lock(),
            Some(Axis::X),
            "releasing another key keeps the lock"
        );
        f.release_axis(Axis::X);
        assert_eq!(f.lock(), None);
        // A locked drag turns exactly about the axis, so the spin does too.
        let tb = Trackball::new(200.0, 200.0)
            .unwrap()
            .with_lock(Some(Axis::Y));
        let d = tb
            .drag(Vec2::new(100.0, 100.0), Vec2::new(130.0, 70.0))
            .unwrap();
        f.press(0.0);
        f.drag(d.rotation, 0.02);
        f.release(0.02);
        let (axis, _) = f.advance(0.01).unwrap().to_axis_angle();
        assert!(axis.abs_diff_eq(Vec3::Y, 1e-5) || axis.abs_diff_eq(-Vec3::Y, 1e-5));
    }
}
