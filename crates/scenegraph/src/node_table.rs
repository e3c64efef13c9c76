//! [`NodeTable`]: node ids to small dense positions, found by the id's slot.
//!
//! Tables that relate a set of nodes to data of their own (a joint index's joints, a
//! loader's file nodes) want a lookup from [`NodeId`] that costs one array read, no
//! hashing and no allocation per query. A node id is a slot index, a generation and the
//! issuing scene's tag; the table keeps, per slot index, the position of the id recorded
//! there, and confirms each hit by comparing the whole id — so a stale id (its slot
//! reused by a later node) or a foreign one (another scene's node in the same slot) is
//! never mistaken for the node recorded. Ids whose slot is already taken by another id
//! (another generation or another scene: rare) go to a small overflow map, looked up only
//! when the slot table does not match.
//!
//! Positions are handed out in insertion order, `0..len()`, so a caller keeps its data
//! in plain vectors indexed by position.
//!
//! ```
//! use armature_scenegraph::{NodeTable, Scene, Transform};
//!
//! let mut scene = Scene::new();
//! let a = scene.spawn(None, Transform::IDENTITY)?;
//! let b = scene.spawn(Some(a), Transform::IDENTITY)?;
//! let mut table = NodeTable::with_capacity(2);
//! assert_eq!(table.insert(b), (0, true));
//! assert_eq!(table.insert(a), (1, true));
//! assert_eq!(table.insert(b), (0, false)); // already there
//! assert_eq!((table.position(a), table.ids()), (Some(1), &[b, a][..]));
//!
//! // A despawned node's id stays unknown even when its slot is reused.
//! scene.despawn(b)?;
//! let c = scene.spawn(None, Transform::IDENTITY)?;
//! assert_eq!(c.index_and_generation().0, b.index_and_generation().0);
//! assert_eq!(table.position(c), None);
//! // So is another scene's node in the same slot.
//! let foreign = Scene::new().spawn(None, Transform::IDENTITY)?;
//! assert_eq!(table.position(foreign), None);
//! # Ok::<(), armature_scenegraph::SceneError>(())
//! ```

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use crate::NodeId;

/// An insertion-ordered set of node ids, each with its position `0..len()`, looked up by
/// the id's slot index (see the [module docs](self)).
#[derive(Clone, Debug, Default)]
pub struct NodeTable {
    /// By slot index ([`NodeId::index_and_generation`]): the position of the id recorded
    /// in that slot, or [`EMPTY`].
    by_slot: Vec<u32>,
    /// Ids whose slot `by_slot` already gives to another id.
    overflow: HashMap<NodeId, u32, BuildHasherDefault<IdHasher>>,
    /// The ids, by position.
    ids: Vec<NodeId>,
}

/// An empty `by_slot` entry.
const EMPTY: u32 = u32::MAX;

impl NodeTable {
    /// An empty table sized for `n` nodes of a fresh scene (whose slots start at 1).
    pub fn with_capacity(n: usize) -> NodeTable {
        NodeTable {
            by_slot: vec![EMPTY; n + 1],
            overflow: HashMap::default(),
            ids: Vec::with_capacity(n),
        }
    }

    /// The position of `id`, or `None` when it was never inserted (a stale or foreign id
    /// included).
    #[inline]
    pub fn position(&self, id: NodeId) -> Option<usize> {
        let slot = id.index_and_generation().0 as usize;
        match self.by_slot.get(slot) {
            Some(&at) if at != EMPTY && self.ids[at as usize] == id => Some(at as usize),
            _ if self.overflow.is_empty() => None,
            _ => self.overflow.get(&id).map(|&at| at as usize),
        }
    }

    /// `true` when `id` is in the table.
    pub fn contains(&self, id: NodeId) -> bool {
        self.position(id).is_some()
    }

    /// Inserts `id` if it is not there yet; returns its position and whether it is new
    /// (a new id takes the next position, `len()` before the call). Grows the slot table
    /// when the id's slot is past its end.
    ///
    /// # Panics
    /// When the table already holds `u32::MAX - 1` ids.
    pub fn insert(&mut self, id: NodeId) -> (usize, bool) {
        if let Some(at) = self.position(id) {
            return (at, false);
        }
        let at = u32::try_from(self.ids.len())
            .ok()
            .filter(|&at| at != EMPTY)
            .expect("a node table holds fewer than u32::MAX ids");
        self.ids.push(id);
        let slot = id.index_and_generation().0 as usize;
        if slot >= self.by_slot.len() {
            self.by_slot.resize(slot + 1, EMPTY);
        }
        if self.by_slot[slot] == EMPTY {
            self.by_slot[slot] = at;
        } else {
            self.overflow.insert(id, at);
        }
        (at as usize, true)
    }

