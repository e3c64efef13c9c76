//! What `inspect` says about a file's meshes, materials and textures (`"meshes"`,
//! `"materials"` and `"textures"` in `--json`, sections of the same names in the tree).
//!
//! * **Meshes**, by the file's mesh index: per primitive its topology (as drawn), vertex
//!   count, index count (`null` when it draws its vertices in order), the same two counts
//!   as drawn, attribute names, material, morph target count, size in the file and GPU
//!   size; per mesh the totals and how many nodes draw it (`instances`). For glTF the
//!   vertex and index counts are the file's, as `gltf-transform inspect` reports them: the
//!   `POSITION` accessor's `count` and the index accessor's `count`. The *drawn* counts
//!   are those of the loaded primitives, which can differ: strips, fans and loops are
//!   converted to indexed lists, and a triangle primitive without `NORMAL` is unwelded for
//!   flat normals (one vertex per corner, no indices). For other formats (OBJ, STL, RON,
//!   URDF meshes) both are the loaded counts. Attribute names are the file's for glTF
//!   (including sets Armature does not read, such as `TEXCOORD_1`); for other formats
//!   they are the glTF names of what the loaded primitive holds.
//! * **Size** (`size_bytes`, glTF only, else `null`): the bytes of the accessors the
//!   primitive uses (its attributes, its morph targets' `POSITION`, `NORMAL` and
//!   `TANGENT`, and its indices), each `count × components × component size` (packed, as
//!   `gltf-transform` holds them: a buffer view's stride is not counted, a sparse accessor
//!   counts as the whole array it stands for). A mesh's size counts an accessor that
//!   several of its primitives share once, so it can be less than the sum of its
//!   primitives'; this is `gltf-transform inspect`'s mesh `size`
//!   ([`GltfSummary::mesh_bytes`](crate::gltf::summary::GltfSummary::mesh_bytes)).
//! * **GPU size** ([`UploadBytes`], when given): the bytes the renderer uploads for the primitive,
//!   once per mesh however many nodes draw it: the vertex buffer (vertices × the
//!   renderer's 48-byte interleaved vertex: position, normal, texture coordinates, colour),
//!   the index buffer (indices × 4, `u32`), and for a mesh that is skinned or has morph
//!   targets the deformation buffers (16 bytes of counts, skinning influences at 64 bytes
//!   a vertex, morph deltas at 32 bytes a vertex and target; an unused buffer still takes
//!   64 bytes). Textures are not included (see their `decoded_bytes`).
//! * **Materials**, by material index: the name and which texture each used slot
//!   (`baseColor`, `metallicRoughness`, `normal`, `occlusion`, `emissive`) names. For glTF
//!   the slots are the file's, so a slot whose image is missing still shows.
//! * **Textures**, by texture index: the image's format, resolution, channels and bit
//!   depth from its header, its encoded size (the buffer view, `data:` URI or file) and
//!   its decoded size (`width × height × 4`: the RGBA8 pixels the loader keeps, mip levels
//!   not counted), whether it was loaded, and which material slots use it. Formats other than glTF keep no encoded
//!   image: their textures have the decoded fields only.

use std::collections::HashMap;
use std::fmt::Write as _;

use armature_scenegraph::{Material, Mesh, MeshId, MeshRef, Primitive, TextureId, Topology};
use serde_json::{Value, json};

use crate::Loaded;
use crate::gltf::summary::{ImageSummary, MaterialSlots};

/// The bytes a renderer uploads for each primitive of a mesh, in its order (the render
/// crate's `armature_render::gpu_mesh::upload_bytes`), for the `gpu_bytes` fields.
pub type UploadBytes = fn(&Mesh) -> Vec<u64>;

/// The glTF attribute names of what a loaded primitive holds.
fn loaded_attributes(p: &Primitive) -> Vec<String> {
    p.attribute_lengths()
        .into_iter()
        .filter(|&(_, n)| n > 0)
        .map(|(name, _)| name.to_owned())
        .collect()
}

