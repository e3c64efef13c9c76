//! Hierarchy queries: parents, children, ancestors, depth-first and breadth-first walks,
//! lookup by name and by path.
//!
//! Walks are iterators with an explicit stack or queue, so a 100 000-deep chain does not
//! overflow the call stack.

use std::collections::VecDeque;

use crate::id::NodeKey;
use crate::{NodeId, Result, Scene, SceneError};

impl Scene {
    /// The node's parent, `None` for a root.
    pub fn parent(&self, id: NodeId) -> Result<Option<NodeId>> {
        Ok(self.node(id)?.parent.map(|k| self.id(k)))
    }

    /// The node's children, in order.
    pub fn children(&self, id: NodeId) -> Result<impl ExactSizeIterator<Item = NodeId> + '_> {
        Ok(self.node(id)?.children.iter().map(|&k| self.id(k)))
    }

    /// The roots, in order.
    pub fn roots(&self) -> impl ExactSizeIterator<Item = NodeId> + '_ {
        self.roots.iter().map(|&k| self.id(k))
    }

    /// The node's ancestors, nearest first (parent, grandparent, …, root).
    pub fn ancestors(&self, id: NodeId) -> Result<impl Iterator<Item = NodeId> + '_> {
        let mut up = self.node(id)?.parent;
        Ok(std::iter::from_fn(move || {
            let k = up?;
            up = self.nodes[k].parent;
            Some(self.id(k))
        }))
    }

    /// The node's depth: 0 for a root.
    pub fn depth(&self, id: NodeId) -> Result<usize> {
        Ok(self.ancestors(id)?.count())
    }

    /// `true` when `ancestor` is a proper ancestor of `id`.
    pub fn is_ancestor_of(&self, ancestor: NodeId, id: NodeId) -> Result<bool> {
        let a = self.key(ancestor)?;
        Ok(self.ancestors(id)?.any(|x| x.key == a))
    }

    /// The subtree of `id` in depth-first pre-order (each node before its children),
    /// starting with `id` itself.
    pub fn pre_order(&self, id: NodeId) -> Result<PreOrder<'_>> {
        let k = self.key(id)?;
        Ok(PreOrder {
            scene: self,
            stack: vec![k],
        })
    }

    /// The descendants of `id` in depth-first pre-order, without `id`.
    pub fn descendants(&self, id: NodeId) -> Result<impl Iterator<Item = NodeId> + '_> {
        Ok(self.pre_order(id)?.skip(1))
    }

    /// The subtree of `id` in depth-first post-order (children before their parent),
    /// ending with `id` itself.
    pub fn post_order(&self, id: NodeId) -> Result<PostOrder<'_>> {
        let k = self.key(id)?;
        Ok(PostOrder {
            scene: self,
            stack: vec![(k, 0)],
        })
    }

    /// The subtree of `id` breadth-first (level by level), starting with `id`.
    pub fn breadth_first(&self, id: NodeId) -> Result<BreadthFirst<'_>> {
        let k = self.key(id)?;
        Ok(BreadthFirst {
            scene: self,
            queue: VecDeque::from([k]),
        })
    }

    /// Every node in depth-first pre-order: roots in order, children in order.
    pub fn iter_pre_order(&self) -> PreOrder<'_> {
        PreOrder {
            scene: self,
            stack: self.roots.iter().rev().copied().collect(),
        }
    }

    /// The first node (in pre-order) named `name`.
    pub fn find_by_name(&self, name: &str) -> Option<NodeId> {
        self.iter_pre_order()
            .find(|&id| self.nodes[id.key].name.as_deref() == Some(name))
    }

    /// Every node named `name`, in pre-order.
    pub fn find_all_by_name<'a>(&'a self, name: &'a str) -> impl Iterator<Item = NodeId> + 'a {
        self.iter_pre_order()
            .filter(move |&id| self.nodes[id.key].name.as_deref() == Some(name))
    }

    /// The node at a `/`-separated path of names from a root, e.g.
    /// `"robot/upper_arm/hand"`. Where several siblings share a name the first matches.
    pub fn find_path(&self, path: &str) -> Result<NodeId> {
        self.find_path_from(None, path)
    }

    /// The node at a `/`-separated path of names below `start` (or from the roots).
    pub fn find_path_from(&self, start: Option<NodeId>, path: &str) -> Result<NodeId> {
        let mut level: &[NodeKey] = match start {
            Some(s) => &self.node(s)?.children,
            None => &self.roots,
        };
        let mut found = None;
        for segment in path.split('/').filter(|s| !s.is_empty()) {
            let k = level
                .iter()
                .copied()
                .find(|&k| self.nodes[k].name.as_deref() == Some(segment))
                .ok_or_else(|| SceneError::PathNotFound {
                    path: path.to_owned(),
                    segment: segment.to_owned(),
                })?;
            found = Some(k);
            level = &self.nodes[k].children;
        }
        match found {
            Some(k) => Ok(self.id(k)),
            None => Err(SceneError::PathNotFound {
                path: path.to_owned(),
                segment: String::new(),
            }),
        }
    }

    /// The `/`-separated path of names from the root to `id` (unnamed nodes appear as
    /// `#index`, their position among their siblings).
    pub fn path_of(&self, id: NodeId) -> Result<String> {
        let mut parts = Vec::new();
        let mut cur = Some(self.key(id)?);
        while let Some(k) = cur {
            let node = &self.nodes[k];
            parts.push(match &node.name {
                Some(n) => n.to_string(),
                None => format!(
                    "#{}",
                    self.siblings(node.parent)
                        .iter()
                        .position(|&x| x == k)
                        .unwrap_or(0)
                ),
            });
            cur = node.parent;
        }
        parts.reverse();
        Ok(parts.join("/"))
    }
}

/// Depth-first pre-order walk, see [`Scene::pre_order`].
pub struct PreOrder<'a> {
    scene: &'a Scene,
    stack: Vec<NodeKey>,
}

impl Iterator for PreOrder<'_> {
    type Item = NodeId;
    fn next(&mut self) -> Option<NodeId> {
        let k = self.stack.pop()?;
        self.stack.extend(self.scene.nodes[k].children.iter().rev());
        Some(self.scene.id(k))
    }
}

/// Depth-first post-order walk, see [`Scene::post_order`].
pub struct PostOrder<'a> {
    scene: &'a Scene,
    /// (node, index of the next child to descend into)
    stack: Vec<(NodeKey, usize)>,
}

impl Iterator for PostOrder<'_> {
    type Item = NodeId;
    fn next(&mut self) -> Option<NodeId> {
        loop {
            let (k, next) = self.stack.last_mut()?;
            let k = *k;
            let children = &self.scene.nodes[k].children;
            if *next < children.len() {
                let c = children[*next];
                *next += 1;
                self.stack.push((c, 0));
            } else {
                self.stack.pop();
                return Some(self.scene.id(k));
            }
        }
    }
}

/// Breadth-first walk, see [`Scene::breadth_first`].
pub struct BreadthFirst<'a> {
    scene: &'a Scene,
    queue: VecDeque<NodeKey>,
}

impl Iterator for BreadthFirst<'_> {
    type Item = NodeId;
    fn next(&mut self) -> Option<NodeId> {
        let k = self.queue.pop_front()?;
        self.queue.extend(self.scene.nodes[k].children.iter());
        Some(self.scene.id(k))
    }
}
