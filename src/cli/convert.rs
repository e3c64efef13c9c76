//! `armature convert IN OUT`: converts between scene formats, chosen by the extensions.
//!
//! Reads anything the loader reads (`.gltf`, `.glb`, `.ron`, `.urdf`) and writes glTF
//! (`.gltf` with a `.bin` beside it, or `.glb`) or Armature's RON format (`.ron`).
//! Built-in shapes become real glTF meshes. glTF → RON keeps the meshes in the glTF file
//! and refers to them (`Gltf(path:, mesh:)`) when the RON file is written in the glTF
//! file's folder or above it; elsewhere they are written inline. Joint positions can be
//! set first with `--joints` (as for `inspect`). Animations are kept both ways: glTF
//! output writes the input's clips (see `armature_loader::gltf::write`; joint-position
//! channels, which glTF cannot hold, are warnings naming them), RON output writes them in
//! its `animations` section (format version 2). Whatever is not written is a `warning:`
//! line naming it. On success one line on stderr (like `render`'s) says what was
//! written: `wrote OUT (N nodes, M meshes, J joints, K movable)`; with `--json`, one JSON
//! object on stdout instead ([`super::report`] has the rule for warnings). `--scene`
//! picks which scene of a glTF input is converted.
//!
//! URDF is z-up (ROS), glTF y-up by definition: a URDF converted to glTF is turned
//! upright (each root link gets `Rx(−90°)`, as `render` does); `--z-up` keeps the raw
//! frame. RON output keeps URDF's frame (it is Armature's own format), and a URDF link's
//! visuals as `Parts`: boxes, spheres and cylinders as RON shapes, mesh files by
//! reference (relative when they lie in the RON file's folder or below, else copied into
//! `<name>_meshes/` beside it, so the file loads under the trust policy wherever it is);
//! `--embed` writes the mesh files' vertices instead.

use std::path::{Component, Path, PathBuf};

use armature_kinematics::Joint;
use armature_loader::ron::{GltfMesh, GltfMeshKey};
use armature_loader::{Format, LoadOptions, Loaded};
use armature_scenegraph::{MeshRef, NodeId};

use super::CliError;
use super::load_args::SceneArg;
use super::report::{Report, file_size, format_key, input_summary};

