//! Named views (front, back, left, right, top, bottom, iso) in the model's own frame,
//! orthographic framing, and the cameras of a turntable (one orbit about the model's up
//! axis) — `armature render --view/--ortho/--turntable` and `armature view --view/--ortho`.
//!
//! A view is named from the model's side: **front** looks at the model's face from in
//! front of it, **left** looks at its left side (the camera stands at the model's left),
//! **top** looks down with the model's front at the bottom of the image, **bottom** looks
//! up with its front at the top, and **iso** is the isometric view from the front, the
//! right and above (the three axes at equal angles, as CAD programs draw it). Which way
//! the model faces is its [`ModelFrame`]: glTF's (+Y up, the front faces +Z, +X is the
//! model's left, glTF 2.0 §3.4), or a robot's (ROS REP 103: x forward, y left, z up; URDF
//! and MJCF), which Armature draws turned upright so that +Y is up
//! ([`ModelFrame::UPRIGHT_ROBOT`]).
//!
//! ```
//! use armature_render::views::{ModelFrame, NamedView};
//! use glam::Vec3;
//! // A robot's front view: the camera stands on its +x axis, which the upright turn
//! // leaves as +X, and the robot's z (the world's +Y) is up in the image.
//! let r = NamedView::Front.rotation(&ModelFrame::UPRIGHT_ROBOT);
//! assert!((r * Vec3::Z).abs_diff_eq(Vec3::X, 1e-6)); // the camera's back points to the eye
//! assert!((r * Vec3::Y).abs_diff_eq(Vec3::Y, 1e-6));
//! ```

use std::fmt;
use std::str::FromStr;

use armature_scenegraph::pick::Ray;
use armature_scenegraph::{Aabb, Projection, Scene};
use glam::{Mat3, Quat, Vec3};

use crate::camera::{
    CameraSelector, DEFAULT_ORBIT, DEFAULT_YFOV, RenderCamera, default_scene_camera,
    framing_distance, orbit_rotation, perspective_for, scene_bounds,
};
use crate::error::Result;

/// A model's own axes in the renderer's (y-up) world: which way is its front, its left
/// and its up. Unit vectors, at right angles, `forward × left = up`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelFrame {
    /// The way the model faces (its front side is on this side).
    pub forward: Vec3,
    /// The model's left.
    pub left: Vec3,
    /// The model's up.
    pub up: Vec3,
}

impl ModelFrame {
    /// glTF (and RON, mesh files as loaded): +Y up, the front faces +Z, −X is the model's
    /// right, so +X its left (glTF 2.0 §3.4, "Coordinate System and Units").
    pub const Y_UP: ModelFrame = ModelFrame {
        forward: Vec3::Z,
        left: Vec3::X,
        up: Vec3::Y,
    };

    /// A z-up robot (ROS REP 103: x forward, y left, z up; URDF, MJCF) as Armature draws
    /// it, turned upright by `Rx(−90°)` (`LoadOptions::y_up`): x stays +X, y becomes −Z
    /// and z becomes +Y.
    pub const UPRIGHT_ROBOT: ModelFrame = ModelFrame {
        forward: Vec3::X,
        left: Vec3::NEG_Z,
        up: Vec3::Y,
    };

    /// A z-up robot in its own coordinates (not turned upright): x forward, y left, z up.
    pub const Z_UP: ModelFrame = ModelFrame {
        forward: Vec3::X,
        left: Vec3::Y,
        up: Vec3::Z,
    };
}

impl Default for ModelFrame {
    fn default() -> Self {
        ModelFrame::Y_UP
    }
}

/// A view named from the model's side (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NamedView {
    /// From in front of the model, its up up.
    Front,
    /// From behind it.
    Back,
    /// From its left side.
    Left,
    /// From its right side.
    Right,
    /// From above, its front at the bottom of the image.
    Top,
    /// From below, its front at the top of the image.
    Bottom,
    /// From the front, the right and above, the three at equal angles (35.26° up).
    Iso,
}

impl NamedView {
    /// Every view, in the order `--help` lists them.
    pub const ALL: [NamedView; 7] = [
        NamedView::Front,
        NamedView::Back,
        NamedView::Left,
        NamedView::Right,
        NamedView::Top,
        NamedView::Bottom,
        NamedView::Iso,
    ];

