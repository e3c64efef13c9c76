//! Meshes: every primitive's attributes and indices, primitive modes converted to
//! lists (strips, fans and loops) or kept (points, lines), flat normals where NORMAL is
//! missing. Each glTF mesh becomes one [`Mesh`] asset, shared by all nodes that use it.

use armature_scenegraph::{MaterialId, Mesh, Primitive, Topology};
use glam::{Vec2, Vec3, Vec4};
use gltf::Semantic;
use gltf::mesh::Mode;

use crate::error::{LoadError, Result};
use crate::gltf::accessor::Reader;
use crate::gltf::morph;

/// Converts one glTF mesh. `materials` maps glTF material indices to assets.
pub fn convert(
    mesh: &gltf::Mesh<'_>,
    reader: &Reader<'_, '_>,
    materials: &[MaterialId],
    warnings: &mut Vec<String>,
) -> Result<Mesh> {
    let mut out = Mesh {
        name: mesh.name().map(str::to_owned),
        primitives: Vec::with_capacity(mesh.primitives().len()),
        weights: mesh.weights().map(<[f32]>::to_vec).unwrap_or_default(),
    };
    for prim in mesh.primitives() {
        let label = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
        if let Some(p) = primitive(&prim, &label, reader, materials, warnings)? {
            out.primitives.push(p);
        }
    }
    let targets = out
        .primitives
        .iter()
        .map(|p| p.morph_targets.len())
        .max()
        .unwrap_or(0);
    if !out.weights.is_empty() && out.weights.len() != targets {
        warnings.push(format!(
            "meshes[{}]: {} default morph weights for {targets} morph targets",
            mesh.index(),
            out.weights.len()
        ));
    }
    Ok(out)
}

fn primitive(
    prim: &gltf::Primitive<'_>,
    label: &str,
    reader: &Reader<'_, '_>,
    materials: &[MaterialId],
    warnings: &mut Vec<String>,
) -> Result<Option<Primitive>> {
    let usage = |name: &str| format!("{label}.attributes.{name}");
    let Some(pos) = prim.get(&Semantic::Positions) else {
        warnings.push(format!("{label} has no POSITION attribute and is skipped"));
        return Ok(None);
    };
    let mut p = Primitive {
        positions: reader
            .floats::<3>(&pos, &usage("POSITION"))?
            .into_iter()
            .map(Vec3::from_array)
            .collect(),
        ..Default::default()
    };
    let n = p.positions.len();
    if let Some(a) = prim.get(&Semantic::Normals) {
        p.normals = reader
            .floats::<3>(&a, &usage("NORMAL"))?
            .into_iter()
            .map(Vec3::from_array)
            .collect();
    }
    if let Some(a) = prim.get(&Semantic::Tangents) {
        p.tangents = reader
            .floats::<4>(&a, &usage("TANGENT"))?
            .into_iter()
            .map(Vec4::from_array)
            .collect();
    }
    if let Some(a) = prim.get(&Semantic::TexCoords(0)) {
        p.uvs = reader
            .floats::<2>(&a, &usage("TEXCOORD_0"))?
            .into_iter()
            .map(Vec2::from_array)
            .collect();
    }
    if let Some(a) = prim.get(&Semantic::Colors(0)) {
        p.colors = reader
            .floats_padded::<4>(&a, &usage("COLOR_0"), 3, [0.0, 0.0, 0.0, 1.0])?
            .into_iter()
            .map(Vec4::from_array)
            .collect();
    }
    for set in 0..2u32 {
        let (joints, weights) = if set == 0 {
            (&mut p.joints, &mut p.weights)
        } else {
            (&mut p.joints_1, &mut p.weights_1)
        };
        if let Some(a) = prim.get(&Semantic::Joints(set)) {
            *joints = read_joints(reader, &a, &usage(&format!("JOINTS_{set}")), label)?;
        }
        if let Some(a) = prim.get(&Semantic::Weights(set)) {
            *weights = reader
                .floats::<4>(&a, &usage(&format!("WEIGHTS_{set}")))?
                .into_iter()
                .map(Vec4::from_array)
                .collect();
        }
    }
    if prim.get(&Semantic::Joints(2)).is_some() {
        warnings.push(format!(
            "{label}: JOINTS_2 and later sets are ignored (at most 8 influences per vertex)"
        ));
    }
    for (name, len) in p.attribute_lengths() {
        if len != 0 && len != n {
            return Err(LoadError::BadPrimitive {
                primitive: label.to_owned(),
                reason: format!("{name} has {len} elements but POSITION has {n}"),
            });
        }
    }
    p.morph_targets = morph::targets(prim, label, n, reader)?;
    let indices = match prim.indices() {
        Some(a) => {
            let idx = reader.indices(&a, &format!("{label}.indices"))?;
            if let Some((at, &index)) = idx.iter().enumerate().find(|&(_, &i)| i as usize >= n) {
                return Err(LoadError::VertexIndexOutOfRange {
                    primitive: label.to_owned(),
                    index,
                    at,
                    vertices: n,
                });
            }
            Some(idx)
        }
        None => None,
    };
    let (topology, indices) = convert_mode(prim.mode(), indices, n, label, warnings);
    p.topology = topology;
    p.indices = indices;
    p.material = match prim.material().index() {
        Some(i) => materials.get(i).copied(),
        None => None,
    };
    if p.normals.is_empty() && p.topology == Topology::Triangles {
        p.generate_flat_normals();
    }
    p.validate().map_err(|e| LoadError::BadPrimitive {
        primitive: label.to_owned(),
        reason: e.to_string(),
    })?;
    Ok(Some(p))
}

