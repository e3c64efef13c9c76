//! The loading flags every subcommand that reads a file shares: `--package NAME=DIR`
//! (repeatable: where `package://NAME/…` mesh paths of a URDF resolve, beside
//! `ROS_PACKAGE_PATH`), `--allow-outside-root`, `--scene N|NAME` and `--quiet` (no
//! `warning:` lines).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use armature_loader::{Format, LoadOptions, Loaded, SceneSelection};

use super::CliError;

/// The loading flags, flattened into each subcommand's arguments.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct LoadArgs {
    /// The folder of ROS package NAME, for `package://NAME/…` mesh paths (repeatable;
    /// searched before ROS_PACKAGE_PATH). Files inside it are trusted like the URDF's own.
    #[arg(long = "package", value_name = "NAME=DIR", value_parser = parse_package)]
    pub packages: Vec<(String, PathBuf)>,
    /// Let the file name buffers, images and meshes outside its own folder (absolute
    /// paths, `file:` URIs, `..`). Off by default: files from others cannot read your files.
    #[arg(long)]
    pub allow_outside_root: bool,
    /// Which scene of a glTF file (index or name); default: the file's default scene.
    #[arg(long, value_name = "N|NAME")]
    pub scene: Option<String>,
    /// Print no warnings (only errors).
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

impl LoadArgs {
    /// The package folders by name (a later `--package` for the same name wins).
    pub fn package_paths(&self) -> HashMap<String, PathBuf> {
        self.packages.iter().cloned().collect()
    }

    /// The loader's options: the package folders, the trust rule, the scene (a
    /// non-negative integer is an index, anything else a name; the file's default scene
    /// without `--scene`), and whether z-up files are turned upright.
    pub fn options(&self, y_up: bool) -> LoadOptions {
        let mut opts = LoadOptions {
            scene: self
                .scene
                .as_deref()
                .map(SceneSelection::parse)
                .unwrap_or_default(),
            allow_outside_root: self.allow_outside_root,
            y_up,
            ..LoadOptions::default()
        };
        opts.package_paths.extend(self.package_paths());
        opts
    }

    /// Loads `file` with [`LoadArgs::options`], or without a file the built-in robot
    /// scene; `--scene` is refused for what has no scenes (the built-in scene, formats
    /// other than glTF).
    ///
    /// # Errors
    /// The loader's error, or the refused `--scene`, as one line.
    pub fn load(&self, file: Option<&Path>, y_up: bool) -> Result<Loaded, CliError> {
        let Some(path) = file else {
            if self.scene.is_some() {
                return Err(
                    "--scene applies to glTF files; the built-in robot scene has no scenes".into(),
                );
            }
            return armature_loader::ron::from_str(
                armature::builtin::ROBOT_RON,
                None,
                &Default::default(),
            )
            .map_err(|e| format!("the built-in robot scene: {e}").into());
        };
        let loaded = armature_loader::load(path, &self.options(y_up))?;
        self.check_scene(path, &loaded)?;
        Ok(loaded)
    }

    /// Refuses `--scene` for a file of another format than glTF.
    ///
    /// # Errors
    /// One line naming the file and its format.
    pub fn check_scene(&self, path: &Path, loaded: &Loaded) -> Result<(), CliError> {
        if self.scene.is_some() && !matches!(loaded.format, Format::Gltf | Format::Glb) {
            return Err(format!(
                "--scene applies to glTF files; {} is a {} file, which has no scenes",
                path.display(),
                loaded.format
            )
            .into());
        }
        Ok(())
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
            allow_outside_root: true,
            scene: Some("2".into()),
            quiet: false,
        };
        assert_eq!(args.package_paths()["robot"], dir.path());
        let opts = args.options(true);
        assert_eq!(opts.package_paths.len(), 1);
        assert!(opts.allow_outside_root && opts.y_up);
        assert_eq!(opts.scene, SceneSelection::Index(2));
        for bad in ["robot", "=x", "a/b=.", &format!("x={d}/missing")] {
            assert!(parse_package(bad).is_err(), "{bad}");
        }
    }
}
