//! The camera a frame is drawn with: the scene's own cameras, or one that frames the scene.

use std::fmt;
use std::str::FromStr;

use armature_scenegraph::{Aabb, Camera, NodeId, Projection, Scene};
use glam::{Affine3A, Mat4, Quat, Vec3};

use crate::error::{RenderError, Result};

/// A camera placed in the world: looks along its local −Z with +Y up (glTF's convention).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderCamera {
    /// Camera-to-world rotation (unit quaternion).
    pub rotation: Quat,
    /// The camera's position in the world.
    pub position: Vec3,
    /// The projection.
    pub projection: Projection,
}

/// Which of the scene's cameras to use: the n-th camera node in hierarchy (pre-)order, or
/// the camera (or camera node) with this name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CameraSelector {
    /// By position among the scene's camera nodes, in depth-first pre-order.
    Index(usize),
    /// By the camera's name, or else its node's name.
    Name(String),
}

impl FromStr for CameraSelector {
    type Err = std::convert::Infallible;

    /// A number selects by index, anything else by name.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s.parse::<usize>() {
            Ok(i) => CameraSelector::Index(i),
            Err(_) => CameraSelector::Name(s.to_owned()),
        })
    }
}

impl fmt::Display for CameraSelector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CameraSelector::Index(i) => write!(f, "#{i}"),
            CameraSelector::Name(n) => write!(f, "\"{n}\""),
        }
    }
}

/// The scene's camera nodes in depth-first pre-order, with their cameras.
pub fn scene_cameras(scene: &Scene) -> Vec<(NodeId, &Camera)> {
    scene
        .iter_pre_order()
        .filter_map(|id| scene.get::<Camera>(id).ok().map(|c| (id, c)))
        .collect()
}

/// The exact box around every vertex the scene draws, in world space (as of the last
/// update), or `None` when nothing is drawn: [`Scene::bounds`] (skinned and morphed
/// meshes in their current pose), what the default camera frames.
pub fn scene_bounds(scene: &Scene) -> Option<Aabb> {
    scene.bounds()
}

/// Which scene camera a frame is drawn through when nobody chose one — Armature's camera
/// rule: none, the view frames the whole model ([`RenderCamera::framing`] of
/// [`scene_bounds`]) even when the file has cameras, since a file's camera often shows a
/// detail, sits inside the model, or was made for another aspect ratio; the file's first
/// camera only when it is the only sensible view: the scene draws nothing that could be
/// framed (no drawable node with bounds). A file camera is otherwise used when asked for
/// (`--camera NAME|INDEX` of `armature render` and `armature view`).
pub fn default_scene_camera(scene: &Scene) -> Option<CameraSelector> {
    (scene_bounds(scene).is_none() && !scene_cameras(scene).is_empty())
        .then_some(CameraSelector::Index(0))
}

/// The vertical field of view of default cameras: 45°.
pub const DEFAULT_YFOV: f32 = std::f32::consts::FRAC_PI_4;

/// The orbit angles of the default camera in degrees: 35° to the right, 25° above.
pub const DEFAULT_ORBIT: (f32, f32) = (35.0, 25.0);

/// The rotation of an orbiting camera: `yaw` about +Y (from looking along −Z), then
/// `pitch` up (positive: the camera rises above the target and looks down). Radians.
pub fn orbit_rotation(yaw: f32, pitch: f32) -> Quat {
    Quat::from_rotation_y(yaw) * Quat::from_rotation_x(-pitch)
}

impl RenderCamera {
    /// A camera from its world matrix (scale is ignored, as glTF requires of cameras).
    pub fn from_world(world: &Affine3A, projection: Projection) -> Self {
        let (_, rotation, position) = world.to_scale_rotation_translation();
        RenderCamera {
            rotation: rotation.normalize(),
            position,
            projection,
        }
    }

