//! The error type of scene operations.

use crate::NodeId;

/// Why a scene operation was rejected. A rejected operation leaves the scene exactly as
/// it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// The id names a node that was despawned (or never existed in this scene's slots).
    #[error("node {0} no longer exists (it was despawned); ids of despawned nodes stay invalid")]
    StaleNode(NodeId),
    /// The id was issued by a different scene.
    #[error("node {0} belongs to a different scene; use ids only with the scene that created them")]
    ForeignNode(NodeId),
    /// The requested parent is the node itself or one of its descendants.
    #[error(
        "cannot put node {child} under {parent}: {parent} is {child} itself or one of its descendants, which would make a cycle"
    )]
    Cycle {
        /// The node being moved.
        child: NodeId,
        /// The parent it was to be put under.
        parent: NodeId,
    },
    /// The node has no component of the requested type.
    #[error("node {node} has no {component} component")]
    MissingComponent {
        /// The node asked for.
        node: NodeId,
        /// The component's Rust type name.
        component: &'static str,
    },
    /// A transform with NaN or infinite entries, a zero-length rotation quaternion or a
    /// matrix whose last row is not `(0, 0, 0, 1)`.
    #[error("invalid transform{}: {reason}", node.map(|n| format!(" for node {n}")).unwrap_or_default())]
    InvalidTransform {
        /// The node whose transform was being set, if any.
        node: Option<NodeId>,
        /// What is wrong with it.
        reason: String,
    },
    /// A matrix that had to be inverted is singular (a zero scale somewhere above or at the
    /// node).
    #[error("cannot {operation} for node {node}: {what} is singular (a zero scale?)")]
    Singular {
        /// The node the operation was for.
        node: NodeId,
        /// What was being computed, e.g. "set the world transform".
        operation: &'static str,
        /// Which matrix was singular, e.g. "the parent's world matrix".
        what: &'static str,
    },
    /// `find_path` found no node for a path segment.
    #[error("no node at path {path:?}: segment {segment:?} not found")]
    PathNotFound {
        /// The full path asked for.
        path: String,
        /// The first segment that matched no node.
        segment: String,
    },
    /// The node was spawned after the last [`Scene::update`](crate::Scene::update), so
    /// there is no propagated world matrix for it yet.
    #[error(
        "node {0} was spawned after the last update: call Scene::update() first, or use Scene::compute_world for a fresh value"
    )]
    NotPropagated(NodeId),
    /// A sibling position past the end of the sibling list.
    #[error("position {index} is out of range: there are {len} siblings")]
    IndexOutOfRange {
        /// The requested position.
        index: usize,
        /// The number of siblings.
        len: usize,
    },
    /// A [`NodeBatch`](crate::NodeBatch) node names a batch position that is not earlier
    /// than its own as its parent.
    #[error(
        "batch node {position} names batch node {parent} as its parent: a parent must come earlier in the batch"
    )]
    BatchParent {
        /// The position of the node whose parent is wrong.
        position: usize,
        /// The position it named.
        parent: usize,
    },
    /// A dense propagation index past the end of the order (see
    /// [`PoseWriter`](crate::PoseWriter)).
    #[error("dense index {index} is out of range: the propagation order holds {len} nodes")]
    DenseIndexOutOfRange {
        /// The requested dense index.
        index: usize,
        /// The number of nodes in the order.
        len: usize,
    },
}

/// Shorthand for `Result<T, SceneError>`.
pub type Result<T, E = SceneError> = std::result::Result<T, E>;
