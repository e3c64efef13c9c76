//! The lights of a frame: the scene's KHR_lights_punctual lights placed by their nodes, or,
//! when the scene has none, a default studio rig placed relative to the camera.
//!
//! # The default rig
//!
//! Three directional lights whose directions are fixed in camera space (x right, y up,
//! the camera looking along −z), so the model is lit the same way from whatever side it
//! is seen, plus a hemisphere ambient term. Azimuths are measured from the view axis
//! (positive: to the camera's right), elevations above the camera's horizontal plane:
//!
//! | light | comes from | azimuth | elevation | intensity |
//! |---|---|---|---|---|
//! | key ([`KEY_INTENSITY`]) | upper left, in front of the model | −45° | 40° | 0.7 |
//! | fill ([`FILL_INTENSITY`]) | the right, low | 60° | 10° | 0.25 |
//! | rim ([`RIM_INTENSITY`]) | behind the model, upper left | −160° | 35° | 0.5 |
//!
//! The key light is the shadow caster ([`FrameLights::shadow_caster`]). The hemisphere
//! ambient blends [`SKY_AMBIENT`] (light from above, a slightly cool grey) into
//! [`GROUND_AMBIENT`] (from below, a dark warm grey) by the world-space normal's up
//! (+Y) component: `mix(ground, sky, n.y · 0.5 + 0.5)`, so even faces the directional
//! lights miss are told apart by which way they face. Intensities follow the shader's
//! units (a directional light of intensity 1 on a white Lambert surface facing it gives
//! white; see `shader.wgsl`): a white surface facing up and towards the key light stays
//! just below white, a face turned away from every light gets the ambient alone.
//!
//! # Files with lights
//!
//! A scene with its own lights is lit by them alone, as its author set them, plus a
//! small uniform ambient ([`SCENE_AMBIENT`], sky and ground alike) so faces none of its
//! lights reach are not pure black; its first directional light (in hierarchy order)
//! casts the shadow, and a scene with only point and spot lights casts none.

use armature_scenegraph::{Light, LightKind, Scene};
use bytemuck::{Pod, Zeroable};
use glam::{Vec3, Vec4};

use crate::camera::RenderCamera;

/// The most lights one frame uses; further lights (in hierarchy order) are ignored.
pub const MAX_LIGHTS: usize = 16;

/// Ambient light (sky and ground alike) when the scene brings its own lights.
pub const SCENE_AMBIENT: f32 = 0.08;
/// The default rig's ambient light from above (linear RGB).
pub const SKY_AMBIENT: Vec3 = Vec3::new(0.17, 0.18, 0.2);
/// The default rig's ambient light from below (linear RGB).
pub const GROUND_AMBIENT: Vec3 = Vec3::new(0.06, 0.055, 0.05);
/// Intensity of the default rig's key light.
pub const KEY_INTENSITY: f32 = 0.7;
/// Intensity of the default rig's fill light.
pub const FILL_INTENSITY: f32 = 0.25;
/// Intensity of the default rig's rim light.
pub const RIM_INTENSITY: f32 = 0.5;
/// (azimuth, elevation) in degrees of the key, fill and rim lights (see the module docs).
pub const RIG_ANGLES: [(f32, f32); 3] = [(-45.0, 40.0), (60.0, 10.0), (-160.0, 35.0)];

/// One light as the shader reads it (64 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuLight {
    /// xyz: world position; w: range (0: infinite).
    pub position: [f32; 4],
    /// xyz: the direction the light travels; w: kind (0 directional, 1 point, 2 spot).
    pub direction: [f32; 4],
    /// rgb: colour × intensity.
    pub color: [f32; 4],
    /// x: spot angle scale, y: spot angle offset.
    pub cone: [f32; 4],
}

