//! Writing [`MeshParts`] meshes (URDF links' visuals) as `Parts([...])`: built-in shapes
//! as shapes, mesh files by reference ([`reference_mesh_files`] makes the references).

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

use armature_scenegraph::{NodeId, Scene};
use glam::{Affine3A, Mat4};

use super::{Writer, shape_def};
use crate::meshes::{MeshParts, PartGeometry};
use crate::ron::error::RonError;
use crate::ron::format::{MeshDef, PartDef};

impl Writer<'_> {
    /// `Parts([...])` for a node with [`MeshParts`]; `None` (the vertices are written
    /// instead) when it has none or a mesh file part has no reference yet.
    pub(super) fn mesh_parts(&mut self, id: NodeId, path: &str) -> Option<MeshDef> {
        let parts = self.scene.get::<MeshParts>(id).ok()?;
        let mut defs = Vec::with_capacity(parts.0.len());
        for part in &parts.0 {
            let mesh = match &part.geometry {
                PartGeometry::Shape(s) => shape_def(s),
                PartGeometry::File { written, .. } => MeshDef::File {
                    path: written.clone()?,
                },
            };
            defs.push(PartDef {
                mesh,
                matrix: (part.placement != Affine3A::IDENTITY)
                    .then(|| Mat4::from(part.placement).to_cols_array().to_vec()),
                material: part.material.map(|m| self.material(m, path)),
            });
        }
        Some(MeshDef::Parts(defs))
    }
}

/// Makes every mesh file of the scene's [`MeshParts`] referable from a RON file to be
/// written at `ron_path`, so that it loads under the trust policy wherever it is: a
/// file inside the RON file's folder (or below) by its relative path; any other is
/// copied into the folder `<stem>_meshes` beside the RON file (an OBJ with its `.mtl`
/// of the same name) and referred to there. Returns the files copied.
pub fn reference_mesh_files(scene: &mut Scene, ron_path: &Path) -> Result<Vec<PathBuf>, RonError> {
    let io = |action: &'static str, path: &Path| {
        let path = path.to_owned();
        move |source| RonError::Io {
            action,
            path,
            source,
        }
    };
    let folder = crate::paths::base_folder(ron_path);
    let out_dir = folder
        .canonicalize()
        .map_err(io("find the folder of", folder))?;
    let stem = ron_path
        .file_stem()
        .map_or_else(|| "scene".to_owned(), |s| s.to_string_lossy().into_owned());
    let copy_dir = format!("{stem}_meshes");
    let mut copied: HashMap<PathBuf, String> = HashMap::new();
    let mut taken: HashMap<String, PathBuf> = HashMap::new();
    let mut copies = Vec::new();
    let nodes: Vec<NodeId> = scene.iter::<MeshParts>().map(|(id, _)| id).collect();
    for id in nodes {
        let Ok(parts) = scene.get_mut::<MeshParts>(id) else {
            continue;
        };
        for part in &mut parts.0 {
            let PartGeometry::File { path, written } = &mut part.geometry else {
                continue;
            };
            if let Some(rel) = relative_inside(path, &out_dir) {
                *written = Some(rel);
                continue;
            }
            if let Some(w) = copied.get(path.as_path()) {
                *written = Some(w.clone());
                continue;
            }
            let name = unique_name(path, &mut taken);
            let dest_dir = out_dir.join(&copy_dir);
            std::fs::create_dir_all(&dest_dir).map_err(io("create", &dest_dir))?;
            let dest = dest_dir.join(&name);
            std::fs::copy(&*path, &dest).map_err(io("copy", path))?;
            copies.push(dest);
            let mtl = path.with_extension("mtl");
            if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("obj"))
                && mtl.is_file()
            {
                if let Some(m) = mtl.file_name() {
                    let mtl_dest = dest_dir.join(m);
                    std::fs::copy(&mtl, &mtl_dest).map_err(io("copy", &mtl))?;
                    copies.push(mtl_dest);
                }
            }
            let w = format!("{copy_dir}/{name}");
            copied.insert(path.clone(), w.clone());
            *written = Some(w);
        }
    }
    Ok(copies)
}

/// `path` relative to `dir`, `/`-separated, when it lies inside it.
fn relative_inside(path: &Path, dir: &Path) -> Option<String> {
    let rel = path.strip_prefix(dir).ok()?;
    let parts: Option<Vec<String>> = rel
        .components()
        .map(|c| match c {
            Component::Normal(s) => Some(s.to_string_lossy().into_owned()),
            _ => None,
        })
        .collect();
    parts.filter(|p| !p.is_empty()).map(|p| p.join("/"))
}

/// The file name `path` gets in the copy folder: its own, or `stem_N.ext` when another
/// file took it.
fn unique_name(path: &Path, taken: &mut HashMap<String, PathBuf>) -> String {
    let name = path
        .file_name()
        .map_or_else(|| "mesh".to_owned(), |n| n.to_string_lossy().into_owned());
    let mut candidate = name.clone();
    let mut n = 1;
    while taken.get(&candidate).is_some_and(|p| p != path) {
        let p = Path::new(&name);
        let stem = p
            .file_stem()
            .map_or(String::new(), |s| s.to_string_lossy().into_owned());
        candidate = match p.extension() {
            Some(e) => format!("{stem}_{n}.{}", e.to_string_lossy()),
            None => format!("{stem}_{n}"),
        };
        n += 1;
    }
    taken.insert(candidate.clone(), path.to_owned());
    candidate
}
