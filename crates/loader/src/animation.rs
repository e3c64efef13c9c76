//! Animation data: keyframe channels targeting node translation, rotation, scale and
//! morph weights, as any loader produces them. Playback (sampling, blending) is a
//! separate system; the glTF reader is `gltf::animation`.

use armature_scenegraph::NodeId;
use glam::{Quat, Vec3};

/// How values between keyframes are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Interpolation {
    /// Hold the previous keyframe's value.
    Step,
    /// Linear interpolation (spherical for rotations).
    Linear,
    /// Cubic Hermite spline; every keyframe stores in-tangent, value, out-tangent.
    CubicSpline,
}

/// The values of a channel, one per keyframe (three per keyframe for
/// [`Interpolation::CubicSpline`]: in-tangent, value, out-tangent).
#[derive(Clone, Debug, PartialEq)]
pub enum Keyframes {
    /// Translations.
    Translation(Vec<Vec3>),
    /// Rotations (not normalised: cubic tangents are not unit quaternions).
    Rotation(Vec<Quat>),
    /// Scales.
    Scale(Vec<Vec3>),
    /// Morph target weights, `targets` values per keyframe, flattened.
    Weights {
        /// The number of morph targets (weights per keyframe value).
        targets: usize,
        /// All weights.
        values: Vec<f32>,
    },
}

/// One animated property of one node.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// The target node (file index).
    pub target: usize,
    /// The target's scene node (`None` when it is not in the loaded scene).
    pub node: Option<NodeId>,
    /// How to interpolate.
    pub interpolation: Interpolation,
    /// Keyframe times in seconds, increasing.
    pub times: Vec<f32>,
    /// Keyframe values.
    pub values: Keyframes,
}

/// An animation: channels played together.
#[derive(Clone, Debug, PartialEq)]
pub struct Animation {
    /// The animation's name.
    pub name: Option<String>,
    /// Its channels.
    pub channels: Vec<Channel>,
    /// The last keyframe time over all channels.
    pub duration: f32,
}
