//! `armature render --json` and `armature convert --json`: on success stdout is exactly
//! one JSON object saying what was written (checked against the file on disk, the
//! input's own JSON and hand counts of the built-in robot), stderr is empty, and warnings
//! are in the object; on failure stdout is empty and stderr holds one `error:` line.
//! `render --scene` and `convert --scene` select a glTF file's scene like `inspect
//! --scene`.
#![cfg(feature = "cli")]

use std::path::{Path, PathBuf};
use std::process::Output;

use armature_testdata::armature_cli;

use serde_json::Value;

use armature_testdata::skip_without_adapter;

fn armature(args: &[&str]) -> Output {
    armature_cli!().run(args)
}

/// The one JSON object of a successful `--json` run (stdout is that object and a newline;
/// stderr is empty). `None`: no adapter, skipped.
fn json_of(out: &Output) -> Option<Value> {
    if skip_without_adapter(out) {
        return None;
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.is_empty(),
        "--json prints nothing on stderr: {stderr}"
    );
    let stdout = String::from_utf8(out.stdout.clone()).unwrap();
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    Some(serde_json::from_str(&stdout).unwrap())
}

/// The CLI's one-line error ([`armature_testdata::one_line_error`]), and no JSON on
/// stdout.
fn one_line_error(out: &Output) -> String {
    assert!(out.stdout.is_empty(), "no JSON on failure: {out:?}");
    armature_testdata::one_line_error(out)
}

fn temp_dir(tag: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("armature-cli-json-{tag}-"))
        .tempdir()
        .unwrap()
}

fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn size_of(p: &Path) -> u64 {
    std::fs::metadata(p).unwrap().len()
}

