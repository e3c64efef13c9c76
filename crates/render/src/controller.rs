//! An orbit camera controller: a virtual trackball rotates the camera about a target,
//! dragging pans, the wheel zooms, and reset goes back to the framing it started with.
//!
//! Pointer positions are normalised device coordinates: x right and y up in [-1, 1] over
//! the window (see [`to_ndc`]).

use armature_scenegraph::Aabb;
use glam::{Quat, Vec2, Vec3};

use crate::camera::{RenderCamera, framing_distance, orbit_rotation, perspective_for};

/// The trackball the controller turns with: the rotation that carries the ball point under
/// `from` to the one under `to` (normalised device coordinates, in camera space).
///
/// This is the virtual trackball of Bell (a sphere of radius 1 blended into a hyperbolic
/// sheet outside it), so rotation is continuous everywhere in the window. It stands in for
/// `armature_scenegraph::math::trackball` until that lands, with the same contract.
pub fn trackball_rotation(from: Vec2, to: Vec2) -> Quat {
    fn project(p: Vec2) -> Vec3 {
        let r = 1.0f32;
        let d2 = p.length_squared();
        let z = if d2 <= r * r * 0.5 {
            (r * r - d2).sqrt()
        } else {
            r * r * 0.5 / d2.sqrt()
        };
        Vec3::new(p.x, p.y, z).normalize()
    }
    let (a, b) = (project(from), project(to));
    if !a.is_finite() || !b.is_finite() {
        return Quat::IDENTITY;
    }
    Quat::from_rotation_arc(a, b)
}

/// Converts a pixel position (x right, y down) in a `width` × `height` window to normalised
/// device coordinates (x right, y up, both in [-1, 1]).
pub fn to_ndc(x: f64, y: f64, width: u32, height: u32) -> Vec2 {
    Vec2::new(
        (2.0 * x / width.max(1) as f64 - 1.0) as f32,
        (1.0 - 2.0 * y / height.max(1) as f64) as f32,
    )
}

/// Orbit, pan and zoom about a target point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitController {
    /// The point the camera looks at and orbits about.
    pub target: Vec3,
    /// The eye's distance from the target.
    pub distance: f32,
    /// Camera-to-world rotation.
    pub rotation: Quat,
    /// Vertical field of view in radians.
    pub yfov: f32,
    /// The scene's radius, for clip planes and pan speed.
    pub radius: f32,
    home: (Vec3, f32, Quat),
}

impl OrbitController {
    /// A controller framing `bounds` from the orbit angles `yaw`, `pitch` (radians), as
    /// [`RenderCamera::framing`] does.
    pub fn framing(bounds: &Aabb, yaw: f32, pitch: f32, yfov: f32, aspect: f32) -> Self {
        let rotation = orbit_rotation(yaw, pitch);
        let (target, distance, radius) = framing_distance(bounds, rotation, yfov, aspect);
        OrbitController {
            target,
            distance,
            rotation,
            yfov,
            radius,
            home: (target, distance, rotation),
        }
    }

    /// Turns the camera about the target as if the scene were a ball dragged from `from` to
    /// `to` (normalised device coordinates): the scene follows the pointer.
    pub fn orbit(&mut self, from: Vec2, to: Vec2) {
        let q = trackball_rotation(from, to);
        self.rotation = (self.rotation * q.inverse()).normalize();
    }

    /// Moves the target (and camera) so the scene point under `from` ends under `to`
    /// (normalised device coordinates, at the target's depth).
    pub fn pan(&mut self, from: Vec2, to: Vec2, aspect: f32) {
        let half_h = (self.yfov * 0.5).tan() * self.distance;
        let d = (to - from) * Vec2::new(half_h * aspect, half_h);
        self.target -= self.rotation * Vec3::new(d.x, d.y, 0.0);
    }

    /// Zooms by `steps` wheel notches (positive: closer); each notch is 10 %.
    pub fn zoom(&mut self, steps: f32) {
        let min = self.radius * 1e-3;
        self.distance = (self.distance * 0.9f32.powf(steps)).max(min);
    }

    /// Back to the framing the controller was made with.
    pub fn reset(&mut self) {
        (self.target, self.distance, self.rotation) = self.home;
    }

    /// The camera's position.
    pub fn eye(&self) -> Vec3 {
        self.target + self.rotation * Vec3::new(0.0, 0.0, self.distance)
    }

    /// The camera to draw with.
    pub fn camera(&self) -> RenderCamera {
        let mut projection = perspective_for(self.distance, self.radius, self.yfov);
        if let armature_scenegraph::Projection::Perspective { znear, .. } = &mut projection {
            *znear = znear.min(self.distance * 0.5);
        }
        RenderCamera {
            rotation: self.rotation,
            position: self.eye(),
            projection,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> Aabb {
        Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        }
    }

    #[test]
    fn trackball_drag_across_the_centre_turns_about_the_vertical() {
        let q = trackball_rotation(Vec2::new(-0.2, 0.0), Vec2::new(0.2, 0.0));
        let (axis, angle) = q.to_axis_angle();
        assert!(axis.abs_diff_eq(Vec3::Y, 1e-5), "{axis}");
        assert!(angle > 0.0);
        assert_eq!(trackball_rotation(Vec2::ONE, Vec2::ONE), Quat::IDENTITY);
    }

    #[test]
    fn orbit_keeps_the_distance_and_the_target_centred() {
        let mut c = OrbitController::framing(&unit_box(), 0.3, 0.2, 0.8, 1.0);
        let d = c.distance;
        c.orbit(Vec2::new(0.1, 0.2), Vec2::new(-0.4, 0.5));
        assert!((c.eye().distance(c.target) - d).abs() < 1e-4);
        let cam = c.camera();
        let (x, y, _) = cam.project(c.target, 200, 100).unwrap();
        assert!((x - 100.0).abs() < 1e-3 && (y - 50.0).abs() < 1e-3);
    }

    #[test]
    fn dragging_right_moves_the_scene_right() {
        let mut c = OrbitController::framing(&unit_box(), 0.0, 0.0, 0.8, 1.0);
        let p = Vec3::new(0.0, 0.0, 1.0); // the front of the box, facing the camera
        let before = c.camera().project(p, 100, 100).unwrap().0;
        c.orbit(Vec2::new(0.0, 0.0), Vec2::new(0.3, 0.0));
        let after = c.camera().project(p, 100, 100).unwrap().0;
        assert!(after > before + 1.0, "{before} -> {after}");
    }

    #[test]
    fn pan_moves_the_point_under_the_pointer_with_it_and_reset_restores() {
        let mut c = OrbitController::framing(&unit_box(), 0.5, 0.3, 0.8, 2.0);
        let home = c;
        let (w, h) = (200, 100);
        let from = Vec2::new(0.0, 0.0);
        let to = Vec2::new(0.5, -0.25);
        c.pan(from, to, 2.0);
        let (x, y, _) = c.camera().project(home.target, w, h).unwrap();
        let expect = ((to.x + 1.0) * 0.5 * w as f32, (1.0 - to.y) * 0.5 * h as f32);
        assert!(
            (x - expect.0).abs() < 1e-2 && (y - expect.1).abs() < 1e-2,
            "{x},{y} vs {expect:?}"
        );
        c.zoom(3.0);
        assert!(c.distance < home.distance);
        c.reset();
        assert_eq!(c, home);
    }
}
