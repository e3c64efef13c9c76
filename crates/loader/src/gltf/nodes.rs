//! The node hierarchy: checks that `children` form a forest (no node with two parents,
//! no cycle, scene roots really are roots), finds the nodes each scene reaches, and
//! converts node transforms (`matrix` kept as a matrix, TRS as TRS).

use armature_scenegraph::{SceneError, Transform};
use glam::{Mat4, Quat, Vec3};
use gltf::Document;

use crate::error::{LoadError, Result};

/// The parent of every node, after checking that the hierarchy is a forest.
#[derive(Clone, Debug)]
pub struct Hierarchy {
    /// `parent[i]` is the node whose `children` list node `i`.
    pub parent: Vec<Option<usize>>,
}

impl Hierarchy {
    /// Builds the parent table and rejects two parents and cycles.
    pub fn analyze(doc: &Document) -> Result<Self> {
        let n = doc.nodes().len();
        let mut parent: Vec<Option<usize>> = vec![None; n];
        for node in doc.nodes() {
            for child in node.children() {
                let c = child.index();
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
        Ok(Hierarchy { parent })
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
