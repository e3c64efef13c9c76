//! The mesh files a URDF names (`<mesh filename=…>`): resolved through the load's trust
//! policy, read with the load's size limits, and charged to its memory budget — STL,
//! OBJ and COLLADA through [`crate::meshes`] (COLLADA as RViz reads it:
//! [`Frame::Rviz`], its declared up axis reported for the importer's policy), glTF with this crate's loader (under the same session).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use armature_scenegraph::{MeshRef, Primitive, Scene};
use glam::Affine3A;

use crate::asset_copy::AssetCopier;
use crate::meshes::{self, Frame, MeshError, MeshFormat, UpAxis};
use crate::trust::{ReadError, Session, TrustError};
use crate::{LoadError, LoadOptions};

/// A mesh file's primitives, each with its transform inside the file, and the up axis
/// the file declares (COLLADA only).
pub(super) type Found = (Vec<(Primitive, Affine3A)>, Option<UpAxis>);

/// Why a mesh gave no geometry.
pub(super) enum Failure {
    /// Not found, unreadable or unsupported: skipped with this warning.
    Skip(String),
    /// Its package (this name) is found nowhere: skipped, and counted for one warning
    /// per package.
    NoPackage(String),
    /// Refused by the trust rules, over a limit, or over the budget: an error.
    Refuse(LoadError),
}

/// Loads mesh files into one URDF import.
pub(super) struct MeshFiles<'a> {
    /// The load's trust policy, limits and budget.
    pub session: &'a Session,
    /// Options of nested glTF loads.
    pub options: &'a LoadOptions,
    /// Mesh files already read, by canonical path (materials already in `scene`).
    pub mesh_cache: &'a mut HashMap<PathBuf, Vec<(Primitive, Affine3A)>>,
    /// The scene materials of glTF visuals are copied into.
    pub scene: &'a mut Scene,
    /// The import's warnings: what a mesh file's reader reported (a missing material
    /// library, a dropped glTF feature), once per file, named by the file's path.
    pub warnings: &'a mut Vec<String>,
    /// The up axis each COLLADA file read declares, by canonical path.
    pub up_axes: &'a mut HashMap<PathBuf, UpAxis>,
}

/// Errors the trust rules and limits raise are errors, everything else a warning.
fn is_refusal(e: &LoadError) -> bool {
    matches!(
        e.cause(),
        LoadError::UriRefused { .. } | LoadError::LimitExceeded { .. } | LoadError::Budget(_)
    )
}

impl MeshFiles<'_> {
    /// Records a mesh file's warning once (a glTF visual used by several links is read
    /// for each use).
    fn warn(&mut self, warning: String) {
        if !self.warnings.contains(&warning) {
            self.warnings.push(warning);
        }
    }

    /// The primitives of the mesh `filename` (as written in the URDF, whose folder is
    /// `base`), each with its transform inside the file, and the up axis the file
    /// declares (COLLADA only).
    pub(crate) fn load(&mut self, filename: &str, base: Option<&Path>) -> Result<Found, Failure> {
        let path = match self.session.policy.resolve_path(filename, base) {
            Ok(p) => p,
            Err(TrustError::PackageNotFound { name, .. }) => return Err(Failure::NoPackage(name)),
            Err(e @ TrustError::NoBaseFolder { .. }) => {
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
        if let Some(format) = MeshFormat::from_extension(&ext) {
            let prims = self.mesh(filename, &path, format)?;
            return Ok((prims, self.up_axes.get(&path).copied()));
        }
        match ext.as_str() {
            "gltf" | "glb" => self.gltf(&path).map(|prims| (prims, None)),
            other => Err(Failure::Skip(format!(
                "mesh format {other:?} of {} is not supported (STL, OBJ, COLLADA and glTF are)",
                path.display()
            ))),
        }
    }

    /// An STL, OBJ or COLLADA mesh (read once per file; each use is a copy, charged to
    /// the budget). A missing file is reported as missing, with the flag that names a
    /// package's folder when the reference is `package://`.
    fn mesh(
        &mut self,
        filename: &str,
        path: &Path,
        format: MeshFormat,
    ) -> Result<Vec<(Primitive, Affine3A)>, Failure> {
        let budget = &self.session.budget;
        let what = || format!("{} mesh {}", format.name(), path.display());
        if let Some(parts) = self.mesh_cache.get(path) {
            for (p, _) in parts {
                budget
                    .charge_primitive(what, p)
                    .map_err(|e| Failure::Refuse(e.into()))?;
            }
            return Ok(parts.clone());
        }
        let bytes = self
            .session
            .read(path, &format!("{} mesh", format.name()))
            .map_err(|e| match e {
                ReadError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
                    Failure::Skip(missing(filename, path))
                }
                ReadError::Io { .. } => Failure::Skip(format!("cannot read mesh: {e}")),
                other => Failure::Refuse(other.into()),
            })?;
        let session = self.session;
        let mut open = |written: &str, base: &Path| -> Result<Vec<u8>, LoadError> {
            let nested = session.policy.resolve_path(written, Some(base))?;
            Ok(session.read(&nested, "material library")?)
        };
        let read = meshes::read(
            &bytes,
            path,
            format,
            Frame::Rviz,
            budget,
            self.session.limits.max_xml_depth,
            &mut open,
        )
        .map_err(|e| match e {
            MeshError::Malformed(m) => Failure::Skip(format!(
                "cannot read {} mesh {}: {}",
                format.name(),
                path.display(),
                crate::error::one_line(&m)
            )),
            MeshError::Budget(b) => Failure::Refuse(b.into()),
            MeshError::Refused(e) => Failure::Refuse(e),
        })?;
        for w in &read.warnings {
            self.warn(format!("{} mesh {}: {w}", format.name(), path.display()));
        }
        if let Some(up) = read.up_axis {
            self.up_axes.insert(path.to_owned(), up);
        }
        let mut out = Vec::with_capacity(read.parts.len());
        for part in read.parts {
            let mut p = part.primitive;
            p.material = part.material.map(|m| self.scene.assets.materials.insert(m));
            out.push((p, part.placement));
        }
        self.mesh_cache.insert(path.to_owned(), out.clone());
        Ok(out)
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
        for w in &loaded.warnings {
            self.warn(format!("glTF mesh {}: {w}", path.display()));
        }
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

/// The warning for a mesh file that does not exist.
fn missing(filename: &str, path: &Path) -> String {
    let hint = match crate::trust::classify_path(filename) {
        Ok(crate::trust::Reference::Package { name, .. }) => format!(
            " (if package {name:?} is elsewhere, name its folder with --package {name}=DIR)"
        ),
        _ => String::new(),
    };
    format!("mesh file {} does not exist{hint}", path.display())
}
