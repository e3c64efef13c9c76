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
use crate::trust::{TrustPolicy, normalize};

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
/// copied into the folder `<stem>_meshes` beside the RON file and referred to there; an
/// OBJ with the material libraries its `mtllib` lines name, as a load reads them: under
/// the trust policy, inside the OBJ's folder (links followed), never a file no `mtllib`
/// names. Returns the files copied.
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
    let mut copied_libraries: HashMap<PathBuf, PathBuf> = HashMap::new();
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
            if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("obj"))
            {
                for (rel, source) in material_libraries(path) {
                    let mtl_dest = dest_dir.join(&rel);
                    match copied_libraries.get(&mtl_dest) {
                        // Another OBJ's library of that name is there already.
                        Some(_) => continue,
                        None => copied_libraries.insert(mtl_dest.clone(), source.clone()),
                    };
                    if let Some(parent) = mtl_dest.parent() {
                        std::fs::create_dir_all(parent).map_err(io("create", parent))?;
                    }
                    std::fs::copy(&source, &mtl_dest).map_err(io("copy", &source))?;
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

/// The material libraries the OBJ file `obj` names (`mtllib NAME`) that resolve, under
/// the trust policy rooted at the OBJ's folder, to files inside it: each as the path it
/// has relative to the OBJ (where a copy of the OBJ finds it) and the file to copy.
/// Libraries refused or missing are left out (the load refused or skipped them too).
fn material_libraries(obj: &Path) -> Vec<(PathBuf, PathBuf)> {
    let Some(folder) = obj.parent() else {
        return Vec::new();
    };
    let Ok(text) = std::fs::read(obj) else {
        return Vec::new();
    };
    let policy = TrustPolicy::with_root(Some(folder), false);
    let mut out = Vec::new();
    for line in text.split(|&b| b == b'\n') {
        let line = String::from_utf8_lossy(line);
        let Some(name) = line.trim().strip_prefix("mtllib") else {
            continue;
        };
        if !name.starts_with(char::is_whitespace) {
            continue;
        }
        let name = name.trim();
        let Some(rel) = normalize(Path::new(name)).filter(|r| {
            r.components().all(|c| matches!(c, Component::Normal(_)))
                && r.components().next().is_some()
        }) else {
            continue;
        };
        match policy.resolve_path(name, Some(folder)) {
            Ok(source) if source.is_file() => out.push((rel, source)),
            _ => {}
        }
    }
    out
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
