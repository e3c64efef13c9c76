//! The node record: one node's hierarchy data, shared by the scene's structural
//! operations and by propagation.

use crate::id::NodeKey;
use crate::transform::Transform;

/// One node's hierarchy data. Transforms and components live beside it.
#[derive(Clone, Debug)]
pub(crate) struct Node {
    /// Short names (up to 24 bytes, as most files' are) are kept inline: a large file's
    /// nodes then cost no allocation each for their names.
    pub(crate) name: Option<compact_str::CompactString>,
    pub(crate) parent: Option<NodeKey>,
    pub(crate) children: Vec<NodeKey>,
    /// The local transform, unless a [`PoseWriter`](crate::PoseWriter) wrote the node
    /// since: then the dense copy is the local and this one is stale until the order is
    /// rebuilt. Read it through [`Scene::local_of_key`](crate::Scene), never directly.
    pub(crate) local: Transform,
    /// Index into the propagation cache's dense arrays, or [`NONE`] when the node was
    /// spawned after the last rebuild of the order.
    pub(crate) dense: u32,
}

/// The dense index of a node that is not (yet) in the propagation order.
pub(crate) const NONE: u32 = u32::MAX;
