//! An orbit camera controller: the virtual trackball of
//! [`armature_math::trackball`] rotates the camera about a target, dragging
//! pans, the wheel zooms, and reset goes back to the framing it started with.
//!
//! Pointer positions are window pixels (x right, y down, origin top left), as windowing
//! libraries report them.

use armature_math::trackball::Trackball;
use armature_scenegraph::Aabb;
use glam::{Quat, Vec2, Vec3};

use crate::camera::{RenderCamera, framing_distance, orbit_rotation, perspective_for};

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
    /// The scene's radius, for clip planes and zoom limits.
    pub radius: f32,
    /// The window size in pixels.
    pub window: Vec2,
    /// Draw with an orthographic projection showing what the perspective one shows at
    /// the target's depth (zoom still changes `distance`).
    pub ortho: bool,
    home: (Vec3, f32, Quat),
}

impl OrbitController {
    /// A controller for a `width` × `height` pixel window framing `bounds` from the orbit
    /// angles `yaw`, `pitch` (radians), as [`RenderCamera::framing`] does.
    pub fn framing(
        bounds: &Aabb,
        yaw: f32,
        pitch: f32,
        yfov: f32,
        width: u32,
        height: u32,
    ) -> Self {
        OrbitController::framing_rotation(bounds, orbit_rotation(yaw, pitch), yfov, width, height)
    }

    /// A controller framing `bounds` from the camera-to-world `rotation` (a
    /// [named view](crate::views::NamedView::rotation)), as
    /// [`RenderCamera::framing_rotation`] does for a perspective camera.
    pub fn framing_rotation(
        bounds: &Aabb,
        rotation: Quat,
        yfov: f32,
        width: u32,
        height: u32,
    ) -> Self {
        let window = Vec2::new(width.max(1) as f32, height.max(1) as f32);
        let (target, distance, radius) =
            framing_distance(bounds, rotation, yfov, window.x / window.y);
        OrbitController {
            target,
            distance,
            rotation,
            yfov,
            radius,
            window,
            ortho: false,
            home: (target, distance, rotation),
        }
    }

    /// The controller drawing orthographically (`true`) or in perspective.
    pub fn with_ortho(mut self, ortho: bool) -> Self {
        self.ortho = ortho;
        self
    }

    /// A controller for a `width` × `height` pixel window that starts from `camera` (a
    /// scene camera): same position and rotation, orbiting about the point on its view
    /// axis nearest the centre of `bounds` (at least a tenth of the bounds' radius ahead).
    /// Orthographic cameras become perspective ones of [`crate::camera::DEFAULT_YFOV`].
    pub fn from_camera(camera: &RenderCamera, bounds: &Aabb, width: u32, height: u32) -> Self {
        let window = Vec2::new(width.max(1) as f32, height.max(1) as f32);
        let radius = ((bounds.max - bounds.min).length() * 0.5).max(1e-3);
        let forward = camera.forward();
        let distance = (bounds.center() - camera.position)
            .dot(forward)
            .max(radius * 0.1);
        let yfov = match camera.projection {
            armature_scenegraph::Projection::Perspective { yfov, .. } => yfov,
            armature_scenegraph::Projection::Orthographic { .. } => crate::camera::DEFAULT_YFOV,
        };
        let target = camera.position + forward * distance;
        OrbitController {
            target,
            distance,
            rotation: camera.rotation,
            yfov,
            radius,
            window,
            ortho: false,
            home: (target, distance, camera.rotation),
        }
    }

    /// Follows a window resize.
    pub fn resize(&mut self, width: u32, height: u32) {
        self.window = Vec2::new(width.max(1) as f32, height.max(1) as f32);
    }

    /// Turns the camera about the target as if the scene were the trackball's sphere
    /// dragged from `from` to `to` (window pixels): the scene follows the pointer.
    /// Non-finite positions are ignored.
    pub fn orbit(&mut self, from: Vec2, to: Vec2) {
        let Ok(ball) = Trackball::new(self.window.x, self.window.y) else {
            return;
        };
        let Ok(drag) = ball.drag(from, to) else {
            return;
        };
        // The drag turns the scene in view space; the camera turns the opposite way.
        self.rotation = (self.rotation * drag.rotation.inverse()).normalize();
    }

