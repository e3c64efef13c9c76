//! Flags every subcommand that reads files shares: `--package NAME=DIR` (repeatable:
//! where `package://NAME/…` mesh paths of a URDF resolve, beside `ROS_PACKAGE_PATH`) and
//! `--quiet` (no `warning:` lines); and `--scene N|NAME` ([`SceneArg`]) for those that
//! draw or write one scene of a glTF file.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use armature_loader::{Format, LoadOptions, Loaded, SceneSelection};

use super::CliError;

/// `--package NAME=DIR …` and `--quiet`, flattened into each subcommand's arguments.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct LoadArgs {
    /// The folder of ROS package NAME, for `package://NAME/…` mesh paths (repeatable;
    /// searched before ROS_PACKAGE_PATH). Files inside it are trusted like the URDF's own.
    #[arg(long = "package", value_name = "NAME=DIR", value_parser = parse_package)]
    pub packages: Vec<(String, PathBuf)>,
    /// Print no warnings (only errors).
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// An argument of a .xacro file, as `NAME:=VALUE` on ROS xacro's command line
    /// (repeatable; it wins over the file's `xacro:arg` default).
    #[arg(long = "xacro-arg", value_name = "NAME=VALUE", value_parser = parse_xacro_arg)]
    pub xacro_args: Vec<(String, String)>,
}

impl LoadArgs {
    /// The package folders by name (a later `--package` for the same name wins).
    pub fn package_paths(&self) -> HashMap<String, PathBuf> {
        self.packages.iter().cloned().collect()
    }

    /// `opts` with the package folders added.
    pub fn apply(&self, mut opts: LoadOptions) -> LoadOptions {
        opts.package_paths.extend(self.package_paths());
        opts.xacro_args.extend(self.xacro_args.iter().cloned());
        opts
    }

    /// Prints each warning as a `warning:` line on stderr, unless `--quiet`.
    pub fn warn<S: std::fmt::Display>(&self, warnings: impl IntoIterator<Item = S>) {
        if self.quiet {
            return;
        }
        for w in warnings {
            eprintln!("warning: {w}");
        }
    }
}

/// `--scene N|NAME`: which scene of a glTF file, as `inspect --scene` takes it.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct SceneArg {
    /// Which scene of a glTF file (index or name); default: the file's default scene.
    #[arg(long, value_name = "N|NAME")]
    pub scene: Option<String>,
}

impl SceneArg {
    /// The loader's selection: a non-negative integer is an index, anything else a name
    /// ([`SceneSelection::parse`]); the file's default scene without `--scene`. A missing
    /// scene is the loader's one-line error naming the scenes the file has.
    pub fn selection(&self) -> SceneSelection {
        self.scene
            .as_deref()
            .map(SceneSelection::parse)
            .unwrap_or_default()
    }

    /// `opts` selecting this scene.
    pub fn apply(&self, opts: LoadOptions) -> LoadOptions {
        opts.with_scene(self.selection())
    }

    /// Refuses `--scene` for what has no scenes: the built-in scene (`file` is `None`)
    /// and files of other formats than glTF.
    ///
    /// # Errors
    /// One line naming the file and its format.
    pub fn check(&self, file: Option<&Path>, loaded: &Loaded) -> Result<(), CliError> {
        if self.scene.is_none() {
            return Ok(());
        }
        match file {
            None => {
                Err("--scene applies to glTF files; the built-in robot scene has no scenes".into())
            }
            Some(f) if !matches!(loaded.format, Format::Gltf | Format::Glb) => Err(format!(
                "--scene applies to glTF files; {} is a {} file, which has no scenes",
                f.display(),
                loaded.format
            )
            .into()),
            Some(_) => Ok(()),
        }
    }
}

/// Parses `NAME=DIR`: a package name without `/`, and a folder that exists.
pub fn parse_package(s: &str) -> Result<(String, PathBuf), String> {
    let (name, dir) = s.split_once('=').ok_or_else(|| {
        format!("--package takes NAME=DIR (e.g. my_robot=./src/my_robot), not {s:?}")
    })?;
    let name = name.trim();
    if name.is_empty() || name.contains('/') || name == "." || name == ".." {
        return Err(format!(
            "--package {s:?}: the package name must be non-empty and without '/'"
        ));
    }
    let dir = PathBuf::from(dir);
    if !dir.is_dir() {
        return Err(format!(
            "--package {s:?}: {} is not a folder",
            dir.display()
        ));
    }
    Ok((name.to_owned(), dir))
}

/// Parses `--xacro-arg NAME=VALUE` (also `NAME:=VALUE`, as ROS xacro writes it).
pub fn parse_xacro_arg(s: &str) -> Result<(String, String), String> {
    let (name, value) = s
        .split_once(":=")
        .or_else(|| s.split_once('='))
        .ok_or_else(|| format!("--xacro-arg takes NAME=VALUE (e.g. prefix=left_), not {s:?}"))?;
    let name = name.trim();
    if name.is_empty() || name.contains(char::is_whitespace) {
        return Err(format!(
            "--xacro-arg {s:?}: the argument name must be non-empty and without spaces"
        ));
    }
    Ok((name.to_owned(), value.to_owned()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packages_parse_and_later_ones_win() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path().display().to_string();
        let a = parse_package(&format!("robot={d}")).unwrap();
        assert_eq!(a, ("robot".to_owned(), dir.path().to_owned()));
        let args = LoadArgs {
            packages: vec![
                ("robot".into(), "/first".into()),
                ("robot".into(), dir.path().to_owned()),
            ],
            quiet: false,
            xacro_args: vec![("a".into(), "1".into()), ("a".into(), "2".into())],
        };
        assert_eq!(args.package_paths()["robot"], dir.path());
        let opts = args.apply(LoadOptions::default());
        assert_eq!(opts.package_paths.len(), 1);
        assert_eq!(opts.xacro_args["a"], "2", "a later --xacro-arg wins");
        assert_eq!(
            parse_xacro_arg("x:=a=b").unwrap(),
            ("x".into(), "a=b".into())
        );
        assert_eq!(
            parse_xacro_arg("xyz=0 0 1").unwrap(),
            ("xyz".into(), "0 0 1".into())
        );
        assert!(parse_xacro_arg("novalue").is_err() && parse_xacro_arg("=1").is_err());
        for bad in ["robot", "=x", "a/b=.", &format!("x={d}/missing")] {
            assert!(parse_package(bad).is_err(), "{bad}");
        }
    }
}
