//! `armature inspect`: the built binary on corpus files, its `--json` output compared
//! with the reference matrices in `../shared/gltf-samples/expected/`, the readable tree,
//! and the error contract (exit code 1, one `error:` line on stderr, no backtrace).

use std::path::{Path, PathBuf};
use std::process::Output;

use armature_testdata::armature_cli;

use serde_json::Value;

fn armature(args: &[&str]) -> Output {
    armature_cli!().env("RUST_BACKTRACE", "1").run(args)
}

fn expected_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            expected_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "json") {
            out.push(p);
        }
    }
    out.sort();
}

fn close(actual: &Value, expected: &Value, what: &str) -> Result<(), String> {
    let (a, e) = (actual.as_array().unwrap(), expected.as_array().unwrap());
    if a.len() != e.len() {
        return Err(format!("{what}: {} values, expected {}", a.len(), e.len()));
    }
    let scale = e
        .iter()
        .fold(1.0f64, |m, v| m.max(v.as_f64().unwrap().abs()));
    for (i, (a, e)) in a.iter().zip(e).enumerate() {
        let (a, e) = (a.as_f64().unwrap(), e.as_f64().unwrap());
        if (a - e).abs() > 1e-5 * scale {
            return Err(format!("{what}[{i}] = {a}, expected {e}"));
        }
    }
    Ok(())
}

#[test]
fn json_output_matches_the_reference_for_every_asset() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let mut files = Vec::new();
    expected_files(&root.join("expected"), &mut files);
    assert_eq!(files.len(), 84);
    let mut failures = Vec::new();
    for exp_path in &files {
        let rel = exp_path
            .strip_prefix(root.join("expected"))
            .unwrap()
            .to_str()
            .unwrap()
            .to_owned();
        let asset = root.join(rel.trim_end_matches(".json"));
        let out = armature(&["inspect", "--json", asset.to_str().unwrap()]);
        if !out.status.success() {
            failures.push(format!(
                "{rel}: exit {:?}: {}",
                out.status.code(),
                String::from_utf8_lossy(&out.stderr)
            ));
            continue;
        }
        // Exactly one JSON value on stdout.
        let stdout = String::from_utf8(out.stdout).unwrap();
        let mut stream = serde_json::Deserializer::from_str(&stdout).into_iter::<Value>();
        let got = stream.next().unwrap().unwrap();
        assert!(
            stream.next().is_none(),
            "{rel}: more than one JSON value on stdout"
        );
        assert!(got.is_object());
        let exp: Value = serde_json::from_str(&std::fs::read_to_string(exp_path).unwrap()).unwrap();
        assert_eq!(got["file"].as_str().unwrap(), asset.to_str().unwrap());
        for key in ["scene", "node_count", "scene_count"] {
            if got[key] != exp[key] {
                failures.push(format!("{rel}: {key} {} expected {}", got[key], exp[key]));
            }
        }
        let (gn, en) = (
            got["nodes"].as_array().unwrap(),
            exp["nodes"].as_array().unwrap(),
        );
        if gn.len() != en.len() {
            failures.push(format!("{rel}: {} nodes, expected {}", gn.len(), en.len()));
            continue;
        }
        for (g, e) in gn.iter().zip(en) {
            let tag = format!("{rel} node {}", e["index"]);
            for key in ["index", "name", "parent", "depth", "mesh", "skin", "camera"] {
                if g[key] != e[key] {
                    failures.push(format!("{tag}: {key} {} expected {}", g[key], e[key]));
                }
            }
            for key in ["local", "world"] {
                if let Err(m) = close(&g[key], &e[key], &format!("{tag} {key}")) {
                    failures.push(m);
                }
            }
            match (&g["normal"], &e["normal"]) {
                (Value::Null, Value::Null) => {}
                (Value::Null, _) | (_, Value::Null) => failures.push(format!(
                    "{tag}: normal {} expected {}",
                    g["normal"], e["normal"]
                )),
                (gv, ev) => {
                    if let Err(m) = close(gv, ev, &format!("{tag} normal")) {
                        failures.push(m);
                    }
                }
            }
            let (gd, ed) = (
                g["world_det"].as_f64().unwrap(),
                e["world_det"].as_f64().unwrap(),
            );
            if (gd < 0.0) != (ed < 0.0) || (gd - ed).abs() > 1e-5 * ed.abs().max(1.0) {
                failures.push(format!("{tag}: world_det {gd} expected {ed}"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} problems:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn scene_selection_and_unreachable_nodes_in_json() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let multi = root.join("glTF-Sample-Models/MultipleScenes/glTF-Embedded/MultipleScenes.gltf");
    let out = armature(&["inspect", "--json", "--scene", "0", multi.to_str().unwrap()]);
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["scene"], 0);
    let skin = root.join("glTF-Asset-Generator/Animation_Skin/Animation_Skin_03.gltf");
    let v: Value =
        serde_json::from_slice(&armature(&["inspect", "--json", skin.to_str().unwrap()]).stdout)
            .unwrap();
    assert_eq!(v["unreachable"], serde_json::json!([1, 2]));
    assert_eq!(v["nodes"].as_array().unwrap().len(), 1);
}

#[test]
fn warnings_go_to_stderr_or_into_the_json() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let f = root.join("glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_00.gltf");
    // The tree: warnings on stderr.
    let out = armature(&["inspect", f.to_str().unwrap()]);
    assert!(out.status.success());
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.lines().all(|l| l.starts_with("warning: ")),
        "{stderr}"
    );
    assert!(stderr.contains("MetallicRoughness_Nodes.png"));
    // --json: only in the object (as render and convert --json do).
    let out = armature(&["inspect", "--json", f.to_str().unwrap()]);
    assert!(out.status.success());
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(
        v["warnings"][0]
            .as_str()
            .unwrap()
            .contains("MetallicRoughness_Nodes.png")
    );
}

