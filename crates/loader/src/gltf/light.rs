//! KHR_lights_punctual: directional, point and spot lights as [`Light`] components.

use armature_scenegraph::{Light, LightKind};
use glam::Vec3;
use gltf::khr_lights_punctual::Kind;

/// Converts a light; `Err` with a reason when its parameters are unusable (reported as
/// a warning by the caller).
pub fn convert(l: &gltf::khr_lights_punctual::Light<'_>) -> Result<Light, String> {
    let color = Vec3::from_array(l.color());
    let intensity = l.intensity();
    if !color.is_finite() || !intensity.is_finite() || intensity < 0.0 {
        return Err(format!(
            "colour {color} and intensity {intensity} must be finite and non-negative"
        ));
    }
    if let Some(r) = l.range().filter(|&r| !crate::gltf::camera::positive(r)) {
        return Err(format!("range {r} must be positive"));
    }
    let kind = match l.kind() {
        Kind::Directional => LightKind::Directional,
        Kind::Point => LightKind::Point,
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let half_pi = std::f32::consts::FRAC_PI_2;
            if !(0.0 <= inner_cone_angle
                && inner_cone_angle < outer_cone_angle
                && outer_cone_angle <= half_pi)
            {
                return Err(format!(
                    "spot cone angles inner {inner_cone_angle} and outer {outer_cone_angle} must satisfy 0 ≤ inner < outer ≤ π/2"
                ));
            }
            LightKind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            }
        }
    };
    Ok(Light {
        name: l.name().map(str::to_owned),
        color,
        intensity,
        range: l.range(),
        kind,
    })
}