    /// The view's name: `front`, `back`, `left`, `right`, `top`, `bottom`, `iso`.
    pub fn name(self) -> &'static str {
        match self {
            NamedView::Front => "front",
            NamedView::Back => "back",
            NamedView::Left => "left",
            NamedView::Right => "right",
            NamedView::Top => "top",
            NamedView::Bottom => "bottom",
            NamedView::Iso => "iso",
        }
    }

    /// The unit direction from the model towards the eye.
    pub fn eye_direction(self, frame: &ModelFrame) -> Vec3 {
        let f = frame;
        match self {
            NamedView::Front => f.forward,
            NamedView::Back => -f.forward,
            NamedView::Left => f.left,
            NamedView::Right => -f.left,
            NamedView::Top => f.up,
            NamedView::Bottom => -f.up,
            NamedView::Iso => (f.forward - f.left + f.up).normalize(),
        }
    }

    /// The world direction that is up in the image.
    pub fn screen_up(self, frame: &ModelFrame) -> Vec3 {
        match self {
            NamedView::Top => -frame.forward,
            NamedView::Bottom => frame.forward,
            _ => frame.up,
        }
    }

    /// The camera-to-world rotation of the view (the camera looks along its −Z).
    pub fn rotation(self, frame: &ModelFrame) -> Quat {
        let z = self.eye_direction(frame);
        let x = self.screen_up(frame).cross(z).normalize();
        let y = z.cross(x);
        Quat::from_mat3(&Mat3::from_cols(x, y, z)).normalize()
    }
}

impl fmt::Display for NamedView {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for NamedView {
    type Err = String;

    /// A view's [name](NamedView::name), in any case.
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        let lower = s.trim().to_ascii_lowercase();
        NamedView::ALL
            .into_iter()
            .find(|v| v.name() == lower)
            .ok_or_else(|| {
                format!("unknown view {s:?}: use front, back, left, right, top, bottom or iso")
            })
    }
}

/// Where a framing camera looks from and how it projects (the flags `--orbit`, `--view`,
/// `--ortho`; [`Default`]: the default orbit, perspective, a y-up model).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ViewOptions {
    /// Orbit angles in degrees, yaw about +Y and pitch up (default [`DEFAULT_ORBIT`]).
    pub orbit: Option<(f32, f32)>,
    /// A named view; wins over `orbit`.
    pub view: Option<NamedView>,
    /// The model's frame the named view and a turntable's up axis are taken in.
    pub frame: ModelFrame,
    /// An orthographic projection instead of a perspective one.
    pub ortho: bool,
}

impl ViewOptions {
    /// The camera-to-world rotation these options look from.
    pub fn rotation(&self) -> Quat {
        match self.view {
            Some(v) => v.rotation(&self.frame),
            None => {
                let (yaw, pitch) = self.orbit.unwrap_or(DEFAULT_ORBIT);
                orbit_rotation(yaw.to_radians(), pitch.to_radians())
            }
        }
    }

    /// Whether anything differs from the default framing (which a scene with nothing to
    /// frame replaces by its own camera).
    fn is_default(&self) -> bool {
        self.orbit.is_none() && self.view.is_none() && !self.ortho
    }
}

/// Half the height an orthographic camera with `rotation` must see for every corner of
/// `bounds` to be inside an image of width / height `aspect`, plus a 5 % margin.
fn ortho_half_height(bounds: &Aabb, rotation: Quat, aspect: f32) -> f32 {
    let inv = rotation.inverse();
    let target = bounds.center();
    let mut half: f32 = 0.0;
    for c in bounds.corners() {
        let p = inv * (c - target);
        half = half.max(p.y.abs()).max(p.x.abs() / aspect.max(1e-3));
    }
    let radius = ((bounds.max - bounds.min).length() * 0.5).max(1e-3);
    (half * 1.05).max(radius * 0.01)
}