#[test]
fn the_tree_shows_names_markers_and_transforms() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let f = root.join("glTF-Sample-Models/Cameras/glTF/Cameras.gltf");
    let out = armature(&["inspect", f.to_str().unwrap()]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    // The header and one line per node; then the scene's bounds and the other sections.
    let lines: Vec<&str> = text.lines().collect();
    let tree = 1 + lines[1..]
        .iter()
        .take_while(|l| l.starts_with(['├', '└', '│', ' ']))
        .count();
    assert_eq!(tree, 4, "{text}");
    assert!(lines[4].starts_with("scene bounds "), "{text}");
    assert!(
        lines[1].starts_with("├─ [0]") && lines[1].contains("mesh 0"),
        "{text}"
    );
    assert!(
        lines[2].contains("camera 0 (perspective)") && lines[2].contains("T(0.5, 0.5, 3)"),
        "{text}"
    );
    assert!(
        lines[3].starts_with("└─ [2]") && lines[3].contains("camera 1 (orthographic)"),
        "{text}"
    );
    let box_ = root.join("glTF-Sample-Models/BoxTextured/glTF/BoxTextured.gltf");
    let text = String::from_utf8(armature(&["inspect", box_.to_str().unwrap()]).stdout).unwrap();
    assert!(text.lines().nth(1).unwrap().contains("matrix ="), "{text}");
    assert!(
        text.lines().nth(2).unwrap().starts_with("   └─ [1]"),
        "{text}"
    );
    let neg = root.join("glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_01.gltf");
    let text = String::from_utf8(armature(&["inspect", neg.to_str().unwrap()]).stdout).unwrap();
    assert!(text.contains("mirrored"), "{text}");
}

fn assert_one_line_error(out: &Output, needle: &str) {
    assert!(out.stdout.is_empty(), "nothing on stdout");
    armature_testdata::sole_error_line(out, needle);
}

#[test]
fn bad_input_exits_1_with_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.gltf");
    assert_one_line_error(
        &armature(&["inspect", missing.to_str().unwrap()]),
        "missing.gltf",
    );
    let garbage = dir.path().join("garbage.glb");
    std::fs::write(&garbage, b"glTF\x02\x00\x00\x00\xff\xff\xff\xff").unwrap();
    assert_one_line_error(
        &armature(&["inspect", "--json", garbage.to_str().unwrap()]),
        ".glb",
    );
    let bad_json = dir.path().join("bad.gltf");
    std::fs::write(
        &bad_json,
        "{\"asset\": {\"version\": \"2.0\"},\n\"nodes\": [}",
    )
    .unwrap();
    assert_one_line_error(
        &armature(&["inspect", bad_json.to_str().unwrap()]),
        "line 2",
    );
    let cyc = dir.path().join("cycle.gltf");
    std::fs::write(
        &cyc,
        r#"{"asset":{"version":"2.0"},"nodes":[{"children":[1]},{"children":[0]}]}"#,
    )
    .unwrap();
    assert_one_line_error(&armature(&["inspect", cyc.to_str().unwrap()]), "cycle");
    // (.obj, .stl and .dae are mesh files Armature reads; .ply is not.)
    let other = dir.path().join("scene.ply");
    std::fs::write(&other, "ply\nformat ascii 1.0\nend_header\n").unwrap();
    assert_one_line_error(&armature(&["inspect", other.to_str().unwrap()]), "ply");
    // Usage errors from the argument parser are one line too.
    assert_one_line_error(&armature(&["render", "--size", "abc"]), "800x600");
    assert_one_line_error(
        &armature(&["inspect", "--no-such-flag", "x.gltf"]),
        "--no-such-flag",
    );
    assert_one_line_error(&armature(&["inspect"]), "FILE");
    // --scene means nothing for a RON file: refused, not ignored.
    let ron = armature_testdata::workspace_root().join("examples/scenes/robot.ron");
    assert_one_line_error(
        &armature(&["inspect", "--scene", "5", ron.to_str().unwrap()]),
        "--scene",
    );
    if let Some(root) = armature_testdata::shared_dir("gltf-samples") {
        let f = root.join("glTF-Sample-Models/Triangle/glTF-Embedded/Triangle.gltf");
        assert_one_line_error(
            &armature(&["inspect", "--scene", "5", f.to_str().unwrap()]),
            "no scene 5",
        );
    }
}

#[test]
fn trust_rules_and_allow_outside_root() {
    let dir = tempfile::tempdir().unwrap();
    let bin: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    std::fs::write(dir.path().join("tri.bin"), bin).unwrap();
    std::fs::create_dir(dir.path().join("m")).unwrap();
    let f = dir.path().join("m/model.gltf");
    std::fs::write(
        &f,
        r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
        "bufferViews":[{"buffer":0,"byteLength":36}],"buffers":[{"byteLength":36,"uri":"../tri.bin"}]}"#,
    )
    .unwrap();
    assert_one_line_error(&armature(&["inspect", f.to_str().unwrap()]), "../tri.bin");
    let out = armature(&[
        "inspect",
        "--json",
        "--allow-outside-root",
        f.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["nodes"][0]["mesh"], 0);
}
