//! What a load returns: the [`Scene`] and everything needed to relate it to the file.

use armature_scenegraph::{MaterialId, MeshId, NodeId, NodeTable, Scene, TextureId};

use crate::animation::Clip;
use crate::skin::{Skin, UnloadedRig};

/// The file formats the loader knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Format {
    /// glTF 2.0 JSON (`.gltf`), with external or embedded buffers.
    Gltf,
    /// Binary glTF 2.0 (`.glb`).
    Glb,
    /// Armature's RON scene format (`.ron`), see [`crate::ron`].
    Ron,
    /// A URDF robot description (`.urdf`), see `crate::urdf` (feature `urdf`).
    Urdf,
    /// An STL mesh (`.stl`, binary or ASCII), opened on its own (feature `urdf`).
    Stl,
    /// A Wavefront OBJ mesh (`.obj`), opened on its own (feature `urdf`).
    Obj,
    /// A COLLADA mesh (`.dae`), opened on its own: y-up metres, as its `<up_axis>` and
    /// `<unit>` say (feature `urdf`).
    Collada,
    /// A MuJoCo MJCF model (`.mjcf`, or `.xml` whose root element is `<mujoco>`), see
    /// `crate::mjcf` (feature `mjcf`).
    Mjcf,
}

/// The format's usual name, for messages: `glTF`, `GLB`, `RON`, `URDF`, `STL`, `OBJ`,
/// `COLLADA`.
impl std::fmt::Display for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Format::Gltf => "glTF",
            Format::Glb => "GLB",
            Format::Ron => "RON",
            Format::Urdf => "URDF",
            Format::Stl => "STL",
            Format::Obj => "OBJ",
            Format::Collada => "COLLADA",
            Format::Mjcf => "MJCF",
        })
    }
}

impl Format {
    /// The format for a file extension (case-insensitive, without the dot).
    pub fn from_extension(ext: &str) -> Option<Format> {
        match ext.to_ascii_lowercase().as_str() {
            "gltf" => Some(Format::Gltf),
            "glb" => Some(Format::Glb),
            "ron" => Some(Format::Ron),
            "urdf" => Some(Format::Urdf),
            "stl" => Some(Format::Stl),
            "obj" => Some(Format::Obj),
            "dae" => Some(Format::Collada),
            "mjcf" => Some(Format::Mjcf),
            _ => None,
        }
    }
}

/// Where a scene node came from in the file.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct NodeSource {
    /// The node's index in the file (glTF: its index in `nodes`).
    pub index: usize,
    /// The source index of its parent, `None` for a root.
    pub parent: Option<usize>,
    /// The file's mesh index the node draws, if any.
    pub mesh: Option<usize>,
    /// The file's skin index, if any.
    pub skin: Option<usize>,
    /// The file's camera index, if any.
    pub camera: Option<usize>,
    /// The file's light index (KHR_lights_punctual), if any.
    pub light: Option<usize>,
}

impl NodeSource {
    /// A source record with only an index and a parent.
    pub fn new(index: usize, parent: Option<usize>) -> Self {
        NodeSource {
            index,
            parent,
            mesh: None,
            skin: None,
            camera: None,
            light: None,
        }
    }
}

/// The two-way map between the file's node indices and the scene's [`NodeId`]s.
#[derive(Clone, Debug, Default)]
pub struct SourceMap {
    by_index: Vec<Option<NodeId>>,
    /// The loaded nodes, found by slot ([`NodeTable`]: one array read, no hashing, since a
    /// load's nodes come from one scene whose slots are dense); a node's position there
    /// is its place in `sources`.
    nodes: NodeTable,
    sources: Vec<NodeSource>,
}

impl SourceMap {
    /// An empty map for a file with `source_nodes` nodes.
    pub fn with_source_len(source_nodes: usize) -> Self {
        SourceMap {
            by_index: vec![None; source_nodes],
            nodes: NodeTable::with_capacity(source_nodes),
            sources: Vec::with_capacity(source_nodes),
        }
    }

    /// The position of `id`'s entry in `sources`.
    fn position(&self, id: NodeId) -> Option<usize> {
        self.nodes.position(id)
    }

    /// Records that the scene node `id` came from `source`. Grows the index table when
    /// the index is past its end.
    pub fn insert(&mut self, id: NodeId, source: NodeSource) {
        if source.index >= self.by_index.len() {
            self.by_index.resize(source.index + 1, None);
        }
        self.by_index[source.index] = Some(id);
        match self.nodes.insert(id) {
            (at, false) => self.sources[at] = source,
            (_, true) => self.sources.push(source),
        }
    }

    /// The scene node made from the file's node `index`; `None` when that node was not
    /// loaded (not in the chosen scene) or does not exist.
    pub fn node(&self, index: usize) -> Option<NodeId> {
        self.by_index.get(index).copied().flatten()
    }

