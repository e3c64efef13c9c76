//! The node hierarchy: checks that `children` form a forest (no node with two parents,
//! no cycle, scene roots really are roots), finds the nodes each scene reaches, and
//! converts node transforms (`matrix` kept as a matrix, TRS as TRS).

use armature_scenegraph::{SceneError, Transform};
use glam::{Mat4, Quat, Vec3};
use gltf::Document;

use crate::error::{LoadError, Result};

/// The parent of every node, after checking that the hierarchy is a forest, and every
/// node's children in one flat table.
#[derive(Clone, Debug)]
pub struct Hierarchy {
    /// `parent[i]` is the node whose `children` list node `i`.
    pub parent: Vec<Option<usize>>,
    /// Node `i`'s children are `children[first_child[i]..first_child[i + 1]]`, in the
    /// file's order. Read in file order while checking, so walking the tree later does not
    /// touch each node's parsed JSON (a cache miss per node on large files) again.
    first_child: Vec<u32>,
    children: Vec<u32>,
}

impl Hierarchy {
    /// Builds the parent table and rejects two parents and cycles.
    pub fn analyze(doc: &Document) -> Result<Self> {
        let n = doc.nodes().len();
        let mut parent: Vec<Option<usize>> = vec![None; n];
        let mut first_child = Vec::with_capacity(n + 1);
        let mut children = Vec::with_capacity(n);
        for node in doc.nodes() {
            // `max_nodes` keeps indices far below u32::MAX.
            first_child.push(children.len() as u32);
            for child in node.children() {
                let c = child.index();
                children.push(c as u32);
                if let Some(first) = parent[c] {
                    return Err(LoadError::TwoParents {
                        node: c,
                        first,
                        second: node.index(),
                    });
                }
                parent[c] = Some(node.index());
            }
        }
        // Each node has at most one parent, so walking up from any node either reaches a
        // root or loops. 0 = unvisited, 1 = on the current walk, 2 = known to reach a root.
        let mut state = vec![0u8; n];
        let mut walk = Vec::new();
        for start in 0..n {
            let mut at = Some(start);
            while let Some(i) = at {
                match state[i] {
                    2 => break,
                    1 => return Err(LoadError::Cycle { node: i }),
                    _ => {
                        state[i] = 1;
                        walk.push(i);
                        at = parent[i];
                    }
                }
            }
            for i in walk.drain(..) {
                state[i] = 2;
            }
        }
        first_child.push(children.len() as u32);
        Ok(Hierarchy {
            parent,
            first_child,
            children,
        })
    }

    /// The children of node `i` (file indices, in the file's order); empty for a node
    /// index past the end.
    pub fn children(&self, i: usize) -> impl DoubleEndedIterator<Item = usize> + '_ {
        let range = match (self.first_child.get(i), self.first_child.get(i + 1)) {
            (Some(&a), Some(&b)) => a as usize..b as usize,
            _ => 0..0,
        };
        self.children[range].iter().map(|&c| c as usize)
    }

    /// Checks that every scene lists only root nodes, each once.
    pub fn check_scenes(&self, doc: &Document) -> Result<()> {
        let mut seen = vec![usize::MAX; self.parent.len()];
        for scene in doc.scenes() {
            for node in scene.nodes() {
                let i = node.index();
                if let Some(p) = self.parent[i] {
                    return Err(LoadError::BadSceneRoot {
                        scene: scene.index(),
                        node: i,
                        reason: format!("it is a child of node {p}"),
                    });
                }
                if seen[i] == scene.index() {
                    return Err(LoadError::BadSceneRoot {
                        scene: scene.index(),
                        node: i,
                        reason: "the scene lists it twice".into(),
                    });
                }
                seen[i] = scene.index();
            }
        }
        Ok(())
    }

    /// The nodes that no scene reaches (empty for a file without scenes).
    pub fn unreachable(&self, doc: &Document) -> Vec<usize> {
        if doc.scenes().len() == 0 {
            return Vec::new();
        }
        let n = self.parent.len();
        let mut root_reached = vec![false; n];
        for scene in doc.scenes() {
            for node in scene.nodes() {
                root_reached[node.index()] = true;
            }
        }
        // A node is reached when the root of its tree is listed by a scene.
        let mut reached = vec![None::<bool>; n];
        let mut walk = Vec::new();
        for start in 0..n {
            let mut at = start;
            let r = loop {
                if let Some(r) = reached[at] {
                    break r;
                }
                walk.push(at);
                match self.parent[at] {
                    Some(p) => at = p,
                    None => break root_reached[at],
                }
            };
            for i in walk.drain(..) {
                reached[i] = Some(r);
            }
        }
        (0..n).filter(|&i| reached[i] != Some(true)).collect()
    }
}