    /// A perspective camera at `eye` looking at `target` with +Y up (or +Z when looking
    /// straight up or down).
    pub fn look_at(eye: Vec3, target: Vec3, projection: Projection) -> Self {
        let forward = (target - eye).normalize_or(Vec3::NEG_Z);
        let up = if forward.cross(Vec3::Y).length_squared() < 1e-8 {
            Vec3::Z
        } else {
            Vec3::Y
        };
        let z = -forward;
        let x = up.cross(z).normalize();
        let y = z.cross(x);
        RenderCamera {
            rotation: Quat::from_mat3(&glam::Mat3::from_cols(x, y, z)).normalize(),
            position: eye,
            projection,
        }
    }

    /// The scene camera `which` (see [`CameraSelector`]), placed by its node's world matrix
    /// of the last update.
    ///
    /// # Errors
    /// [`RenderError::NoSuchCamera`] listing the cameras there are.
    pub fn from_scene(scene: &Scene, which: &CameraSelector) -> Result<Self> {
        let cameras = scene_cameras(scene);
        let found = match which {
            CameraSelector::Index(i) => cameras.get(*i),
            CameraSelector::Name(n) => cameras
                .iter()
                .find(|(_, c)| c.name.as_deref() == Some(n.as_str()))
                .or_else(|| {
                    cameras
                        .iter()
                        .find(|(id, _)| scene.name(*id).ok().flatten() == Some(n.as_str()))
                }),
        };
        let Some((id, camera)) = found else {
            let names: Vec<String> = cameras
                .iter()
                .enumerate()
                .map(
                    |(i, (id, c))| match c.name.as_deref().or(scene.name(*id).ok().flatten()) {
                        Some(n) => format!("{i}: \"{n}\""),
                        None => format!("{i}"),
                    },
                )
                .collect();
            return Err(RenderError::NoSuchCamera {
                wanted: which.to_string(),
                available: if names.is_empty() {
                    "no cameras".into()
                } else {
                    format!("cameras {}", names.join(", "))
                },
            });
        };
        Ok(RenderCamera::from_world(
            &scene.world(*id)?,
            camera.projection,
        ))
    }

    /// A perspective camera that sees all of `bounds` from the orbit angles `yaw`, `pitch`
    /// (radians, see [`orbit_rotation`]) with vertical field of view `yfov`, for images of
    /// width / height `aspect`.
    pub fn framing(bounds: &Aabb, yaw: f32, pitch: f32, yfov: f32, aspect: f32) -> Self {
        let rotation = orbit_rotation(yaw, pitch);
        let (target, distance, radius) = framing_distance(bounds, rotation, yfov, aspect);
        RenderCamera {
            rotation,
            position: target + rotation * Vec3::new(0.0, 0.0, distance),
            projection: perspective_for(distance, radius, yfov),
        }
    }

    /// The default camera of a scene: [`RenderCamera::framing`] of [`scene_bounds`] from
    /// [`DEFAULT_ORBIT`], or a camera at (0, 0, 5) looking at the origin for an empty scene.
    pub fn default_for(scene: &Scene, aspect: f32) -> Self {
        let (yaw, pitch) = DEFAULT_ORBIT;
        let bounds = scene_bounds(scene).unwrap_or(Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        });
        RenderCamera::framing(
            &bounds,
            yaw.to_radians(),
            pitch.to_radians(),
            DEFAULT_YFOV,
            aspect,
        )
    }

    /// Armature's camera rule (`armature render` and `view`): the scene camera `camera`
    /// selects; else a camera framing `framing` (default: [`scene_bounds`]) from the
    /// orbit angles `orbit` in degrees (default [`DEFAULT_ORBIT`]), even when the file has
    /// cameras; the scene's first camera ([`default_scene_camera`]) only without `orbit`
    /// when the scene has nothing to frame.
    ///
    /// # Errors
    /// [`RenderError::NoSuchCamera`] for a selector the scene has no camera for.
    pub fn choose(
        scene: &Scene,
        camera: Option<&CameraSelector>,
        orbit: Option<(f32, f32)>,
        aspect: f32,
        framing: Option<Aabb>,
    ) -> Result<Self> {
        let view = crate::views::ViewOptions {
            orbit,
            ..Default::default()
        };
        RenderCamera::choose_view(scene, camera, &view, aspect, framing)
    }

    /// The view matrix (world to camera).
    pub fn view(&self) -> Mat4 {
        Mat4::from_rotation_translation(self.rotation, self.position).inverse()
    }

    /// The viewing direction (the camera's −Z in the world).
    pub fn forward(&self) -> Vec3 {
        self.rotation * Vec3::NEG_Z
    }

    /// Projection × view for an image of width / height `aspect`.
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection.matrix(aspect) * self.view()
    }

    /// Projects a world point to pixel coordinates (x right, y down, pixel centres at
    /// half-integers) of a `width` × `height` image, with its depth; `None` behind the eye.
    pub fn project(&self, p: Vec3, width: u32, height: u32) -> Option<(f32, f32, f32)> {
        let clip = self.view_projection(width as f32 / height as f32) * p.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some((
            (ndc.x + 1.0) * 0.5 * width as f32,
            (1.0 - ndc.y) * 0.5 * height as f32,
            ndc.z,
        ))
    }
}