    /// The ids, by position (insertion order).
    pub fn ids(&self) -> &[NodeId] {
        &self.ids
    }

    /// How many ids the table holds.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// `true` when the table holds no id.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }
}

impl FromIterator<NodeId> for NodeTable {
    /// A table of these ids, in order (an id listed twice keeps its first position).
    fn from_iter<I: IntoIterator<Item = NodeId>>(iter: I) -> NodeTable {
        let iter = iter.into_iter();
        let mut table = NodeTable::with_capacity(iter.size_hint().0);
        for id in iter {
            table.insert(id);
        }
        table
    }
}

/// A fast hasher for node ids (slot indices, generations and scene tags: small integers
/// the scene hands out, not chosen by a file), the multiply-rotate step of rustc's FxHash.
/// SipHash made the loader's node map a tenth of a 100 000-node load.
#[derive(Default, Clone, Copy)]
struct IdHasher(u64);

impl Hasher for IdHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u32(&mut self, n: u32) {
        self.write_u64(u64::from(n));
    }

    fn write_u64(&mut self, n: u64) {
        self.0 = (self.0.rotate_left(5) ^ n).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::{Scene, Transform};

    #[test]
    fn stale_and_foreign_ids_sharing_a_slot_are_kept_apart() {
        let mut one = Scene::new();
        let mut two = Scene::new();
        let a = one.spawn(None, Transform::IDENTITY).unwrap();
        let b = two.spawn(None, Transform::IDENTITY).unwrap();
        assert_eq!(a.index_and_generation().0, b.index_and_generation().0);
        one.despawn(a).unwrap();
        let c = one.spawn(None, Transform::IDENTITY).unwrap();
        assert_eq!(c.index_and_generation().0, a.index_and_generation().0);

        let mut table = NodeTable::with_capacity(1);
        assert_eq!(table.insert(a), (0, true));
        // Before they are inserted, the stale slot's new tenant and the foreign id miss.
        assert_eq!((table.position(b), table.position(c)), (None, None));
        assert_eq!(table.insert(b), (1, true));
        assert_eq!(table.insert(c), (2, true));
        assert_eq!(
            (table.position(a), table.position(b), table.position(c)),
            (Some(0), Some(1), Some(2))
        );
        assert_eq!(table.insert(b), (1, false));
        assert_eq!(table.ids(), &[a, b, c]);
        assert!(table.contains(c) && !NodeTable::default().contains(c));
    }

    #[test]
    fn a_slot_far_past_the_end_grows_the_table() {
        let mut big = Scene::new();
        let ids: Vec<_> = (0..40)
            .map(|_| big.spawn(None, Transform::IDENTITY).unwrap())
            .collect();
        let mut small = NodeTable::with_capacity(1);
        assert_eq!(small.insert(ids[39]), (0, true));
        assert_eq!(small.position(ids[39]), Some(0));
        assert_eq!(small.position(ids[38]), None);
        let all: NodeTable = ids.iter().copied().chain(ids.iter().copied()).collect();
        assert_eq!(all.len(), 40);
        assert!(
            ids.iter()
                .enumerate()
                .all(|(i, &id)| all.position(id) == Some(i))
        );
    }

    proptest! {
        /// Against a linear search over the inserted ids: spawns and despawns in two
        /// scenes, random inserts, every live and dead id looked up.
        #[test]
        fn positions_match_a_linear_search(ops in prop::collection::vec((0u8..4, 0usize..16), 1..80)) {
            let mut scenes = [Scene::new(), Scene::new()];
            let mut live: Vec<(usize, NodeId)> = Vec::new();
            let mut seen: Vec<NodeId> = Vec::new();
            let mut table = NodeTable::default();
            let mut inserted: Vec<NodeId> = Vec::new();
            for (op, k) in ops {
                match op {
                    0 | 1 => {
                        let s = op as usize;
                        let id = scenes[s].spawn(None, Transform::IDENTITY).unwrap();
                        live.push((s, id));
                        seen.push(id);
                    }
                    2 if !live.is_empty() => {
                        let (s, id) = live.remove(k % live.len());
                        scenes[s].despawn(id).unwrap();
                    }
                    _ if !seen.is_empty() => {
                        let id = seen[k % seen.len()];
                        let expected = inserted.iter().position(|&x| x == id);
                        let got = table.insert(id);
                        prop_assert_eq!(got, (expected.unwrap_or(inserted.len()), expected.is_none()));
                        if expected.is_none() {
                            inserted.push(id);
                        }
                    }
                    _ => {}
                }
                for &id in &seen {
                    prop_assert_eq!(table.position(id), inserted.iter().position(|&x| x == id));
                }
            }
            prop_assert_eq!(table.ids(), &inserted[..]);
        }
    }
}