impl RenderCamera {
    /// An orthographic camera with `rotation` looking at `target`, showing `2·half_height`
    /// vertically (the width follows the image's aspect), whose clip planes enclose a
    /// sphere of `radius` around the target and a floor six times its size.
    pub fn orthographic(target: Vec3, rotation: Quat, half_height: f32, radius: f32) -> Self {
        let back = radius * 8.0;
        RenderCamera {
            rotation,
            position: target + rotation * Vec3::new(0.0, 0.0, back),
            projection: Projection::Orthographic {
                xmag: half_height,
                ymag: half_height,
                znear: radius * 0.5,
                zfar: back + radius * 8.0,
            },
        }
    }

    /// A camera with `rotation` that sees all of `bounds` in an image of width / height
    /// `aspect`: perspective of vertical field of view `yfov` (as
    /// [`RenderCamera::framing`]), or orthographic (`ortho`) with the same 5 % margin.
    pub fn framing_rotation(
        bounds: &Aabb,
        rotation: Quat,
        yfov: f32,
        aspect: f32,
        ortho: bool,
    ) -> Self {
        let (target, distance, radius) = framing_distance(bounds, rotation, yfov, aspect);
        if ortho {
            let half = ortho_half_height(bounds, rotation, aspect);
            return RenderCamera::orthographic(target, rotation, half, radius);
        }
        RenderCamera {
            rotation,
            position: target + rotation * Vec3::new(0.0, 0.0, distance),
            projection: perspective_for(distance, radius, yfov),
        }
    }

    /// [`RenderCamera::choose`] with a named view and a projection: the scene camera
    /// `camera` selects; else, when `view` is all defaults, nothing is framed and the
    /// scene has a camera, that camera ([`default_scene_camera`]); else a camera framing
    /// `framing` (default: [`scene_bounds`]) from `view`'s rotation.
    ///
    /// # Errors
    /// [`crate::RenderError::NoSuchCamera`] for a selector the scene has no camera for.
    pub fn choose_view(
        scene: &Scene,
        camera: Option<&CameraSelector>,
        view: &ViewOptions,
        aspect: f32,
        framing: Option<Aabb>,
    ) -> Result<Self> {
        if let Some(which) = camera {
            return RenderCamera::from_scene(scene, which);
        }
        if framing.is_none()
            && view.is_default()
            && let Some(which) = default_scene_camera(scene)
        {
            return RenderCamera::from_scene(scene, &which);
        }
        let bounds = framing.or_else(|| scene_bounds(scene)).unwrap_or(Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        });
        Ok(RenderCamera::framing_rotation(
            &bounds,
            view.rotation(),
            DEFAULT_YFOV,
            aspect,
            view.ortho,
        ))
    }
}

impl RenderCamera {
    /// The ray from the camera through the pixel position `(x, y)` (x right, y down,
    /// pixel centres at half-integers, as [`RenderCamera::project`] returns them) of a
    /// `width` × `height` image, starting on the near plane: what is under the mouse,
    /// for [`Scene::pick`]. `None` for a non-finite position or a degenerate camera.
    pub fn pixel_ray(&self, x: f32, y: f32, width: u32, height: u32) -> Option<Ray> {
        let (w, h) = (width.max(1) as f32, height.max(1) as f32);
        let ndc = glam::Vec2::new(2.0 * x / w - 1.0, 1.0 - 2.0 * y / h);
        let inverse = self.view_projection(w / h).inverse();
        let near = inverse.project_point3(ndc.extend(0.0));
        // Halfway in depth: finite even for an infinite far plane.
        let mid = inverse.project_point3(ndc.extend(0.5));
        Ray::new(near, mid - near).ok()
    }
}