impl GpuLight {
    /// A light of `light`'s kind at `position` shining along `direction` (unit).
    pub fn new(light: &Light, position: Vec3, direction: Vec3) -> Self {
        let (kind, cone) = match light.kind {
            LightKind::Directional => (0.0, [0.0; 4]),
            LightKind::Point => (1.0, [0.0; 4]),
            LightKind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                // KHR_lights_punctual's recommended smooth falloff between the cones.
                let cos_outer = outer_cone_angle.cos();
                let scale = 1.0 / (inner_cone_angle.cos() - cos_outer).max(1e-3);
                (2.0, [scale, -cos_outer * scale, 0.0, 0.0])
            }
        };
        GpuLight {
            position: position
                .extend(light.range.unwrap_or(0.0).max(0.0))
                .to_array(),
            direction: direction.extend(kind).to_array(),
            color: (light.color * light.intensity.max(0.0))
                .extend(0.0)
                .to_array(),
            cone,
        }
    }
}

/// The lights of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameLights {
    /// Ambient light arriving from above (linear RGB), for normals pointing +Y.
    pub sky: Vec3,
    /// Ambient light arriving from below (linear RGB), for normals pointing −Y.
    pub ground: Vec3,
    /// Up to [`MAX_LIGHTS`] lights.
    pub lights: Vec<GpuLight>,
    /// The scene had no lights and the default rig (key, fill, rim) is used.
    pub default_rig: bool,
    /// The index in `lights` of the directional light that casts the shadow (the rig's
    /// key light, or the scene's first directional light); `None` when there is none.
    pub shadow_caster: Option<usize>,
}

/// The direction a rig light at `azimuth`, `elevation` (degrees, see the module docs)
/// comes from, in camera space (unit, pointing from the model towards the light).
pub fn rig_direction_in_camera(azimuth: f32, elevation: f32) -> Vec3 {
    let (a, e) = (azimuth.to_radians(), elevation.to_radians());
    Vec3::new(a.sin() * e.cos(), e.sin(), a.cos() * e.cos())
}

/// The default rig for `camera`: key, fill and rim directional lights (in this order),
/// their travel directions turned with the camera.
pub fn default_rig(camera: &RenderCamera) -> Vec<GpuLight> {
    [KEY_INTENSITY, FILL_INTENSITY, RIM_INTENSITY]
        .into_iter()
        .zip(RIG_ANGLES)
        .map(|(intensity, (azimuth, elevation))| {
            let light = Light {
                name: None,
                color: Vec3::ONE,
                intensity,
                range: None,
                kind: LightKind::Directional,
            };
            let from = camera.rotation * rig_direction_in_camera(azimuth, elevation);
            GpuLight::new(&light, camera.position, -from.normalize())
        })
        .collect()
}

/// Collects the scene's lights (placed by their nodes' last propagated world matrices), or
/// the default rig for `camera` when there are none. Visits only the nodes that have a
/// [`Light`]; when there are more than [`MAX_LIGHTS`], the first in hierarchy order win.
pub fn collect(scene: &Scene, camera: &RenderCamera) -> FrameLights {
    let mut placed: Vec<(usize, &Light, glam::Affine3A)> = scene
        .iter::<Light>()
        .filter_map(|(id, light)| {
            let order = scene.frame().index_of(id)?;
            Some((order, light, scene.world(id).ok()?))
        })
        .collect();
    placed.sort_unstable_by_key(|&(order, ..)| order);
    let mut lights = Vec::with_capacity(placed.len().min(MAX_LIGHTS));
    let mut shadow_caster = None;
    for (_, light, world) in placed.into_iter().take(MAX_LIGHTS) {
        let direction = Vec3::from(world.matrix3 * glam::Vec3A::NEG_Z).normalize_or(Vec3::NEG_Z);
        if shadow_caster.is_none() && light.kind == LightKind::Directional {
            shadow_caster = Some(lights.len());
        }
        lights.push(GpuLight::new(light, world.translation.into(), direction));
    }
    if lights.is_empty() {
        FrameLights {
            sky: SKY_AMBIENT,
            ground: GROUND_AMBIENT,
            lights: default_rig(camera),
            default_rig: true,
            shadow_caster: Some(0),
        }
    } else {
        FrameLights {
            sky: Vec3::splat(SCENE_AMBIENT),
            ground: Vec3::splat(SCENE_AMBIENT),
            lights,
            default_rig: false,
            shadow_caster,
        }
    }
}

