//! The error type of samplers, clips, bindings, the player and trajectories.

use armature_kinematics::KinematicsError;
use armature_scenegraph::{NodeId, SceneError};

use crate::property::Property;

/// Why an animation operation was rejected. A rejected operation changes nothing (no
/// sampler, clip, player state or scene is modified).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AnimationError {
    /// A sampler without keyframes.
    #[error("a sampler needs at least one keyframe; this one has no times")]
    NoKeys,
    /// A keyframe time that is NaN or infinite.
    #[error("keyframe {index}: time {time} is not a finite number of seconds")]
    NonFiniteTime {
        /// The keyframe (0-based).
        index: usize,
        /// The time given.
        time: f32,
    },
    /// A keyframe time not after the previous one.
    #[error(
        "keyframe {index}: time {time} is not after the previous key's {previous}: keyframe times must be strictly increasing"
    )]
    TimesNotIncreasing {
        /// The keyframe (0-based).
        index: usize,
        /// The previous key's time.
        previous: f32,
        /// This key's time.
        time: f32,
    },
    /// The number of values does not fit the number of keys.
    #[error(
        "{got} values for {keys} keyframes of {width} number(s) each{}: expected {expected}",
        if *cubic { " (CUBICSPLINE stores in-tangent, value, out-tangent per key)" } else { "" }
    )]
    ValueCount {
        /// Keyframes.
        keys: usize,
        /// Numbers per value.
        width: usize,
        /// `true` for CUBICSPLINE (three values per key).
        cubic: bool,
        /// Numbers expected.
        expected: usize,
        /// Numbers given.
        got: usize,
    },
    /// A caller-provided output slice of the wrong length.
    #[error("the output slice has {got} numbers, but the sampler's values have {expected}")]
    OutputLength {
        /// The sampler's value width.
        expected: usize,
        /// The slice's length.
        got: usize,
    },
    /// A value of zero width (a weights sampler for zero morph targets).
    #[error("a sampler's values must have at least one number each")]
    ZeroWidth,
    /// A NaN or infinite keyframe value.
    #[error("keyframe {key}: value {value} is NaN or infinite")]
    NonFiniteValue {
        /// The keyframe (0-based).
        key: usize,
        /// The value.
        value: f32,
    },
    /// A rotation keyframe that cannot be normalised.
    #[error("keyframe {key}: the rotation quaternion has zero length; it is no rotation")]
    ZeroQuaternion {
        /// The keyframe (0-based).
        key: usize,
    },
    /// A sampler whose value kind does not fit the channel's property.
    #[error("a {property} channel needs {needs}, but the sampler holds {got}")]
    WrongValueKind {
        /// The channel's property.
        property: Property,
        /// What the property needs.
        needs: &'static str,
        /// What the sampler holds.
        got: String,
    },
    /// Two channels of one clip animate the same property of the same node.
    #[error(
        "clip {clip:?}: channels {first} and {second} both animate the {property} of node {node}; keep one"
    )]
    DuplicateChannel {
        /// The clip's name.
        clip: String,
        /// The node.
        node: NodeId,
        /// The property.
        property: Property,
        /// The first channel (0-based).
        first: usize,
        /// The second channel.
        second: usize,
    },
    /// A channel whose target is not in the scene (stale or foreign id).
    #[error("clip {clip:?}, channel {channel}: its target cannot be used: {source}")]
    BadTarget {
        /// The clip's name.
        clip: String,
        /// The channel (0-based).
        channel: usize,
        /// What the scene said.
        source: SceneError,
    },
    /// A joint-position channel on a node without a movable joint, or of the wrong width.
    #[error("clip {clip:?}, channel {channel}: node {node} {reason}")]
    BadJointChannel {
        /// The clip's name.
        clip: String,
        /// The channel (0-based).
        channel: usize,
        /// The target node.
        node: NodeId,
        /// What is wrong.
        reason: String,
    },
    /// Transform channels and a joint channel on one node (the joint writes the node's
    /// local transform, so one of them would be lost).
    #[error(
        "node {node} has both a joint-position channel and translation/rotation/scale channels; animate the joint or the transform, not both"
    )]
    ConflictingChannels {
        /// The node.
        node: NodeId,
    },
    /// Weights channels of different widths on one node.
    #[error(
        "node {node}: weights channels with {first} and {second} morph targets; every weights channel of a node must have as many values as the node has targets"
    )]
    WeightsWidth {
        /// The node.
        node: NodeId,
        /// The width seen first.
        first: usize,
        /// The other width.
        second: usize,
    },
    /// A clip index past the player's clips.
    #[error("there is no clip {index}: the player has {len}")]
    NoSuchClip {
        /// The index asked for.
        index: usize,
        /// How many clips there are.
        len: usize,
    },
    /// A layer id past the player's layers.
    #[error("there is no layer {index}: the player has {len}")]
    NoSuchLayer {
        /// The index asked for.
        index: usize,
        /// How many layers there are.
        len: usize,
    },
    /// A weight, speed, time or fade duration that is not usable.
    #[error("{what} must be {requirement}, got {value}")]
    BadParameter {
        /// Which parameter.
        what: &'static str,
        /// What it must be.
        requirement: &'static str,
        /// The value given.
        value: f32,
    },
    /// A node of the binding was despawned since the player was built.
    #[error("node {node} animated by the player no longer exists: {source}; build a new player")]
    TargetGone {
        /// The node.
        node: NodeId,
        /// What the scene said.
        source: SceneError,
    },
    /// The scene's joints were added, removed or re-wired since the player was built.
    #[error("the scene's joints changed since the player was built ({reason}): build a new player")]
    JointsChanged {
        /// What changed.
        reason: String,
    },
    /// A dense binding needs the scene's dense order, which is out of date.
    #[error(
        "the scene's dense order is out of date (never updated, or a spawn, despawn or re-link since the last update): call Scene::update() first, then bind"
    )]
    OrderOutOfDate,
    /// A scene operation failed.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A joint operation failed.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// A malformed CSV trajectory.
    #[error("trajectory line {line}{}: {reason}", column.map(|c| format!(", column {c}")).unwrap_or_default())]
    Trajectory {
        /// The 1-based line of the file.
        line: usize,
        /// The 1-based column (field), where one is to blame.
        column: Option<usize>,
        /// What is wrong and what to do.
        reason: String,
    },
    /// A trajectory value outside its joint's limits.
    #[error(
        "trajectory line {line}, column {column}: joint {joint:?} position {value} is outside its limits [{lower}, {upper}]"
    )]
    OutOfLimits {
        /// The 1-based line.
        line: usize,
        /// The 1-based column.
        column: usize,
        /// The joint's name.
        joint: String,
        /// The value.
        value: f32,
        /// The lower limit.
        lower: f32,
        /// The upper limit.
        upper: f32,
    },
}

/// Shorthand for `Result<T, AnimationError>`.
pub type Result<T, E = AnimationError> = std::result::Result<T, E>;
