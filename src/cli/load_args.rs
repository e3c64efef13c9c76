//! The loading flags every subcommand that reads a file shares: `--package NAME=DIR`
//! (repeatable: where `package://NAME/…` mesh paths of a URDF resolve, beside
//! `ROS_PACKAGE_PATH`), `--allow-outside-root`, `--scene N|NAME`, `--quiet` (no
//! `warning:` lines), and for URDF `--collada-up-axis` and `--collision`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use armature_loader::{ColladaUpAxis, Format, LoadOptions, Loaded, SceneSelection};
use clap::builder::{PossibleValuesParser, TypedValueParser as _};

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
    /// A glTF file's material variant (KHR_materials_variants) to draw or write, by name.
    #[arg(long, value_name = "NAME")]
    pub variant: Option<String>,
    /// Print no warnings (only errors).
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// An argument of a .xacro file, as `NAME:=VALUE` on ROS xacro's command line
    /// (repeatable; it wins over the file's `xacro:arg` default).
    #[arg(long = "xacro-arg", value_name = "NAME=VALUE", value_parser = parse_xacro_arg)]
    pub xacro_args: Vec<(String, String)>,
    /// URDF: COLLADA meshes declaring a non-z up axis are drawn raw as in RViz (`rviz`) or
    /// turned z-up as the COLLADA specification says (`honor`); both keep their unit.
    #[arg(long, value_name = "rviz|honor", default_value = "rviz", value_parser = PossibleValuesParser::new(["rviz", "honor"]).map(|s| if s == "honor" { ColladaUpAxis::Honor } else { ColladaUpAxis::Rviz }))]
    pub collada_up_axis: ColladaUpAxis,
    /// URDF: draw each link's collision geometry instead of its visual geometry.
    #[arg(long)]
    pub collision: bool,
    /// `--qpos`, `--keyframe`, `--mjcf-groups` (MJCF models).
    #[command(flatten)]
    pub mjcf: MjcfArgs,
}

/// The MJCF flags: `--qpos '[…]'`, `--keyframe NAME|INDEX` and `--mjcf-groups 0,1,2`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct MjcfArgs {
    /// MJCF: pose the model at MuJoCo's qpos, a JSON array of nq numbers in qpos order
    /// (hinge radians, slide metres, ball [w,x,y,z], free [x,y,z,w,x,y,z]), whatever
    /// <compiler angle> says. Default: qpos0 (every body at its XML pose).
    #[arg(long, value_name = "JSON", allow_hyphen_values = true)]
    pub qpos: Option<String>,
    /// MJCF: pose the model at a <keyframe> key, by name, else by index.
    #[arg(long, value_name = "NAME|INDEX", conflicts_with = "qpos")]
    pub keyframe: Option<String>,
    /// MJCF: draw only the geoms of these groups (e.g. 0,1,2); default: every group.
    #[arg(long = "mjcf-groups", value_name = "G,G,...", value_parser = parse_groups)]
    pub mjcf_groups: Option<MjcfGroups>,
}

/// The geom groups of `--mjcf-groups`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MjcfGroups(pub Vec<i32>);

/// Parses `0,1,2` (integers separated by commas).
pub fn parse_groups(s: &str) -> Result<MjcfGroups, String> {
    s.split(',')
        .map(|g| {
            g.trim().parse::<i32>().map_err(|_| {
                format!(
                    "--mjcf-groups takes geom groups separated by commas (e.g. 0,1,2), not {s:?}"
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()
        .map(MjcfGroups)
}

impl MjcfArgs {
    /// Poses an MJCF model at `--qpos` or `--keyframe` (and updates its world
    /// matrices); nothing without them.
    ///
    /// # Errors
    /// One line: a flag given for a file that is not MJCF, a qpos that is not a JSON
    /// array of nq numbers, an unknown keyframe (the message names those there are).
    pub fn pose(&self, file: Option<&Path>, loaded: &mut Loaded) -> Result<(), CliError> {
        let flag = match (&self.qpos, &self.keyframe, &self.mjcf_groups) {
            (Some(_), _, _) => "--qpos",
            (None, Some(_), _) => "--keyframe",
            (None, None, Some(_)) => "--mjcf-groups",
            (None, None, None) => return Ok(()),
        };
        if loaded.format != Format::Mjcf {
            let what = match file {
                Some(f) => format!("{} is a {} file", f.display(), loaded.format),
                None => "the built-in robot scene is not one".to_owned(),
            };
            return Err(format!("{flag} applies to MJCF models (<mujoco> files); {what}").into());
        }
        if let Some(q) = &self.qpos {
            let qpos: Vec<f64> = serde_json::from_str(q).map_err(|_| {
                format!("--qpos takes a JSON array of numbers (MuJoCo's qpos), not {q:?}")
            })?;
            armature_loader::mjcf::set_qpos(&mut loaded.scene, &qpos)
                .map_err(|e| format!("--qpos: {e}"))?;
        } else if let Some(k) = &self.keyframe {
            armature_loader::mjcf::set_keyframe(&mut loaded.scene, k)
                .map_err(|e| format!("--keyframe: {e}"))?;
        }
        loaded.scene.update();
        Ok(())
    }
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
            collada_up_axis: self.collada_up_axis,
            collision: self.collision,
            variant: self.variant.clone(),
            ..LoadOptions::default()
        };
        opts.package_paths.extend(self.package_paths());
        opts.xacro_args.extend(self.xacro_args.iter().cloned());
        opts.mjcf_groups = self.mjcf.mjcf_groups.clone().map(|g| g.0);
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
            allow_outside_root: true,
            scene: Some("2".into()),
            quiet: false,
            xacro_args: vec![("a".into(), "1".into()), ("a".into(), "2".into())],
            ..Default::default()
        };
        assert_eq!(args.package_paths()["robot"], dir.path());
        let opts = args.options(true);
        assert_eq!(opts.package_paths.len(), 1);
        assert!(opts.allow_outside_root && opts.y_up);
        assert_eq!(opts.scene, SceneSelection::Index(2));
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

    #[test]
    fn mjcf_groups_parse() {
        assert_eq!(parse_groups("0,1, 2").unwrap(), MjcfGroups(vec![0, 1, 2]));
        assert_eq!(parse_groups("3").unwrap(), MjcfGroups(vec![3]));
        for bad in ["", "0,,1", "a", "1.5"] {
            assert!(parse_groups(bad).is_err(), "{bad}");
        }
    }
}
