//! glTF 2.0: loading `.gltf`/`.glb` into a [`Scene`], and
//! writing scenes back ([`write`](mod@write)).
//!
//! The public surface: [`load`] and [`load_from_slice`] (also through [`crate::load`]), the
//! writer ([`write`](mod@write)), what a load reports ([`summary`], [`skin`],
//! [`animation`], [`morph`]), the conversions of single objects ([`mesh`], [`material`],
//! [`camera`], [`light`]), the extensions known and what this build does with them ([`extensions`]) and the
//! `.glb` container ([`is_glb`], [`build_glb`]).
//!
//! Crate-private, one module per concept: `document` (parsing, validation, buffers),
//! `uri` (data URIs, percent-decoding, the trust rules), `glb` (the binary container),
//! `accessor` (strided, sparse, normalized reads), `nodes` (the forest checks and the
//! node table the scene is built from).

pub(crate) mod accessor;
pub mod animation;
pub mod camera;
pub mod codecs;
pub(crate) mod document;
#[cfg(feature = "draco")]
pub mod draco;
pub mod extensions;
pub mod file_stats;
pub(crate) mod glb;
pub mod image_header;
pub mod light;
pub mod material;
pub mod mesh;
pub mod meshopt;
pub mod morph;
pub(crate) mod nodes;
pub mod skin;
pub mod summary;
#[cfg(feature = "ktx2")]
pub mod texture_codecs;
pub(crate) mod uri;
pub mod variants;
pub mod write;

pub use glb::{build as build_glb, is_glb};

use std::path::Path;

use armature_scenegraph::{
    BatchParent, Camera, Light, MaterialId, MeshId, MeshRef, NodeBatch, NodeId, Scene, TextureId,
};

use crate::animation::Clip;

use crate::error::{LoadError, Result};
use crate::loaded::{Format, Loaded, NodeSource, SceneInfo, SourceMap};
use crate::options::{LoadOptions, SceneSelection};
use crate::trust::Session;
use crate::trust::budget::primitive_bytes;

/// Loads a `.gltf` or `.glb` file (by its content, whatever its extension). External
/// files it names resolve relative to its folder, under the trust rules of
/// [`LoadOptions`].
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Loaded> {
    let session = Session::new(Some(crate::paths::base_folder(path)), opts);
    load_in(path, opts, &session)
}

/// Loads a glTF file as part of a load (a RON mesh or include, a URDF visual): under
/// that load's trust root, limits and memory budget.
pub(crate) fn load_in(path: &Path, opts: &LoadOptions, session: &Session) -> Result<Loaded> {
    let bytes = session.read(path, "the glTF file")?;
    from_slice_in(&bytes, Some(crate::paths::base_folder(path)), opts, session)
}

/// Loads glTF (JSON or binary) from bytes. `base` is the folder relative URIs resolve
/// against (normally the file's folder).
pub fn load_from_slice(bytes: &[u8], base: Option<&Path>, opts: &LoadOptions) -> Result<Loaded> {
    let session = Session::new(base, opts);
    from_slice_in(bytes, base, opts, &session)
}

