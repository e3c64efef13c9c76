//! Punctual lights (KHR_lights_punctual) as node components.
//!
//! Lights shine along their node's −Z axis (directional and spot); point and spot lights
//! sit at the node's origin.

use glam::Vec3;

/// The kind of light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Parallel rays along the node's −Z, intensity in lux.
    Directional,
    /// From the node's origin in all directions, intensity in candela.
    Point,
    /// A cone along the node's −Z, intensity in candela.
    Spot {
        /// Angle from the axis where the falloff starts, radians.
        inner_cone_angle: f32,
        /// Angle from the axis where the light ends, radians (≤ π/2).
        outer_cone_angle: f32,
    },
}

/// Component: a light on a node.
#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    /// The light's name.
    pub name: Option<String>,
    /// Linear RGB colour.
    pub color: Vec3,
    /// Brightness (lux for directional lights, candela otherwise).
    pub intensity: f32,
    /// Distance where the light's influence ends; `None`: infinite.
    pub range: Option<f32>,
    /// Directional, point or spot.
    pub kind: LightKind,
}
