//! KHR_lights_punctual: directional, point and spot lights as [`Light`] components.

use armature_scenegraph::light::LightError;
use armature_scenegraph::{Light, LightKind};
use glam::Vec3;
use gltf::khr_lights_punctual::Kind;

/// Converts a light; `Err` when its parameters break a rule of [`Light::validate`]
/// (reported as a warning by the caller).
pub fn convert(l: &gltf::khr_lights_punctual::Light<'_>) -> Result<Light, LightError> {
    let kind = match l.kind() {
        Kind::Directional => LightKind::Directional,
        Kind::Point => LightKind::Point,
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => LightKind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        },
    };
    let light = Light {
        name: l.name().map(str::to_owned),
        color: Vec3::from_array(l.color()),
        intensity: l.intensity(),
        range: l.range(),
        kind,
    };
    light.validate()?;
    Ok(light)
}
