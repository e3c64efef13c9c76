//! Punctual lights (KHR_lights_punctual) as node components.
//!
//! Lights shine along their node's −Z axis (directional and spot); point and spot lights
//! sit at the node's origin.
//!
//! [`Light::validate`] holds the rules a usable light follows; every loader checks lights
//! with it.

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

/// Why a [`Light`] is unusable (see [`Light::validate`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LightError {
    /// A colour component that is NaN or infinite.
    #[error("the light colour {color} must be finite")]
    Color {
        /// The colour.
        color: Vec3,
    },
    /// An intensity that is negative, NaN or infinite.
    #[error("the light intensity {intensity} must be finite and ≥ 0")]
    Intensity {
        /// The intensity.
        intensity: f32,
    },
    /// A range that is not a finite distance above 0.
    #[error(
        "the light range {range} must be a finite distance above 0 (leave it out for an infinite range)"
    )]
    Range {
        /// The range.
        range: f32,
    },
    /// Spot cone angles outside 0 ≤ inner < outer ≤ π/2.
    #[error(
        "spot light cone angles must satisfy 0 ≤ inner < outer ≤ π/2 (inner {inner_cone_angle}, outer {outer_cone_angle})"
    )]
    ConeAngles {
        /// The inner cone angle, radians.
        inner_cone_angle: f32,
        /// The outer cone angle, radians.
        outer_cone_angle: f32,
    },
}

impl Light {
    /// Checks that the light can be drawn (KHR_lights_punctual's rules, and finiteness):
    /// a finite colour, a finite intensity `≥ 0`, a range (when given) finite and `> 0`,
    /// and for a spot light `0 ≤ inner_cone_angle < outer_cone_angle ≤ π/2`.
    ///
    /// ```
    /// use armature_scenegraph::{Light, LightKind};
    /// use armature_scenegraph::light::LightError;
    /// let mut l = Light { name: None, color: glam::Vec3::ONE, intensity: 2.0, range: None, kind: LightKind::Point };
    /// assert_eq!(l.validate(), Ok(()));
    /// l.range = Some(0.0);
    /// assert_eq!(l.validate(), Err(LightError::Range { range: 0.0 }));
    /// ```
    pub fn validate(&self) -> Result<(), LightError> {
        if !self.color.is_finite() {
            return Err(LightError::Color { color: self.color });
        }
        if !(self.intensity >= 0.0 && self.intensity.is_finite()) {
            return Err(LightError::Intensity {
                intensity: self.intensity,
            });
        }
        if let Some(range) = self.range.filter(|&r| !(r > 0.0 && r.is_finite())) {
            return Err(LightError::Range { range });
        }
        if let LightKind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } = self.kind
            && !(0.0 <= inner_cone_angle
                && inner_cone_angle < outer_cone_angle
                && outer_cone_angle <= std::f32::consts::FRAC_PI_2)
        {
            return Err(LightError::ConeAngles {
                inner_cone_angle,
                outer_cone_angle,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn light(kind: LightKind) -> Light {
        Light {
            name: None,
            color: Vec3::new(1.0, 0.5, 0.25),
            intensity: 3.0,
            range: Some(10.0),
            kind,
        }
    }

    fn spot(inner: f32, outer: f32) -> Light {
        light(LightKind::Spot {
            inner_cone_angle: inner,
            outer_cone_angle: outer,
        })
    }

    #[test]
    fn usable_lights_pass() {
        assert_eq!(light(LightKind::Directional).validate(), Ok(()));
        assert_eq!(light(LightKind::Point).validate(), Ok(()));
        assert_eq!(spot(0.0, std::f32::consts::FRAC_PI_2).validate(), Ok(()));
        let mut dark = light(LightKind::Point);
        dark.intensity = 0.0;
        dark.range = None;
        assert_eq!(dark.validate(), Ok(()));
    }

    #[test]
    fn colour_is_finite() {
        let mut l = light(LightKind::Point);
        l.color = Vec3::new(1.0, f32::NAN, 0.0);
        assert!(matches!(l.validate(), Err(LightError::Color { .. })));
        l.color = Vec3::new(f32::INFINITY, 0.0, 0.0);
        assert!(matches!(l.validate(), Err(LightError::Color { .. })));
    }

    #[test]
    fn intensity_is_finite_and_not_negative() {
        for i in [-0.5, f32::NAN, f32::INFINITY] {
            let mut l = light(LightKind::Directional);
            l.intensity = i;
            assert!(
                matches!(l.validate(), Err(LightError::Intensity { .. })),
                "{i}"
            );
        }
    }

    #[test]
    fn range_is_finite_and_positive() {
        for r in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            let mut l = light(LightKind::Point);
            l.range = Some(r);
            assert!(matches!(l.validate(), Err(LightError::Range { .. })), "{r}");
        }
    }

    #[test]
    fn spot_cones_are_ordered_and_at_most_a_right_angle() {
        for (inner, outer) in [
            (-0.1, 0.5),
            (0.5, 0.5),
            (0.6, 0.5),
            (0.1, 1.6),
            (f32::NAN, 0.5),
            (0.1, f32::NAN),
        ] {
            let e = spot(inner, outer).validate().unwrap_err();
            assert!(
                matches!(e, LightError::ConeAngles { .. }),
                "{inner} {outer}: {e:?}"
            );
        }
    }
}