fn topology_name(t: Topology) -> &'static str {
    match t {
        Topology::Points => "points",
        Topology::Lines => "lines",
        Topology::Triangles => "triangles",
    }
}

/// One primitive as `inspect` describes it.
#[derive(Clone, Debug, PartialEq)]
pub struct PrimitiveInfo {
    /// Points, lines or triangles (as drawn).
    pub topology: &'static str,
    /// Vertices: for glTF the `POSITION` accessor's count, else as loaded.
    pub vertices: u64,
    /// Indices (for glTF the index accessor's count, else as loaded), `None` when the
    /// primitive is not indexed.
    pub indices: Option<u64>,
    /// Vertices of the loaded primitive, as drawn.
    pub drawn_vertices: u64,
    /// Indices of the loaded primitive, as drawn; `None` when it is not indexed.
    pub drawn_indices: Option<u64>,
    /// The bytes of the accessors it uses (glTF only; see the [module docs](self)).
    pub size_bytes: Option<u64>,
    /// Attribute names.
    pub attributes: Vec<String>,
    /// The material's index, `None` for the default material.
    pub material: Option<usize>,
    /// Morph targets.
    pub morph_targets: usize,
    /// The bytes the renderer uploads for it ([`UploadBytes`]); `None` when no
    /// renderer's sizes were given.
    pub gpu_bytes: Option<u64>,
}

/// One mesh as `inspect` describes it.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshInfo {
    /// The mesh's index (the file's, or its place in the loader's mesh list).
    pub index: usize,
    /// Its name.
    pub name: Option<String>,
    /// Its primitives.
    pub primitives: Vec<PrimitiveInfo>,
    /// What `gltf-transform inspect` says of it.
    pub tally: MeshTally,
    /// The bytes of the accessors its primitives use, a shared one once (glTF only).
    pub size_bytes: Option<u64>,
    /// The extension its data is stored compressed with (`EXT_meshopt_compression`,
    /// `KHR_draco_mesh_compression`); `None` when it is not (glTF only).
    pub compression: Option<&'static str>,
}

impl MeshInfo {
    /// Vertices of all primitives.
    pub fn vertices(&self) -> u64 {
        self.primitives.iter().map(|p| p.vertices).sum()
    }

    /// Indices of all indexed primitives.
    pub fn indices(&self) -> u64 {
        self.primitives.iter().filter_map(|p| p.indices).sum()
    }

    /// Vertices of all primitives as drawn.
    pub fn drawn_vertices(&self) -> u64 {
        self.primitives.iter().map(|p| p.drawn_vertices).sum()
    }

    /// Indices of all primitives as drawn.
    pub fn drawn_indices(&self) -> u64 {
        self.primitives.iter().filter_map(|p| p.drawn_indices).sum()
    }

    /// GPU bytes of all primitives (`None` without a renderer's sizes).
    pub fn gpu_bytes(&self) -> Option<u64> {
        self.primitives.iter().map(|p| p.gpu_bytes).sum()
    }

    /// The largest morph target count of its primitives.
    pub fn morph_targets(&self) -> usize {
        self.primitives
            .iter()
            .map(|p| p.morph_targets)
            .max()
            .unwrap_or(0)
    }
}

/// A mesh as `gltf-transform inspect` counts it (its rules; for formats other than glTF
/// the same rules over the loaded primitives, whose attributes are `f32` but
/// `JOINTS_n:u16`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshTally {
    /// Distinct primitive modes in order of first appearance, joined by `, `.
    pub mode: String,
    /// Points, lines or triangles drawn, summed over the primitives (may be fractional).
    pub gl_primitives: f64,
    /// Distinct index types of the indexed primitives, sorted and joined by `, `; `None`
    /// when none is indexed.
    pub index_type: Option<String>,
    /// Distinct `SEMANTIC:type` strings over the primitives, sorted by character code.
    pub attributes: Vec<String>,
    /// Vertices: the counts of the distinct `POSITION` accessors, summed.
    pub vertices: u64,
    /// Nodes that use the mesh (for glTF, in the whole file).
    pub instances: usize,
}

