//! Writing a loaded file in another format, as `armature convert` does: glTF (`.gltf`
//! with a `.bin` beside it, or `.glb`) or Armature's RON (`.ron`), chosen by the output's
//! extension ([`save`]).
//!
//! Built-in shapes become real glTF meshes. glTF → RON keeps the meshes in the glTF file
//! and refers to them (`Gltf(path:, mesh:)`) when the RON file is written in the glTF
//! file's folder or above it; elsewhere they are written inline. Animations are kept both
//! ways (glTF cannot hold joint-position channels: warnings name them). RON output keeps
//! a URDF's mesh files by reference (relative when they lie in the RON file's folder or
//! below, else copied into `<name>_meshes/` beside it) unless [`SaveOptions::embed`].
//! Whatever is not written is a warning naming it. A URDF is written y-up for glTF only
//! when it was loaded so ([`LoadOptions::y_up`](crate::LoadOptions::y_up)).

use std::path::{Component, Path};

use armature_scenegraph::{MeshRef, NodeId, SceneError};

use crate::ron::{GltfMesh, GltfMeshKey, RonError};
use crate::{Format, Loaded, WriteError};

/// How to save.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SaveOptions {
    /// RON output: write the vertices of mesh files (STL, OBJ, COLLADA) into the file
    /// instead of referring to them.
    pub embed: bool,
    /// glTF output: compress the geometry and animation data with EXT_meshopt_compression
    /// ([`Export::compress_meshopt`](crate::gltf::write::Export::compress_meshopt)).
    pub meshopt: bool,
}