/// The node's local transform: a `matrix` stays a [`Transform::Matrix`], TRS stays TRS.
/// Returns a warning when the rotation had to be renormalised.
pub fn transform(node: &gltf::Node<'_>) -> Result<(Transform, Option<String>)> {
    let idx = node.index();
    let invalid = |reason: String| LoadError::InvalidTransform {
        node: idx,
        reason,
        source: None,
    };
    let refused = |e: SceneError| LoadError::InvalidTransform {
        node: idx,
        reason: scene_reason(&e),
        source: Some(e),
    };
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            let m = Mat4::from_cols_array_2d(&matrix);
            let t = Transform::from_mat4(m).map_err(refused)?;
            Ok((t, None))
        }
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let t = Vec3::from_array(translation);
            let s = Vec3::from_array(scale);
            let q = Quat::from_array(rotation);
            if !t.is_finite() || !s.is_finite() || !q.is_finite() {
                return Err(invalid(
                    "NaN or infinite translation, rotation or scale".into(),
                ));
            }
            let len = q.length();
            if len < 1e-6 {
                return Err(invalid(format!(
                    "the rotation quaternion {rotation:?} has length {len}, it must be a unit quaternion"
                )));
            }
            let warning = ((len - 1.0).abs() > 1e-3).then(|| {
                format!("node {idx}: the rotation quaternion {rotation:?} has length {len}; it was normalised")
            });
            let trs = Transform::from_trs(t, q / len, s);
            let trs = trs.validated().map_err(refused)?;
            Ok((trs, warning))
        }
    }
}

/// The scene graph's reason without its node prefix (the loader's message names the
/// file's node index instead).
fn scene_reason(e: &SceneError) -> String {
    match e {
        SceneError::InvalidTransform { reason, .. } => reason.clone(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::Hierarchy;

    fn doc(json: &str) -> gltf::Document {
        gltf::Gltf::from_slice(json.as_bytes()).unwrap().document
    }

    #[test]
    fn the_children_table_lists_each_nodes_children_in_file_order() {
        let d = doc(r#"{"asset": {"version": "2.0"}, "nodes": [
            {"children": [3, 1]}, {}, {"children": [0]}, {"children": [4]}, {}
        ]}"#);
        let h = Hierarchy::analyze(&d).unwrap();
        let table: Vec<Vec<usize>> = (0..5).map(|i| h.children(i).collect()).collect();
        assert_eq!(table, vec![vec![3, 1], vec![], vec![0], vec![4], vec![]]);
        // The same as the gltf crate's own lists, and reversible.
        for node in d.nodes() {
            let theirs: Vec<usize> = node.children().map(|c| c.index()).collect();
            assert_eq!(h.children(node.index()).collect::<Vec<_>>(), theirs);
        }
        assert_eq!(h.children(0).rev().collect::<Vec<_>>(), vec![1, 3]);
        assert_eq!(h.children(5).count(), 0, "past the end: no children");
        assert_eq!(h.parent, vec![Some(2), Some(0), None, Some(0), Some(3)]);
    }
}