/// `a, b, c` of the distinct strings, in order of first appearance.
fn distinct_joined<'a>(items: impl Iterator<Item = &'a str>) -> String {
    let mut seen: Vec<&str> = Vec::new();
    for i in items {
        if !seen.contains(&i) {
            seen.push(i);
        }
    }
    seen.join(", ")
}

/// The sorted distinct strings.
fn sorted_distinct(items: impl Iterator<Item = String>) -> Vec<String> {
    let set: std::collections::BTreeSet<String> = items.collect();
    set.into_iter().collect()
}

impl MeshTally {
    /// From the file's primitives, used by `instances` nodes.
    pub fn of_file(file: &[crate::gltf::file_stats::PrimitiveStats], instances: usize) -> Self {
        let mut positions = std::collections::HashSet::new();
        let index_types = sorted_distinct(
            file.iter()
                .filter_map(|p| Some(p.indices.as_ref()?.1.clone())),
        );
        MeshTally {
            mode: distinct_joined(file.iter().map(|p| p.mode)),
            gl_primitives: file.iter().map(|p| p.gl_primitives()).sum(),
            index_type: (!index_types.is_empty()).then(|| index_types.join(", ")),
            attributes: sorted_distinct(file.iter().flat_map(|p| p.attributes.iter().cloned())),
            vertices: file
                .iter()
                .filter_map(|p| p.position)
                .filter(|(a, _)| positions.insert(*a))
                .map(|(_, n)| n)
                .sum(),
            instances,
        }
    }

    /// From the loaded primitives, used by `instances` scene nodes.
    fn of_loaded(mesh: &Mesh, prims: &[PrimitiveInfo], instances: usize) -> Self {
        let file: Vec<crate::gltf::file_stats::PrimitiveStats> = mesh
            .primitives
            .iter()
            .zip(prims)
            .enumerate()
            .map(|(i, (p, info))| crate::gltf::file_stats::PrimitiveStats {
                mode: match p.topology {
                    Topology::Triangles => "TRIANGLES",
                    Topology::Lines => "LINES",
                    Topology::Points => "POINTS",
                },
                position: Some((i, info.drawn_vertices)),
                indices: info.drawn_indices.map(|n| (n, "u32".to_owned())),
                attributes: info
                    .attributes
                    .iter()
                    .map(|a| {
                        let ty = if a.starts_with("JOINTS_") {
                            "u16"
                        } else {
                            "f32"
                        };
                        format!("{a}:{ty}")
                    })
                    .collect(),
            })
            .collect();
        Self::of_file(&file, instances)
    }
}

/// The scene's vertex counts as `gltf-transform inspect`'s SCENES table has them:
/// `(render, upload, upload naive)` over the nodes `mesh_of_row` names (file mesh
/// indices): the vertices drawn per instance (indices, else positions), the distinct
/// `POSITION` accessors, and the positions of the distinct meshes.
pub fn scene_vertex_counts(
    loaded: &Loaded,
    meshes: &[MeshInfo],
    rows: &[usize],
) -> (u64, u64, u64) {
    let file = loaded.gltf.as_ref().map(|g| &g.stats.meshes);
    let (mut render, mut upload, mut naive) = (0, 0, 0);
    let mut seen_meshes = std::collections::HashSet::new();
    let mut seen_positions = std::collections::HashSet::new();
    for &m in rows {
        let first = seen_meshes.insert(m);
        if let Some(prims) = file.and_then(|f| f.get(m)) {
            render += prims.iter().map(|p| p.render_vertices()).sum::<u64>();
            for (a, n) in prims.iter().filter_map(|p| p.position) {
                if first {
                    naive += n;
                }
                if seen_positions.insert(a) {
                    upload += n;
                }
            }
        } else if let Some(info) = meshes.iter().find(|i| i.index == m) {
            render += info
                .primitives
                .iter()
                .map(|p| p.drawn_indices.unwrap_or(p.drawn_vertices))
                .sum::<u64>();
            if first {
                naive += info.drawn_vertices();
                upload += info.drawn_vertices();
            }
        }
    }
    (render, upload, naive)
}