/// Why a loaded file could not be saved.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SaveError {
    /// The output has no extension to choose the format by.
    #[error("cannot tell the output format of {0:?}: give it an extension (.gltf, .glb or .ron)")]
    NoExtension(String),
    /// The output names a format that is read but not written.
    #[error(
        "writing URDF is not supported (only a .xacro input writes its expansion): convert to .ron, .gltf or .glb"
    )]
    Urdf,
    /// The output names no format.
    #[error("cannot write {0:?} files: the output must end in .ron, .gltf or .glb")]
    Unsupported(String),
    /// Writing glTF failed.
    #[error(transparent)]
    Gltf(#[from] WriteError),
    /// Writing RON failed.
    #[error(transparent)]
    Ron(#[from] RonError),
    /// Tagging the scene's meshes failed.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The output is the input file (the same file once links are resolved): writing it
    /// would destroy what is being read.
    #[error("{} is the input file: writing it would overwrite the scene being converted; choose another output", .0.display())]
    SameFile(std::path::PathBuf),
}

/// Whether `a` and `b` name the same existing file (after resolving links and `..`).
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// The format `output`'s extension names: glTF, GLB or RON.
///
/// # Errors
/// No extension, URDF, or an extension of no format.
pub fn output_format(output: &Path) -> Result<Format, SaveError> {
    // `o` and `o.` name no format.
    let Some(ext) = output.extension().filter(|e| !e.is_empty()) else {
        return Err(SaveError::NoExtension(output.display().to_string()));
    };
    let ext = ext.to_string_lossy();
    match Format::from_extension(&ext) {
        Some(f @ (Format::Gltf | Format::Glb | Format::Ron)) => Ok(f),
        Some(Format::Urdf) => Err(SaveError::Urdf),
        _ => Err(SaveError::Unsupported(ext.into_owned())),
    }
}

/// Writes `loaded` (read from `input`, when it came from a file) to `output` in the
/// format its extension names (see the [module docs](self)); returns the warnings, one
/// line each. glTF → RON tags the scene's mesh nodes with their glTF source.
///
/// # Errors
/// [`output_format`]'s, [`SaveError::SameFile`] when `output` is `input` (nothing is
/// written then), or the writer's.
pub fn save(
    loaded: &mut Loaded,
    input: Option<&Path>,
    output: &Path,
    options: &SaveOptions,
) -> Result<Vec<String>, SaveError> {
    let format = output_format(output)?;
    if let Some(input) = input.filter(|i| same_file(i, output)) {
        return Err(SaveError::SameFile(input.to_owned()));
    }
    if format != Format::Ron {
        return Ok(crate::gltf::write::write_compressed(
            &loaded.scene,
            &loaded.animations,
            output,
            options.meshopt,
        )?);
    }
    let mut warnings = Vec::new();
    if matches!(loaded.format, Format::Gltf | Format::Glb)
        && let Some(input) = input
    {
        match relative_to(input, output) {
            Some(rel) => refer_to_gltf_meshes(loaded, &rel)?,
            None => warnings.push(format!(
                "{} is not in the folder of {} or below it: its meshes are written inline",
                input.display(),
                output.display()
            )),
        }
    }
    // Without the mesh-files readers there are no mesh files to refer to.
    #[cfg(feature = "mesh-files")]
    if !options.embed {
        crate::ron::reference_mesh_files(&mut loaded.scene, output)?;
    }
    for (i, skin) in loaded.skins.iter().enumerate() {
        warnings.push(match &skin.name {
            Some(n) => format!("skin {i} {n:?} is not written: the RON format has no skins"),
            None => format!("skin {i} is not written: the RON format has no skins"),
        });
    }
    warnings.extend(crate::ron::save_with_animations(
        &loaded.scene,
        &loaded.animations,
        output,
    )?);
    Ok(warnings)
}

/// The line `armature convert` prints on success: what was written to `output`, and its
/// node, mesh and joint counts (no joints for glTF, which cannot hold them: [`save`]'s
/// warnings say so), e.g. `wrote arm.ron (4 nodes, 1 mesh, 3 joints, 3 movable)`.
pub fn summary(output: &Path, loaded: &Loaded) -> String {
    use crate::inspect::count;
    let scene = &loaded.scene;
    // A node's stacked joints (MJCF) count, one by one.
    let joints: usize = scene
        .iter::<armature_kinematics::Joint>()
        .map(|(_, j)| j.joint_count())
        .sum();
    let movable = scene
        .iter::<armature_kinematics::Joint>()
        .filter(|(_, j)| j.kind().is_movable())
        .map(|(_, j)| j.joint_count())
        .sum::<usize>();
    let gltf = matches!(output_format(output), Ok(Format::Gltf | Format::Glb));
    let joints = match gltf {
        true => String::new(),
        false => format!(", {}, {movable} movable", count(joints, "joint", "joints")),
    };
    format!(
        "wrote {} ({}, {}{joints})",
        output.display(),
        count(scene.node_count(), "node", "nodes"),
        count(scene.assets.meshes.len(), "mesh", "meshes"),
    )
}

/// Tags every mesh node with its mesh in the glTF file `rel` (relative to the output).
fn refer_to_gltf_meshes(loaded: &mut Loaded, rel: &str) -> Result<(), SceneError> {
    let tagged: Vec<(NodeId, usize)> = loaded
        .scene
        .iter::<MeshRef>()
        .filter_map(|(id, m)| loaded.mesh_index(m.0).map(|i| (id, i)))
        .collect();
    for (id, index) in tagged {
        let mesh = GltfMesh {
            path: rel.to_owned(),
            mesh: GltfMeshKey::Index(index),
        };
        loaded.scene.insert(id, mesh)?;
    }
    Ok(())
}

/// `input` as a path relative to `output`'s folder, when it lies in that folder or below.
fn relative_to(input: &Path, output: &Path) -> Option<String> {
    let dir = std::fs::canonicalize(crate::base_folder(output)).ok()?;
    let input = std::fs::canonicalize(input).ok()?;
    let rel = input.strip_prefix(&dir).ok()?;
    if rel.components().any(|c| !matches!(c, Component::Normal(_))) {
        return None;
    }
    let parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    Some(parts.join("/"))
}