fn from_slice_in(
    bytes: &[u8],
    base: Option<&Path>,
    opts: &LoadOptions,
    session: &Session,
) -> Result<Loaded> {
    let limits = opts.limits;
    if bytes.len() as u64 > limits.max_file_bytes {
        return Err(LoadError::limit(
            "the file",
            bytes.len() as u64,
            limits.max_file_bytes,
            "bytes",
        ));
    }
    let mut warnings = Vec::new();
    charge_json(bytes, session)?;
    let imported = document::parse(bytes, &mut warnings)?;
    let doc = &imported.document;
    let node_count = doc.nodes().len();
    if node_count > limits.max_nodes {
        return Err(LoadError::limit(
            "the node count",
            node_count as u64,
            limits.max_nodes as u64,
            "nodes",
        ));
    }
    session.budget.charge_nodes(
        || format!("the file's {node_count} nodes"),
        node_count as u64,
    )?;
    let mut table = nodes::NodeTable::read(doc)?;
    let hierarchy = &table.hierarchy;
    hierarchy.check_scenes(doc)?;
    let (scenes, default_scene) = scene_infos(doc);
    let scene_index = choose_scene(&opts.scene, &scenes, default_scene)?;
    let unreachable = hierarchy.unreachable(doc);

    let resolver = uri::Resolver {
        base: base.map(Path::to_path_buf).or_else(|| opts.root.clone()),
        session,
        options: opts,
    };
    let buffers = document::Buffers::resolve(doc, imported.bin, &resolver)?;
    let reader = accessor::Reader::new(&buffers, limits, &session.budget);
    #[cfg(feature = "draco")]
    let draco = draco::decode_all(doc, &buffers, &limits, &session.budget)?;
    #[cfg(feature = "draco")]
    let reader = reader.with_decoded(&draco);
    let mut scene = Scene::with_capacity(node_count);
    let (materials, textures, image_reads) =
        convert_materials(doc, &mut scene, &resolver, &buffers, opts, &mut warnings)?;
    let meshes = convert_meshes(doc, &mut scene, &reader, &materials, session, &mut warnings)?;
    charge_morph_weights(&table, &scene, &meshes, session)?;
    let components = NodeComponents {
        meshes: &meshes,
        cameras: convert_cameras(doc, &mut warnings),
        lights: convert_lights(doc, &mut warnings),
    };
    let roots: Vec<usize> = match scene_index {
        Some(i) => scenes[i].roots.clone(),
        None => (0..node_count)
            .filter(|&i| hierarchy.parent[i].is_none())
            .collect(),
    };
    let map = spawn_nodes(
        doc,
        &mut table,
        &roots,
        &components,
        &mut scene,
        &mut warnings,
    )?;
    let skins = doc
        .skins()
        .map(|s| skin::convert(&mut scene, &s, &reader, &map, &table.hierarchy, doc))
        .collect::<Result<Vec<_>>>()?;
    attach_skins(&mut scene, &map, &skins, &mut warnings);
    let unloaded_rig = if skins.is_empty() {
        None
    } else {
        skin::unloaded_rig(doc, &reader, &map, &table.hierarchy)?.map(std::sync::Arc::new)
    };
    let animations = convert_animations(doc, &reader, &map, &mut warnings)?;

    let variants = variants::read(doc, &materials, &meshes, &mut warnings);
    let stats =
        file_stats::FileStats::with_mesh_instances(doc, table.mesh_instances(doc.meshes().len()));
    scene.update();
    let format = if imported.is_glb {
        Format::Glb
    } else {
        Format::Gltf
    };
    let mut loaded = Loaded {
        scenes,
        default_scene,
        scene_index,
        unreachable,
        // By file index, which the slot order need not be (an image that failed is None).
        meshes,
        materials,
        textures,
        skins,
        unloaded_rig,
        animations,
        warnings,
        gltf: Some(summary::GltfSummary {
            variants,
            ..summary::GltfSummary::with_stats(doc, &buffers, &resolver, &image_reads, stats)
        }),
        ..Loaded::new(scene, format, map)
    };
    if let Some(name) = &opts.variant {
        loaded.apply_variant(Some(name))?;
    }
    Ok(loaded)
}

/// The bytes the parsed JSON document holds per object (measured: a file of a million
/// empty nodes peaks at about 900 bytes per node with the scene's own
/// [`Budget::NODE_BYTES`](crate::trust::Budget::NODE_BYTES)).
const JSON_OBJECT_BYTES: u64 = 640;

/// Charges the JSON document to the budget before it is parsed: at most one object per
/// `{` (a bound: braces inside strings count too), so a small file of millions of empty
/// objects is refused before the parser allocates them.
fn charge_json(bytes: &[u8], session: &Session) -> Result<()> {
    let json = if glb::is_glb(bytes) {
        glb::parse(bytes)?.json
    } else {
        bytes
    };
    let objects = count_byte(json, b'{');
    session.budget.charge_items(
        || format!("the glTF JSON's {objects} objects"),
        objects,
        JSON_OBJECT_BYTES,
    )?;
    Ok(())
}

/// How often `byte` occurs in `bytes`: in blocks of 255 with a byte-wide sum, which
/// vectorises (a plain `filter().count()` over the 12 MB of a 100 000-node file took about
/// as long as checking its whole hierarchy).
fn count_byte(bytes: &[u8], byte: u8) -> u64 {
    bytes
        .chunks(255)
        .map(|block| u64::from(block.iter().map(|&b| u8::from(b == byte)).sum::<u8>()))
        .sum()
}

