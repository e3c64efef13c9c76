//! STL and Wavefront OBJ through `mesh-loader`.

use std::path::Path;

use glam::{Affine3A, Vec3};

use super::{MeshError, MeshPart, MeshRead, OpenNested, charge_vertices, material, triangles};
use crate::LoadError;
use crate::trust::Budget;

/// An STL file (binary or ASCII) as one part.
pub(super) fn stl(bytes: &[u8], path: &Path, budget: &Budget) -> Result<MeshRead, MeshError> {
    let binary_named_solid;
    let bytes = if is_binary_starting_with_solid(bytes) {
        // mesh-loader takes a file starting with "solid" for ASCII; many exporters
        // (Solo12's feet) write binary files whose 80-byte header starts so.
        let mut b = bytes.to_vec();
        b[..5].copy_from_slice(b"SOLID");
        binary_named_solid = b;
        &binary_named_solid[..]
    } else {
        bytes
    };
    let scene = mesh_loader::Loader::default()
        .load_stl_from_slice(bytes, path)
        .map_err(|e| MeshError::Malformed(format!("not a valid STL file: {e}")))?;
    parts(scene, path, budget, false).map(|parts| MeshRead {
        parts,
        warnings: Vec::new(),
        up_axis: None,
    })
}

/// A binary STL file whose header begins with `solid`: its size is exactly that of
/// the triangle count in its header.
fn is_binary_starting_with_solid(bytes: &[u8]) -> bool {
    if bytes.len() < 84 || !bytes.starts_with(b"solid") {
        return false;
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
    n.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(bytes.len() as u64)
}

/// An OBJ file, one part per object/group and material; its `mtllib` files are opened
/// through `open`.
pub(super) fn obj(
    bytes: &[u8],
    path: &Path,
    budget: &Budget,
    open: &mut OpenNested<'_>,
) -> Result<MeshRead, MeshError> {
    let folder = path.parent().unwrap_or(Path::new(""));
    let mut refused: Option<LoadError> = None;
    let mut warnings = Vec::new();
    let reader = |nested: &Path| -> std::io::Result<Vec<u8>> {
        let written = nested.strip_prefix(folder).unwrap_or(nested);
        let written = written.to_string_lossy().replace('\\', "/");
        match open(&written, folder) {
            Ok(b) => Ok(b),
            Err(LoadError::Io { source, .. }) => {
                warnings.push(format!(
                    "material library {written:?} not read ({source}); its materials are left out"
                ));
                Err(std::io::Error::other("not read"))
            }
            Err(e) => {
                refused.get_or_insert(e);
                Err(std::io::Error::other("refused"))
            }
        }
    };
    let scene = mesh_loader::Loader::default().load_obj_from_slice_with_reader(bytes, path, reader);
    if let Some(e) = refused {
        return Err(MeshError::Refused(e));
    }
    let scene = scene.map_err(|e| MeshError::Malformed(format!("not a valid OBJ file: {e}")))?;
    parts(scene, path, budget, true).map(|parts| MeshRead {
        parts,
        warnings,
        up_axis: None,
    })
}

/// mesh-loader's meshes as parts (its `materials[i]` belongs to `meshes[i]`). Faces
/// are checked against the vertices; normals are used when the file has one per vertex.
fn parts(
    scene: mesh_loader::Scene,
    path: &Path,
    budget: &Budget,
    with_materials: bool,
) -> Result<Vec<MeshPart>, MeshError> {
    let mut out = Vec::with_capacity(scene.meshes.len());
    for (i, mesh) in scene.meshes.iter().enumerate() {
        if mesh.faces.is_empty() {
            continue;
        }
        let corners = mesh.faces.len().saturating_mul(3);
        charge_vertices(budget, path, corners)?;
        let has_normals = mesh.normals.len() == mesh.vertices.len();
        let mut positions = Vec::with_capacity(corners);
        let mut normals = Vec::with_capacity(if has_normals { corners } else { 0 });
        for face in &mesh.faces {
            for &v in face {
                let p = mesh.vertices.get(v as usize).ok_or_else(|| {
                    MeshError::Malformed(format!(
                        "a face names vertex {v}, but the mesh has {} vertices",
                        mesh.vertices.len()
                    ))
                })?;
                positions.push(Vec3::from(*p));
                if has_normals {
                    normals.push(Vec3::from(mesh.normals[v as usize]));
                }
            }
        }
        let primitive =
            triangles(positions, has_normals.then_some(normals)).map_err(MeshError::Malformed)?;
        let material = with_materials
            .then(|| scene.materials.get(i))
            .flatten()
            .and_then(|m| {
                let rgba = m.color.diffuse?;
                let alpha = m.opacity.unwrap_or(rgba[3]);
                Some(material(
                    Some(m.name.clone()),
                    [rgba[0], rgba[1], rgba[2], alpha],
                ))
            });
        out.push(MeshPart {
            primitive,
            placement: Affine3A::IDENTITY,
            material,
        });
    }
    Ok(out)
}
