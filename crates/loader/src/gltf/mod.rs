//! glTF 2.0: loading `.gltf`/`.glb` into a [`Scene`], and
//! writing scenes back ([`write`](mod@write)).
//!
//! One module per concept: [`document`] (parsing, validation, buffers), [`uri`] (the
//! trust rules), [`glb`] (the binary container), [`accessor`], [`nodes`], [`mesh`],
//! [`morph`], [`material`], [`camera`], [`light`], [`skin`], [`animation`].

pub mod accessor;
pub mod animation;
pub mod camera;
pub mod document;
pub mod glb;
pub mod light;
pub mod material;
pub mod mesh;
pub mod morph;
pub mod nodes;
pub mod skin;
pub mod uri;
pub mod write;

use std::path::Path;

use armature_scenegraph::{MeshRef, Scene};

use crate::error::{LoadError, Result};
use crate::loaded::{Format, Loaded, NodeSource, SceneInfo, SourceMap};
use crate::options::{LoadOptions, SceneSelection};

/// Loads a `.gltf` or `.glb` file (by its content, whatever its extension). External
/// files it names resolve relative to its folder, under the trust rules of
/// [`LoadOptions`].
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Loaded> {
    let bytes = uri::read_file_limited(path, opts.limits.max_file_bytes, "the file")?;
    load_from_slice(&bytes, Some(crate::paths::base_folder(path)), opts)
}

/// Loads glTF (JSON or binary) from bytes. `base` is the folder relative URIs resolve
/// against (normally the file's folder).
pub fn load_from_slice(bytes: &[u8], base: Option<&Path>, opts: &LoadOptions) -> Result<Loaded> {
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
    let hierarchy = nodes::Hierarchy::analyze(doc)?;
    hierarchy.check_scenes(doc)?;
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
    let scene_index = choose_scene(&opts.scene, &scenes, default_scene)?;
    let unreachable = hierarchy.unreachable(doc);

    let resolver = uri::Resolver {
        base: base.map(Path::to_path_buf).or_else(|| opts.root.clone()),
        root: opts.root.clone().or_else(|| base.map(Path::to_path_buf)),
        options: opts,
    };
    let buffers = document::Buffers::resolve(doc, imported.bin, &resolver)?;
    let reader = accessor::Reader::new(&buffers, limits);
    let mut scene = Scene::with_capacity(node_count);

    // Materials (and, through them, textures).
    let mut textures = material::Textures {
        resolver: &resolver,
        buffers: &buffers,
        slots: vec![None; doc.textures().len()],
        images: vec![None; doc.images().len()],
    };
    let mut materials = Vec::with_capacity(doc.materials().len());
    for m in doc.materials() {
        let mat = material::convert(
            &m,
            &mut scene,
            &mut textures,
            opts.skip_images,
            &mut warnings,
        )?;
        materials.push(scene.assets.materials.insert(mat));
    }
    let texture_ids = textures.slots.iter().map(|s| s.flatten()).collect();

    // Meshes, each once.
    let mut meshes = Vec::with_capacity(doc.meshes().len());
    for m in doc.meshes() {
        let mesh = mesh::convert(&m, &reader, &materials, &mut warnings)?;
        meshes.push(scene.assets.meshes.insert(mesh));
    }

    // Cameras and lights, converted once per file object.
    let cameras: Vec<_> = doc
        .cameras()
        .map(|c| {
            camera::convert(&c).map_err(|reason| {
                warnings.push(format!("cameras[{}] is ignored: {reason}", c.index()));
            })
        })
        .collect();
    let lights: Vec<_> = doc
        .lights()
        .into_iter()
        .flatten()
        .map(|l| {
            light::convert(&l).map_err(|reason| {
                warnings.push(format!(
                    "KHR_lights_punctual lights[{}] is ignored: {reason}",
                    l.index()
                ));
            })
        })
        .collect();

    // Nodes, depth-first pre-order so that spawning appends children in file order.
    let roots: Vec<usize> = match scene_index {
        Some(i) => scenes[i].roots.clone(),
        None => (0..node_count)
            .filter(|&i| hierarchy.parent[i].is_none())
            .collect(),
    };
    let gnodes: Vec<gltf::Node<'_>> = doc.nodes().collect();
    let mut map = SourceMap::with_source_len(node_count);
    let mut stack: Vec<(usize, Option<armature_scenegraph::NodeId>)> =
        roots.iter().rev().map(|&r| (r, None)).collect();
    while let Some((i, parent)) = stack.pop() {
        let node = &gnodes[i];
        let (local, warning) = nodes::transform(node)?;
        warnings.extend(warning);
        let id = match node.name() {
            Some(name) => scene.spawn_named(name, parent, local),
            None => scene.spawn(parent, local),
        }
        .map_err(|e| LoadError::InvalidTransform {
            node: i,
            reason: e.to_string(),
        })?;
        let mut source = NodeSource::new(i, hierarchy.parent[i]);
        if let Some(m) = node.mesh() {
            let mesh_id = meshes[m.index()];
            scene.insert(id, MeshRef(mesh_id)).ok();
            if let Some(w) = morph::initial_weights(node, &scene.assets.meshes[mesh_id]) {
                scene.insert(id, w).ok();
            }
            source.mesh = Some(m.index());
        }
        if let Some(s) = node.skin() {
            scene.insert(id, skin::SkinRef(s.index())).ok();
            source.skin = Some(s.index());
        }
        if let Some(c) = node.camera() {
            if let Some(Ok(cam)) = cameras.get(c.index()) {
                scene.insert(id, cam.clone()).ok();
            }
            source.camera = Some(c.index());
        }
        if let Some(l) = node.light() {
            if let Some(Ok(light)) = lights.get(l.index()) {
                scene.insert(id, light.clone()).ok();
            }
            source.light = Some(l.index());
        }
        map.insert(id, source);
        for child in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((child.index(), Some(id)));
        }
    }

    let skins = doc
        .skins()
        .map(|s| skin::convert(&s, &reader, &map))
        .collect::<Result<Vec<_>>>()?;
    let targets_of = |node: usize| {
        gnodes[node]
            .mesh()
            .map(|m| {
                m.primitives()
                    .map(|p| p.morph_targets().len())
                    .max()
                    .unwrap_or(0)
            })
            .unwrap_or(0)
    };
    let animations = doc
        .animations()
        .map(|a| animation::convert(&a, &reader, &map, targets_of, &mut warnings))
        .collect::<Result<Vec<_>>>()?;

    scene.update();
    Ok(Loaded {
        scene,
        format: if imported.is_glb {
            Format::Glb
        } else {
            Format::Gltf
        },
        scenes,
        default_scene,
        scene_index,
        nodes: map,
        unreachable,
        meshes,
        materials,
        textures: texture_ids,
        skins,
        animations,
        warnings,
    })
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
