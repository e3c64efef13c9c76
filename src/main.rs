//! The `armature` command-line tool.
//!
//! Every failure prints one line (`error: …`) on stderr and exits with status 1.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// Armature: inspect, convert and render scene graphs (glTF 2.0, RON, URDF).
#[derive(Parser)]
#[command(name = "armature", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print a scene's hierarchy with transforms (or JSON with --json).
    Inspect(cli::inspect::Args),
    /// Convert a scene between formats, chosen by the extensions (.gltf/.glb/.ron in,
    /// also .urdf; .gltf/.glb/.ron out).
    Convert(cli::convert::Args),
    /// Render a scene (or the built-in robot) to a PNG image.
    Render(cli::render::Args),
    /// Open a scene in a window: drag to orbit, right-drag or shift-drag to pan, wheel to zoom.
    #[cfg(feature = "viewer")]
    View(cli::view::Args),
}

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
