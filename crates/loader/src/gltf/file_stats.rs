//! What `gltf-transform inspect` counts in a glTF file, by its rules
//! (`packages/functions/src/inspect.ts` and `get-vertex-count.ts`): per primitive its mode,
//! POSITION accessor, index type and typed attributes; per mesh the nodes of the whole
//! file that use it; per material the distinct primitives that use it; per image the
//! material slots and distinct materials that use it; per animation its channels,
//! samplers, keyframes and accessor bytes. Read from the document alone.

use std::collections::HashSet;

use gltf::accessor::DataType;
use gltf::mesh::Mode;

pub use crate::gltf_summary::{AnimationStats, FileStats, ImageUses, PrimitiveStats};

impl PrimitiveStats {
    /// Its `glPrimitives`: points, lines or triangles drawn (fractional when the count is
    /// not a whole number of them, as `gltf-transform` divides).
    pub fn gl_primitives(&self) -> f64 {
        let n = self
            .indices
            .as_ref()
            .map(|i| i.0)
            .or(self.position.map(|p| p.1))
            .unwrap_or(0) as f64;
        match self.mode {
            "POINTS" | "LINE_LOOP" => n,
            "LINES" => n / 2.0,
            "LINE_STRIP" => n - 1.0,
            "TRIANGLES" => n / 3.0,
            _ => n - 2.0,
        }
    }

    /// The vertices it draws (`RENDER`): the index count, else the position count.
    pub fn render_vertices(&self) -> u64 {
        self.indices
            .as_ref()
            .map(|i| i.0)
            .or(self.position.map(|p| p.1))
            .unwrap_or(0)
    }
}

/// `f32`, `u32`, `u16`, `u8`, `i16`, `i8`, with `_norm` when normalized.
pub fn type_label(a: &gltf::Accessor<'_>) -> String {
    let base = match a.data_type() {
        DataType::F32 => "f32",
        DataType::U32 => "u32",
        DataType::U16 => "u16",
        DataType::U8 => "u8",
        DataType::I16 => "i16",
        DataType::I8 => "i8",
    };
    if a.normalized() {
        format!("{base}_norm")
    } else {
        base.to_owned()
    }
}

/// glTF's name of a primitive mode (`"TRIANGLES"`, `"LINE_STRIP"`, …), as the
/// specification and gltf-transform spell it.
pub(crate) fn mode_label(mode: Mode) -> &'static str {
    match mode {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

fn primitive(p: &gltf::Primitive<'_>) -> PrimitiveStats {
    PrimitiveStats {
        mode: mode_label(p.mode()),
        position: p
            .get(&gltf::Semantic::Positions)
            .map(|a| (a.index(), a.count() as u64)),
        indices: p.indices().map(|a| (a.count() as u64, type_label(&a))),
        attributes: p
            .attributes()
            .map(|(s, a)| format!("{}:{}", s.to_string(), type_label(&a)))
            .collect(),
    }
}

/// Distinct accessor bytes (`count × components × component size`, as
/// [`AccessorSize`](super::summary::AccessorSize)).
fn accessor_bytes<'a>(accessors: impl Iterator<Item = gltf::Accessor<'a>>) -> u64 {
    let mut seen = HashSet::new();
    accessors
        .filter(|a| seen.insert(a.index()))
        .map(|a| super::summary::AccessorSize::of(&a).bytes)
        .sum()
}

fn animation(a: &gltf::Animation<'_>) -> AnimationStats {
    let samplers: Vec<_> = a.samplers().collect();
    AnimationStats {
        channels: a.channels().count(),
        samplers: samplers.len(),
        keyframes: samplers.iter().map(|s| s.input().count() as u64).sum(),
        bytes: accessor_bytes(samplers.iter().flat_map(|s| [s.input(), s.output()])),
    }
}

/// The images' uses: materials in order, each material's slots in the order
/// `gltf-transform` reads them.
fn image_uses(doc: &gltf::Document) -> Vec<ImageUses> {
    let mut uses = vec![ImageUses::default(); doc.images().len()];
    let mut last_material: Vec<Option<usize>> = vec![None; uses.len()];
    for m in doc.materials() {
        let pbr = m.pbr_metallic_roughness();
        let slots = [
            (
                "baseColorTexture",
                pbr.base_color_texture().map(|t| t.texture()),
            ),
            ("emissiveTexture", m.emissive_texture().map(|t| t.texture())),
            ("normalTexture", m.normal_texture().map(|t| t.texture())),
            (
                "occlusionTexture",
                m.occlusion_texture().map(|t| t.texture()),
            ),
            (
                "metallicRoughnessTexture",
                pbr.metallic_roughness_texture().map(|t| t.texture()),
            ),
        ];
        for (slot, texture) in slots {
            let Some(image) = texture.map(|t| t.source().index()) else {
                continue;
            };
            let Some(u) = uses.get_mut(image) else {
                continue;
            };
            if !u.slots.contains(&slot) {
                u.slots.push(slot);
            }
            if last_material[image] != m.index() {
                last_material[image] = m.index();
                u.materials += 1;
            }
        }
    }
    uses
}

impl FileStats {
    /// The numbers of `doc`.
    pub fn of(doc: &gltf::Document) -> Self {
        let mut mesh_instances = vec![0; doc.meshes().len()];
        for n in doc.nodes() {
            if let Some(m) = n.mesh() {
                mesh_instances[m.index()] += 1;
            }
        }
        Self::with_mesh_instances(doc, mesh_instances)
    }

    /// [`FileStats::of`] with the mesh instances already counted (the load counts them
    /// from its node table instead of sweeping the parsed nodes again).
    pub(crate) fn with_mesh_instances(doc: &gltf::Document, mesh_instances: Vec<usize>) -> Self {
        let mut material_instances = vec![0; doc.materials().len()];
        for m in doc.meshes() {
            for p in m.primitives() {
                if let Some(i) = p.material().index() {
                    material_instances[i] += 1;
                }
            }
        }
        let asset = &doc.as_json().asset;
        FileStats {
            generator: asset.generator.clone(),
            copyright: asset.copyright.clone(),
            meshes: doc
                .meshes()
                .map(|m| m.primitives().map(|p| primitive(&p)).collect())
                .collect(),
            mesh_instances,
            material_instances,
            images: image_uses(doc),
            animations: doc.animations().map(|a| animation(&a)).collect(),
        }
    }
}
