//! The node hierarchy: checks that `children` form a forest (no node with two parents,
//! no cycle, scene roots really are roots), finds the nodes each scene reaches, and
//! converts node transforms (`matrix` kept as a matrix, TRS as TRS). [`NodeTable`] reads
//! all of that, and what each node refers to, in one pass over the file's nodes.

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

/// What building the scene needs of one node, read from its JSON in [`NodeTable::read`].
#[derive(Clone, Debug)]
pub(crate) struct NodeEntry<'a> {
    /// Its local transform, checked ([`transform`]); the identity where the check failed
    /// (see [`NodeTable::check`]).
    pub local: Transform,
    /// Its name.
    pub name: Option<&'a str>,
}

/// What one node refers to by file index, read in [`NodeTable::read`]. Kept apart from
/// its [`NodeEntry`]: the depth-first spawn reads only the entries, the file-order pass
/// that attaches components and fills the source map only these.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct NodeRefs {
    /// The file's mesh index it draws.
    pub mesh: Option<u32>,
    /// The file's skin index.
    pub skin: Option<u32>,
    /// The file's camera index.
    pub camera: Option<u32>,
    /// The file's KHR_lights_punctual light index.
    pub light: Option<u32>,
}

/// A node's transform problem, kept until the node is loaded.
#[derive(Debug)]
enum Problem {
    /// The transform is refused: loading the node fails with this error.
    Refused(LoadError),
    /// The rotation was renormalised: this warning is given when the node is loaded.
    Renormalised(String),
}

/// Every node of the file read once, in file order (the order their parsed JSON lies in
/// memory, so the sweep streams): the checked [`Hierarchy`] and a compact [`NodeEntry`]
/// and [`NodeRefs`] per node. Building the scene walks this table depth-first instead of the JSON, which
/// on large files cost a cache miss per node.
///
/// A node's transform is converted here but judged when the node is loaded
/// ([`NodeTable::check`]): a bad transform on a node the chosen scene does not reach
/// refuses nothing, as before.
#[derive(Debug)]
pub(crate) struct NodeTable<'a> {
    /// The checked hierarchy.
    pub hierarchy: Hierarchy,
    /// One entry per node, by file index.
    pub nodes: Vec<NodeEntry<'a>>,
    /// What each node refers to, by file index.
    pub refs: Vec<NodeRefs>,
    /// Transform problems by node index, in increasing order.
    problems: Vec<(usize, Option<Problem>)>,
    /// How many nodes of the file draw each mesh, by mesh index (counted in the sweep,
    /// so neither the morph-weight charge nor the statistics sweep the table again).
    instances: Vec<u32>,
    /// (mesh, `weights` length) of every node that draws a mesh and lists weights.
    weighted: Vec<(u32, u32)>,
}

impl<'a> NodeTable<'a> {
    /// Reads every node in file order, rejecting two parents and cycles (as
    /// [`Hierarchy::analyze`]) and converting every transform.
    pub(crate) fn read(doc: &'a Document) -> Result<Self> {
        // The parsed JSON nodes themselves, not the `gltf` crate's wrappers: validation
        // has checked every index they hold, and each wrapper call (`children()`,
        // `mesh()`, `light()`, ...) would build an iterator or look its target up again.
        let json = &doc.as_json().nodes;
        let n = json.len();
        let mut parent: Vec<Option<usize>> = vec![None; n];
        let mut first_child = Vec::with_capacity(n + 1);
        let mut children = Vec::with_capacity(n);
        let mut nodes = Vec::with_capacity(n);
        let mut refs = Vec::with_capacity(n);
        let mut problems = Vec::new();
        let mut instances = vec![0u32; doc.as_json().meshes.len()];
        let mut weighted = Vec::new();
        for (i, node) in json.iter().enumerate() {
            // `max_nodes` keeps indices far below u32::MAX.
            first_child.push(children.len() as u32);
            for child in node.children.as_deref().unwrap_or_default() {
                let c = child.value();
                // Validation checked the index; a bad one is still an error, not a panic.
                let Some(slot) = parent.get_mut(c) else {
                    return Err(LoadError::IndexOutOfRange {
                        path: format!("nodes[{i}].children"),
                    });
                };
                if let Some(first) = *slot {
                    return Err(LoadError::TwoParents {
                        node: c,
                        first,
                        second: i,
                    });
                }
                *slot = Some(i);
                children.push(c as u32);
            }
            let local = match transform_json(i, node) {
                Ok((local, warning)) => {
                    if let Some(w) = warning {
                        problems.push((i, Some(Problem::Renormalised(w))));
                    }
                    local
                }
                Err(e) => {
                    problems.push((i, Some(Problem::Refused(e))));
                    Transform::IDENTITY
                }
            };
            let index = |i: usize| i as u32;
            let weights = node.weights.as_ref().map_or(0, |w| index(w.len()));
            if let Some(m) = node.mesh.map(|m| m.value()) {
                if let Some(count) = instances.get_mut(m) {
                    *count += 1;
                }
                if weights > 0 {
                    weighted.push((index(m), weights));
                }
            }
            let light = node.extensions.as_ref();
            nodes.push(NodeEntry {
                local,
                name: node.name.as_deref(),
            });
            refs.push(NodeRefs {
                mesh: node.mesh.map(|m| index(m.value())),
                skin: node.skin.map(|s| index(s.value())),
                camera: node.camera.map(|c| index(c.value())),
                light: light
                    .and_then(|e| e.khr_lights_punctual.as_ref())
                    .map(|l| index(l.light.value())),
            });
        }
        first_child.push(children.len() as u32);
        check_acyclic(&parent)?;
        Ok(NodeTable {
            hierarchy: Hierarchy {
                parent,
                first_child,
                children,
            },
            nodes,
            refs,
            problems,
            instances,
            weighted,
        })
    }

