//! Running a built binary (the `armature` CLI) from a test, with the environment the test
//! needs spelled out: [`Cli`] is a small builder over [`Command`], and [`armature_cli!`]
//! makes one for the facade's `armature` binary (`CARGO_BIN_EXE_armature` is known only
//! inside the facade's integration tests, so the macro expands there; this example is
//! not compiled here for that reason, the facade's `tests/cli_*.rs` are its users).
//!
//! ```ignore
//! use armature_testdata::armature_cli;
//!
//! // A plain run, and one that keeps the machine's ROS packages out of it.
//! let help = armature_cli!().succeed(["--help"]);
//! let out = armature_cli!()
//!     .env_remove("ROS_PACKAGE_PATH")
//!     .run(["inspect", "robot.urdf"]);
//! # let _ = (help, out);
//! ```

use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A binary to run, with its working folder and environment changes (see the
/// [module docs](self)). Cloning it is cheap; every run starts a fresh process.
#[derive(Clone, Debug)]
pub struct Cli {
    program: PathBuf,
    dir: Option<PathBuf>,
    /// In order: `(key, Some(value))` sets, `(key, None)` removes.
    env: Vec<(OsString, Option<OsString>)>,
}

/// A [`Cli`] for the facade's `armature` binary: `Cli::new(env!("CARGO_BIN_EXE_armature"))`,
/// expanded in the calling test (only the facade's integration tests know that path).
#[macro_export]
macro_rules! armature_cli {
    () => {
        $crate::cli::Cli::new(env!("CARGO_BIN_EXE_armature"))
    };
}

impl Cli {
    /// Runs `program` in the test's own folder and environment.
    pub fn new(program: impl Into<PathBuf>) -> Cli {
        Cli {
            program: program.into(),
            dir: None,
            env: Vec::new(),
        }
    }

    /// Runs it in `dir`.
    pub fn current_dir(mut self, dir: impl AsRef<Path>) -> Cli {
        self.dir = Some(dir.as_ref().to_owned());
        self
    }

    /// Sets the environment variable `key` to `value` for the run.
    pub fn env(mut self, key: impl AsRef<OsStr>, value: impl AsRef<OsStr>) -> Cli {
        self.env
            .push((key.as_ref().to_owned(), Some(value.as_ref().to_owned())));
        self
    }

    /// Removes the environment variable `key` for the run.
    pub fn env_remove(mut self, key: impl AsRef<OsStr>) -> Cli {
        self.env.push((key.as_ref().to_owned(), None));
        self
    }

    /// The [`Command`] of a run with `args` (to add what the builder does not cover).
    pub fn command<I, S>(&self, args: I) -> Command
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        let mut c = Command::new(&self.program);
        c.args(args);
        if let Some(dir) = &self.dir {
            c.current_dir(dir);
        }
        for (key, value) in &self.env {
            match value {
                Some(v) => c.env(key, v),
                None => c.env_remove(key),
            };
        }
        c
    }

    /// Runs it with `args` and returns what it printed and how it exited.
    ///
    /// # Panics
    /// When the binary cannot be started.
    pub fn run<I, S>(&self, args: I) -> Output
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        self.command(args)
            .output()
            .unwrap_or_else(|e| panic!("the binary {} runs: {e}", self.program.display()))
    }

    /// Runs it with `args`, which must succeed.
    ///
    /// # Panics
    /// When the run fails (the message holds the arguments and stderr).
    pub fn succeed<I, S>(&self, args: I) -> Output
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        let args: Vec<OsString> = args.into_iter().map(|a| a.as_ref().to_owned()).collect();
        let out = self.run(&args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        out
    }

    /// Runs it with `args`, which must succeed, and reads its stdout as one JSON value.
    ///
    /// # Panics
    /// When the run fails or stdout is not JSON.
    pub fn json<I, S>(&self, args: I) -> serde_json::Value
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        let out = self.succeed(args);
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
            panic!(
                "stdout is not JSON ({e}): {}",
                String::from_utf8_lossy(&out.stdout)
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The builder's environment and folder reach the process, in order (a later
    /// removal undoes an earlier set).
    #[test]
    fn environment_and_folder_reach_the_process() {
        let dir = std::env::temp_dir().canonicalize().unwrap();
        let sh = Cli::new("sh")
            .current_dir(&dir)
            .env("ARMATURE_TESTDATA_A", "one")
            .env("ARMATURE_TESTDATA_B", "two")
            .env_remove("ARMATURE_TESTDATA_B");
        let out = sh.succeed([
            "-c",
            "printf '%s|%s|%s' \"$ARMATURE_TESTDATA_A\" \"${ARMATURE_TESTDATA_B-unset}\" \"$(pwd -P)\"",
        ]);
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            format!("one|unset|{}", dir.display())
        );
        let v = Cli::new("sh").json(["-c", "echo '{\"a\": [1, 2]}'"]);
        assert_eq!(v["a"][1], 2);
        let failed = Cli::new("sh").run(["-c", "exit 3"]);
        assert_eq!(failed.status.code(), Some(3));
    }

    #[test]
    #[should_panic(expected = "exit 3")]
    fn succeed_names_the_arguments_of_a_failed_run() {
        Cli::new("sh").succeed(["-c", "exit 3"]);
    }
}
