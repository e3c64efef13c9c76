//! Structural operations: spawning, re-linking, reordering and despawning nodes.
//!
//! Every operation validates all its inputs before it changes anything, so a rejected
//! call leaves the scene exactly as it was. Operations that change the topology
//! invalidate the cached propagation order; the next [`Scene::update`] rebuilds it.

use crate::id::NodeKey;
use crate::node::{NONE, Node};
use crate::{NodeId, Result, Scene, SceneError, Transform};

/// Tolerance (relative to the matrix's size) under which a solved local matrix is stored
/// as TRS again. See [`Scene::set_parent_in_place`].
pub(crate) const FIT_TOLERANCE: f32 = 1e-5;

impl Scene {
    /// Spawns an unnamed node, as a new last root (`parent: None`) or as the last child of
    /// `parent`.
    pub fn spawn(&mut self, parent: Option<NodeId>, local: Transform) -> Result<NodeId> {
        self.spawn_inner(None, parent, local)
    }

    /// Spawns a named node, as a new last root or as the last child of `parent`.
    pub fn spawn_named(
        &mut self,
        name: impl Into<String>,
        parent: Option<NodeId>,
        local: Transform,
    ) -> Result<NodeId> {
        self.spawn_inner(Some(name.into()), parent, local)
    }

    fn spawn_inner(
        &mut self,
        name: Option<String>,
        parent: Option<NodeId>,
        local: Transform,
    ) -> Result<NodeId> {
        let parent = parent.map(|p| self.key(p)).transpose()?;
        let local = local.validated()?;
        let key = self.nodes.insert(Node {
            name: name.map(Into::into),
            parent,
            children: Vec::new(),
            local,
            dense: NONE,
        });
        match parent {
            Some(p) => self.nodes[p].children.push(key),
            None => self.roots.push(key),
        }
        self.prop.invalidate();
        Ok(self.id(key))
    }

    /// Makes `child` the last child of `parent`, keeping its **local** transform (so its
    /// world pose changes with the new parent's). Like three.js `add`. See
    /// [`Scene::set_parent_in_place`] to keep the world pose instead.
    pub fn add_child(&mut self, parent: NodeId, child: NodeId) -> Result<()> {
        self.set_parent(child, Some(parent))
    }

    /// Moves `child` under `parent` (or makes it a root for `None`) as the last child,
    /// keeping its local transform. Moving a node under itself or one of its descendants is
    /// [`SceneError::Cycle`].
    pub fn set_parent(&mut self, child: NodeId, parent: Option<NodeId>) -> Result<()> {
        let (c, p) = self.check_move(child, parent)?;
        self.relink(c, p, None);
        Ok(())
    }

    /// Moves `child` under `parent` (or to the roots) keeping its **world** pose: the new
    /// local transform is `parent_world⁻¹ · child_world`. Like three.js `attach` and Bevy
    /// `set_parent_in_place`.
    ///
    /// The result is exact as a matrix. When the node's local was TRS and the solved matrix
    /// is TRS again (within 1e-5 relative), it stays TRS. When it is not — a rotated child
    /// under a non-uniformly scaled parent gives shear, which TRS cannot hold — the local
    /// becomes a [`Transform::Matrix`], so the world matrix is still kept exactly (three.js
    /// loses it in that case). A node whose local already was a matrix always keeps a
    /// matrix. A singular new parent (zero scale) is [`SceneError::Singular`].
    #[doc(alias = "attach")]
    pub fn set_parent_in_place(&mut self, child: NodeId, parent: Option<NodeId>) -> Result<()> {
        let (c, p) = self.check_move(child, parent)?;
        let world = self.world_of_key(c);
        let local = match p {
            None => world,
            Some(pk) => {
                let pw = self.world_of_key(pk);
                if !crate::pose::invertible(&pw) {
                    return Err(SceneError::Singular {
                        node: child,
                        operation: "re-parent keeping the world pose",
                        what: "the new parent's world matrix",
                    });
                }
                pw.inverse() * world
            }
        };
        let local = self.solved_local(c, local);
        let local = local.validated_for(child)?;
        self.relink(c, p, None);
        self.write_local(c, local);
        Ok(())
    }

    /// Makes `id` a root (the last one), keeping its local transform. Use
    /// `set_parent_in_place(id, None)` to keep its world pose instead.
    pub fn detach(&mut self, id: NodeId) -> Result<()> {
        self.set_parent(id, None)
    }

    /// Inserts `child` under `parent` (or among the roots) at position `index` of the
    /// sibling list, keeping its local transform. `index` may be the list's length.
    pub fn insert_child(
        &mut self,
        parent: Option<NodeId>,
        index: usize,
        child: NodeId,
    ) -> Result<()> {
        let (c, p) = self.check_move(child, parent)?;
        let len = self.siblings(p).iter().filter(|&&k| k != c).count();
        if index > len {
            return Err(SceneError::IndexOutOfRange { index, len });
        }
        self.relink(c, p, Some(index));
        Ok(())
    }

    /// Moves `id` to position `index` among its siblings (or among the roots).
    pub fn set_sibling_index(&mut self, id: NodeId, index: usize) -> Result<()> {
        let k = self.key(id)?;
        let p = self.nodes[k].parent;
        let len = self.siblings(p).len();
        if index >= len {
            return Err(SceneError::IndexOutOfRange { index, len });
        }
        let from = self.sibling_position(k);
        let list = self.siblings_mut(p);
        let item = list.remove(from);
        list.insert(index, item);
        self.prop.invalidate();
        Ok(())
    }