/// Centre, eye distance and bounding-sphere radius for a camera with `rotation` looking
/// at the centre of `bounds`: the smallest distance at which all eight corners are inside
/// the view (plus a 5 % margin).
pub(crate) fn framing_distance(
    bounds: &Aabb,
    rotation: Quat,
    yfov: f32,
    aspect: f32,
) -> (Vec3, f32, f32) {
    let target = bounds.center();
    let radius = ((bounds.max - bounds.min).length() * 0.5).max(1e-3);
    let tan_y = (yfov * 0.5).tan();
    let tan_x = tan_y * aspect.max(1e-3);
    let inv = rotation.inverse();
    let mut distance: f32 = 0.0;
    for c in bounds.corners() {
        // The corner in camera axes relative to the target; the eye sits at +z = distance.
        let p = inv * (c - target);
        distance = distance
            .max(p.z + p.x.abs() / tan_x)
            .max(p.z + p.y.abs() / tan_y);
    }
    let distance = (distance * 1.05).max(radius * 0.1);
    (target, distance, radius)
}

/// A perspective projection whose clip planes enclose a sphere of `radius` at `distance`.
pub(crate) fn perspective_for(distance: f32, radius: f32, yfov: f32) -> Projection {
    Projection::Perspective {
        yfov,
        aspect_ratio: None,
        znear: (distance - radius * 1.5).max(radius * 0.01),
        zfar: Some(distance + radius * 4.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn framing_keeps_every_corner_in_view() {
        let b = Aabb {
            min: Vec3::new(-1.0, 0.0, -3.0),
            max: Vec3::new(2.0, 5.0, 1.0),
        };
        for (yaw, pitch, aspect) in [(0.0, 0.0, 1.0), (0.6, 0.4, 2.0), (-2.0, -0.3, 0.5)] {
            let cam = RenderCamera::framing(&b, yaw, pitch, DEFAULT_YFOV, aspect);
            let (w, h) = ((100.0 * aspect) as u32, 100);
            for c in b.corners() {
                let (x, y, z) = cam.project(c, w, h).unwrap();
                assert!(
                    (0.0..=w as f32).contains(&x) && (0.0..=h as f32).contains(&y),
                    "{c} -> {x} {y}"
                );
                assert!((0.0..=1.0).contains(&z));
            }
            // The centre projects to the image centre.
            let (x, y, _) = cam.project(b.center(), w, h).unwrap();
            assert!((x - w as f32 / 2.0).abs() < 1e-3 && (y - 50.0).abs() < 1e-3);
        }
    }

    /// The default framing's margin: every corner of the bounds projects inside the
    /// image, and the bounds fill a good part of it (the tightest side spans at least
    /// 70 % of the image, what the 5 % distance margin leaves for boxes seen corner-on).
    #[test]
    fn the_default_framing_fits_the_bounds_with_a_margin() {
        let boxes = [
            Aabb {
                min: Vec3::new(-1.0, 0.0, -3.0),
                max: Vec3::new(2.0, 5.0, 1.0),
            },
            Aabb {
                min: Vec3::splat(-0.01),
                max: Vec3::splat(0.01),
            },
            Aabb {
                min: Vec3::new(-20.0, -0.1, -20.0),
                max: Vec3::new(20.0, 17.0, 20.0),
            },
        ];
        let (yaw, pitch) = DEFAULT_ORBIT;
        for b in boxes {
            for (w, h) in [(800u32, 600u32), (600, 800), (256, 192)] {
                let cam = RenderCamera::framing(
                    &b,
                    yaw.to_radians(),
                    pitch.to_radians(),
                    DEFAULT_YFOV,
                    w as f32 / h as f32,
                );
                let (mut lo, mut hi) = (glam::Vec2::splat(f32::MAX), glam::Vec2::splat(f32::MIN));
                for c in b.corners() {
                    let (x, y, z) = cam.project(c, w, h).unwrap();
                    assert!(
                        x > 0.0 && x < w as f32 && y > 0.0 && y < h as f32,
                        "{c} -> {x} {y}"
                    );
                    assert!((0.0..1.0).contains(&z));
                    lo = lo.min(glam::Vec2::new(x, y));
                    hi = hi.max(glam::Vec2::new(x, y));
                }
                let fill = ((hi.x - lo.x) / w as f32).max((hi.y - lo.y) / h as f32);
                assert!(
                    (0.7..0.99).contains(&fill),
                    "{b:?} at {w}x{h}: fills {fill}"
                );
            }
        }
    }

    #[test]
    fn only_a_scene_with_nothing_to_frame_uses_its_camera_by_default() {
        use armature_scenegraph::{Mesh, MeshRef, Primitive, Transform};
        let mut scene = Scene::new();
        let cam = scene.spawn(None, Transform::IDENTITY).unwrap();
        scene
            .insert(
                cam,
                Camera {
                    name: None,
                    projection: persp(),
                },
            )
            .unwrap();
        scene.update();
        assert_eq!(default_scene_camera(&scene), Some(CameraSelector::Index(0)));
        let tri = scene.assets.meshes.insert(Mesh::from_primitive(
            None,
            Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]),
        ));
        let n = scene.spawn(None, Transform::IDENTITY).unwrap();
        scene.insert(n, MeshRef(tri)).unwrap();
        scene.update();
        assert_eq!(default_scene_camera(&scene), None, "a model to frame");
        assert_eq!(default_scene_camera(&Scene::new()), None, "no camera");
    }

    #[test]
    fn look_at_points_the_camera_at_the_target() {
        let cam = RenderCamera::look_at(
            Vec3::new(3.0, 4.0, 5.0),
            Vec3::ZERO,
            crate::camera::tests::persp(),
        );
        assert!(
            cam.forward()
                .abs_diff_eq(-Vec3::new(3.0, 4.0, 5.0).normalize(), 1e-5)
        );
        let v = cam.view().transform_point3(Vec3::ZERO);
        assert!(v.abs_diff_eq(
            Vec3::new(0.0, 0.0, -Vec3::new(3.0, 4.0, 5.0).length()),
            1e-4
        ));
    }

    pub(crate) fn persp() -> Projection {
        Projection::Perspective {
            yfov: 1.0,
            aspect_ratio: None,
            znear: 0.1,
            zfar: Some(100.0),
        }
    }

    #[test]
    fn selector_parses_numbers_as_indices() {
        assert_eq!(
            "2".parse::<CameraSelector>().unwrap(),
            CameraSelector::Index(2)
        );
        assert_eq!(
            "top".parse::<CameraSelector>().unwrap(),
            CameraSelector::Name("top".into())
        );
    }
}