/// Every mesh of the load, in the loader's (file) order; a mesh id the scene's assets do
/// not hold is left out.
/// `upload` gives the GPU sizes (`None`: unknown).
pub fn meshes(loaded: &Loaded, upload: Option<UploadBytes>) -> Vec<MeshInfo> {
    let assets = &loaded.scene.assets;
    let mut instances: HashMap<MeshId, usize> = HashMap::new();
    for (_, MeshRef(id)) in loaded.scene.iter::<MeshRef>() {
        *instances.entry(*id).or_default() += 1;
    }
    loaded
        .meshes
        .iter()
        .enumerate()
        .filter_map(|(index, &id)| {
            let mesh = assets.meshes.get(id)?;
            let file_names = loaded
                .gltf
                .as_ref()
                .and_then(|g| g.attributes.get(index))
                .filter(|names| names.len() == mesh.primitives.len());
            let file_counts = loaded
                .gltf
                .as_ref()
                .and_then(|g| g.primitives.get(index))
                .filter(|counts| counts.len() == mesh.primitives.len());
            let gpu = upload.map(|f| f(mesh));
            let primitives: Vec<PrimitiveInfo> = mesh
                .primitives
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let drawn_vertices = p.positions.len() as u64;
                    let drawn_indices = p.indices.as_ref().map(|i| i.len() as u64);
                    let file = file_counts.map(|c| &c[i]);
                    PrimitiveInfo {
                        topology: topology_name(p.topology),
                        vertices: file.map_or(drawn_vertices, |c| c.vertices),
                        indices: file.map_or(drawn_indices, |c| c.indices),
                        drawn_vertices,
                        drawn_indices,
                        size_bytes: file.map(|c| c.bytes()),
                        attributes: file_names
                            .map_or_else(|| loaded_attributes(p), |names| names[i].clone()),
                        material: p
                            .material
                            .and_then(|m| loaded.materials.iter().position(|&x| x == m)),
                        morph_targets: p.morph_targets.len(),
                        gpu_bytes: gpu.as_ref().and_then(|g| g.get(i).copied()),
                    }
                })
                .collect();
            let scene_instances = instances.get(&id).copied().unwrap_or(0);
            let tally = match loaded.gltf.as_ref().and_then(|g| {
                Some((
                    g.stats.meshes.get(index)?,
                    *g.stats.mesh_instances.get(index)?,
                ))
            }) {
                Some((file, instances)) => MeshTally::of_file(file, instances),
                None => MeshTally::of_loaded(mesh, &primitives, scene_instances),
            };
            Some(MeshInfo {
                index,
                name: mesh.name.clone(),
                primitives,
                tally,
                size_bytes: file_counts.and_then(|_| loaded.gltf.as_ref()?.mesh_bytes(index)),
                compression: loaded
                    .gltf
                    .as_ref()
                    .and_then(|g| g.mesh_compression.get(index).copied().flatten()),
            })
        })
        .collect()
}

/// The `"meshes"` array of `--json`.
pub fn meshes_json(meshes: &[MeshInfo]) -> Value {
    Value::Array(
        meshes
            .iter()
            .map(|m| {
                json!({
                    "index": m.index,
                    "name": m.name,
                    "instances": m.tally.instances,
                    "primitive_count": m.primitives.len(),
                    "mode": m.tally.mode,
                    "gl_primitives": m.tally.gl_primitives,
                    "index_type": m.tally.index_type,
                    "attributes": m.tally.attributes,
                    "vertex_count": m.tally.vertices,
                    "index_count": m.indices(),
                    "drawn_vertex_count": m.drawn_vertices(),
                    "drawn_index_count": m.drawn_indices(),
                    "size_bytes": m.size_bytes,
                    "gpu_bytes": m.gpu_bytes(),
                    "compression": m.compression,
                    "morph_targets": m.morph_targets(),
                    "primitives": m.primitives.iter().map(|p| json!({
                        "topology": p.topology,
                        "vertex_count": p.vertices,
                        "index_count": p.indices,
                        "drawn_vertex_count": p.drawn_vertices,
                        "drawn_index_count": p.drawn_indices,
                        "attributes": p.attributes,
                        "material": p.material,
                        "morph_targets": p.morph_targets,
                        "size_bytes": p.size_bytes,
                        "gpu_bytes": p.gpu_bytes,
                    })).collect::<Vec<_>>(),
                })
            })
            .collect(),
    )
}

