//! `armature convert IN OUT`: converts between scene formats, chosen by the extensions.
//!
//! Loads the input (as every subcommand does, [`super::load_args`]), sets `--joints`, and
//! writes it with [`armature_loader::save`] (its docs say what is kept and what is a
//! warning). On success one line on stderr says what was written
//! ([`armature_loader::save::summary`]); with `--json`, one JSON object on stdout instead
//! ([`super::report`] has the rule for warnings). URDF is z-up (ROS), glTF y-up by
//! definition: a URDF converted to glTF is loaded turned upright
//! ([`armature_loader::LoadOptions::y_up`]); `--z-up` keeps the raw frame. RON output
//! keeps URDF's frame (it is Armature's own format).

use std::path::{Path, PathBuf};

use armature_loader::{Format, SaveOptions};

use super::CliError;
use super::report::{Report, file_size, format_key, input_summary};

/// Arguments of `armature convert`.
#[derive(clap::Args)]
pub struct Args {
    /// The input scene (.gltf, .glb, .ron, .urdf, or a mesh file: .stl, .obj, .dae).
    pub input: PathBuf,
    /// The output file (.gltf, .glb or .ron; .urdf for a .xacro input: the expansion).
    pub output: PathBuf,
    /// Joint positions to set before writing, as a JSON object of joint name → position.
    #[arg(long, value_name = "JSON")]
    pub joints: Option<String>,
    /// URDF to glTF: keep URDF's z-up frame (ROS) instead of turning the robot upright
    /// (glTF is y-up by definition, so by default each root link gets `Rx(−90°)`).
    #[arg(long)]
    pub z_up: bool,
    /// RON output: write the vertices of mesh files (STL, OBJ, COLLADA) into the file
    /// instead of referring to the files (by relative path when they lie in the RON
    /// file's folder or below, else copied into a folder `<name>_meshes` beside it).
    #[arg(long)]
    pub embed: bool,
    /// glTF output: compress the geometry and animation data with
    /// EXT_meshopt_compression (meshoptimizer's codecs, lossless on Armature's floats).
    #[arg(long)]
    pub meshopt: bool,
    /// Print one JSON object on stdout that says what was written (path, format, size,
    /// counts, warnings) instead of the `wrote …` line and `warning:` lines on stderr.
    #[arg(long)]
    pub json: bool,
    /// `--package NAME=DIR`, `--allow-outside-root`, `--scene N|NAME`, `--quiet`.
    #[command(flatten)]
    pub load: super::load_args::LoadArgs,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    if is_xacro(&args.input)
        && args
            .output
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
    {
        return write_xacro_expansion(&args);
    }
    let out_format = armature_loader::save::output_format(&args.output)?;
    let mut report = Report::new(args.json, args.load.quiet);
    let upright = !args.z_up && matches!(out_format, Format::Gltf | Format::Glb);
    let mut loaded = args.load.load(Some(&args.input), upright)?;
    report.warn_all(&loaded.warnings);
    args.load.mjcf.pose(Some(&args.input), &mut loaded)?;
    if let Some(j) = &args.joints {
        super::joints::apply_json(&mut loaded.scene, j)?;
    }
    let options = SaveOptions {
        embed: args.embed,
        meshopt: args.meshopt,
    };
    let warnings = armature_loader::save(&mut loaded, Some(&args.input), &args.output, &options)?;
    report.warn_all(&warnings);
    let mut fields = input_summary(Some(&args.input), &loaded);
    fields.insert("output".into(), args.output.display().to_string().into());
    fields.insert("output_format".into(), format_key(out_format).into());
    fields.insert("bytes".into(), file_size(&args.output).into());
    report.finish(
        &armature_loader::save::summary(&args.output, &loaded),
        fields,
    )
}

fn is_xacro(input: &Path) -> bool {
    input
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("xacro"))
}

/// `convert robot.urdf.xacro robot.urdf`: writes the expansion, what ROS's `xacro`
/// prints. The counts come from importing it (without meshes); an expansion that is
/// not a URDF robot (xacro also writes other XML) is still written, with a warning.
fn write_xacro_expansion(args: &Args) -> Result<(), CliError> {
    let mut report = Report::new(args.json, args.load.quiet);
    let opts = args.load.options(false);
    let expansion = armature_loader::xacro::expand(&args.input, &opts)?;
    report.warn_all(&expansion.warnings);
    let check = armature_loader::urdf::UrdfOptions {
        load_meshes: false,
        ..armature_loader::urdf::UrdfOptions::for_load(&opts)
    };
    let imported = armature_loader::urdf::from_str(
        &expansion.urdf,
        Some(armature_loader::base_folder(&args.input)),
        &check,
    );
    if armature_loader::save::same_file(&args.input, &args.output) {
        return Err(armature_loader::SaveError::SameFile(args.input.clone()).into());
    }
    std::fs::write(&args.output, &expansion.urdf)
        .map_err(|e| format!("cannot write {}: {e}", args.output.display()))?;
    let mut fields = serde_json::Map::new();
    let line = match imported {
        Ok(imported) => {
            let loaded = imported.into_loaded();
            fields = input_summary(Some(&args.input), &loaded);
            armature_loader::save::summary(&args.output, &loaded)
        }
        Err(e) => {
            report.warn(format!("the expansion is not a URDF robot: {e}"));
            fields.insert("file".into(), args.input.display().to_string().into());
            format!("wrote {} (the xacro expansion)", args.output.display())
        }
    };
    fields.insert("output".into(), args.output.display().to_string().into());
    fields.insert("output_format".into(), "urdf".into());
    fields.insert("bytes".into(), file_size(&args.output).into());
    fields.insert("files_read".into(), expansion.files.len().into());
    report.finish(&line, fields)
}