    /// The position of `id` among its siblings (or among the roots).
    pub fn sibling_index(&self, id: NodeId) -> Result<usize> {
        let k = self.key(id)?;
        Ok(self.sibling_position(k))
    }

    /// Despawns one node and its components. Its children take its place in its parent's
    /// child list (or among the roots), in order, **keeping their world pose**: each child's
    /// new local is `node_local · child_local` (TRS when that is exact, else a matrix).
    ///
    /// A merged local that is not finite (a huge scale folded into a huge child) is
    /// [`SceneError::InvalidTransform`] naming the child, and nothing changes.
    pub fn despawn(&mut self, id: NodeId) -> Result<()> {
        let k = self.key(id)?;
        let node_local = self.local_of_key(k).to_affine();
        // Every new local is solved and checked before anything is written.
        let mut merged = Vec::with_capacity(self.nodes[k].children.len());
        for &c in &self.nodes[k].children {
            let m = node_local * self.local_of_key(c).to_affine();
            merged.push(self.solved_local(c, m).validated_for(self.id(c))?);
        }
        let children = std::mem::take(&mut self.nodes[k].children);
        for (&c, local) in children.iter().zip(merged) {
            self.write_local(c, local);
        }
        let parent = self.nodes[k].parent;
        for &c in &children {
            self.nodes[c].parent = parent;
        }
        let at = self.sibling_position(k);
        self.siblings_mut(parent).splice(at..=at, children);
        self.components.remove_node(k);
        self.nodes.remove(k);
        self.prop.invalidate();
        Ok(())
    }

    /// Despawns a node with all its descendants and their components. Returns how many
    /// nodes were removed.
    pub fn despawn_recursive(&mut self, id: NodeId) -> Result<usize> {
        let k = self.key(id)?;
        let parent = self.nodes[k].parent;
        let at = self.sibling_position(k);
        self.siblings_mut(parent).remove(at);
        let mut stack = vec![k];
        let mut removed = 0;
        while let Some(n) = stack.pop() {
            // Every key on the stack is a live descendant (the forest has no cycles and
            // each node is listed once), so `remove` finds it.
            if let Some(node) = self.nodes.remove(n) {
                self.components.remove_node(n);
                stack.extend(node.children);
                removed += 1;
            }
        }
        self.prop.invalidate();
        Ok(removed)
    }

    /// Removes every node and component.
    pub fn clear(&mut self) {
        self.nodes.clear();
        self.roots.clear();
        self.components = Default::default();
        self.prop.invalidate();
    }

    // ----- helpers ----------------------------------------------------------------------

    /// Validates a move of `child` under `parent`: both ids live, and no cycle.
    fn check_move(
        &self,
        child: NodeId,
        parent: Option<NodeId>,
    ) -> Result<(NodeKey, Option<NodeKey>)> {
        let c = self.key(child)?;
        let p = match parent {
            None => None,
            Some(pid) => {
                let p = self.key(pid)?;
                let mut up = Some(p);
                while let Some(a) = up {
                    if a == c {
                        return Err(SceneError::Cycle { child, parent: pid });
                    }
                    up = self.nodes[a].parent;
                }
                Some(p)
            }
        };
        Ok((c, p))
    }

    /// Unlinks `c` from its parent and links it under `p` at `index` (default: last).
    fn relink(&mut self, c: NodeKey, p: Option<NodeKey>, index: Option<usize>) {
        let old = self.nodes[c].parent;
        let at = self.sibling_position(c);
        self.siblings_mut(old).remove(at);
        self.nodes[c].parent = p;
        let list = self.siblings_mut(p);
        let at = index.unwrap_or(list.len()).min(list.len());
        list.insert(at, c);
        self.prop.invalidate();
    }

    /// The position of live node `k` in its parent's child list (or among the roots).
    ///
    /// Infallible by the forest invariant, which every structural operation keeps: a node
    /// is listed exactly once, in the child list of its `parent` (in `roots` when it has
    /// none) — `spawn_inner` pushes it there, `relink` removes it from the old list before
    /// inserting it into the new one, and `despawn`/`despawn_recursive` take it out of the
    /// list before removing the node. The only place that looks a node up in its
    /// siblings, so that invariant is checked here and nowhere else.
    fn sibling_position(&self, k: NodeKey) -> usize {
        self.siblings(self.nodes[k].parent)
            .iter()
            .position(|&x| x == k)
            .expect("forest invariant: a node is listed in its parent's child list")
    }

    pub(crate) fn siblings(&self, parent: Option<NodeKey>) -> &Vec<NodeKey> {
        match parent {
            Some(p) => &self.nodes[p].children,
            None => &self.roots,
        }
    }

    fn siblings_mut(&mut self, parent: Option<NodeKey>) -> &mut Vec<NodeKey> {
        match parent {
            Some(p) => &mut self.nodes[p].children,
            None => &mut self.roots,
        }
    }

    /// The local transform to store for a solved matrix: a matrix stays a matrix, TRS
    /// stays TRS where exact.
    pub(crate) fn solved_local(&self, k: NodeKey, m: glam::Affine3A) -> Transform {
        if self.local_of_key(k).is_matrix() {
            Transform::Matrix(m)
        } else {
            Transform::fit(m, FIT_TOLERANCE)
        }
    }
}