impl FrameLights {
    /// The ambient light a surface with world-space unit normal `n` receives: the shader's
    /// hemisphere term.
    pub fn ambient_at(&self, n: Vec3) -> Vec3 {
        self.ground.lerp(self.sky, n.y * 0.5 + 0.5)
    }

    /// The travel direction of the shadow-casting light, if any.
    pub fn shadow_direction(&self) -> Option<Vec3> {
        let l = self.lights.get(self.shadow_caster?)?;
        Some(Vec3::from_slice(&l.direction[..3]))
    }
}

/// Packs the sky ambient and the light count as the shader's `ambient` field.
pub(crate) fn ambient_field(l: &FrameLights) -> Vec4 {
    l.sky.extend(l.lights.len().min(MAX_LIGHTS) as f32)
}

/// Packs the ground ambient and the shadow caster's index (−1: none) as the shader's
/// `ground` field.
pub(crate) fn ground_field(l: &FrameLights) -> Vec4 {
    l.ground.extend(l.shadow_caster.map_or(-1.0, |i| i as f32))
}

#[cfg(test)]
mod tests {
    use super::*;
    use armature_scenegraph::Transform;
    use glam::Quat;

    #[test]
    fn lights_shine_along_their_nodes_negative_z() {
        let mut scene = Scene::new();
        let n = scene
            .spawn(
                None,
                Transform::from_translation(Vec3::new(1.0, 2.0, 3.0))
                    .with_rotation(Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2)),
            )
            .unwrap();
        scene
            .insert(
                n,
                Light {
                    name: None,
                    color: Vec3::new(1.0, 0.5, 0.25),
                    intensity: 2.0,
                    range: Some(10.0),
                    kind: LightKind::Spot {
                        inner_cone_angle: 0.0,
                        outer_cone_angle: std::f32::consts::FRAC_PI_4,
                    },
                },
            )
            .unwrap();
        scene.update();
        let cam = RenderCamera::look_at(
            Vec3::Z * 5.0,
            Vec3::ZERO,
            armature_scenegraph::Projection::Orthographic {
                xmag: 1.0,
                ymag: 1.0,
                znear: 0.1,
                zfar: 10.0,
            },
        );
        let l = collect(&scene, &cam);
        assert!(!l.default_rig);
        assert_eq!(l.shadow_caster, None, "a spot light casts no shadow");
        let g = l.lights[0];
        assert_eq!(g.position, [1.0, 2.0, 3.0, 10.0]);
        assert!(Vec3::from_slice(&g.direction[..3]).abs_diff_eq(Vec3::NEG_Y, 1e-6));
        assert_eq!(g.direction[3], 2.0);
        assert_eq!(g.color, [2.0, 1.0, 0.5, 0.0]);
        // Full strength on the axis (cd = 1), zero at the outer cone.
        let at = |cd: f32| (cd * g.cone[0] + g.cone[1]).clamp(0.0, 1.0);
        assert!((at(1.0) - 1.0).abs() < 1e-5);
        assert!(at(std::f32::consts::FRAC_PI_4.cos()).abs() < 1e-5);
    }

    /// Lambert diffuse of a white surface with normal `n` under `l` (shader units).
    fn white_lambert(l: &FrameLights, n: Vec3) -> f32 {
        let direct: f32 = l
            .lights
            .iter()
            .map(|g| g.color[0] * n.dot(-Vec3::from_slice(&g.direction[..3])).max(0.0))
            .sum();
        direct + l.ambient_at(n).x
    }

    #[test]
    fn the_default_rig_turns_with_the_camera_and_tells_faces_apart() {
        let (yaw, pitch) = crate::camera::DEFAULT_ORBIT;
        let rotation = crate::camera::orbit_rotation(yaw.to_radians(), pitch.to_radians());
        let cam = RenderCamera {
            rotation,
            position: rotation * Vec3::Z * 10.0,
            projection: armature_scenegraph::Projection::Orthographic {
                xmag: 1.0,
                ymag: 1.0,
                znear: 0.1,
                zfar: 20.0,
            },
        };
        let l = collect(&Scene::new(), &cam);
        assert!(l.default_rig);
        assert_eq!(l.shadow_caster, Some(0), "the key light casts");
        assert_eq!(l.lights.len(), 3);
        // The key light comes from the camera's upper left, in front of the model: in
        // camera space (−sin45°·cos40°, sin40°, cos45°·cos40°).
        let key_from_cam = rotation.inverse() * -l.shadow_direction().unwrap();
        let c40 = 40f32.to_radians().cos();
        let expected = Vec3::new(
            -0.5f32.sqrt() * c40,
            40f32.to_radians().sin(),
            0.5f32.sqrt() * c40,
        );
        assert!(key_from_cam.abs_diff_eq(expected, 1e-5), "{key_from_cam}");
        let intensities: Vec<f32> = l.lights.iter().map(|g| g.color[0]).collect();
        assert_eq!(intensities, [KEY_INTENSITY, FILL_INTENSITY, RIM_INTENSITY]);
        // Hemisphere: sky straight up, ground straight down, their mean sideways.
        assert_eq!(l.ambient_at(Vec3::Y), SKY_AMBIENT);
        assert_eq!(l.ambient_at(Vec3::NEG_Y), GROUND_AMBIENT);
        assert!(
            l.ambient_at(Vec3::X)
                .abs_diff_eq((SKY_AMBIENT + GROUND_AMBIENT) * 0.5, 1e-6)
        );
        // The faces of a white box seen from the default orbit: the top is brightest and
        // stays below white; the two side faces the camera sees differ clearly.
        let top = white_lambert(&l, Vec3::Y);
        let front = white_lambert(&l, rotation * Vec3::Z); // facing the camera
        let left = white_lambert(&l, (rotation * Vec3::NEG_X).with_y(0.0).normalize());
        let right = white_lambert(&l, (rotation * Vec3::X).with_y(0.0).normalize());
        assert!(top > 0.8 && top < 1.0, "top {top}");
        assert!((left - right).abs() > 0.1, "left {left}, right {right}");
        assert!(front < top && front > 0.4, "front {front}");
        // Turning the camera turns the rig: the key light stays at the same place in view.
        let turned = RenderCamera {
            rotation: Quat::from_rotation_y(2.0) * rotation,
            ..cam
        };
        let t = collect(&Scene::new(), &turned);
        let key_turned = turned.rotation.inverse() * -t.shadow_direction().unwrap();
        assert!(key_turned.abs_diff_eq(expected, 1e-5));
    }

    /// More lights than the shader takes: the first in hierarchy order are kept, whatever
    /// order the nodes were created in.
    #[test]
    fn the_first_lights_in_hierarchy_order_are_kept() {
        let mut scene = Scene::new();
        let first_root = scene.spawn(None, Transform::IDENTITY).unwrap();
        let point = || Light {
            name: None,
            color: Vec3::ONE,
            intensity: 1.0,
            range: None,
            kind: LightKind::Point,
        };
        // Spawned later, but under the first root: these come first in hierarchy order.
        for i in 0..MAX_LIGHTS + 4 {
            let n = scene
                .spawn(
                    None,
                    Transform::from_translation(Vec3::X * (100 + i) as f32),
                )
                .unwrap();
            scene.insert(n, point()).unwrap();
        }
        for i in 0..4 {
            let n = scene
                .spawn(
                    Some(first_root),
                    Transform::from_translation(Vec3::X * i as f32),
                )
                .unwrap();
            scene.insert(n, point()).unwrap();
        }
        scene.update();
        let cam = RenderCamera::look_at(
            Vec3::Z * 5.0,
            Vec3::ZERO,
            armature_scenegraph::Projection::Orthographic {
                xmag: 1.0,
                ymag: 1.0,
                znear: 0.1,
                zfar: 10.0,
            },
        );
        let l = collect(&scene, &cam);
        assert_eq!(l.lights.len(), MAX_LIGHTS);
        let xs: Vec<f32> = l.lights.iter().map(|g| g.position[0]).collect();
        let mut expected: Vec<f32> = (0..4).map(|i| i as f32).collect();
        expected.extend((0..MAX_LIGHTS - 4).map(|i| (100 + i) as f32));
        assert_eq!(xs, expected);
    }
}
