//! Node identifiers: generational slotmap keys tagged with the scene that issued them.

use std::fmt;
use std::sync::atomic::{AtomicU32, Ordering};

use slotmap::Key;

slotmap::new_key_type! {
    /// The slotmap key inside one scene (index + generation). Internal.
    #[doc(hidden)]
    pub struct NodeKey;
}

/// Which [`Scene`](crate::Scene) issued an id. Every scene gets a fresh tag, so an id from
/// another scene is recognised as foreign instead of silently naming an unrelated node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct SceneTag(pub(crate) u32);

static NEXT_TAG: AtomicU32 = AtomicU32::new(1);

impl SceneTag {
    pub(crate) fn fresh() -> Self {
        SceneTag(NEXT_TAG.fetch_add(1, Ordering::Relaxed))
    }
}

/// A handle to a node of a [`Scene`](crate::Scene).
///
/// Ids are generational: after a node is despawned its id stays invalid forever, even
/// when the slot is reused, and an id from a different scene is rejected. Every scene
/// operation taking an id returns [`SceneError::StaleNode`](crate::SceneError::StaleNode)
/// or [`SceneError::ForeignNode`](crate::SceneError::ForeignNode) instead of panicking or
/// touching the wrong node. Ids are `Copy`, hashable and ordered (by slot, then
/// generation; the order means nothing about the hierarchy).
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId {
    pub(crate) key: NodeKey,
    pub(crate) scene: SceneTag,
}

impl NodeId {
    /// The slot index and generation, for debugging and stable printing.
    pub fn index_and_generation(self) -> (u32, u32) {
        let ffi = self.key.data().as_ffi();
        (ffi as u32, (ffi >> 32) as u32)
    }
}

impl fmt::Debug for NodeId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl fmt::Display for NodeId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (i, g) = self.index_and_generation();
        write!(f, "#{i}v{g}")
    }
}

impl NodeId {
    #[inline]
    pub(crate) fn key_of(id: NodeId) -> NodeKey {
        id.key
    }
}
