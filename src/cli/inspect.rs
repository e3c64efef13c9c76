//! `armature inspect FILE [--scene N] [--json]`.

use std::path::PathBuf;

use super::CliError;

/// Arguments of `armature inspect`.
#[derive(clap::Args)]
pub struct Args {
    /// The scene file (.gltf, .glb, .ron, .urdf).
    pub file: PathBuf,
    /// Which scene of a glTF file (index or name); default: the file's default scene.
    #[arg(long)]
    pub scene: Option<String>,
    /// Print one JSON object instead of a tree.
    #[arg(long)]
    pub json: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    Err(format!(
        "cannot inspect {}: file loading is not implemented yet",
        args.file.display()
    )
    .into())
}
