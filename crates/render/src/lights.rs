//! The lights of a frame: the scene's KHR_lights_punctual lights placed by their nodes, or a
//! default headlight with ambient light when the scene has none.

use armature_scenegraph::{Light, LightKind, Scene};
use bytemuck::{Pod, Zeroable};
use glam::{Vec3, Vec4};

use crate::camera::RenderCamera;

/// The most lights one frame uses; further lights (in hierarchy order) are ignored.
pub const MAX_LIGHTS: usize = 16;

/// Ambient light when the scene brings its own lights.
pub const SCENE_AMBIENT: f32 = 0.08;
/// Ambient light with the default headlight.
pub const DEFAULT_AMBIENT: f32 = 0.25;
/// Intensity of the default headlight.
pub const HEADLIGHT_INTENSITY: f32 = 0.8;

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
    /// Ambient light (linear RGB).
    pub ambient: Vec3,
    /// Up to [`MAX_LIGHTS`] lights.
    pub lights: Vec<GpuLight>,
    /// The scene had no lights and the headlight is used.
    pub headlight: bool,
}

/// The headlight's direction in camera space: along the view axis, tilted down a little
/// (as if mounted above the lens) so faces square to the view are not all equally bright.
pub fn headlight_direction(camera: &RenderCamera) -> Vec3 {
    (camera.rotation * Vec3::new(0.0, -0.25, -1.0)).normalize()
}

/// Collects the scene's lights (placed by their nodes' last propagated world matrices), or
/// the headlight for `camera` when there are none. Visits only the nodes that have a
/// [`Light`]; when there are more than [`MAX_LIGHTS`], the first in hierarchy order win.
pub fn collect(scene: &Scene, camera: &RenderCamera) -> FrameLights {
    let mut placed: Vec<(usize, &Light, glam::Affine3A)> = scene
        .iter::<Light>()
        .filter_map(|(id, light)| {
            let order = scene.dense_index(id).ok()??;
            Some((order, light, scene.world(id).ok()?))
        })
        .collect();
    placed.sort_unstable_by_key(|&(order, ..)| order);
    let mut lights = Vec::with_capacity(placed.len().min(MAX_LIGHTS));
    for (_, light, world) in placed.into_iter().take(MAX_LIGHTS) {
        let direction = Vec3::from(world.matrix3 * glam::Vec3A::NEG_Z).normalize_or(Vec3::NEG_Z);
        lights.push(GpuLight::new(light, world.translation.into(), direction));
    }
    if lights.is_empty() {
        let head = Light {
            name: None,
            color: Vec3::ONE,
            intensity: HEADLIGHT_INTENSITY,
            range: None,
            kind: LightKind::Directional,
        };
        FrameLights {
            ambient: Vec3::splat(DEFAULT_AMBIENT),
            lights: vec![GpuLight::new(
                &head,
                camera.position,
                headlight_direction(camera),
            )],
            headlight: true,
        }
    } else {
        FrameLights {
            ambient: Vec3::splat(SCENE_AMBIENT),
            lights,
            headlight: false,
        }
    }
}

/// Packs ambient light and light count as the shader's `ambient` field.
pub(crate) fn ambient_field(l: &FrameLights) -> Vec4 {
    l.ambient.extend(l.lights.len().min(MAX_LIGHTS) as f32)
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
        assert!(!l.headlight);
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