/// The texture list `inspect` numbers textures by: the loader's (for glTF and RON, by
/// file index), else every texture of the scene's assets.
fn texture_ids(loaded: &Loaded) -> Vec<Option<TextureId>> {
    if loaded.gltf.is_some() || !loaded.textures.is_empty() {
        loaded.textures.clone()
    } else {
        loaded.scene.assets.textures.keys().map(Some).collect()
    }
}

/// A material's used slots with their texture indices: the file's for glTF, else those
/// of the loaded material.
fn slots(
    loaded: &Loaded,
    index: usize,
    material: &Material,
    textures: &[Option<TextureId>],
) -> Vec<(&'static str, usize)> {
    let file = loaded.gltf.as_ref().and_then(|g| g.materials.get(index));
    let slots = match file {
        Some(s) => *s,
        None => {
            let at = |r: &Option<armature_scenegraph::TextureRef>| {
                r.as_ref()
                    .and_then(|r| textures.iter().position(|&t| t == Some(r.texture)))
            };
            MaterialSlots {
                base_color: at(&material.base_color_texture),
                metallic_roughness: at(&material.metallic_roughness_texture),
                normal: at(&material.normal_texture),
                occlusion: at(&material.occlusion_texture),
                emissive: at(&material.emissive_texture),
            }
        }
    };
    slots
        .named()
        .into_iter()
        .filter_map(|(name, t)| Some((name, t?)))
        .collect()
}

/// The `"materials"` array of `--json`: index, name and `"textures"`, an object of used
/// slot → texture index.
pub fn materials_json(loaded: &Loaded) -> Value {
    let textures = texture_ids(loaded);
    Value::Array(
        loaded
            .materials
            .iter()
            .enumerate()
            .filter_map(|(index, &id)| {
                let m = loaded.scene.assets.materials.get(id)?;
                let used: serde_json::Map<String, Value> = slots(loaded, index, m, &textures)
                    .into_iter()
                    .map(|(slot, t)| (slot.to_owned(), json!(t)))
                    .collect();
                let instances = loaded
                    .gltf
                    .as_ref()
                    .and_then(|g| g.stats.material_instances.get(index).copied())
                    .unwrap_or_else(|| loaded_material_instances(loaded, id));
                Some(json!({
                    "index": index,
                    "name": m.name,
                    "textures": used,
                    "instances": instances,
                    "alpha_mode": match m.alpha_mode {
                        armature_scenegraph::AlphaMode::Opaque => "OPAQUE",
                        armature_scenegraph::AlphaMode::Mask { .. } => "MASK",
                        armature_scenegraph::AlphaMode::Blend => "BLEND",
                    },
                    "double_sided": m.double_sided,
                    "base_color_factor": m.base_color.to_array(),
                    "metallic_factor": m.metallic,
                    "roughness_factor": m.roughness,
                    "emissive_factor": m.emissive.to_array(),
                }))
            })
            .collect(),
    )
}

/// Distinct loaded primitives that use material `id`.
fn loaded_material_instances(loaded: &Loaded, id: armature_scenegraph::MaterialId) -> usize {
    loaded
        .scene
        .assets
        .meshes
        .iter()
        .flat_map(|(_, m)| &m.primitives)
        .filter(|p| p.material == Some(id))
        .count()
}