/// The `frames` cameras of one turn about the model's up axis (`view.frame.up`) through
/// the centre of `bounds`, starting from `view`'s rotation: frame `i` has turned the model
/// by `360° · i / frames` (counter-clockwise seen from above, right-handed about up), so
/// the last frame leads back to the first when the image loops. Every frame keeps the
/// same target and distance (or orthographic size): the largest any angle needs for all
/// of `bounds` to be in view, so the model turns without the camera zooming.
pub fn turntable_cameras(
    bounds: &Aabb,
    view: &ViewOptions,
    frames: usize,
    aspect: f32,
) -> Vec<RenderCamera> {
    let start = view.rotation();
    let up = view.frame.up;
    let rotations: Vec<Quat> = (0..frames)
        .map(|i| {
            let angle = std::f32::consts::TAU * i as f32 / frames as f32;
            // Turning the camera by −angle turns the model by +angle in the image.
            (Quat::from_axis_angle(up, -angle) * start).normalize()
        })
        .collect();
    let mut target = bounds.center();
    let (mut distance, mut radius, mut half): (f32, f32, f32) = (0.0, 0.0, 0.0);
    for r in &rotations {
        let (t, d, rad) = framing_distance(bounds, *r, DEFAULT_YFOV, aspect);
        (target, distance, radius) = (t, distance.max(d), rad);
        half = half.max(ortho_half_height(bounds, *r, aspect));
    }
    rotations
        .into_iter()
        .map(|rotation| {
            if view.ortho {
                RenderCamera::orthographic(target, rotation, half, radius)
            } else {
                RenderCamera {
                    rotation,
                    position: target + rotation * Vec3::new(0.0, 0.0, distance),
                    projection: perspective_for(distance, radius, DEFAULT_YFOV),
                }
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_2;

    fn close(a: Quat, b: Quat) -> bool {
        a.dot(b).abs() > 1.0 - 1e-6
    }

    #[test]
    fn gltf_views_are_the_hand_computed_rotations() {
        let f = ModelFrame::Y_UP;
        // Front: the camera on +Z looking down −Z, +Y up: no rotation at all.
        assert!(close(NamedView::Front.rotation(&f), Quat::IDENTITY));
        assert!(close(
            NamedView::Back.rotation(&f),
            Quat::from_rotation_y(2.0 * FRAC_PI_2)
        ));
        // The model's left is +X (glTF: −X is right): the camera stands on +X.
        assert!(close(
            NamedView::Left.rotation(&f),
            Quat::from_rotation_y(FRAC_PI_2)
        ));
        assert!(close(
            NamedView::Right.rotation(&f),
            Quat::from_rotation_y(-FRAC_PI_2)
        ));
        // Top is the orbit's pitch of 90°; bottom the opposite pitch.
        assert!(close(
            NamedView::Top.rotation(&f),
            orbit_rotation(0.0, FRAC_PI_2)
        ));
        assert!(close(
            NamedView::Bottom.rotation(&f),
            Quat::from_rotation_x(FRAC_PI_2)
        ));
        // Iso: the eye along (−1, 1, 1)/√3 (front, right, above), 35.26° up.
        let iso = NamedView::Iso.rotation(&f);
        let eye = iso * Vec3::Z;
        assert!(eye.abs_diff_eq(Vec3::new(-1.0, 1.0, 1.0) / 3f32.sqrt(), 1e-6));
        assert!(((eye.y).asin().to_degrees() - 35.264_39).abs() < 1e-3);
        // The image's x axis stays level in every view.
        for v in NamedView::ALL {
            let r = v.rotation(&f);
            assert!((r * Vec3::X).dot(Vec3::Y).abs() < 1e-6, "{v}");
            assert!(r.is_normalized());
        }
    }

    #[test]
    fn top_and_bottom_put_the_front_where_blender_does() {
        let f = ModelFrame::Y_UP;
        let top = NamedView::Top.rotation(&f);
        // Looking down −Y, the image's up is the model's back (−Z).
        assert!((top * Vec3::NEG_Z).abs_diff_eq(Vec3::NEG_Y, 1e-6));
        assert!((top * Vec3::Y).abs_diff_eq(Vec3::NEG_Z, 1e-6));
        let bottom = NamedView::Bottom.rotation(&f);
        assert!((bottom * Vec3::NEG_Z).abs_diff_eq(Vec3::Y, 1e-6));
        assert!((bottom * Vec3::Y).abs_diff_eq(Vec3::Z, 1e-6));
    }

    #[test]
    fn robot_views_follow_ros_axes_turned_upright() {
        let f = ModelFrame::UPRIGHT_ROBOT;
        // The upright turn Rx(−90°) maps ROS x, y, z to the frame's forward, left, up.
        let turn = Quat::from_rotation_x(-FRAC_PI_2);
        assert!((turn * Vec3::X).abs_diff_eq(f.forward, 1e-6));
        assert!((turn * Vec3::Y).abs_diff_eq(f.left, 1e-6));
        assert!((turn * Vec3::Z).abs_diff_eq(f.up, 1e-6));
        // Front: the camera on +X looking down −X: a quarter turn about +Y.
        assert!(close(
            NamedView::Front.rotation(&f),
            Quat::from_rotation_y(FRAC_PI_2)
        ));
        // Left: the camera at the robot's left (ROS +y, the world's −Z) looking back.
        assert!(close(
            NamedView::Left.rotation(&f),
            Quat::from_rotation_y(2.0 * FRAC_PI_2)
        ));
        assert!(close(NamedView::Right.rotation(&f), Quat::IDENTITY));
        // The same views of the robot in its own z-up coordinates, turned upright, are
        // these: the two frames name the same sides.
        for v in NamedView::ALL {
            let own = v.rotation(&ModelFrame::Z_UP);
            assert!(close(turn * own, v.rotation(&f)), "{v}");
        }
        let iso_eye = NamedView::Iso.rotation(&f) * Vec3::Z;
        assert!(iso_eye.abs_diff_eq(Vec3::ONE / 3f32.sqrt(), 1e-6));
    }

    #[test]
    fn names_parse_in_any_case_and_unknown_ones_list_the_views() {
        for v in NamedView::ALL {
            assert_eq!(v.name().parse::<NamedView>(), Ok(v));
            assert_eq!(v.name().to_uppercase().parse::<NamedView>(), Ok(v));
        }
        let e = "side".parse::<NamedView>().unwrap_err();
        assert!(
            e.contains("front, back, left, right, top, bottom or iso"),
            "{e}"
        );
    }

    fn model() -> Aabb {
        Aabb {
            min: Vec3::new(-1.0, 0.0, -3.0),
            max: Vec3::new(2.0, 5.0, 1.0),
        }
    }

    /// Every corner inside a `w` × `h` image and in the depth range; returns how much of
    /// the image the box's projection spans at its widest (the tightest side).
    fn fits(cam: &RenderCamera, b: &Aabb, w: u32, h: u32) -> f32 {
        let (mut lo, mut hi) = (glam::Vec2::splat(f32::MAX), glam::Vec2::splat(f32::MIN));
        for c in b.corners() {
            let (x, y, z) = cam.project(c, w, h).unwrap();
            assert!(
                x > 0.0 && x < w as f32 && y > 0.0 && y < h as f32,
                "{c} -> {x} {y}"
            );
            assert!((0.0..1.0).contains(&z), "{c}: depth {z}");
            lo = lo.min(glam::Vec2::new(x, y));
            hi = hi.max(glam::Vec2::new(x, y));
        }
        ((hi.x - lo.x) / w as f32).max((hi.y - lo.y) / h as f32)
    }

    #[test]
    fn orthographic_framing_fits_the_box_with_the_same_margin() {
        let b = model();
        for v in NamedView::ALL {
            for (w, h) in [(800u32, 600u32), (300, 900)] {
                let r = v.rotation(&ModelFrame::Y_UP);
                let cam =
                    RenderCamera::framing_rotation(&b, r, DEFAULT_YFOV, w as f32 / h as f32, true);
                assert!(matches!(cam.projection, Projection::Orthographic { .. }));
                // The box spans 1/1.05 of the image's tighter side: the 5 % margin.
                let fill = fits(&cam, &b, w, h);
                assert!((fill - 1.0 / 1.05).abs() < 1e-3, "{v} {w}x{h}: {fill}");
                let persp =
                    RenderCamera::framing_rotation(&b, r, DEFAULT_YFOV, w as f32 / h as f32, false);
                fits(&persp, &b, w, h);
            }
        }
        // Front orthographic of the box: 5 high, 3 wide at 1:1, so half-height 2.625.
        let cam = RenderCamera::framing_rotation(&b, Quat::IDENTITY, DEFAULT_YFOV, 1.0, true);
        let Projection::Orthographic { ymag, .. } = cam.projection else {
            unreachable!()
        };
        assert!((ymag - 2.5 * 1.05).abs() < 1e-5, "{ymag}");
        // A point's image position does not depend on its depth.
        let a = cam.project(Vec3::new(1.0, 1.0, -3.0), 100, 100).unwrap();
        let c = cam.project(Vec3::new(1.0, 1.0, 1.0), 100, 100).unwrap();
        assert!((a.0 - c.0).abs() < 1e-3 && (a.1 - c.1).abs() < 1e-3 && a.2 > c.2);
    }

    #[test]
    fn a_turntable_goes_once_round_the_up_axis_at_one_distance() {
        let b = model();
        for ortho in [false, true] {
            let view = ViewOptions {
                ortho,
                ..Default::default()
            };
            let cams = turntable_cameras(&b, &view, 12, 4.0 / 3.0);
            assert_eq!(cams.len(), 12);
            assert!(close(cams[0].rotation, view.rotation()));
            let c = b.center();
            let d0 = cams[0].position.distance(c);
            for (i, cam) in cams.iter().enumerate() {
                assert!((cam.position.distance(c) - d0).abs() < 1e-4 * d0);
                assert_eq!(cam.projection, cams[0].projection);
                fits(cam, &b, 400, 300);
                // The eye turns by −30° a frame about +Y (the model by +30°).
                let flat = |p: Vec3| Vec3::new(p.x - c.x, 0.0, p.z - c.z).normalize();
                let next = &cams[(i + 1) % 12];
                let turn = Quat::from_rotation_arc(flat(cam.position), flat(next.position));
                let (axis, angle) = turn.to_axis_angle();
                assert!((angle.to_degrees() - 30.0).abs() < 1e-2, "{angle}");
                assert!(axis.abs_diff_eq(Vec3::NEG_Y, 1e-4), "{axis}");
                // The height above the centre stays.
                assert!((cam.position.y - cams[0].position.y).abs() < 1e-4 * d0);
            }
        }
    }

    #[test]
    fn a_pixel_ray_passes_through_what_projects_there() {
        let b = model();
        for ortho in [false, true] {
            let r = NamedView::Iso.rotation(&ModelFrame::Y_UP);
            let cam = RenderCamera::framing_rotation(&b, r, DEFAULT_YFOV, 2.0, ortho);
            for p in b.corners().into_iter().chain([b.center()]) {
                let (x, y, _) = cam.project(p, 200, 100).unwrap();
                let ray = cam.pixel_ray(x, y, 200, 100).unwrap();
                let t = (p - ray.origin).dot(ray.direction);
                assert!(t > 0.0 && ray.at(t).distance(p) < 1e-3, "{ortho} {p}");
                if ortho {
                    assert!(ray.direction.abs_diff_eq(cam.forward(), 1e-5));
                }
            }
        }
        assert!(
            RenderCamera::default_for(&Scene::new(), 1.0)
                .pixel_ray(f32::NAN, 0.0, 10, 10)
                .is_none()
        );
    }

    #[test]
    fn choose_view_keeps_the_file_camera_rule() {
        use armature_scenegraph::{Camera, Transform};
        let mut scene = Scene::new();
        let node = scene.spawn(None, Transform::IDENTITY).unwrap();
        let projection = Projection::Perspective {
            yfov: 0.5,
            aspect_ratio: None,
            znear: 0.1,
            zfar: None,
        };
        scene
            .insert(
                node,
                Camera {
                    name: None,
                    projection,
                },
            )
            .unwrap();
        scene.update();
        let file =
            RenderCamera::choose_view(&scene, None, &ViewOptions::default(), 1.0, None).unwrap();
        assert_eq!(file.projection, projection);
        let front = ViewOptions {
            view: Some(NamedView::Top),
            ortho: true,
            ..Default::default()
        };
        let framed = RenderCamera::choose_view(&scene, None, &front, 1.0, Some(model())).unwrap();
        assert!(close(framed.rotation, orbit_rotation(0.0, FRAC_PI_2)));
        assert!(matches!(framed.projection, Projection::Orthographic { .. }));
    }
}