/// The file's scenes and its default scene (`scene`, else 0 when there are scenes).
fn scene_infos(doc: &gltf::Document) -> (Vec<SceneInfo>, Option<usize>) {
    let scenes: Vec<SceneInfo> = doc
        .scenes()
        .map(|s| SceneInfo {
            name: s.name().map(str::to_owned),
            roots: s.nodes().map(|n| n.index()).collect(),
        })
        .collect();
    let default_scene = doc
        .default_scene()
        .map(|s| s.index())
        .or((!scenes.is_empty()).then_some(0));
    (scenes, default_scene)
}

/// The material ids and texture ids by file index, and what was read of each image by
/// image index.
type ConvertedMaterials = (
    Vec<MaterialId>,
    Vec<Option<TextureId>>,
    Vec<Option<summary::ImageRead>>,
);

/// Every material into `scene.assets` (and, through them, the textures they use, each
/// image decoded once unless `skip_images`); returns the material ids by file index, the
/// texture ids by file index and, by image index, what was read of each image (for the
/// summary, which then does not read it again).
fn convert_materials(
    doc: &gltf::Document,
    scene: &mut Scene,
    resolver: &uri::Resolver<'_>,
    buffers: &document::Buffers<'_>,
    opts: &LoadOptions,
    warnings: &mut Vec<String>,
) -> Result<ConvertedMaterials> {
    let mut textures = material::Textures {
        resolver,
        buffers,
        slots: vec![None; doc.textures().len()],
        images: vec![None; doc.images().len()],
        reads: vec![None; doc.images().len()],
    };
    let mut materials = Vec::with_capacity(doc.materials().len());
    for m in doc.materials() {
        let mat = material::convert(&m, scene, &mut textures, opts.skip_images, warnings)?;
        materials.push(scene.assets.materials.insert(mat));
    }
    let texture_ids = textures.slots.iter().map(|s| s.flatten()).collect();
    Ok((materials, texture_ids, textures.reads))
}

/// Every mesh into `scene.assets`, each once; returns the ids by file index.
fn convert_meshes(
    doc: &gltf::Document,
    scene: &mut Scene,
    reader: &accessor::Reader<'_, '_>,
    materials: &[MaterialId],
    session: &Session,
    warnings: &mut Vec<String>,
) -> Result<Vec<MeshId>> {
    let mut meshes = Vec::with_capacity(doc.meshes().len());
    for m in doc.meshes() {
        let mut mesh = mesh::convert(&m, reader, materials, warnings)?;
        crate::tangents::for_normal_maps(&mut mesh, m.index(), &scene.assets, warnings);
        // Decoded data is bounded by the buffers' limits; the budget counts it too.
        let bytes = mesh
            .primitives
            .iter()
            .map(primitive_bytes)
            .fold(0, u64::saturating_add);
        session
            .budget
            .charge(|| format!("meshes[{}]", m.index()), bytes)?;
        meshes.push(scene.assets.meshes.insert(mesh));
    }
    Ok(meshes)
}

/// Charges the morph weights every node drawing a mesh with morph targets gets (its own
/// vector, one weight per target: [`morph::initial_weights`]), before any is made. Every
/// node of the file is counted, loaded or not: a bound.
fn charge_morph_weights(
    table: &nodes::NodeTable<'_>,
    scene: &Scene,
    meshes: &[MeshId],
    session: &Session,
) -> Result<()> {
    // Targets per mesh once, then the node table's per-mesh counts (not the JSON).
    let targets: Vec<u64> = meshes
        .iter()
        .map(|&mesh| {
            scene.assets.meshes[mesh]
                .primitives
                .iter()
                .map(|p| p.morph_targets.len() as u64)
                .max()
                .unwrap_or(0)
        })
        .collect();
    let weights = table.morph_weights(&targets);
    session.budget.charge_items(
        || format!("the morph weights of the file's nodes ({weights} weights)"),
        weights,
        4,
    )?;
    Ok(())
}

/// Every camera, converted once per file object; `None` (with a warning) for one that
/// breaks a rule of [`Projection::validate`](armature_scenegraph::Projection::validate).
fn convert_cameras(doc: &gltf::Document, warnings: &mut Vec<String>) -> Vec<Option<Camera>> {
    doc.cameras()
        .map(|c| match camera::convert(&c) {
            Ok(cam) => Some(cam),
            Err(reason) => {
                warnings.push(format!("cameras[{}] is ignored: {reason}", c.index()));
                None
            }
        })
        .collect()
}