/// `gltf-transform`'s `gpuSize` of an image: the RGBA8 mip chain down to 1×1 of its
/// size, for a PNG or JPEG (by `mimeType`, else the URI's extension); `None` otherwise.
pub fn gpu_size(image: &ImageSummary) -> Option<u64> {
    let by_uri = image.uri.as_deref().and_then(|u| {
        let ext = u.rsplit('.').next()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "png" => "image/png",
            "jpg" | "jpeg" => "image/jpeg",
            _ => return None,
        })
    });
    let mime = image.mime_type.as_deref().or(by_uri)?;
    if mime != "image/png" && mime != "image/jpeg" {
        return None;
    }
    let (mut w, mut h) = image
        .header?
        .size
        .map(|(w, h)| (u64::from(w), u64::from(h)))?;
    let mut bytes = 0;
    while w > 1 || h > 1 {
        bytes += w * h * 4;
        w = (w / 2).max(1);
        h = (h / 2).max(1);
    }
    Some(bytes + 4)
}

/// One texture as `inspect` describes it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TextureInfo {
    /// The texture's index.
    pub index: usize,
    /// The texture's (or its image's) name.
    pub name: Option<String>,
    /// glTF: the image it shows.
    pub image: Option<usize>,
    /// What the file says about that image (glTF only).
    pub source: Option<ImageSummary>,
    /// Width and height in pixels.
    pub size: Option<(u32, u32)>,
    /// The RGBA8 bytes decoded (`width × height × 4`).
    pub decoded_bytes: Option<u64>,
    /// The loader decoded it (it is in the scene's assets).
    pub loaded: bool,
    /// The material slots that use it, as `(material, slot)`.
    pub used_by: Vec<(usize, &'static str)>,
    /// `gltf-transform`'s slots of its image (`baseColorTexture`, …; distinct, in order).
    pub slots: Vec<&'static str>,
    /// `gltf-transform`'s instances of its image: distinct materials using it.
    pub instances: usize,
}

/// Every texture, by index.
pub fn textures(loaded: &Loaded) -> Vec<TextureInfo> {
    let ids = texture_ids(loaded);
    let mut used_by: Vec<Vec<(usize, &'static str)>> = vec![Vec::new(); ids.len()];
    for (m, &id) in loaded.materials.iter().enumerate() {
        let Some(material) = loaded.scene.assets.materials.get(id) else {
            continue;
        };
        for (slot, t) in slots(loaded, m, material, &ids) {
            if let Some(list) = used_by.get_mut(t) {
                list.push((m, slot));
            }
        }
    }
    ids.iter()
        .enumerate()
        .map(|(index, id)| {
            let tex = id.and_then(|id| loaded.scene.assets.textures.get(id));
            let image = loaded
                .gltf
                .as_ref()
                .and_then(|g| g.texture_images.get(index).copied());
            let source = loaded
                .gltf
                .as_ref()
                .zip(image)
                .and_then(|(g, i)| g.images.get(i).cloned());
            let uses = loaded
                .gltf
                .as_ref()
                .zip(image)
                .and_then(|(g, i)| g.stats.images.get(i));
            let size = tex
                .map(|t| (t.width, t.height))
                .or_else(|| source.as_ref()?.header?.size);
            TextureInfo {
                index,
                name: tex
                    .and_then(|t| t.name.clone())
                    .or_else(|| source.as_ref()?.name.clone()),
                image,
                decoded_bytes: size.map(|(w, h)| u64::from(w) * u64::from(h) * 4),
                size,
                source,
                loaded: tex.is_some(),
                slots: uses.map_or_else(
                    || used_by[index].iter().map(|&(_, s)| gltf_slot(s)).collect(),
                    |u| u.slots.clone(),
                ),
                instances: uses.map_or_else(
                    || {
                        let mut m: Vec<usize> = used_by[index].iter().map(|&(m, _)| m).collect();
                        m.dedup();
                        m.len()
                    },
                    |u| u.materials,
                ),
                used_by: std::mem::take(&mut used_by[index]),
            }
        })
        .collect()
}

/// The glTF property name of a slot (`baseColor` → `baseColorTexture`).
fn gltf_slot(slot: &str) -> &'static str {
    match slot {
        "baseColor" => "baseColorTexture",
        "metallicRoughness" => "metallicRoughnessTexture",
        "normal" => "normalTexture",
        "occlusion" => "occlusionTexture",
        _ => "emissiveTexture",
    }
}