    /// How many nodes of the whole file draw each mesh (`meshes` of them), from the
    /// table instead of another sweep over the parsed JSON.
    pub(crate) fn mesh_instances(&self, meshes: usize) -> Vec<usize> {
        let mut count: Vec<usize> = self.instances.iter().map(|&c| c as usize).collect();
        count.resize(meshes, 0);
        count
    }

    /// The morph weights every node of the file drawing a mesh with morph targets gets:
    /// per such node, the larger of its mesh's target count (`targets`, by mesh index)
    /// and the length of its own `weights`. Saturates (the budget then refuses it).
    pub(crate) fn morph_weights(&self, targets: &[u64]) -> u64 {
        let target = |m: usize| targets.get(m).copied().unwrap_or(0);
        let mut total = self
            .instances
            .iter()
            .enumerate()
            .map(|(m, &count)| u64::from(count).saturating_mul(target(m)))
            .fold(0u64, u64::saturating_add);
        // Nodes listing more weights than their mesh has targets get their own count.
        for &(m, w) in &self.weighted {
            let t = target(m as usize);
            if t > 0 && u64::from(w) > t {
                total = total.saturating_add(u64::from(w) - t);
            }
        }
        total
    }

    /// Judges node `i`'s transform as it is loaded: its error if it was refused, else
    /// `Ok`, with the renormalisation warning (given once) pushed onto `warnings`.
    pub(crate) fn check(&mut self, i: usize, warnings: &mut Vec<String>) -> Result<()> {
        if self.problems.is_empty() {
            return Ok(());
        }
        let Ok(at) = self.problems.binary_search_by_key(&i, |&(n, _)| n) else {
            return Ok(());
        };
        match self.problems[at].1.take() {
            Some(Problem::Refused(e)) => Err(e),
            Some(Problem::Renormalised(w)) => {
                warnings.push(w);
                Ok(())
            }
            None => Ok(()),
        }
    }
}

/// Each node has at most one parent, so walking up from any node either reaches a root
/// or loops: rejects the loop.
fn check_acyclic(parent: &[Option<usize>]) -> Result<()> {
    // 0 = unvisited, 1 = on the current walk, 2 = known to reach a root.
    let n = parent.len();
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
    Ok(())
}