    /// Moves the target (and camera) so the scene point under `from` ends under `to`
    /// (window pixels, at the target's depth).
    pub fn pan(&mut self, from: Vec2, to: Vec2) {
        let ndc = |p: Vec2| {
            to_ndc(
                p.x as f64,
                p.y as f64,
                self.window.x as u32,
                self.window.y as u32,
            )
        };
        let half_h = (self.yfov * 0.5).tan() * self.distance;
        let aspect = self.window.x / self.window.y;
        let d = (ndc(to) - ndc(from)) * Vec2::new(half_h * aspect, half_h);
        if d.is_finite() {
            self.target -= self.rotation * Vec3::new(d.x, d.y, 0.0);
        }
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
        if self.ortho {
            let half = (self.yfov * 0.5).tan() * self.distance;
            return RenderCamera::orthographic(self.target, self.rotation, half, self.radius);
        }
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
    fn starting_from_a_camera_keeps_its_eye_and_direction() {
        let cam = RenderCamera::look_at(
            Vec3::new(0.0, 0.0, 10.0),
            Vec3::new(0.0, 0.0, 0.0),
            armature_scenegraph::Projection::Perspective {
                yfov: 0.7,
                aspect_ratio: None,
                znear: 0.1,
                zfar: Some(100.0),
            },
        );
        let b = Aabb {
            min: Vec3::new(2.0, -1.0, -1.0),
            max: Vec3::new(4.0, 1.0, 1.0),
        };
        let c = OrbitController::from_camera(&cam, &b, 200, 100);
        assert!(c.eye().abs_diff_eq(cam.position, 1e-5));
        assert!(c.camera().forward().abs_diff_eq(cam.forward(), 1e-6));
        // The orbit centre: the point of the view axis nearest the bounds' centre (3, 0, 0).
        assert!(c.target.abs_diff_eq(Vec3::ZERO, 1e-5), "{}", c.target);
        assert_eq!(c.yfov, 0.7);
    }

    #[test]
    fn orbit_keeps_the_distance_and_the_target_centred() {
        let mut c = OrbitController::framing(&unit_box(), 0.3, 0.2, 0.8, 200, 100);
        let d = c.distance;
        c.orbit(Vec2::new(110.0, 40.0), Vec2::new(60.0, 20.0));
        assert!((c.eye().distance(c.target) - d).abs() < 1e-4);
        let (x, y, _) = c.camera().project(c.target, 200, 100).unwrap();
        assert!((x - 100.0).abs() < 1e-3 && (y - 50.0).abs() < 1e-3);
    }

    #[test]
    fn dragging_right_moves_the_front_of_the_scene_right() {
        let mut c = OrbitController::framing(&unit_box(), 0.0, 0.0, 0.8, 100, 100);
        let p = Vec3::new(0.0, 0.0, 1.0); // the front of the box, facing the camera
        let before = c.camera().project(p, 100, 100).unwrap().0;
        c.orbit(Vec2::new(50.0, 50.0), Vec2::new(65.0, 50.0));
        let after = c.camera().project(p, 100, 100).unwrap().0;
        assert!(after > before + 1.0, "{before} -> {after}");
        // A drag along the equator by half the ball's radius turns by 30° about the view's y.
        let mut c = OrbitController::framing(&unit_box(), 0.0, 0.0, 0.8, 100, 100);
        c.orbit(Vec2::new(50.0, 50.0), Vec2::new(75.0, 50.0));
        let (axis, angle) = c.rotation.to_axis_angle();
        assert!(axis.abs_diff_eq(-Vec3::Y, 1e-5) && (angle.to_degrees() - 30.0).abs() < 1e-3);
        // Non-finite input changes nothing.
        let before = c;
        c.orbit(Vec2::NAN, Vec2::ZERO);
        assert_eq!(c, before);
    }

    #[test]
    fn pan_moves_the_point_under_the_pointer_with_it_and_reset_restores() {
        let (w, h) = (200, 100);
        let mut c = OrbitController::framing(&unit_box(), 0.5, 0.3, 0.8, w, h);
        let home = c;
        let (from, to) = (Vec2::new(100.0, 50.0), Vec2::new(150.0, 62.5));
        c.pan(from, to);
        let (x, y, _) = c.camera().project(home.target, w, h).unwrap();
        assert!(
            (x - to.x).abs() < 1e-2 && (y - to.y).abs() < 1e-2,
            "{x},{y} vs {to}"
        );
        c.zoom(3.0);
        assert!(c.distance < home.distance);
        c.reset();
        assert_eq!(c, home);
    }

    #[test]
    fn an_orthographic_controller_shows_what_perspective_shows_at_the_target() {
        let (w, h) = (200, 100);
        let persp = OrbitController::framing(&unit_box(), 0.5, 0.3, 0.8, w, h);
        let ortho = persp.with_ortho(true);
        assert!(matches!(
            ortho.camera().projection,
            armature_scenegraph::Projection::Orthographic { .. }
        ));
        // A point in the target's plane lands on the same pixel in both.
        let p = persp.target + persp.rotation * Vec3::new(0.3, -0.2, 0.0);
        let a = persp.camera().project(p, w, h).unwrap();
        let b = ortho.camera().project(p, w, h).unwrap();
        assert!(
            (a.0 - b.0).abs() < 1e-2 && (a.1 - b.1).abs() < 1e-2,
            "{a:?} {b:?}"
        );
        // Zooming in magnifies it.
        let mut zoomed = ortho;
        zoomed.zoom(2.0);
        let c = zoomed.camera().project(p, w, h).unwrap();
        assert!((c.0 - 100.0).abs() > (b.0 - 100.0).abs());
    }
}
