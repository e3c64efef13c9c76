//! `armature completions SHELL`: prints a completion script for bash, zsh, fish, elvish or
//! PowerShell on stdout (clap_complete), covering every subcommand and flag.

use std::io::Write;

use clap_complete::Shell;

use super::CliError;

/// Arguments of `armature completions`.
#[derive(clap::Args)]
pub struct Args {
    /// The shell to write the completion script for.
    #[arg(value_enum)]
    pub shell: Shell,
}

/// Writes the completion script of `command` (the whole CLI) for `args.shell` to stdout.
pub fn run(args: Args, command: &mut clap::Command) -> Result<(), CliError> {
    let mut script = Vec::new();
    clap_complete::generate(args.shell, command, "armature", &mut script);
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(&script)
        .and_then(|()| stdout.flush())
        .map_err(|e| format!("cannot write the completion script: {e}"))?;
    Ok(())
}
