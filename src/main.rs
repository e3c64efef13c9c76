//! The `armature` command-line tool.
//!
//! Every failure prints one line (`error: …`) on stderr and exits with status 1.

// The binary has no public API: its modules' `pub` is visibility between the CLI's own
// modules (`src/cli/*`), so `unreachable_pub` (on for every package, for the libraries'
// sake) says nothing here. The facade's library (`src/lib.rs`) keeps the lint.
#![allow(unreachable_pub)]

use std::process::ExitCode;

use clap::error::ErrorKind;
use clap::{CommandFactory, Parser, Subcommand};

mod cli;

/// Armature: inspect, convert and render scene graphs (glTF 2.0, RON, URDF).
#[derive(Parser)]
#[command(name = "armature", version, about, arg_required_else_help = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print a scene's hierarchy with transforms (or JSON with --json).
    #[command(after_help = INSPECT_EXAMPLES)]
    Inspect(cli::inspect::Args),
    /// Convert a scene between formats, chosen by the extensions (.gltf/.glb/.ron in,
    /// also .urdf; .gltf/.glb/.ron out).
    #[command(after_help = CONVERT_EXAMPLES)]
    Convert(cli::convert::Args),
    /// Render a scene (or the built-in robot) to an image (.png, .jpg, .gif), or its
    /// animation or a robot trajectory to an animated GIF or APNG.
    #[command(after_help = RENDER_EXAMPLES)]
    Render(cli::render::Args),
    /// Open a scene in a window and play its animations: drag to orbit, right-drag or
    /// shift-drag to pan, wheel to zoom, space to pause (every key: --help).
    #[cfg(feature = "viewer")]
    #[command(after_help = cli::view::AFTER_HELP)]
    View(cli::view::Args),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell) on stdout.
    #[command(after_help = COMPLETIONS_EXAMPLES)]
    Completions(cli::completions::Args),
}

/// `armature inspect --help`: examples.
const INSPECT_EXAMPLES: &str = "\
Examples:
  armature inspect model.glb                   the tree: names, meshes, cameras, local TRS
  armature inspect model.gltf --json > m.json  one JSON object (fields: see the README)
  armature inspect scenes.gltf --scene 1       another scene of the file (index or name)
  armature inspect robot.urdf --joints '{\"shoulder_pan_joint\": 0.5}'
  armature inspect Fox.glb --animation Walk --time 0.5";

/// `armature convert --help`: examples.
const CONVERT_EXAMPLES: &str = "\
Examples:
  armature convert model.gltf model.glb        glTF with side files -> one binary .glb
  armature convert scene.ron scene.glb         RON -> glTF (shapes become meshes)
  armature convert model.glb model.ron         glTF -> RON (meshes stay in the .glb)
  armature convert robot.urdf robot.glb --joints '{\"elbow\": 1.2}'
  armature convert scenes.gltf second.glb --scene 1 --json   what was written, as JSON";

/// `armature render --help`: examples.
const RENDER_EXAMPLES: &str = "\
Examples:
  armature render -o robot.png                 the built-in robot scene
  armature render model.glb -o model.png --size 1920x1080 --orbit 35,25
  armature render model.glb --camera 0 -o camera.png   through the file's first camera
  armature render model.glb --background '#202020' --normals -o normals.png
  armature render robot.urdf --software -o robot.png   on Mesa's software driver
  armature render Fox.glb --animation Walk --time 0.5 -o pose.png
  armature render Fox.glb --animation 0 --fps 24 --loop -o walk.gif   (.png: APNG)
  armature render robot.urdf --trajectory run.csv -o run.gif
  armature render robot.urdf --view front --ortho --axes --grid -o front.png
  armature render model.glb --turntable 6 -o spin.gif   one orbit, looping (.png: APNG)
  armature render scenes.gltf --scene Lobby -o lobby.png --json   a JSON summary on stdout";

/// `armature completions --help`: examples.
const COMPLETIONS_EXAMPLES: &str = "\
Examples:
  armature completions bash > ~/.local/share/bash-completion/completions/armature
  armature completions zsh > ~/.zfunc/_armature    (with fpath+=~/.zfunc in ~/.zshrc)
  armature completions fish > ~/.config/fish/completions/armature.fish";

/// Mesa's drivers print `error: XDG_RUNTIME_DIR is invalid or not set in the environment.`
/// on stderr when that variable is unset (headless machines, containers, CI), although
/// rendering works; that would break the CLI's rule of one clear line on failure and none
/// on success. Point it at the temporary folder when it is unset.
fn quiet_mesa() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // SAFETY: called first thing in `main`, before any other thread exists, so nothing
        // can read the environment concurrently.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir()) };
    }
}

fn main() -> ExitCode {
    quiet_mesa();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            // Bare `armature` (or a subcommand group without its subcommand): the usage,
            // on stdout, as --help would print it.
            let _ = Cli::command().print_help();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // --help and --version are not errors: print them whole.
            if !e.use_stderr() {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // A usage error: one line, like every other failure. clap's message spreads
            // over several lines (the missing arguments, a tip, the usage); keep the
            // message and its details, drop the tip and the usage.
            let rendered = e.to_string();
            let message: Vec<&str> = rendered
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
                .filter(|l| !l.is_empty() && !l.starts_with("tip:"))
                .collect();
            let message = message.join(" ");
            let message = message.strip_prefix("error: ").unwrap_or(&message);
            eprintln!("error: {message} (see --help)");
            return ExitCode::from(1);
        }
    };
    let result = match cli.command {
        Command::Inspect(args) => cli::inspect::run(args),
        Command::Convert(args) => cli::convert::run(args),
        Command::Render(args) => cli::render::run(args),
        Command::Completions(args) => cli::completions::run(args, &mut Cli::command()),
        #[cfg(feature = "viewer")]
        Command::View(args) => cli::view::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}
