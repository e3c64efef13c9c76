//! Errors of joints, robots and inverse kinematics.

use armature_scenegraph::{NodeId, SceneError};

/// Why a joint operation or a kinematic query was rejected. A rejected operation leaves
/// the joint, robot or scene exactly as it was.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// A joint axis of zero length, NaN or infinity.
    #[error(
        "joint {joint:?}: the axis {} cannot be normalised (zero length or NaN)",
        tuple(axis)
    )]
    BadAxis {
        /// The joint's name.
        joint: String,
        /// The axis given.
        axis: [f32; 3],
    },
    /// A joint anchor with a NaN or infinite coordinate.
    #[error("joint {joint:?}: the anchor {} must be finite", tuple(anchor))]
    BadAnchor {
        /// The joint's name.
        joint: String,
        /// The anchor given.
        anchor: [f32; 3],
    },
    /// Limits with `lower > upper`, NaN, or limits on a joint type that has none.
    #[error("joint {joint:?}: invalid limits [{lower}, {upper}]: {reason}")]
    BadLimits {
        /// The joint's name.
        joint: String,
        /// The lower limit given.
        lower: f32,
        /// The upper limit given.
        upper: f32,
        /// What is wrong.
        reason: &'static str,
    },
    /// A position vector of the wrong length for the joint type.
    #[error("joint {joint:?} ({kind}) takes {expected} position value(s), got {got}")]
    PositionLength {
        /// The joint's name.
        joint: String,
        /// The joint type.
        kind: &'static str,
        /// How many values it takes.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// A NaN or infinite position, or a zero quaternion for a floating joint.
    #[error("joint {joint:?}: position {} is not valid: {reason}", tuple(values))]
    BadPosition {
        /// The joint's name.
        joint: String,
        /// The values given.
        values: Vec<f32>,
        /// What is wrong.
        reason: &'static str,
    },
    /// A position outside the joint's limits (the checked setters).
    #[error("joint {joint:?}: position {value} is outside the limits [{lower}, {upper}]")]
    OutOfLimits {
        /// The joint's name.
        joint: String,
        /// The value given.
        value: f32,
        /// The lower limit.
        lower: f32,
        /// The upper limit.
        upper: f32,
    },
    /// A robot's whole position vector has the wrong length.
    #[error("the robot has {expected} independent position values, got {got}")]
    PositionsLength {
        /// The robot's number of independent position values.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// A mimic relation that cannot be used.
    #[error("joint {joint:?}: bad mimic relation: {reason}")]
    BadMimic {
        /// The mimic joint's name.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// No joint of that name in the robot.
    #[error("no joint named {0:?} in the robot")]
    UnknownJoint(String),
    /// A [`JointId`](crate::JointId) past the joints its node carries.
    #[error("the node of joint {first:?} carries {count} joint(s): it has no joint #{index}")]
    NoStackedJoint {
        /// The name of the node's first joint.
        first: String,
        /// The index asked for.
        index: usize,
        /// How many joints the node carries.
        count: usize,
    },
    /// A joint that cannot be stacked onto a node's joints.
    #[error("joint {joint:?} cannot be stacked onto a node's joints: {reason}")]
    BadStack {
        /// The joint's name.
        joint: String,
        /// Why not.
        reason: &'static str,
    },
    /// No link of that name (or index) in the robot.
    #[error("no link {0} in the robot")]
    UnknownLink(String),
    /// The node is not one of the robot's links.
    #[error("node {0} is not a link of this robot")]
    NotALink(NodeId),
    /// IK was asked for a chain whose tip is not below its base.
    #[error(
        "link {tip:?} is not a descendant of link {base:?}: there is no serial chain between them"
    )]
    NotAChain {
        /// The base link's name.
        base: String,
        /// The tip link's name.
        tip: String,
    },
    /// A singular frame had to be inverted (a zero scale in a link's origin).
    #[error("the frame of link {0:?} is singular (a zero scale?) and cannot be inverted")]
    Singular(String),
    /// An IK target with NaN or infinite entries.
    #[error("the IK target has NaN or infinite entries")]
    BadTarget,
    /// A [`JointIndex`](crate::JointIndex) used on a scene whose joints no longer match
    /// it (or on another scene): build a new index.
    #[error("the joint index is out of date ({0}): build a new JointIndex")]
    StaleJointIndex(String),
    /// A robot's base frame with NaN or infinite entries.
    #[error("the robot's base frame has NaN or infinite entries")]
    BadBase,
    /// The scene's joint component on a robot's link is not of the kind the robot was
    /// built with (the scene changed since; build the robot again).
    #[error(
        "node {node}: the scene's joint is {found}, the robot was built with {expected}: rebuild the robot"
    )]
    JointKindChanged {
        /// The link's node.
        node: NodeId,
        /// The kind the robot was built with.
        expected: &'static str,
        /// The kind in the scene now.
        found: &'static str,
    },
    /// A scene operation failed.
    /// An [`IkOptions`](crate::IkOptions) field out of its range (a NaN or negative
    /// damping or tolerance, a NaN or non-positive `max_step`).
    #[error("IK option {option} = {value} is not valid: it must be {expected}")]
    BadIkOption {
        /// The field's name.
        option: &'static str,
        /// Its value.
        value: f32,
        /// What it must be.
        expected: &'static str,
    },
    /// The scene refused the operation (a stale or foreign node id, a value it cannot hold).
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// Numbers as messages write them: `(0, 0, 1)` (Rust's shortest float text, no `Debug`
/// brackets).
fn tuple(values: &[f32]) -> String {
    let parts: Vec<String> = values.iter().map(f32::to_string).collect();
    format!("({})", parts.join(", "))
}

impl KinematicsError {
    /// The refusal to set the mimic joint `joint` directly, naming the joint it follows
    /// (`leader`, when known) as the one to set instead.
    pub(crate) fn mimic_is_not_set(joint: &str, leader: Option<&str>) -> Self {
        KinematicsError::BadMimic {
            joint: joint.to_owned(),
            reason: match leader {
                Some(l) => format!("it mimics {l:?} and follows it; set {l:?} instead"),
                None => "a mimic joint follows its leader; set the leader instead".to_owned(),
            },
        }
    }
}
