//! `armature convert IN OUT`: converts between scene formats, chosen by the extensions.
//!
//! Reads anything the loader reads (`.gltf`, `.glb`, `.ron`, `.urdf`) and writes glTF
//! (`.gltf` with a `.bin` beside it, or `.glb`) or Armature's RON format (`.ron`).
//! Built-in shapes become real glTF meshes. glTF → RON keeps the meshes in the glTF file
//! and refers to them (`Gltf(path:, mesh:)`) when the RON file is written in the glTF
//! file's folder or above it; elsewhere they are written inline. Joint positions can be
//! set first with `--joints` (as for `inspect`). glTF output keeps the input's animations
//! (see `armature_loader::gltf::write`); RON output does not yet, and says so. Whatever is
//! not written is a `warning:` line naming it.

use std::path::{Component, Path, PathBuf};

use armature_loader::ron::{GltfMesh, GltfMeshKey};
use armature_loader::{Format, LoadOptions};
use armature_scenegraph::{MeshRef, NodeId};

use super::CliError;

/// Arguments of `armature convert`.
#[derive(clap::Args)]
pub struct Args {
    /// The input scene (.gltf, .glb, .ron, .urdf).
    pub input: PathBuf,
    /// The output file (.gltf, .glb or .ron).
    pub output: PathBuf,
    /// Joint positions to set before writing, as a JSON object of joint name → position.
    #[arg(long, value_name = "JSON")]
    pub joints: Option<String>,
    /// Let the input name files outside its own folder.
    #[arg(long)]
    pub allow_outside_root: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    let ext = args
        .output
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("");
    let out_format = match Format::from_extension(ext) {
        Some(f @ (Format::Gltf | Format::Glb | Format::Ron)) => f,
        Some(Format::Urdf) => {
            return Err("writing URDF is not supported: convert to .ron, .gltf or .glb".into());
        }
        _ => {
            return Err(format!(
                "cannot write {:?} files: the output must end in .ron, .gltf or .glb",
                ext
            )
            .into());
        }
    };
    let opts = LoadOptions {
        allow_outside_root: args.allow_outside_root,
        ..Default::default()
    };
    let mut loaded = armature_loader::load(&args.input, &opts)?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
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
                    None => eprintln!(
                        "warning: {} is not in the folder of {} or below it: its meshes are written inline",
                        args.input.display(),
                        args.output.display()
                    ),
                }
            }
            for (i, clip) in loaded.animations.iter().enumerate() {
                eprintln!(
                    "warning: animation {i} {:?} is not written: the RON format has no animations yet",
                    clip.name()
                );
            }
            for (i, skin) in loaded.skins.iter().enumerate() {
                eprintln!(
                    "warning: skin {i} {:?} is not written: the RON format has no skins",
                    skin.name.as_deref().unwrap_or("")
                );
            }
            armature_loader::ron::save(&loaded.scene, &args.output)?
        }
        _ => armature_loader::gltf::write::write_with_animations(
            &loaded.scene,
            &loaded.animations,
            &args.output,
        )?,
    };
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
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