impl Hierarchy {
    /// Builds the parent table and rejects two parents and cycles (the hierarchy part of
    /// [`NodeTable::read`]).
    pub fn analyze(doc: &Document) -> Result<Self> {
        NodeTable::read(doc).map(|t| t.hierarchy)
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
pub(crate) fn transform(node: &gltf::Node<'_>) -> Result<(Transform, Option<String>)> {
    let (matrix, t, r, s) = match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => (Some(matrix), [0.0; 3], [0.0; 4], [0.0; 3]),
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => (None, translation, rotation, scale),
    };
    let json = gltf::json::Node {
        matrix: matrix.map(|m| Mat4::from_cols_array_2d(&m).to_cols_array()),
        translation: Some(t),
        rotation: Some(gltf::json::scene::UnitQuaternion(r)),
        scale: Some(s),
        ..Default::default()
    };
    transform_json(node.index(), &json)
}

/// [`transform`] of the parsed JSON node `idx`, by the `gltf` crate's `Node::transform`
/// rules: a `matrix` wins, missing TRS parts are the identity's.
fn transform_json(idx: usize, node: &gltf::json::Node) -> Result<(Transform, Option<String>)> {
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
    match node.matrix {
        Some(matrix) => {
            let m = Mat4::from_cols_array(&matrix);
            let t = Transform::from_mat4(m).map_err(refused)?;
            Ok((t, None))
        }
        None => {
            let translation = node.translation.unwrap_or([0.0; 3]);
            let rotation = node.rotation.unwrap_or_default().0;
            let scale = node.scale.unwrap_or([1.0; 3]);
            let t = Vec3::from_array(translation);
            let s = Vec3::from_array(scale);
            let q = Quat::from_array(rotation);
            if !t.is_finite() || !s.is_finite() || !q.is_finite() {
                return Err(invalid(
                    "NaN or infinite translation, rotation or scale".into(),
                ));
            }
            // The usual case, a unit quaternion to float precision, is kept as it is (as
            // `Transform::validated` keeps it); anything else is divided by its length.
            let len2 = q.length_squared();
            if (len2 - 1.0).abs() <= 4.0 * f32::EPSILON {
                return Ok((Transform::from_trs(t, q, s), None));
            }
            let len = len2.sqrt();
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
    use super::{Hierarchy, NodeTable};
    use crate::error::LoadError;
    use crate::{LoadOptions, load_bytes};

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

    #[test]
    fn the_tables_counts_equal_a_sweep_of_the_documents_nodes() {
        // Node 3 is in no scene: instances count every node of the file, as
        // gltf-transform does (and as `FileStats::of` counts from the JSON).
        let d = doc(r#"{"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
            "nodes": [
                {"mesh": 1, "children": [1]}, {"mesh": 0, "weights": [0.5, 0.25]},
                {"mesh": 1, "weights": [1]}, {"mesh": 1}, {}
            ],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]},
                       {"primitives": [{"attributes": {"POSITION": 0}}]}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                "min": [0, 0, 0], "max": [1, 1, 0]}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}],
            "buffers": [{"byteLength": 36}]
        }"#);
        let t = NodeTable::read(&d).unwrap();
        assert_eq!(t.mesh_instances(2), [1, 3]);
        assert_eq!(
            t.mesh_instances(2),
            crate::gltf::file_stats::FileStats::of(&d).mesh_instances
        );
        assert_eq!(
            t.weighted,
            [(0, 2), (1, 1)],
            "(mesh, weights) of nodes 1 and 2"
        );
        // Mesh 0 with 3 targets: node 1 (2 weights) gets 3; mesh 1 with 1 target: nodes
        // 0, 2 (1 weight) and 3 get 1 each. Without targets no node gets any.
        assert_eq!(t.morph_weights(&[3, 1]), 3 + 3);
        // Mesh 0 without targets, mesh 1 with 0 targets: none.
        assert_eq!(t.morph_weights(&[0, 0]), 0);
        // Node 1's 2 weights beat mesh 0's 1 target.
        assert_eq!(t.morph_weights(&[1, 0]), 2);
        // The same as counting node by node through the gltf crate.
        for targets in [[3u64, 1], [1, 4], [2, 0], [0, 2]] {
            let by_node: u64 = d
                .nodes()
                .filter_map(|n| {
                    let w = n.weights().map_or(0, |w| w.len() as u64);
                    Some((targets[n.mesh()?.index()], w))
                })
                .filter(|&(t, _)| t > 0)
                .map(|(t, w)| t.max(w))
                .sum();
            assert_eq!(t.morph_weights(&targets), by_node, "{targets:?}");
        }
        assert_eq!(
            t.morph_weights(&[u64::MAX, u64::MAX]),
            u64::MAX,
            "saturates"
        );
        // A mesh index past the count given is not counted (nor a panic).
        assert_eq!(t.mesh_instances(1), [1]);
    }

    #[test]
    fn the_table_holds_what_the_json_says_in_file_order() {
        let d = doc(r#"{"asset": {"version": "2.0"},
            "nodes": [
                {"name": "root", "children": [1, 2], "translation": [1, 2, 3]},
                {"mesh": 0, "skin": 0, "matrix": [2,0,0,0, 0,2,0,0, 0,0,2,0, 4,5,6,1]},
                {"camera": 0, "rotation": [0, 0, 0, 2]}
            ],
            "cameras": [{"type": "perspective", "perspective": {"yfov": 1, "znear": 0.1}}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
            "skins": [{"joints": [0]}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                "min": [0, 0, 0], "max": [1, 1, 0]}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}],
            "buffers": [{"byteLength": 36}]
        }"#);
        let mut t = NodeTable::read(&d).unwrap();
        let names: Vec<_> = t.nodes.iter().map(|e| e.name).collect();
        assert_eq!(names, [Some("root"), None, None]);
        let refs: Vec<_> = t
            .refs
            .iter()
            .map(|e| (e.mesh, e.skin, e.camera, e.light))
            .collect();
        assert_eq!(
            refs,
            [
                (None, None, None, None),
                (Some(0), Some(0), None, None),
                (None, None, Some(0), None)
            ]
        );
        // The same transforms as converting each node on its own.
        for node in d.nodes() {
            let (local, _) = super::transform(&node).unwrap();
            assert_eq!(t.nodes[node.index()].local, local);
        }
        let m = t.nodes[1].local.to_affine();
        assert_eq!(m.translation, glam::Vec3A::new(4.0, 5.0, 6.0));
        assert_eq!(m.matrix3.x_axis, glam::Vec3A::new(2.0, 0.0, 0.0));
        // Node 2's rotation (length 2) was renormalised: one warning, given once.
        let mut warnings = Vec::new();
        t.check(0, &mut warnings).unwrap();
        t.check(2, &mut warnings).unwrap();
        t.check(2, &mut warnings).unwrap();
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(warnings[0].starts_with("node 2: "), "{warnings:?}");
        assert_eq!(t.hierarchy.parent, vec![None, Some(0), Some(0)]);
    }

    #[test]
    fn the_table_reads_the_json_as_the_gltf_crates_accessors_do() {
        // Lights, weights, matrices and partial TRS, each against the `gltf` crate's own
        // wrappers (the table reads the parsed JSON directly).
        let d = doc(
            r#"{"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_lights_punctual"],
            "extensions": {"KHR_lights_punctual": {"lights": [
                {"type": "point"}, {"type": "directional"}]}},
            "nodes": [
                {"children": [1, 2], "extensions": {"KHR_lights_punctual": {"light": 1}}},
                {"scale": [2, 3, 4], "weights": [0.5, 0.5, 0.5]},
                {"matrix": [1,0,0,0, 0,0,-1,0, 0,1,0,0, 7,8,9,1],
                 "extensions": {"KHR_lights_punctual": {"light": 0}}},
                {"translation": [1, 2, 3], "rotation": [0, 0.6, 0, 0.8]}
            ]}"#,
        );
        let t = NodeTable::read(&d).unwrap();
        for node in d.nodes() {
            let e = &t.nodes[node.index()];
            let light = t.refs[node.index()].light;
            assert_eq!(light, node.light().map(|l| l.index() as u32));
            let theirs = glam::Mat4::from_cols_array_2d(&node.transform().matrix());
            let ours = glam::Mat4::from(e.local.to_affine());
            assert!(ours.abs_diff_eq(theirs, 1e-6), "node {}", node.index());
        }
        let lights: Vec<_> = t.refs.iter().map(|e| e.light).collect();
        assert_eq!(lights, [Some(1), None, Some(0), None]);
    }

    #[test]
    fn a_child_index_past_the_end_is_an_error_even_unvalidated() {
        // Validation refuses it first in a load; the table does not rely on that.
        let root = gltf::json::Root::from_slice(
            br#"{"asset": {"version": "2.0"}, "nodes": [{"children": [5]}]}"#,
        )
        .unwrap();
        let d = gltf::Document::from_json_without_validation(root);
        match NodeTable::read(&d) {
            Err(LoadError::IndexOutOfRange { path }) => assert_eq!(path, "nodes[0].children"),
            other => panic!("expected an index error, got {other:?}"),
        }
    }

    fn gltf_with(nodes: &str, scenes: &str) -> Vec<u8> {
        format!(r#"{{"asset": {{"version": "2.0"}}, "nodes": {nodes}, "scenes": {scenes}}}"#)
            .into_bytes()
    }

    #[test]
    fn transform_problems_are_reported_in_spawn_order_and_only_for_loaded_nodes() {
        // Depth-first from root 0, whose children are [2, 1]: node 2 is reached before
        // node 1, so its refusal is the one reported, as when nodes were spawned one by
        // one.
        let bad = r#"{"rotation": [0, 0, 0, 0]}"#;
        let nodes = format!(r#"[{{"children": [2, 1]}}, {bad}, {bad}, {bad}]"#);
        let bytes = gltf_with(&nodes, r#"[{"nodes": [0]}, {"nodes": [3]}]"#);
        match load_bytes(&bytes, &LoadOptions::default()) {
            Err(LoadError::InvalidTransform { node, .. }) => assert_eq!(node, 2),
            other => panic!("expected node 2's transform refused, got {other:?}"),
        }
        // A bad node no loaded scene reaches refuses nothing; its warning is not given.
        let nodes = r#"[{"children": [2, 1]},
            {"rotation": [0, 0, 0, 2]}, {"rotation": [0, 0, 3, 0]},
            {"rotation": [0, 0, 0, 0]}, {"rotation": [0, 5, 0, 0]}]"#;
        let bytes = gltf_with(nodes, r#"[{"nodes": [0]}, {"nodes": [3, 4]}]"#);
        let l = load_bytes(&bytes, &LoadOptions::default()).unwrap();
        assert_eq!(l.scene.node_count(), 3);
        let renormalised: Vec<&str> = l
            .warnings
            .iter()
            .filter(|w| w.contains("normalised"))
            .map(|w| &w[..7])
            .collect();
        assert_eq!(renormalised, ["node 2:", "node 1:"], "{:?}", l.warnings);
    }
}
