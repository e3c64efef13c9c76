//! KHR_materials_variants: named material sets (the root's `variants`) and, on each
//! primitive, which material each variant gives it (`mappings`). A loaded file keeps them
//! in [`GltfSummary::variants`](super::summary::GltfSummary::variants);
//! [`Loaded::apply_variant`] switches the scene's primitives to a variant's materials
//! (and back to the defaults), and [`LoadOptions::variant`](crate::LoadOptions::variant)
//! (`--variant NAME` on the command line) loads a file with one applied.
//!
//! The indices are checked as they are read: a mapping naming a material or a variant the
//! file does not have is left out with a warning (the primitive keeps its default there).

use armature_scenegraph::{MaterialId, MeshId};
use serde_json::Value;

use crate::Loaded;
use crate::error::{LoadError, Result};
pub use crate::gltf_summary::{MaterialVariants, PrimitiveVariants};

/// The extension's name.
pub const NAME: &str = "KHR_materials_variants";

/// Reads the file's variants and mappings (`None` when it has none). `materials` and
/// `meshes` are the loaded assets by file index.
pub(crate) fn read(
    doc: &gltf::Document,
    materials: &[MaterialId],
    meshes: &[MeshId],
    warnings: &mut Vec<String>,
) -> Option<MaterialVariants> {
    let root = doc.extension_value(NAME)?;
    let names: Vec<String> = root
        .get("variants")
        .and_then(Value::as_array)
        .map(|list| {
            list.iter()
                .enumerate()
                .map(|(i, v)| {
                    v.get("name")
                        .and_then(Value::as_str)
                        .map_or_else(|| format!("variant {i}"), str::to_owned)
                })
                .collect()
        })
        .unwrap_or_default();
    let mut primitives = Vec::new();
    for mesh in doc.meshes() {
        let Some(&mesh_id) = meshes.get(mesh.index()) else {
            continue;
        };
        // The loader keeps the primitives with a POSITION, in order.
        let kept = mesh
            .primitives()
            .filter(|p| p.get(&gltf::Semantic::Positions).is_some());
        for (loaded, p) in kept.enumerate() {
            let Some(mappings) = p
                .extension_value(NAME)
                .and_then(|e| e.get("mappings"))
                .and_then(Value::as_array)
            else {
                continue;
            };
            let label = format!("meshes[{}].primitives[{}]", mesh.index(), p.index());
            let mut by_variant = vec![None; names.len()];
            for (m, mapping) in mappings.iter().enumerate() {
                let material = mapping
                    .get("material")
                    .and_then(Value::as_u64)
                    .and_then(|i| materials.get(i as usize).copied());
                let Some(material) = material else {
                    warnings.push(format!(
                        "{label}: {NAME} mapping {m} names no material of the file; ignored"
                    ));
                    continue;
                };
                for v in mapping
                    .get("variants")
                    .and_then(Value::as_array)
                    .into_iter()
                    .flatten()
                {
                    match v.as_u64().and_then(|v| by_variant.get_mut(v as usize)) {
                        Some(slot) => *slot = Some(material),
                        None => warnings.push(format!(
                            "{label}: {NAME} mapping {m} names variant {v}, which the file does not have; ignored"
                        )),
                    }
                }
            }
            primitives.push(PrimitiveVariants {
                mesh: mesh_id,
                primitive: loaded,
                default: p.material().index().and_then(|i| materials.get(i).copied()),
                by_variant,
            });
        }
    }
    Some(MaterialVariants {
        names,
        primitives,
        active: None,
    })
}

impl MaterialVariants {
    /// The index of the variant called `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

impl Loaded {
    /// The file's material variant names (KHR_materials_variants), in file order; empty
    /// when it has none.
    pub fn variant_names(&self) -> &[String] {
        self.gltf
            .as_ref()
            .and_then(|g| g.variants.as_ref())
            .map_or(&[], |v| &v.names)
    }

    /// Gives every primitive the material variant `name` maps it to (KHR_materials_variants),
    /// the others their default; `None` restores every default.
    ///
    /// # Errors
    /// [`LoadError::NoSuchVariant`] when the file has no variant called `name`; the scene
    /// is then unchanged.
    pub fn apply_variant(&mut self, name: Option<&str>) -> Result<()> {
        let Some(variants) = self.gltf.as_mut().and_then(|g| g.variants.as_mut()) else {
            return match name {
                None => Ok(()),
                Some(n) => Err(LoadError::NoSuchVariant {
                    wanted: n.to_owned(),
                    available: "the file has no material variants".to_owned(),
                }),
            };
        };
        let index = match name {
            None => None,
            Some(n) => Some(variants.find(n).ok_or_else(|| LoadError::NoSuchVariant {
                wanted: n.to_owned(),
                available: format!(
                    "its variants are {}",
                    variants
                        .names
                        .iter()
                        .map(|v| format!("{v:?}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })?),
        };
        for p in &variants.primitives {
            let material = index
                .and_then(|i| p.by_variant.get(i).copied().flatten())
                .or(p.default);
            if let Some(prim) = self
                .scene
                .assets
                .meshes
                .get_mut(p.mesh)
                .and_then(|m| m.primitives.get_mut(p.primitive))
            {
                prim.material = material;
            }
        }
        variants.active = index;
        Ok(())
    }
}