/// Every KHR_lights_punctual light, converted once; `None` (with a warning) for one that
/// breaks a rule of [`Light::validate`].
fn convert_lights(doc: &gltf::Document, warnings: &mut Vec<String>) -> Vec<Option<Light>> {
    doc.lights()
        .into_iter()
        .flatten()
        .map(|l| match light::convert(&l) {
            Ok(light) => Some(light),
            Err(reason) => {
                warnings.push(format!(
                    "KHR_lights_punctual lights[{}] is ignored: {reason}",
                    l.index()
                ));
                None
            }
        })
        .collect()
}

/// What nodes refer to by file index: meshes (already in the scene's assets), cameras
/// and lights (`None`: unusable, left off the node).
struct NodeComponents<'m> {
    meshes: &'m [MeshId],
    cameras: Vec<Option<Camera>>,
    lights: Vec<Option<Light>>,
}

/// Spawns the nodes reachable from `roots`, depth-first pre-order so that spawning
/// appends children in file order, with their components; returns the source map.
///
/// The nodes come from the compact `table` (read in file order), not from the JSON, and
/// go into the scene in one [`Scene::spawn_batch`]; a node's transform problem is
/// reported as it is reached, in the order spawning one by one met them. Components and
/// the source map are then filled in file order, which reads the table and writes the
/// map's index table front to back instead of in the tree's order.
fn spawn_nodes(
    doc: &gltf::Document,
    table: &mut nodes::NodeTable<'_>,
    roots: &[usize],
    components: &NodeComponents<'_>,
    scene: &mut Scene,
    warnings: &mut Vec<String>,
) -> Result<SourceMap> {
    const UNLOADED: u32 = u32::MAX;
    let n = table.nodes.len();
    let mut batch = NodeBatch::with_capacity(n);
    // Each file node's position in the batch (`max_nodes` keeps it below u32::MAX).
    let mut position = vec![UNLOADED; n];
    let mut stack: Vec<(usize, BatchParent)> = roots
        .iter()
        .rev()
        .map(|&r| (r, BatchParent::Root))
        .collect();
    while let Some((i, parent)) = stack.pop() {
        table.check(i, warnings)?;
        let node = &table.nodes[i];
        let at = batch.push(node.name, parent, node.local);
        position[i] = at as u32;
        // Children in reverse onto the stack, so they are spawned in the file's order.
        let children = table.hierarchy.children(i).rev();
        stack.extend(children.map(|child| (child, BatchParent::Earlier(at))));
    }
    // Every transform was checked by `nodes::transform` and every parent is an earlier
    // batch node, so the scene refuses nothing here; if it did, it says why.
    let ids = scene.spawn_batch(batch).map_err(|e| LoadError::Invalid {
        path: "nodes".into(),
        problem: format!("the scene graph refused the nodes: {e}"),
    })?;
    let mut map = SourceMap::with_source_len(n);
    let index = |x: Option<u32>| x.map(|x| x as usize);
    for (i, (node, &at)) in table.refs.iter().zip(&position).enumerate() {
        if at == UNLOADED {
            continue;
        }
        let id = ids[at as usize];
        let source = NodeSource {
            index: i,
            parent: table.hierarchy.parent[i],
            mesh: index(node.mesh),
            skin: index(node.skin),
            camera: index(node.camera),
            light: index(node.light),
        };
        attach_components(scene, id, doc, &source, components);
        map.insert(id, source);
    }
    Ok(map)
}

/// Puts a [`skin::SkinRef`] on every loaded node whose glTF node names a skin, and warns
/// when that node's mesh has nothing to skin. (A skinned mesh on a node without a skin is
/// drawn unskinned, as its bind shape: the writer leaves such nodes when it cannot write a
/// skin, and says so.)
fn attach_skins(
    scene: &mut Scene,
    map: &SourceMap,
    skins: &[skin::Skin],
    warnings: &mut Vec<String>,
) {
    if skins.is_empty() {
        return;
    }
    for (id, source) in map.iter() {
        let Some(s) = source.skin else {
            continue;
        };
        if let Some(skin) = skins.get(s) {
            // The node is alive, so inserting cannot fail.
            scene.insert(id, skin::SkinRef(skin.id)).ok();
        }
        let skinned_mesh = scene
            .get::<MeshRef>(id)
            .ok()
            .and_then(|m| scene.assets.meshes.get(m.0))
            .is_some_and(|m| m.primitives.iter().any(|p| p.is_skinned()));
        if !skinned_mesh {
            warnings.push(format!(
                "nodes[{}]: has skin {s} but its mesh has no JOINTS_0/WEIGHTS_0; the skin has no effect",
                source.index
            ));
        }
    }
}

