//! A mesh file opened on its own (`armature render part.dae`): one node, named after
//! the file, drawing one mesh made of the file's parts (each placed where the file puts
//! it, with its own material). COLLADA is read in [`Frame::Specification`]: y-up metres.

use std::collections::HashMap;
use std::path::Path;

use armature_scenegraph::{Mesh, MeshRef, Scene, Transform};

use super::{Frame, MeshError, MeshFormat};
use crate::loaded::Format;
use crate::trust::Session;
use crate::{LoadError, LoadOptions, Loaded, NodeSource, SourceMap};

/// Loads the mesh file `path` of `format` under `opts`' trust rules, limits and budget.
pub(crate) fn load(
    path: &Path,
    format: MeshFormat,
    opts: &LoadOptions,
) -> Result<Loaded, LoadError> {
    let session = Session::new(Some(crate::paths::base_folder(path)), opts);
    let bytes = session.read(path, &format!("{} mesh", format.name()))?;
    let mut open = |written: &str, base: &Path| -> Result<Vec<u8>, LoadError> {
        let nested = session.policy.resolve_path(written, Some(base))?;
        Ok(session.read(&nested, "material library")?)
    };
    let read = super::read(
        &bytes,
        path,
        format,
        Frame::Specification,
        &session.budget,
        session.limits.max_xml_depth,
        &mut open,
    )
    .map_err(|e| into_load_error(e, format, path))?;
    session
        .budget
        .charge_nodes(|| format!("the node of {}", path.display()), 1)?;
    let mut scene = Scene::with_capacity(1);
    let name = path
        .file_stem()
        .map_or_else(|| "mesh".to_owned(), |s| s.to_string_lossy().into_owned());
    let node = scene
        .spawn_named(name.clone(), None, Transform::IDENTITY)
        .map_err(|e| mesh_problem(format, path, e.to_string()))?;
    let mut materials = Vec::new();
    let mut shared = HashMap::new();
    let mut primitives = Vec::with_capacity(read.parts.len());
    for part in read.parts {
        let mut p = part.primitive;
        p.bake(part.placement);
        if let Some(m) = part.material {
            let key = (m.name.clone(), m.base_color.to_array().map(f32::to_bits));
            let id = *shared.entry(key).or_insert_with(|| {
                let id = scene.assets.materials.insert(m);
                materials.push(id);
                id
            });
            p.material = Some(id);
        }
        primitives.push(p);
    }
    let mut meshes = Vec::new();
    if !primitives.is_empty() {
        let id = scene.assets.meshes.insert(Mesh {
            name: Some(name),
            primitives,
            weights: Vec::new(),
        });
        scene
            .insert(node, MeshRef(id))
            .map_err(|e| mesh_problem(format, path, e.to_string()))?;
        meshes.push(id);
    }
    scene.update();
    let mut nodes = SourceMap::with_source_len(1);
    let mut source = NodeSource::new(0, None);
    source.mesh = (!meshes.is_empty()).then_some(0);
    nodes.insert(node, source);
    let format = match format {
        MeshFormat::Stl => Format::Stl,
        MeshFormat::Obj => Format::Obj,
        MeshFormat::Collada => Format::Collada,
    };
    let loaded = Loaded {
        warnings: read.warnings,
        ..Loaded::new(scene, format, nodes)
    };
    debug_assert!(loaded.meshes == meshes && loaded.materials == materials);
    Ok(loaded)
}

/// A mesh file's error as a [`LoadError`].
pub(crate) fn into_load_error(e: MeshError, format: MeshFormat, path: &Path) -> LoadError {
    match e {
        MeshError::Malformed(reason) => mesh_problem(format, path, reason),
        MeshError::Budget(b) => LoadError::Budget(b),
        // The refused file is named by the mesh file: name that one too.
        MeshError::Refused(e) => e.in_file(path),
    }
}

fn mesh_problem(format: MeshFormat, path: &Path, reason: String) -> LoadError {
    LoadError::BadPrimitive {
        primitive: format!("{} mesh {}", format.name(), path.display()),
        // The parsers quote the file, line breaks included: one line.
        reason: crate::error::one_line(&reason),
    }
}
