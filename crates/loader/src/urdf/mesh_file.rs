//! The mesh files a URDF names (`<mesh filename=…>`): resolved through the load's trust
//! policy, read with the load's size limits, and charged to its memory budget — STL with
//! `stl_io`, glTF with this crate's loader (under the same session), COLLADA and other
//! formats skipped.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use armature_scenegraph::{MeshRef, Primitive, Scene};
use glam::{Affine3A, Vec3};

use crate::asset_copy::AssetCopier;
use crate::trust::{ReadError, Session, TrustError};
use crate::{LoadError, LoadOptions};

/// The bytes one STL triangle holds in the primitive: three positions and normals, and
/// three indices.
const STL_TRIANGLE_BYTES: u64 = 3 * (12 + 12) + 3 * 4;

/// What stl_io holds per triangle while parsing (faces, vertices, the vertex map), on
/// top of the primitive: checked against what is left of the budget, not kept.
const STL_PARSE_BYTES: u64 = 36 + 36 + 96;

/// The smallest record of one triangle (binary STL: 50 bytes; ASCII facets are longer),
/// so a file of `n` bytes holds at most `n / 50` triangles.
const STL_MIN_TRIANGLE_RECORD: u64 = 50;

/// Why a mesh gave no geometry.
pub(super) enum Failure {
    /// Not found, unreadable or unsupported: skipped with this warning.
    Skip(String),
    /// Refused by the trust rules, over a limit, or over the budget: an error.
    Refuse(LoadError),
}

/// Loads mesh files into one URDF import.
pub(super) struct MeshFiles<'a> {
    /// The load's trust policy, limits and budget.
    pub session: &'a Session,
    /// Options of nested glTF loads.
    pub options: &'a LoadOptions,
    /// STL meshes already read, by canonical path.
    pub stl_cache: &'a mut HashMap<PathBuf, Primitive>,
    /// The scene materials of glTF visuals are copied into.
    pub scene: &'a mut Scene,
}

/// Errors the trust rules and limits raise are errors, everything else a warning.
fn is_refusal(e: &LoadError) -> bool {
    matches!(
        e,
        LoadError::UriRefused { .. } | LoadError::LimitExceeded { .. } | LoadError::Budget(_)
    )
}

impl MeshFiles<'_> {
    /// The primitives of the mesh `filename` (as written in the URDF, whose folder is
    /// `base`), each with its transform inside the file.
    pub fn load(
        &mut self,
        filename: &str,
        base: Option<&Path>,
    ) -> Result<Vec<(Primitive, Affine3A)>, Failure> {
        let path = match self.session.policy.resolve_path(filename, base) {
            Ok(p) => p,
            Err(e @ (TrustError::PackageNotFound { .. } | TrustError::NoBaseFolder { .. })) => {
                return Err(Failure::Skip(format!(
                    "cannot resolve mesh {filename:?}: {e}"
                )));
            }
            Err(e) => return Err(Failure::Refuse(e.into())),
        };
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match ext.as_str() {
            "stl" => Ok(vec![(self.stl(&path)?, Affine3A::IDENTITY)]),
            "gltf" | "glb" => self.gltf(&path),
            "dae" => Err(Failure::Skip(format!(
                "COLLADA mesh {} is not supported (convert it to glTF or STL)",
                path.display()
            ))),
            other => Err(Failure::Skip(format!(
                "mesh format {other:?} of {} is not supported",
                path.display()
            ))),
        }
    }

    /// An STL mesh (read once per file; each use is a copy, charged to the budget).
    fn stl(&mut self, path: &Path) -> Result<Primitive, Failure> {
        let budget = &self.session.budget;
        let what = || format!("STL mesh {}", path.display());
        if let Some(p) = self.stl_cache.get(path) {
            budget
                .charge_primitive(what, p)
                .map_err(|e| Failure::Refuse(e.into()))?;
            return Ok(p.clone());
        }
        let bytes = self.session.read(path, "STL mesh").map_err(|e| match e {
            ReadError::Io { .. } => Failure::Skip(format!("cannot read STL mesh: {e}")),
            other => Failure::Refuse(other.into()),
        })?;
        let most = bytes.len() as u64 / STL_MIN_TRIANGLE_RECORD;
        budget
            .fits(
                what,
                most.saturating_mul(STL_TRIANGLE_BYTES + STL_PARSE_BYTES),
            )
            .map_err(|e| Failure::Refuse(e.into()))?;
        let p = read_stl(&bytes)
            .map_err(|e| Failure::Skip(format!("cannot read STL mesh {}: {e}", path.display())))?;
        budget
            .charge_primitive(what, &p)
            .map_err(|e| Failure::Refuse(e.into()))?;
        self.stl_cache.insert(path.to_owned(), p.clone());
        Ok(p)
    }

    /// Every primitive of a glTF visual, once per node that draws it (each copy charged
    /// to the budget before it is made), with the node's world transform.
    fn gltf(&mut self, path: &Path) -> Result<Vec<(Primitive, Affine3A)>, Failure> {
        let nested = LoadOptions {
            scene: Default::default(),
            ..self.options.clone()
        };
        let loaded = crate::gltf::load_in(path, &nested, self.session).map_err(|e| {
            if is_refusal(&e) {
                Failure::Refuse(e)
            } else {
                Failure::Skip(format!("cannot load glTF mesh {}: {e}", path.display()))
            }
        })?;
        let mut out = Vec::new();
        let mut copier = AssetCopier::default();
        let src = &loaded.scene;
        for id in src.iter_pre_order() {
            let (Ok(m), Ok(world)) = (src.get::<MeshRef>(id), src.world(id)) else {
                continue;
            };
            let Some(mesh) = src.assets.meshes.get(m.0) else {
                continue;
            };
            for p in &mesh.primitives {
                self.session
                    .budget
                    .charge_primitive(|| format!("a copy of a mesh of {}", path.display()), p)
                    .map_err(|e| Failure::Refuse(e.into()))?;
                let mut p = p.clone();
                p.material = p.material.map(|mat| copier.material(src, mat, self.scene));
                out.push((p, world));
            }
        }
        Ok(out)
    }
}

/// An STL file's triangles as one primitive (flat normals; the stored normal is used
/// when it agrees with the winding).
fn read_stl(bytes: &[u8]) -> Result<Primitive, String> {
    let mut cursor = std::io::Cursor::new(bytes);
    let mesh = stl_io::read_stl(&mut cursor).map_err(|e| e.to_string())?;
    let mut positions = Vec::with_capacity(mesh.faces.len() * 3);
    let mut normals = Vec::with_capacity(mesh.faces.len() * 3);
    for face in &mesh.faces {
        let mut corner = [Vec3::ZERO; 3];
        for (k, &vi) in face.vertices.iter().enumerate() {
            let v = mesh
                .vertices
                .get(vi)
                .ok_or("a face names a vertex that does not exist")?;
            corner[k] = Vec3::from(v.0);
        }
        let geometric = (corner[1] - corner[0])
            .cross(corner[2] - corner[0])
            .normalize_or_zero();
        let stored = Vec3::from(face.normal.0).normalize_or_zero();
        // Trust the winding (glTF convention) when the stored normal is missing or odd.
        let n = if stored.dot(geometric) > 0.0 {
            stored
        } else {
            geometric
        };
        positions.extend_from_slice(&corner);
        normals.extend_from_slice(&[n; 3]);
    }
    let count = u32::try_from(positions.len()).map_err(|_| "more than 2³² vertices")?;
    Ok(Primitive {
        positions,
        normals,
        indices: Some((0..count).collect()),
        ..Default::default()
    })
}