/// A glTF file with two named scenes and two named cameras: scene "first" holds the
/// node `a`; scene "second" holds `b` with the children `c` (camera "near") and `d`
/// (camera "far"); `a` and `b` draw one triangle (a render with nothing to draw is an
/// error).
fn two_scene_gltf(dir: &Path) -> PathBuf {
    let path = dir.join("two_scenes.gltf");
    let text = r#"{
      "asset": {"version": "2.0"},
      "scene": 0,
      "scenes": [{"name": "first", "nodes": [0]}, {"name": "second", "nodes": [1]}],
      "nodes": [
        {"name": "a", "mesh": 0},
        {"name": "b", "mesh": 0, "children": [2, 3]},
        {"name": "c", "camera": 0, "translation": [0, 0, 5]},
        {"name": "d", "camera": 1, "translation": [0, 0, 9]}
      ],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                     "min": [0, 0, 0], "max": [1, 1, 0]}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "buffers": [{"byteLength": 36,
                   "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
      "cameras": [
        {"name": "near", "type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}},
        {"name": "far", "type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}}
      ]
    }"#;
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn render_json_describes_the_builtin_robot_image() {
    let dir = temp_dir("robot");
    let png = dir.path().join("robot.png");
    let out = armature(&[
        "render",
        "-o",
        path_str(&png),
        "--size",
        "64x48",
        "--software",
        "--camera",
        "0",
        "--json",
    ]);
    let Some(v) = json_of(&out) else { return };
    assert_eq!(v["file"], Value::Null);
    assert_eq!(v["format"], "ron");
    assert_eq!(v["scene"], Value::Null);
    assert_eq!(v["output"], path_str(&png));
    assert_eq!(v["output_format"], "png");
    assert_eq!(v["bytes"], size_of(&png));
    let img = armature::render::image::open(&png).unwrap();
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64()),
        (Some(64), Some(48))
    );
    assert_eq!((img.width(), img.height()), (64, 48));
    assert_eq!(v["frames"], 1);
    assert_eq!(v["fps"], Value::Null);
    assert_eq!(v["time"], Value::Null);
    assert_eq!(v["animation"], Value::Null);
    // examples/scenes/robot.ron by hand: robot, base, base_geometry, upper_arm,
    // upper_arm_geometry, shoulder, lower_arm, lower_arm_geometry, elbow, hand, floor,
    // sun, camera; seven of them draw a shape; joints alpha and beta; one clip, "wave".
    assert_eq!(v["node_count"], 13);
    assert_eq!(v["mesh_count"], 7);
    assert_eq!(v["joint_count"], 2);
    assert_eq!(v["movable_joint_count"], 2);
    assert_eq!(v["animation_count"], 1);
    assert_eq!(v["skin_count"], 0);
    assert!(v["material_count"].as_u64().unwrap() >= 5, "{v}");
    // The scene's only camera, a camera node named "camera".
    assert_eq!(v["camera"]["source"], "file");
    assert_eq!(v["camera"]["index"], 0);
    assert_eq!(v["camera"]["name"], "camera");
    // Seven shapes: at least seven draw calls, and triangles of boxes (12 each) at least.
    assert!(v["draw_calls"].as_u64().unwrap() >= 7, "{v}");
    assert!(v["triangles"].as_u64().unwrap() >= 2 * 12, "{v}");
    assert!(v["adapter"].as_str().is_some_and(|a| !a.is_empty()), "{v}");
    assert_eq!(v["warnings"], serde_json::json!([]));

    // --orbit frames the scene instead of using its camera.
    let out = armature(&[
        "render",
        "-o",
        path_str(&png),
        "--size",
        "32x32",
        "--software",
        "--orbit",
        "20,10",
        "--json",
    ]);
    let v = json_of(&out).unwrap();
    assert_eq!(v["camera"]["source"], "framed");
    assert_eq!(v["camera"]["index"], Value::Null);
}

#[test]
fn render_json_describes_an_animation() {
    let dir = temp_dir("anim");
    let gif = dir.path().join("wave.gif");
    // 1 s at 4 fps, played once: frames at 0, 0.25, 0.5, 0.75 and 1 s.
    let out = armature(&[
        "render",
        "-o",
        path_str(&gif),
        "--size",
        "32x24",
        "--software",
        "--animation",
        "wave",
        "--fps",
        "4",
        "--duration",
        "1",
        "--json",
    ]);
    let Some(v) = json_of(&out) else { return };
    assert_eq!(v["output_format"], "gif");
    assert_eq!(v["frames"], 5);
    assert_eq!(v["fps"], 4.0);
    assert_eq!(v["duration"], 1.0);
    assert_eq!(v["looping"], false);
    assert_eq!(v["animation"], 0);
    assert_eq!(v["bytes"], size_of(&gif));
    // Looping, as APNG: the last frame would repeat the first, so there are four.
    let apng = dir.path().join("wave.png");
    let out = armature(&[
        "render",
        "-o",
        path_str(&apng),
        "--size",
        "32x24",
        "--software",
        "--animation",
        "0",
        "--fps",
        "4",
        "--duration",
        "1",
        "--loop",
        "--json",
    ]);
    let v = json_of(&out).unwrap();
    assert_eq!(v["output_format"], "apng");
    assert_eq!(v["frames"], 4);
    assert_eq!(v["looping"], true);
    // A still of the clip says when.
    let out = armature(&[
        "render",
        "-o",
        path_str(&apng),
        "--size",
        "32x24",
        "--software",
        "--animation",
        "wave",
        "--time",
        "0.5",
        "--json",
    ]);
    let v = json_of(&out).unwrap();
    assert_eq!(v["output_format"], "png");
    assert_eq!(v["frames"], 1);
    assert_eq!(v["time"], 0.5);
}

#[test]
fn render_scene_selects_by_index_and_name_and_refuses_a_missing_one() {
    let dir = temp_dir("scene");
    let file = two_scene_gltf(dir.path());
    let png = dir.path().join("s.png");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "render",
            path_str(&file),
            "-o",
            path_str(&png),
            "--size",
            "16x16",
            "--software",
            "--json",
        ];
        args.extend_from_slice(extra);
        armature(&args)
    };
    let Some(v) = json_of(&run(&[])) else { return };
    assert_eq!(
        (v["scene"].as_u64(), v["node_count"].as_u64()),
        (Some(0), Some(1))
    );
    // Scene "first" has no camera: the view frames it.
    assert_eq!(v["camera"]["source"], "framed");
    for which in ["1", "second"] {
        let v = json_of(&run(&["--scene", which, "--camera", "0"])).unwrap();
        assert_eq!(v["scene"], 1, "{which}");
        assert_eq!(v["node_count"], 3, "{which}");
        // The scene's first camera in hierarchy order ...
        assert_eq!(v["camera"]["source"], "file");
        assert_eq!(v["camera"]["index"], 0);
        assert_eq!(v["camera"]["name"], "near");
    }
    // ... and its second, by index or by name.
    for which in ["1", "far"] {
        let v = json_of(&run(&["--scene", "second", "--camera", which])).unwrap();
        assert_eq!(v["camera"]["index"], 1, "{which}");
        assert_eq!(v["camera"]["name"], "far", "{which}");
    }
    for missing in ["2", "third"] {
        let e = one_line_error(&run(&["--scene", missing]));
        assert!(
            e.contains(missing) && e.contains("\"first\"") && e.contains("\"second\""),
            "{e}"
        );
    }
    // The built-in scene and RON files have no scenes.
    let e = one_line_error(&armature(&["render", "-o", path_str(&png), "--scene", "1"]));
    assert!(e.contains("--scene applies to glTF files"), "{e}");
    let ron = armature_testdata::workspace_root().join("examples/scenes/robot.ron");
    let e = one_line_error(&armature(&[
        "render",
        path_str(&ron),
        "-o",
        path_str(&png),
        "--software",
        "--scene",
        "0",
    ]));
    assert!(e.contains("RON file, which has no scenes"), "{e}");
}

