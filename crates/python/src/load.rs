//! `armature.load(path, *, scene=None, packages=None, allow_outside_root=False,
//! xacro_args=None, quiet=False, variant=None, collada_up_axis="rviz", collision=False,
//! mjcf_groups=None)`: the CLI's loading, as one call of
//! [`armature::loader::load`] with the same [`LoadOptions`] the CLI's flags build.

use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;

use armature::loader::{self, ColladaUpAxis, Format, LoadOptions, SceneSelection};
use pyo3::prelude::*;

use crate::errors::{load_error, warn_all};
use crate::scene::{PyScene, State};

/// `scene=`: an index or a name.
#[derive(FromPyObject)]
pub enum SceneArg {
    /// A scene index.
    Index(usize),
    /// A scene name (the first scene so named).
    Name(String),
}

/// Checks `packages` as the CLI checks `--package NAME=DIR`: a name without `/`, a folder
/// that exists.
fn check_packages(packages: &HashMap<String, PathBuf>) -> PyResult<()> {
    for (name, dir) in packages {
        if name.trim().is_empty() || name.contains('/') || name == "." || name == ".." {
            return Err(load_error(format!(
                "packages: the package name {name:?} must be non-empty and without '/'"
            )));
        }
        if !dir.is_dir() {
            return Err(load_error(format!(
                "packages[{name:?}]: {} is not a folder",
                dir.display()
            )));
        }
    }
    Ok(())
}

/// Loads a scene file (glTF, GLB, RON, URDF, STL, OBJ, DAE: whatever `armature inspect`
/// reads) into an `armature.Scene`.
///
/// `scene`: which scene of a glTF file (index or name; default: the file's default
/// scene). `packages`: dict NAME -> folder for `package://NAME/...` paths (as the CLI's
/// `--package NAME=DIR`). `allow_outside_root`: let the file name files outside its own
/// folder (`--allow-outside-root`). `xacro_args`: dict of xacro arguments for `.xacro`
/// files. `quiet`: do not issue the load's warnings as `armature.LoadWarning` (they are
/// in `Scene.warnings` either way). `variant`: a glTF file's material variant
/// (`--variant`). `collada_up_axis`: `"rviz"` (default) or `"honor"`, how a URDF's
/// COLLADA meshes declaring a non-z up axis are turned (`--collada-up-axis`).
/// `collision`: a URDF's links carry their collision geometry instead of their visuals
/// (`--collision`). `mjcf_groups`: an MJCF model's geom groups to keep (`--mjcf-groups`;
/// refused for other files, as the CLI refuses it).
///
/// Raises `armature.LoadError` (a ValueError) whose `str()` is the CLI's one-line message.
/// The GIL is released while the file is read.
#[pyfunction]
#[pyo3(signature = (path, *, scene = None, packages = None, allow_outside_root = false, xacro_args = None, quiet = false, variant = None, collada_up_axis = "rviz", collision = false, mjcf_groups = None))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one per CLI flag
pub fn load(
    py: Python<'_>,
    path: PathBuf,
    scene: Option<SceneArg>,
    packages: Option<HashMap<String, PathBuf>>,
    allow_outside_root: bool,
    xacro_args: Option<BTreeMap<String, String>>,
    quiet: bool,
    variant: Option<String>,
    collada_up_axis: &str,
    collision: bool,
    mjcf_groups: Option<Vec<i32>>,
) -> PyResult<PyScene> {
    let collada_up_axis: ColladaUpAxis = collada_up_axis
        .parse()
        .map_err(|e| load_error(format!("collada_up_axis: {e}")))?;
    let packages = packages.unwrap_or_default();
    check_packages(&packages)?;
    let selection = match &scene {
        None => SceneSelection::Default,
        Some(SceneArg::Index(i)) => SceneSelection::Index(*i),
        Some(SceneArg::Name(n)) => SceneSelection::Name(n.clone()),
    };
    let mut opts = LoadOptions {
        scene: selection,
        allow_outside_root,
        variant,
        collada_up_axis,
        collision,
        ..Default::default()
    };
    let groups = mjcf_groups.is_some();
    opts.mjcf_groups = mjcf_groups;
    opts.package_paths.extend(packages);
    opts.xacro_args.extend(xacro_args.unwrap_or_default());
    let file = path.display().to_string();
    let state = py
        .detach(|| {
            let loaded = loader::load(&path, &opts).map_err(|e| e.to_string())?;
            if scene.is_some() && !matches!(loaded.format, Format::Gltf | Format::Glb) {
                return Err(format!(
                    "--scene applies to glTF files; {} is a {} file, which has no scenes",
                    path.display(),
                    loaded.format
                ));
            }
            if groups && loaded.format != Format::Mjcf {
                return Err(format!(
                    "mjcf_groups applies to MJCF models (<mujoco> files); {} is a {} file",
                    path.display(),
                    loaded.format
                ));
            }
            Ok(State::new(loaded, file))
        })
        .map_err(load_error)?;
    if !quiet {
        warn_all(py, &state.loaded.warnings)?;
    }
    Ok(PyScene::new(state))
}