/// The `"textures"` array of `--json`.
pub fn textures_json(textures: &[TextureInfo]) -> Value {
    Value::Array(
        textures
            .iter()
            .map(|t| {
                let src = t.source.as_ref();
                let header = src.and_then(|s| s.header);
                json!({
                    "index": t.index,
                    "name": t.name,
                    "image": t.image,
                    "uri": src.and_then(|s| s.uri.clone()),
                    "mime_type": src.and_then(|s| s.mime_type.clone()),
                    "format": header.map(|h| h.format.to_string()),
                    "width": t.size.map(|s| s.0),
                    "height": t.size.map(|s| s.1),
                    "channels": header.and_then(|h| h.channels),
                    "bit_depth": header.and_then(|h| h.bit_depth),
                    "encoded_bytes": src.and_then(|s| s.encoded_bytes),
                    "decoded_bytes": t.decoded_bytes,
                    "loaded": t.loaded,
                    "slots": t.slots,
                    "instances": t.instances,
                    "gpu_size_bytes": src.and_then(gpu_size),
                    // gltf-transform's: the KTX 2 codec, "" for other images.
                    "compression": header.map(|h| h.compression.unwrap_or("")),
                    "used_by": t.used_by.iter().map(|&(material, slot)| {
                        json!({"material": material, "slot": slot})
                    }).collect::<Vec<_>>(),
                })
            })
            .collect(),
    )
}