/// Arguments of `armature convert`.
#[derive(clap::Args)]
pub struct Args {
    /// The input scene (.gltf, .glb, .ron, .urdf, or a mesh file: .stl, .obj, .dae).
    pub input: PathBuf,
    /// The output file (.gltf, .glb or .ron).
    pub output: PathBuf,
    /// Joint positions to set before writing, as a JSON object of joint name → position.
    #[arg(long, value_name = "JSON")]
    pub joints: Option<String>,
    /// Let the input name files outside its own folder.
    #[arg(long)]
    pub allow_outside_root: bool,
    /// URDF to glTF: keep URDF's z-up frame (ROS) instead of turning the robot upright
    /// (glTF is y-up by definition, so by default each root link gets `Rx(−90°)`).
    #[arg(long)]
    pub z_up: bool,
    /// RON output: write the vertices of mesh files (STL, OBJ, COLLADA) into the file
    /// instead of referring to the files (by relative path when they lie in the RON
    /// file's folder or below, else copied into a folder `<name>_meshes` beside it).
    #[arg(long)]
    pub embed: bool,
    /// Print one JSON object on stdout that says what was written (path, format, size,
    /// counts, warnings) instead of the `wrote …` line and `warning:` lines on stderr.
    #[arg(long)]
    pub json: bool,
    /// `--scene N|NAME`.
    #[command(flatten)]
    pub scene: SceneArg,
    /// `--package NAME=DIR`, `--quiet`.
    #[command(flatten)]
    pub load: super::load_args::LoadArgs,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    // `o` and `o.` name no format.
    let Some(ext) = args.output.extension().filter(|e| !e.is_empty()) else {
        return Err(format!(
            "cannot tell the output format of {:?}: give it an extension (.gltf, .glb or .ron)",
            args.output.display().to_string()
        )
        .into());
    };
    let ext = ext.to_string_lossy();
    let out_format = match Format::from_extension(&ext) {
        Some(f @ (Format::Gltf | Format::Glb | Format::Ron)) => f,
        Some(Format::Urdf) => {
            return Err("writing URDF is not supported: convert to .ron, .gltf or .glb".into());
        }
        _ => {
            return Err(format!(
                "cannot write {ext:?} files: the output must end in .ron, .gltf or .glb"
            )
            .into());
        }
    };
    let mut report = Report::new(args.json, args.load.quiet);
    let opts = args.scene.apply(args.load.apply(LoadOptions {
        allow_outside_root: args.allow_outside_root,
        ..Default::default()
    }));
    let upright = !args.z_up && matches!(out_format, Format::Gltf | Format::Glb);
    let mut loaded = load(&args.input, &opts, upright)?;
    args.scene.check(Some(&args.input), &loaded)?;
    report.warn_all(&loaded.warnings);
    args.load.mjcf.pose(Some(&args.input), &mut loaded)?;
    if upright {
        super::load_args::upright_mjcf(&mut loaded);
    }
    if let Some(j) = &args.joints {
        super::joints::apply_json(&mut loaded.scene, j)?;
    }
    let warnings = match out_format {
        Format::Ron => {
            if matches!(loaded.format, Format::Gltf | Format::Glb) {
                match relative_to(&args.input, &args.output) {
                    Some(rel) => {
                        let tagged: Vec<(NodeId, usize)> = loaded
                            .scene
                            .iter::<MeshRef>()
                            .filter_map(|(id, m)| loaded.mesh_index(m.0).map(|i| (id, i)))
                            .collect();
                        for (id, index) in tagged {
                            loaded.scene.insert(
                                id,
                                GltfMesh {
                                    path: rel.clone(),
                                    mesh: GltfMeshKey::Index(index),
                                },
                            )?;
                        }
                    }
                    None => report.warn(format!(
                        "{} is not in the folder of {} or below it: its meshes are written inline",
                        args.input.display(),
                        args.output.display()
                    )),
                }
            }
            if !args.embed {
                armature_loader::ron::reference_mesh_files(&mut loaded.scene, &args.output)?;
            }
            for (i, skin) in loaded.skins.iter().enumerate() {
                report.warn(match &skin.name {
                    Some(n) => {
                        format!("skin {i} {n:?} is not written: the RON format has no skins")
                    }
                    None => format!("skin {i} is not written: the RON format has no skins"),
                });
            }
            armature_loader::ron::save_with_animations(
                &loaded.scene,
                &loaded.animations,
                &args.output,
            )?
        }
        _ => armature_loader::gltf::write::write_with_animations(
            &loaded.scene,
            &loaded.animations,
            &args.output,
        )?,
    };
    report.warn_all(&warnings);
    let mut fields = input_summary(Some(&args.input), &loaded);
    fields.insert("output".into(), args.output.display().to_string().into());
    fields.insert("output_format".into(), format_key(out_format).into());
    fields.insert("bytes".into(), file_size(&args.output).into());
    report.finish(&summary(&args.output, &loaded), fields)
}

/// Loads the input; a URDF turned upright (y-up) when `upright`.
fn load(input: &Path, opts: &LoadOptions, upright: bool) -> Result<Loaded, CliError> {
    let is_urdf = input
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"));
    if is_urdf && upright {
        let options = armature_loader::urdf::UrdfOptions {
            y_up: true,
            ..armature_loader::urdf::UrdfOptions::for_load(opts)
        };
        return Ok(armature_loader::urdf::load(input, &options)?.into_loaded());
    }
    Ok(armature_loader::load(input, opts)?)
}

/// The line printed on success: what was written, and its node, mesh and joint counts.
pub fn summary(output: &Path, loaded: &Loaded) -> String {
    let scene = &loaded.scene;
    let joints = scene.iter::<Joint>().count();
    let movable = scene
        .iter::<Joint>()
        .filter(|(_, j)| j.kind().is_movable())
        .count();
    format!(
        "wrote {} ({} nodes, {} meshes, {} joints, {} movable)",
        output.display(),
        scene.node_count(),
        scene.assets.meshes.len(),
        joints,
        movable
    )
}

/// `input` as a path relative to `output`'s folder, when it lies in that folder or below.
fn relative_to(input: &Path, output: &Path) -> Option<String> {
    let dir = std::fs::canonicalize(armature_loader::base_folder(output)).ok()?;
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