#[test]
fn render_scene_of_the_multiple_scenes_sample_draws_that_scene() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let file = root.join("glTF-Sample-Models/MultipleScenes/glTF-Embedded/MultipleScenes.gltf");
    let gltf: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    // Each scene holds one node with one indexed triangle list: its index count / 3.
    let triangles = |scene: usize| {
        let node = gltf["scenes"][scene]["nodes"][0].as_u64().unwrap() as usize;
        let mesh = gltf["nodes"][node]["mesh"].as_u64().unwrap() as usize;
        let indices = gltf["meshes"][mesh]["primitives"][0]["indices"]
            .as_u64()
            .unwrap() as usize;
        gltf["accessors"][indices]["count"].as_u64().unwrap() / 3
    };
    assert_ne!(triangles(0), triangles(1));
    let dir = temp_dir("multiple");
    let png = dir.path().join("m.png");
    for scene in [0, 1] {
        let s = scene.to_string();
        let out = armature(&[
            "render",
            path_str(&file),
            "-o",
            path_str(&png),
            "--size",
            "16x16",
            "--software",
            "--scene",
            &s,
            "--json",
        ]);
        let Some(v) = json_of(&out) else { return };
        assert_eq!(v["scene"], scene);
        assert_eq!(v["triangles"], triangles(scene), "scene {scene}");
    }
}

#[test]
fn render_json_failure_is_one_line_and_no_json() {
    let dir = temp_dir("fail");
    let png = dir.path().join("x.png");
    let e = one_line_error(&armature(&[
        "render",
        "/nonexistent/scene.gltf",
        "-o",
        path_str(&png),
        "--json",
    ]));
    assert!(e.contains("/nonexistent/scene.gltf"), "{e}");
    let e = one_line_error(&armature(&[
        "render",
        "-o",
        path_str(&dir.path().join("x.bmp")),
        "--json",
    ]));
    assert!(e.contains(".bmp"), "{e}");
    let e = one_line_error(&armature(&[
        "convert",
        "/nonexistent/scene.gltf",
        path_str(&dir.path().join("x.glb")),
        "--json",
    ]));
    assert!(e.contains("/nonexistent/scene.gltf"), "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn convert_json_describes_what_was_written_and_scene_selects() {
    let dir = temp_dir("convert");
    let file = two_scene_gltf(dir.path());
    let out_path = dir.path().join("second.gltf");
    let out = armature(&[
        "convert",
        path_str(&file),
        path_str(&out_path),
        "--scene",
        "second",
        "--json",
    ]);
    let v = json_of(&out).unwrap();
    assert_eq!(v["file"], path_str(&file));
    assert_eq!(v["format"], "gltf");
    assert_eq!(v["scene"], 1);
    assert_eq!(v["output"], path_str(&out_path));
    assert_eq!(v["output_format"], "gltf");
    assert_eq!(v["bytes"], size_of(&out_path));
    assert_eq!(v["node_count"], 3);
    assert_eq!(v["mesh_count"], 1);
    assert_eq!(v["warnings"], serde_json::json!([]));
    // The file written holds scene "second": three nodes, two cameras.
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(&out_path).unwrap()).unwrap();
    assert_eq!(written["nodes"].as_array().unwrap().len(), 3);
    assert_eq!(written["cameras"].as_array().unwrap().len(), 2);
    let e = one_line_error(&armature(&[
        "convert",
        path_str(&file),
        path_str(&out_path),
        "--scene",
        "7",
        "--json",
    ]));
    assert!(e.contains("\"first\"") && e.contains("\"second\""), "{e}");

    // The built-in robot's file to GLB: the counts of the hand count above.
    let ron = armature_testdata::workspace_root().join("examples/scenes/robot.ron");
    let glb = dir.path().join("robot.glb");
    let out = armature(&["convert", path_str(&ron), path_str(&glb), "--json"]);
    let v = json_of(&out).unwrap();
    assert_eq!(v["format"], "ron");
    assert_eq!(v["scene"], Value::Null);
    assert_eq!(v["output_format"], "glb");
    assert_eq!(v["bytes"], size_of(&glb));
    assert_eq!(v["node_count"], 13);
    assert_eq!(v["mesh_count"], 7);
    assert_eq!(v["joint_count"], 2);
    assert_eq!(v["animation_count"], 1);
    // glTF cannot hold the clip's joint channels: the warnings say so, in the JSON only.
    let warnings = v["warnings"].as_array().unwrap();
    assert!(!warnings.is_empty(), "{v}");
    assert!(
        warnings.iter().all(|w| w
            .as_str()
            .is_some_and(|w| !w.contains('\n') && !w.is_empty())),
        "{v}"
    );
    // --quiet silences text, not data: the JSON still lists them.
    let out = armature(&[
        "convert",
        path_str(&ron),
        path_str(&glb),
        "--json",
        "--quiet",
    ]);
    let q = json_of(&out).unwrap();
    assert_eq!(q["warnings"], v["warnings"]);
}