    /// Where the scene node came from.
    pub fn source(&self, id: NodeId) -> Option<&NodeSource> {
        self.position(id).map(|at| &self.sources[at])
    }

    /// The file's node index of a scene node.
    pub fn index_of(&self, id: NodeId) -> Option<usize> {
        self.source(id).map(|s| s.index)
    }

    /// The number of nodes the file has (loaded or not).
    pub fn source_len(&self) -> usize {
        self.by_index.len()
    }

    /// The number of nodes loaded.
    pub fn len(&self) -> usize {
        self.sources.len()
    }

    /// `true` when no node was loaded.
    pub fn is_empty(&self) -> bool {
        self.sources.is_empty()
    }

    /// Every loaded node with its source, in the file's node order.
    pub fn iter(&self) -> impl Iterator<Item = (NodeId, &NodeSource)> + '_ {
        self.by_index
            .iter()
            .flatten()
            .filter_map(|&id| self.position(id).map(|at| (id, &self.sources[at])))
    }
}

/// One scene of the file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneInfo {
    /// The scene's name.
    pub name: Option<String>,
    /// Its root nodes (source indices), in order.
    pub roots: Vec<usize>,
}

/// A loaded file: the scene and what relates it to the file.
pub struct Loaded {
    /// The scene, already propagated ([`Scene::update`] was called), so world matrices
    /// can be read at once.
    pub scene: Scene,
    /// The format the file was read as.
    pub format: Format,
    /// The file's scenes.
    pub scenes: Vec<SceneInfo>,
    /// The file's default scene (glTF `scene`, else 0; `None` without scenes).
    pub default_scene: Option<usize>,
    /// The scene that was loaded (`None`: the file has no scenes, so every root node was
    /// loaded).
    pub scene_index: Option<usize>,
    /// File node index ↔ scene node.
    pub nodes: SourceMap,
    /// The file's nodes that no scene reaches. They are reported, not loaded (except for a
    /// file without scenes, where every node is loaded and this is empty).
    pub unreachable: Vec<usize>,
    /// The file's meshes, by index, as stored in `scene.assets.meshes`.
    pub meshes: Vec<MeshId>,
    /// The file's materials, by index, as stored in `scene.assets.materials`.
    pub materials: Vec<MaterialId>,
    /// The file's textures, by index; `None` where the image was missing or could not be
    /// decoded (see the warnings) or was not needed.
    pub textures: Vec<Option<TextureId>>,
    /// Skins (joints, inverse bind matrices).
    pub skins: Vec<Skin>,
    /// What animates the skin joints outside the loaded scene (see [`UnloadedRig`]):
    /// one for the whole load, however many skins share those joints; `None` when every
    /// joint is loaded or the format has no skins.
    pub unloaded_rig: Option<std::sync::Arc<UnloadedRig>>,
    /// Animations, one clip per file animation in file order, bound to the scene's
    /// nodes (see [`crate::gltf::animation`] for what a glTF file's clips leave out).
    pub animations: Vec<Clip>,
    /// Problems that did not stop the load (missing images, unknown extensions, …).
    pub warnings: Vec<String>,
    /// What a glTF file says about itself beyond the scene (extensions, image encodings,
    /// material slots, attribute names: [`GltfSummary`](crate::gltf::summary::GltfSummary));
    /// `None` for other formats.
    pub gltf: Option<crate::gltf_summary::GltfSummary>,
}

impl std::fmt::Debug for Loaded {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Loaded")
            .field("format", &self.format)
            .field("nodes", &self.scene.node_count())
            .field("scene_index", &self.scene_index)
            .field("scenes", &self.scenes)
            .field("unreachable", &self.unreachable)
            .field("meshes", &self.meshes.len())
            .field("skins", &self.skins.len())
            .field("animations", &self.animations.len())
            .field("warnings", &self.warnings)
            .finish_non_exhaustive()
    }
}

impl Loaded {
    /// The one constructor every format's load ends with: `scene` (already propagated),
    /// read as `format`, its nodes related to the file by `nodes`; the file's meshes,
    /// materials and textures are the scene's assets in slot order (their insertion
    /// order). No scenes, skins, animations or warnings: a format that has them sets
    /// those fields on the result (`Loaded { animations, ..Loaded::new(..) }`).
    pub fn new(scene: Scene, format: Format, nodes: SourceMap) -> Loaded {
        Loaded {
            meshes: scene.assets.meshes.keys().collect(),
            materials: scene.assets.materials.keys().collect(),
            textures: scene.assets.textures.keys().map(Some).collect(),
            scene,
            format,
            scenes: Vec::new(),
            default_scene: None,
            scene_index: None,
            nodes,
            unreachable: Vec::new(),
            skins: Vec::new(),
            unloaded_rig: None,
            animations: Vec::new(),
            warnings: Vec::new(),
            gltf: None,
        }
    }