/// A byte count for people: `512 B`, `1.5 KiB`, `2.25 MiB`.
pub fn human_bytes(n: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if n < 1024 {
        return format!("{n} B");
    }
    let mut v = n as f64 / 1024.0;
    let mut unit = 0;
    while v >= 1024.0 && unit + 1 < UNITS.len() {
        v /= 1024.0;
        unit += 1;
    }
    let text = format!("{v:.2}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    format!("{text} {}", UNITS[unit])
}

fn quoted(name: Option<&str>) -> String {
    name.map_or("(unnamed)".to_owned(), |n| format!("{n:?}"))
}

fn count(n: u64, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// The tree's `meshes:`, `materials:` and `textures:` sections (each left out when
/// empty).
pub fn describe(s: &mut String, loaded: &Loaded, meshes: &[MeshInfo], textures: &[TextureInfo]) {
    describe_meshes(s, meshes);
    describe_materials(s, loaded);
    describe_textures(s, textures);
}

/// The tree's `meshes:` section.
fn describe_meshes(s: &mut String, meshes: &[MeshInfo]) {
    if !meshes.is_empty() {
        let _ = writeln!(s, "meshes:");
    }
    for m in meshes {
        let drawn = if (m.drawn_vertices(), m.drawn_indices()) == (m.vertices(), m.indices()) {
            String::new()
        } else {
            format!(
                " (drawn: {}, {})",
                count(m.drawn_vertices(), "vertex", "vertices"),
                count(m.drawn_indices(), "index", "indices")
            )
        };
        let sizes: Vec<String> = [
            m.size_bytes
                .map(|n| format!("{} of accessors", human_bytes(n))),
            m.gpu_bytes()
                .map(|n| format!("{} on the GPU", human_bytes(n))),
            m.compression.map(|c| format!("stored with {c}")),
        ]
        .into_iter()
        .flatten()
        .collect();
        let _ = writeln!(
            s,
            "  [{}] {}  {}, {}, {}{drawn}{}{}{}",
            m.index,
            quoted(m.name.as_deref()),
            count(m.primitives.len() as u64, "primitive", "primitives"),
            count(m.tally.vertices, "vertex", "vertices"),
            count(m.indices(), "index", "indices"),
            sizes.iter().map(|t| format!(", {t}")).collect::<String>(),
            match m.morph_targets() {
                0 => String::new(),
                n => format!(", {}", count(n as u64, "morph target", "morph targets")),
            },
            match m.tally.instances {
                1 => String::new(),
                n => format!(", drawn by {n} nodes"),
            }
        );
        let indices = |n: Option<u64>| match n {
            Some(n) => count(n, "index", "indices"),
            None => "not indexed".to_owned(),
        };
        for (i, p) in m.primitives.iter().enumerate() {
            let drawn = if (p.drawn_vertices, p.drawn_indices) == (p.vertices, p.indices) {
                String::new()
            } else {
                format!(
                    " (drawn: {}, {})",
                    count(p.drawn_vertices, "vertex", "vertices"),
                    indices(p.drawn_indices)
                )
            };
            let _ = writeln!(
                s,
                "      primitive {i}: {}, {}, {}{drawn}, {}, {}{}",
                p.topology,
                count(p.vertices, "vertex", "vertices"),
                indices(p.indices),
                p.attributes.join(" "),
                p.material
                    .map_or("default material".to_owned(), |m| format!("material {m}")),
                match p.morph_targets {
                    0 => String::new(),
                    n => format!(", {}", count(n as u64, "morph target", "morph targets")),
                }
            );
        }
    }
}

/// The tree's `materials:` section.
fn describe_materials(s: &mut String, loaded: &Loaded) {
    let tex_ids = texture_ids(loaded);
    let materials: Vec<(usize, &Material)> = loaded
        .materials
        .iter()
        .enumerate()
        .filter_map(|(i, &id)| Some((i, loaded.scene.assets.materials.get(id)?)))
        .collect();
    if !materials.is_empty() {
        let _ = writeln!(s, "materials:");
    }
    for (i, m) in materials {
        let used: Vec<String> = slots(loaded, i, m, &tex_ids)
            .into_iter()
            .map(|(slot, t)| format!("{slot} texture {t}"))
            .collect();
        let _ = writeln!(
            s,
            "  [{i}] {}  {}",
            quoted(m.name.as_deref()),
            if used.is_empty() {
                "no textures".to_owned()
            } else {
                used.join(", ")
            }
        );
    }
}

/// The tree's `textures:` section.
fn describe_textures(s: &mut String, textures: &[TextureInfo]) {
    if !textures.is_empty() {
        let _ = writeln!(s, "textures:");
    }
    for t in textures {
        let src = t.source.as_ref();
        let header = src.and_then(|s| s.header);
        let mut parts = Vec::new();
        if let Some(i) = t.image {
            parts.push(match src.and_then(|s| s.uri.as_deref()) {
                Some(uri) => format!("image {i} ({uri})"),
                None => format!("image {i}"),
            });
        }
        if let Some(h) = header {
            parts.push(match h.compression {
                Some(c) => format!("{} ({c})", h.format),
                None => h.format.to_string(),
            });
        }
        if let Some((w, h)) = t.size {
            parts.push(format!("{w}×{h}"));
        }
        if let Some(h) = header
            && let (Some(c), Some(d)) = (h.channels, h.bit_depth)
        {
            parts.push(format!("{c} channels of {d} bits"));
        }
        if let Some(n) = src.and_then(|s| s.encoded_bytes) {
            parts.push(format!("{} encoded", human_bytes(n)));
        }
        if let Some(n) = t.decoded_bytes {
            parts.push(format!("{} decoded", human_bytes(n)));
        }
        if !t.loaded {
            parts.push("not loaded".to_owned());
        }
        if !t.used_by.is_empty() {
            let uses: Vec<String> = t
                .used_by
                .iter()
                .map(|(m, slot)| format!("material {m} {slot}"))
                .collect();
            parts.push(format!("used by {}", uses.join(", ")));
        }
        let _ = writeln!(
            s,
            "  [{}] {}  {}",
            t.index,
            quoted(t.name.as_deref()),
            parts.join(", ")
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn human_bytes_use_binary_units() {
        assert_eq!(human_bytes(0), "0 B");
        assert_eq!(human_bytes(1023), "1023 B");
        assert_eq!(human_bytes(1024), "1 KiB");
        assert_eq!(human_bytes(1536), "1.5 KiB");
        assert_eq!(human_bytes(3 * 1024 * 1024 + 262_144), "3.25 MiB");
    }
}
