//! The Khronos glTF validator (npm `gltf-validator`, installed by `.ci/run` into
//! `target/gltf-validator`), run through `validate.cjs` over files the writer produced.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// An installed validator and a `node` to run it.
pub(crate) struct Validator {
    node_path: PathBuf,
}

impl Validator {
    /// The installed validator (`GLTF_VALIDATOR_NODE_PATH`, then `$CARGO_TARGET_DIR` or
    /// `target/` + `gltf-validator/node_modules`), or `None` after saying why the test skips.
    pub(crate) fn find() -> Option<Self> {
        let ws = armature_testdata::workspace_root();
        let mut candidates = Vec::new();
        if let Ok(p) = std::env::var("GLTF_VALIDATOR_NODE_PATH") {
            candidates.push(PathBuf::from(p));
        }
        if let Ok(t) = std::env::var("CARGO_TARGET_DIR") {
            candidates.push(ws.join(t).join("gltf-validator/node_modules"));
        }
        candidates.push(ws.join("target/gltf-validator/node_modules"));
        let Some(node_path) = candidates
            .into_iter()
            .find(|p| p.join("gltf-validator").is_dir())
        else {
            eprintln!(
                "skipping: npm package gltf-validator not installed (npm install --prefix target/gltf-validator gltf-validator@2.0.0-dev.3.10)"
            );
            return None;
        };
        if Command::new("node").arg("--version").output().is_err() {
            eprintln!("skipping: node not found");
            return None;
        }
        Some(Self { node_path })
    }

    /// The validator's report for each of `files`, in order (`file`, `errors`,
    /// `warnings`, `messages`).
    ///
    /// # Panics
    /// If the script fails or does not report on every file.
    pub(crate) fn reports(&self, files: &[PathBuf]) -> Vec<Value> {
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/validator/validate.cjs");
        let out = Command::new("node")
            .arg(script)
            .args(files)
            .env("NODE_PATH", &self.node_path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "validator script failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let reports: Vec<Value> = String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(reports.len(), files.len(), "one report per file");
        reports
    }
}
