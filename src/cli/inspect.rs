//! `armature inspect FILE [--scene N] [--json] [--allow-outside-root] [--joints JSON]
//! [--animation A [--time T]]`.
//!
//! Loads a scene file and prints what [`armature::inspect`] describes: a readable tree,
//! or with `--json` one JSON object on stdout (the machine interface documented in
//! README.md, section "armature inspect --json"). Warnings go to stderr as `warning: …`
//! lines and into the JSON's `warnings` array. With `--animation`, the pose is that of
//! the animation at `--time` ([`armature_loader::Loaded::pose`]).

use std::path::PathBuf;

use armature_loader::{Loaded, PoseError, PoseInfo};

use super::CliError;

/// Arguments of `armature inspect`.
#[derive(clap::Args)]
pub struct Args {
    /// The scene file (.gltf, .glb, .ron, .urdf, or a mesh file: .stl, .obj, .dae).
    pub file: PathBuf,
    /// Print one JSON object instead of a tree.
    #[arg(long)]
    pub json: bool,
    /// Joint positions to set before printing, as a JSON object of joint name →
    /// position: a number (radians or metres), `[x, y, z, qx, qy, qz, qw]` for a
    /// floating joint, `[x, y, θ]` for a planar one. Mimic joints follow their leaders.
    #[arg(long, value_name = "JSON")]
    pub joints: Option<String>,
    /// Show the pose of this animation: a non-negative integer is an animation index,
    /// anything else the name of the first animation so named.
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub animation: Option<String>,
    /// Seconds into the animation given by --animation (default 0; may be negative, which
    /// holds the first keys; past the end holds the last).
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub time: Option<String>,
    /// `--package NAME=DIR`, `--allow-outside-root`, `--scene N|NAME`, `--quiet`.
    #[command(flatten)]
    pub load: super::load_args::LoadArgs,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    let mut loaded = args.load.load(Some(&args.file), false)?;
    // As for render and convert: with --json the warnings are the object's `warnings`
    // list and nothing goes to stderr.
    if !args.json {
        args.load.warn(&loaded.warnings);
    }
    if let Some(joints) = &args.joints {
        super::joints::apply_json(&mut loaded.scene, joints)?;
    }
    let posed = match (&args.animation, &args.time) {
        (Some(a), t) => Some(apply(&mut loaded, a, t.as_deref())?),
        (None, Some(_)) => return Err("--time needs --animation (which animation to pose)".into()),
        (None, None) => None,
    };
    let inspection =
        armature::inspect::inspection(args.file.display().to_string(), &loaded).posed(posed);
    use std::io::Write;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let written = if args.json {
        inspection.write_json(&mut out)
    } else {
        out.write_all(inspection.to_tree().as_bytes())
    };
    // A closed pipe (`armature inspect … | head`) is not an error.
    match written.and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(format!("cannot write to stdout: {e}").into())
        }
        _ => Ok(()),
    }
}

/// A [`PoseError`] as the CLI's one line about `--animation` or `--time`.
pub fn flag_error(e: PoseError) -> CliError {
    match e {
        PoseError::NoAnimations => "--animation: the file has no animations".into(),
        PoseError::NonFiniteTime(_) => format!("--time: {e}").into(),
        PoseError::NoSuchIndex { .. } | PoseError::NoSuchName { .. } => format!("--{e}").into(),
        e => e.to_string().into(),
    }
}

/// Finds the clip `selector` names (an index, else the first clip of that name).
pub fn choose(loaded: &Loaded, selector: &str) -> Result<usize, CliError> {
    loaded.find_animation(selector).map_err(flag_error)
}

/// Parses `--time` (default 0): a finite number of seconds (finite as an `f32` too).
pub fn parse_time(time: Option<&str>) -> Result<f64, CliError> {
    let Some(text) = time else { return Ok(0.0) };
    match text.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && (t as f32).is_finite() => Ok(t),
        _ => Err(format!("--time {text:?}: expected a finite number of seconds").into()),
    }
}

/// Poses `loaded` with the clip `selector` names at `time` ([`Loaded::pose`]).
///
/// # Errors
/// No animations, an unknown or out-of-range selector, a time that is not a finite
/// number, or a clip the player refuses; the message is one line.
pub fn apply(
    loaded: &mut Loaded,
    selector: &str,
    time: Option<&str>,
) -> Result<PoseInfo, CliError> {
    let index = choose(loaded, selector)?;
    let t = parse_time(time)?;
    loaded.pose(index, t).map_err(flag_error)
}
