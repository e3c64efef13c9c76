//! Morph targets: per-primitive displacements (POSITION, NORMAL, TANGENT) and the
//! weights that blend them.

use armature_scenegraph::mesh::MorphTarget;
use glam::Vec3;

use crate::error::{LoadError, Result};
use crate::gltf::accessor::Reader;

pub use armature_scenegraph::MorphWeights;

/// Reads the morph targets of a primitive with `vertices` vertices.
pub fn targets(
    prim: &gltf::Primitive<'_>,
    label: &str,
    vertices: usize,
    reader: &Reader<'_, '_>,
) -> Result<Vec<MorphTarget>> {
    let mut out = Vec::new();
    for (t, target) in prim.morph_targets().enumerate() {
        let read = |a: Option<gltf::Accessor<'_>>, name: &str| -> Result<Vec<Vec3>> {
            let Some(a) = a else { return Ok(Vec::new()) };
            let v: Vec<Vec3> = reader
                .floats::<3>(&a, &format!("{label}.targets[{t}].{name}"))?
                .into_iter()
                .map(Vec3::from_array)
                .collect();
            if v.len() != vertices {
                return Err(LoadError::BadPrimitive {
                    primitive: label.to_owned(),
                    reason: format!(
                        "morph target {t} {name} has {} elements but POSITION has {vertices}",
                        v.len()
                    ),
                });
            }
            Ok(v)
        };
        out.push(MorphTarget {
            positions: read(target.positions(), "POSITION")?,
            normals: read(target.normals(), "NORMAL")?,
            tangents: read(target.tangents(), "TANGENT")?,
        });
    }
    Ok(out)
}

/// The weights a node starts with: its own, else its mesh's, else zeros (one per target).
pub fn initial_weights(
    node: &gltf::Node<'_>,
    mesh: &armature_scenegraph::Mesh,
) -> Option<MorphWeights> {
    let targets = mesh
        .primitives
        .iter()
        .map(|p| p.morph_targets.len())
        .max()
        .unwrap_or(0);
    if targets == 0 {
        return None;
    }
    let w = node
        .weights()
        .map(<[f32]>::to_vec)
        .or_else(|| (!mesh.weights.is_empty()).then(|| mesh.weights.clone()))
        .unwrap_or_else(|| vec![0.0; targets]);
    Some(MorphWeights(w))
}