/// Puts a node's mesh (with its initial morph weights), camera and light, as `source`
/// names them, on the scene node `id`. (Its skin is attached by [`attach_skins`] once
/// the skins are read.)
fn attach_components(
    scene: &mut Scene,
    id: NodeId,
    doc: &gltf::Document,
    source: &NodeSource,
    components: &NodeComponents<'_>,
) {
    // The node is fresh and alive, so inserting its components cannot fail.
    if let Some(m) = source.mesh {
        let mesh_id = components.meshes[m];
        scene.insert(id, MeshRef(mesh_id)).ok();
        let mesh = &scene.assets.meshes[mesh_id];
        // The node's JSON is touched again only for a mesh with morph targets.
        let morphed = mesh.primitives.iter().any(|p| !p.morph_targets.is_empty());
        let weights = morphed
            .then(|| doc.nodes().nth(source.index))
            .flatten()
            .and_then(|node| morph::initial_weights(&node, mesh));
        if let Some(w) = weights {
            scene.insert(id, w).ok();
        }
    }
    if let Some(c) = source.camera
        && let Some(Some(cam)) = components.cameras.get(c)
    {
        scene.insert(id, cam.clone()).ok();
    }
    if let Some(l) = source.light
        && let Some(Some(light)) = components.lights.get(l)
    {
        scene.insert(id, light.clone()).ok();
    }
}

/// Every animation as a clip bound to the loaded nodes; `weights` channels take the
/// morph target count of their node's mesh.
fn convert_animations(
    doc: &gltf::Document,
    reader: &accessor::Reader<'_, '_>,
    map: &SourceMap,
    warnings: &mut Vec<String>,
) -> Result<Vec<Clip>> {
    let targets_of = |node: usize| {
        doc.nodes()
            .nth(node)
            .and_then(|n| n.mesh())
            .map(|m| {
                m.primitives()
                    .map(|p| p.morph_targets().len())
                    .max()
                    .unwrap_or(0)
            })
            .unwrap_or(0)
    };
    doc.animations()
        .map(|a| animation::convert(&a, reader, map, targets_of, warnings))
        .collect()
}

fn choose_scene(
    sel: &SceneSelection,
    scenes: &[SceneInfo],
    default: Option<usize>,
) -> Result<Option<usize>> {
    let available = || {
        if scenes.is_empty() {
            "no scenes".to_owned()
        } else {
            let names: Vec<String> = scenes
                .iter()
                .enumerate()
                .map(|(i, s)| match &s.name {
                    Some(n) => format!("{i} {n:?}"),
                    None => i.to_string(),
                })
                .collect();
            format!(
                "{} scene{} ({})",
                scenes.len(),
                if scenes.len() == 1 { "" } else { "s" },
                names.join(", ")
            )
        }
    };
    match sel {
        SceneSelection::Default => Ok(default),
        SceneSelection::Index(i) if *i < scenes.len() => Ok(Some(*i)),
        SceneSelection::Index(i) => Err(LoadError::NoSuchScene {
            wanted: i.to_string(),
            available: available(),
        }),
        SceneSelection::Name(n) => match scenes
            .iter()
            .position(|s| s.name.as_deref() == Some(n.as_str()))
        {
            Some(i) => Ok(Some(i)),
            None => Err(LoadError::NoSuchScene {
                wanted: format!("{n:?}"),
                available: available(),
            }),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::count_byte;

    #[test]
    fn count_byte_counts_across_block_boundaries() {
        assert_eq!(count_byte(b"", b'{'), 0);
        assert_eq!(count_byte(br#"{"a": {"b": "{"}}"#, b'{'), 3);
        // 255-byte blocks of nothing but the byte: the byte-wide sums reach 255 exactly.
        for n in [254, 255, 256, 510, 511, 1000] {
            assert_eq!(count_byte(&vec![b'{'; n], b'{'), n as u64, "{n} braces");
        }
        let mixed: Vec<u8> = (0..10_000u32)
            .map(|i| if i % 3 == 0 { b'{' } else { b'x' })
            .collect();
        assert_eq!(count_byte(&mixed, b'{'), 3334);
    }
}