    /// The rig that animates the skin joints outside the loaded scene (see
    /// [`UnloadedRig`]); `None` when every joint is loaded or the format has no skins.
    pub fn unloaded_rig(&self) -> Option<&UnloadedRig> {
        self.unloaded_rig.as_deref()
    }

    /// Poses every skin's joints outside the loaded scene at `time` (seconds) of
    /// animation `animation` (an index of [`Loaded::animations`]; `None`: the rest pose),
    /// through [`Loaded::unloaded_rig`] ([`Skin::pose_unloaded_joints`]). Pose the loaded
    /// nodes with the same clip (its player) and propagate for the whole pose; nothing
    /// changes when every joint is loaded.
    pub fn pose_unloaded_joints(&mut self, animation: Option<usize>, time: f32) {
        let Some(rig) = self.unloaded_rig.clone() else {
            return;
        };
        for skin in &mut self.skins {
            skin.pose_unloaded_joints(&mut self.scene, &rig, animation, time);
        }
    }

    /// The file's mesh index of a mesh asset.
    pub fn mesh_index(&self, id: MeshId) -> Option<usize> {
        self.meshes.iter().position(|&m| m == id)
    }
}

#[cfg(test)]
mod tests {
    use armature_scenegraph::{Scene, Transform};

    use super::{NodeSource, SourceMap};

    #[test]
    fn formats_display_their_usual_names() {
        use super::Format;
        let names: Vec<String> = [
            Format::Gltf,
            Format::Glb,
            Format::Ron,
            Format::Urdf,
            Format::Stl,
            Format::Obj,
            Format::Collada,
        ]
        .iter()
        .map(ToString::to_string)
        .collect();
        assert_eq!(
            names,
            ["glTF", "GLB", "RON", "URDF", "STL", "OBJ", "COLLADA"]
        );
    }

    #[test]
    fn source_map_answers_both_ways_and_a_second_insert_replaces_the_first() {
        let mut scene = Scene::new();
        let a = scene.spawn(None, Transform::IDENTITY).unwrap();
        let b = scene.spawn(Some(a), Transform::IDENTITY).unwrap();
        let mut map = SourceMap::with_source_len(2);
        map.insert(a, NodeSource::new(1, None));
        map.insert(b, NodeSource::new(0, Some(1)));
        assert_eq!(
            (map.node(1), map.node(0), map.node(2)),
            (Some(a), Some(b), None)
        );
        assert_eq!(map.index_of(b), Some(0));
        assert_eq!(map.source(b).unwrap().parent, Some(1));
        // File order, not insertion order.
        let order: Vec<_> = map.iter().map(|(id, s)| (id, s.index)).collect();
        assert_eq!(order, vec![(b, 0), (a, 1)]);
        // The same node again: its source is replaced, nothing is counted twice.
        let mut again = NodeSource::new(1, None);
        again.mesh = Some(7);
        map.insert(a, again.clone());
        assert_eq!(map.len(), 2);
        assert_eq!(map.source(a), Some(&again));
        // An index past the end grows the table.
        let c = scene.spawn(None, Transform::IDENTITY).unwrap();
        map.insert(c, NodeSource::new(5, None));
        assert_eq!((map.source_len(), map.node(5), map.len()), (6, Some(c), 3));
        // A node of another scene is not in the map.
        let other = Scene::new().spawn(None, Transform::IDENTITY).unwrap();
        assert_eq!(map.source(other), None);
    }

    #[test]
    fn source_map_keeps_nodes_that_share_a_slot() {
        // Two scenes' first nodes share slot 1: the second goes to the node table's
        // overflow (stale and respawned ids, and slots past the end, are the table's own
        // tests in armature-scenegraph's node_table.rs).
        let a = Scene::new().spawn(None, Transform::IDENTITY).unwrap();
        let b = Scene::new().spawn(None, Transform::IDENTITY).unwrap();
        assert_eq!(a.index_and_generation().0, b.index_and_generation().0);
        let mut map = SourceMap::with_source_len(2);
        map.insert(a, NodeSource::new(0, None));
        map.insert(b, NodeSource::new(1, None));
        assert_eq!((map.index_of(a), map.index_of(b)), (Some(0), Some(1)));
        // Replacing the one in the overflow table replaces it there.
        map.insert(b, NodeSource::new(1, Some(0)));
        assert_eq!(map.source(b).unwrap().parent, Some(0));
        assert_eq!(map.len(), 2);
        let order: Vec<_> = map.iter().map(|(id, s)| (id, s.index)).collect();
        assert_eq!(order, vec![(a, 0), (b, 1)]);
    }
}
