//! What `render` and `convert` tell on success: their warnings and a summary of what they
//! wrote, either as text on stderr (`warning: …` lines as they arise, then one `wrote …`
//! line) or, with `--json`, as one JSON object on stdout and nothing on stderr.
//!
//! The rule, for both subcommands:
//! - without `--json`, each warning is one `warning: …` line on stderr when it arises
//!   (none with `--quiet`), and the run ends with the summary line on stderr;
//! - with `--json`, stdout holds exactly one JSON object, written when the output is
//!   complete; its `"warnings"` array holds every warning, one string each, whether or not
//!   `--quiet` is given (`--quiet` silences text, not data), and nothing is printed on
//!   stderr;
//! - on failure, with or without `--json`, stdout stays empty and stderr holds the one
//!   `error: …` line; the exit status is 1.

use std::io::Write as _;
use std::path::Path;

use armature_kinematics::Joint;
use armature_loader::{Format, Loaded};
use serde_json::{Map, Value, json};

use super::CliError;

/// Where a subcommand's warnings and summary go.
#[derive(Debug)]
pub struct Report {
    json: bool,
    quiet: bool,
    warnings: Vec<String>,
}

impl Report {
    /// A report printed as text (`json == false`, silenced by `quiet`) or collected for
    /// one JSON object (`json == true`).
    pub fn new(json: bool, quiet: bool) -> Report {
        Report {
            json,
            quiet,
            warnings: Vec::new(),
        }
    }

    /// One warning: a `warning:` line on stderr now (unless quiet), or a string of the
    /// JSON's `"warnings"`.
    pub fn warn(&mut self, warning: impl std::fmt::Display) {
        if self.json {
            self.warnings.push(warning.to_string());
        } else if !self.quiet {
            eprintln!("warning: {warning}");
        }
    }

    /// [`Report::warn`] for each of `warnings`.
    pub fn warn_all<S: std::fmt::Display>(&mut self, warnings: impl IntoIterator<Item = S>) {
        for w in warnings {
            self.warn(w);
        }
    }

    /// Ends a successful run: `line` on stderr, or `summary` with `"warnings"` added as
    /// one line of JSON on stdout.
    ///
    /// # Errors
    /// Stdout cannot be written (a closed pipe is not an error).
    pub fn finish(self, line: &str, summary: Map<String, Value>) -> Result<(), CliError> {
        if !self.json {
            eprintln!("{line}");
            return Ok(());
        }
        let mut summary = summary;
        summary.insert("warnings".into(), json!(self.warnings));
        let text = format!("{}\n", armature_loader::json::shortened(summary.into()));
        let mut out = std::io::stdout().lock();
        match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                Err(format!("cannot write to stdout: {e}").into())
            }
            _ => Ok(()),
        }
    }
}

/// The name of a scene format in JSON: `gltf`, `glb`, `ron`, `urdf`, `stl`, `obj`,
/// `collada` (the values of `inspect --json`'s `"format"`).
pub fn format_key(format: Format) -> String {
    format.to_string().to_lowercase()
}

/// The input's part of a summary: `"file"` (as given; `null` for the built-in scene),
/// `"format"`, `"scene"` (the glTF scene index used, else `null`), and the counts of what
/// the loaded scene holds: nodes, meshes, materials, joints (and movable ones), skins,
/// animations.
pub fn input_summary(file: Option<&Path>, loaded: &Loaded) -> Map<String, Value> {
    let scene = &loaded.scene;
    // A node's stacked joints (MJCF) count, one by one.
    let joints: usize = scene.iter::<Joint>().map(|(_, j)| j.joint_count()).sum();
    let movable = scene
        .iter::<Joint>()
        .filter(|(_, j)| j.kind().is_movable())
        .map(|(_, j)| j.joint_count())
        .sum::<usize>();
    let v = json!({
        "file": file.map(|f| f.display().to_string()),
        "format": format_key(loaded.format),
        "scene": loaded.scene_index,
        "node_count": scene.node_count(),
        "mesh_count": scene.assets.meshes.len(),
        "material_count": scene.assets.materials.len(),
        "joint_count": joints,
        "movable_joint_count": movable,
        "skin_count": loaded.skins.len(),
        "animation_count": loaded.animations.len(),
    });
    match v {
        Value::Object(m) => m,
        _ => Map::new(),
    }
}

/// The size in bytes of the file at `path` (0 when it cannot be read).
pub fn file_size(path: &Path) -> u64 {
    std::fs::metadata(path).map_or(0, |m| m.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_collects_warnings_and_text_does_not() {
        let mut text = Report::new(false, true);
        text.warn("a");
        assert!(text.warnings.is_empty());
        let mut json = Report::new(true, true);
        json.warn_all(["first", "second"]);
        assert_eq!(json.warnings, ["first", "second"]);
    }

    #[test]
    fn input_summary_counts_the_builtin_robot() {
        let loaded =
            armature_loader::ron::from_str(armature::builtin::ROBOT_RON, None, &Default::default())
                .unwrap();
        let s = input_summary(None, &loaded);
        assert_eq!(s["file"], Value::Null);
        assert_eq!(s["format"], "ron");
        assert_eq!(s["scene"], Value::Null);
        // examples/scenes/robot.ron by hand: 13 nodes, 7 of them with a shape, the
        // revolute joints alpha and beta, the clip "wave".
        assert_eq!(s["node_count"], 13);
        assert_eq!(s["mesh_count"], 7);
        assert_eq!(s["joint_count"], 2);
        assert_eq!(s["movable_joint_count"], 2);
        assert_eq!(s["skin_count"], 0);
        assert_eq!(s["animation_count"], 1);
    }
}