/// Reads a JOINTS_n accessor (u8 or u16 in a valid file; larger indices are refused).
fn read_joints(
    reader: &Reader<'_, '_>,
    a: &gltf::Accessor<'_>,
    usage: &str,
    label: &str,
) -> Result<Vec<[u16; 4]>> {
    let joints = reader.uints::<4>(a, usage)?;
    let mut out = Vec::with_capacity(joints.len());
    for (v, j) in joints.iter().enumerate() {
        if j.iter().any(|&x| x > u16::MAX as u32) {
            return Err(LoadError::BadPrimitive {
                primitive: label.to_owned(),
                reason: format!("{usage} of vertex {v} is {j:?}, more than 65535 joints"),
            });
        }
        out.push(j.map(|x| x as u16));
    }
    Ok(out)
}

/// Converts a glTF primitive mode with its (optional) indices to Armature's list
/// topologies. Strips, fans and loops always come back indexed; incomplete trailing
/// elements are dropped with a warning.
pub fn convert_mode(
    mode: Mode,
    indices: Option<Vec<u32>>,
    vertices: usize,
    label: &str,
    warnings: &mut Vec<String>,
) -> (Topology, Option<Vec<u32>>) {
    let seq = |indices: Option<Vec<u32>>| indices.unwrap_or_else(|| (0..vertices as u32).collect());
    let mut trim = |topology: Topology, per: usize, list: Option<Vec<u32>>| {
        let count = list.as_ref().map_or(vertices, Vec::len);
        if count.is_multiple_of(per) {
            return (topology, list);
        }
        warnings.push(format!(
            "{label}: {count} elements do not make whole {topology}; the last {} are dropped",
            count % per
        ));
        let mut l = seq(list);
        l.truncate(count - count % per);
        (topology, Some(l))
    };
    match mode {
        Mode::Points => (Topology::Points, indices),
        Mode::Lines => trim(Topology::Lines, 2, indices),
        Mode::Triangles => trim(Topology::Triangles, 3, indices),
        Mode::LineStrip | Mode::LineLoop => {
            let v = seq(indices);
            let mut out = Vec::with_capacity(v.len() * 2);
            for w in v.windows(2) {
                out.extend_from_slice(w);
            }
            if mode == Mode::LineLoop && v.len() > 2 {
                out.push(v[v.len() - 1]);
                out.push(v[0]);
            }
            (Topology::Lines, Some(out))
        }
        Mode::TriangleStrip => {
            let v = seq(indices);
            let mut out = Vec::with_capacity(v.len().saturating_sub(2) * 3);
            // glTF: triangle i is (v[i], v[i + 1 + i % 2], v[i + 2 - i % 2]), which keeps the
            // winding of every triangle counter-clockwise.
            for i in 0..v.len().saturating_sub(2) {
                let odd = i % 2;
                out.extend_from_slice(&[v[i], v[i + 1 + odd], v[i + 2 - odd]]);
            }
            (Topology::Triangles, Some(out))
        }
        Mode::TriangleFan => {
            let v = seq(indices);
            let mut out = Vec::with_capacity(v.len().saturating_sub(2) * 3);
            // glTF: triangle i is (v[i + 1], v[i + 2], v[0]).
            for i in 0..v.len().saturating_sub(2) {
                out.extend_from_slice(&[v[i + 1], v[i + 2], v[0]]);
            }
            (Topology::Triangles, Some(out))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn conv(mode: Mode, idx: Option<Vec<u32>>, n: usize) -> (Topology, Option<Vec<u32>>) {
        convert_mode(mode, idx, n, "test", &mut Vec::new())
    }

    #[test]
    fn strips_fans_and_loops_become_lists() {
        assert_eq!(
            conv(Mode::TriangleStrip, None, 5),
            (Topology::Triangles, Some(vec![0, 1, 2, 1, 3, 2, 2, 3, 4]))
        );
        assert_eq!(
            conv(Mode::TriangleFan, None, 5),
            (Topology::Triangles, Some(vec![1, 2, 0, 2, 3, 0, 3, 4, 0]))
        );
        assert_eq!(
            conv(Mode::LineStrip, Some(vec![4, 5, 6]), 7),
            (Topology::Lines, Some(vec![4, 5, 5, 6]))
        );
        assert_eq!(
            conv(Mode::LineLoop, None, 3),
            (Topology::Lines, Some(vec![0, 1, 1, 2, 2, 0]))
        );
        assert_eq!(conv(Mode::Points, None, 3), (Topology::Points, None));
        assert_eq!(conv(Mode::Triangles, None, 3), (Topology::Triangles, None));
        assert_eq!(
            conv(Mode::TriangleStrip, None, 2),
            (Topology::Triangles, Some(vec![]))
        );
    }

    #[test]
    fn incomplete_lists_are_trimmed_with_a_warning() {
        let mut w = Vec::new();
        let r = convert_mode(Mode::Triangles, Some(vec![0, 1, 2, 0]), 3, "p", &mut w);
        assert_eq!(r, (Topology::Triangles, Some(vec![0, 1, 2])));
        assert_eq!(w.len(), 1);
    }
}
