//! How an animation channel names its node: by a name only one node has, by a path of
//! names from a root, or by the node's position in the file's node order. The reader
//! resolves a reference with [`Targets::resolve`]; the writer writes the first of the
//! three forms that resolves back to the node ([`Targets::reference`]).

use std::collections::HashMap;

use armature_scenegraph::{NodeId, Scene};

use super::format::NodeRefDef;

/// The scene's node names and the file's node order, indexed once.
pub(crate) struct Targets<'a> {
    scene: &'a Scene,
    /// How many nodes have each name, and the first of them.
    names: HashMap<&'a str, (usize, NodeId)>,
    /// The file's node definitions in reading order.
    order: &'a [NodeId],
    /// Each node's position in `order`.
    positions: HashMap<NodeId, usize>,
}

impl<'a> Targets<'a> {
    /// Indexes the names of `scene` (every node, included ones too); `order` is the
    /// file's node order (what an index refers to).
    pub(crate) fn new(scene: &'a Scene, order: &'a [NodeId]) -> Targets<'a> {
        let mut names: HashMap<&str, (usize, NodeId)> = HashMap::new();
        for id in scene.iter_pre_order() {
            if let Ok(Some(n)) = scene.name(id) {
                names.entry(n).and_modify(|e| e.0 += 1).or_insert((1, id));
            }
        }
        let positions = order.iter().enumerate().map(|(i, &n)| (n, i)).collect();
        Targets {
            scene,
            names,
            order,
            positions,
        }
    }

    /// The node a reference names, or why it names none.
    pub(crate) fn resolve(&self, r: &NodeRefDef) -> Result<NodeId, String> {
        match r {
            NodeRefDef::Index(i) => self.order.get(*i).copied().ok_or_else(|| {
                format!(
                    "there is no node {i}: the file defines {} nodes (0 to {})",
                    self.order.len(),
                    self.order.len().saturating_sub(1)
                )
            }),
            NodeRefDef::Name(n) => match self.names.get(n.as_str()) {
                Some(&(1, id)) => Ok(id),
                _ if n.contains('/') => self
                    .scene
                    .find_path(n)
                    .map_err(|_| format!("no node is named {n:?} and no node is at that path")),
                Some(&(count, _)) => Err(format!(
                    "{count} nodes are named {n:?}: name the node by its path (\"parent/{n}\") or by its position in the file"
                )),
                None => Err(format!("no node is named {n:?}")),
            },
        }
    }

    /// Whether `node` is one of the file's own node definitions (not a node of an
    /// included glTF file).
    pub(crate) fn is_defined(&self, node: NodeId) -> bool {
        self.positions.contains_key(&node)
    }

    /// What the writer writes for `node`: its name when only it has that name, else its
    /// path when that finds it, else its position in the file (`None`: it has none, it is
    /// not written).
    pub(crate) fn reference(&self, node: NodeId) -> Option<NodeRefDef> {
        let back = |r: NodeRefDef| (self.resolve(&r) == Ok(node)).then_some(r);
        if let Ok(Some(name)) = self.scene.name(node)
            && let Some(r) = back(NodeRefDef::Name(name.to_owned()))
        {
            return Some(r);
        }
        if let Ok(path) = self.scene.path_of(node)
            && let Some(r) = back(NodeRefDef::Name(path))
        {
            return Some(r);
        }
        back(NodeRefDef::Index(*self.positions.get(&node)?))
    }
}
