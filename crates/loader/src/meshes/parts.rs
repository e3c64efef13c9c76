//! Where a mesh assembled from parts came from: [`MeshParts`], the component a URDF
//! link's node gets (its visuals: built-in shapes and mesh files, each placed, with its
//! material), and RON's `File`/`Parts` meshes. The RON writer writes it back as
//! `Parts([...])` — shapes as shapes, mesh files by reference — instead of vertex lists.

use std::path::{Path, PathBuf};

use armature_scenegraph::MaterialId;
use armature_scenegraph::shapes::Shape;
use glam::Affine3A;

use super::{Frame, MeshFormat, MeshRead};
use crate::LoadError;
use crate::trust::Session;

/// Component: the parts a node's mesh was assembled from, in order. It describes the
/// mesh as it was built; a mesh edited afterwards no longer matches it.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshParts(pub Vec<PartSource>);

/// One part: its geometry, where it lies in the node's frame, and its material (for a
/// mesh file: of the parts without one of their own).
#[derive(Clone, Debug, PartialEq)]
pub struct PartSource {
    /// The part's placement in the node's frame (URDF: the visual's origin, the shape
    /// frame fix-up, the mesh scale).
    pub placement: Affine3A,
    /// A shape or a mesh file.
    pub geometry: PartGeometry,
    /// The material, if one was given.
    pub material: Option<MaterialId>,
}

/// A part's geometry.
#[derive(Clone, Debug, PartialEq)]
pub enum PartGeometry {
    /// A built-in shape.
    Shape(Shape),
    /// An STL, OBJ or COLLADA file (COLLADA read as RViz does, [`Frame::Rviz`]).
    File {
        /// The file, resolved (canonical).
        path: PathBuf,
        /// How a RON file refers to it (relative to the RON file, `/`-separated); `None`:
        /// not referable yet, so the RON writer writes the vertices instead (see
        /// [`crate::ron::reference_mesh_files`]).
        written: Option<String>,
    },
}

/// Reads a mesh file (resolved already) under `session`: its size limit, its budget,
/// nested files through its trust policy; COLLADA as RViz reads it.
pub(crate) fn read_file(path: &Path, session: &Session) -> Result<MeshRead, LoadError> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let format = MeshFormat::from_extension(ext).ok_or_else(|| LoadError::UnsupportedFormat {
        extension: format!("{ext} (a mesh file must be .stl, .obj or .dae)"),
    })?;
    let bytes = session.read(path, &format!("{} mesh", format.name()))?;
    let mut open = |written: &str, base: &Path| -> Result<Vec<u8>, LoadError> {
        let nested = session.policy.resolve_path(written, Some(base))?;
        Ok(session.read(&nested, "material library")?)
    };
    super::read(
        &bytes,
        path,
        format,
        Frame::Rviz,
        &session.budget,
        session.limits.max_xml_depth,
        &mut open,
    )
    .map_err(|e| super::standalone::into_load_error(e, format, path))
}
