//! Warnings as people read them: files that make the loader, the mesh readers and the
//! writers warn (a glTF with an unsupported extension, a URDF naming a missing mesh and
//! a textured material, a RON file including an animated glTF whose
//! animation is dropped, a glTF converted to RON that loses its textures) print one
//! `warning: …` line per warning on every subcommand, none of them with a Rust `Debug`
//! rendering (`Some(…)`, `None`, `{ … }`, `Type::Variant`, `Backends(…)`), and `--quiet`
//! silences every one of them while the run still succeeds. Errors and warnings name no
//! internals a user cannot act on either: a corrupt texture, a missing ROS package, a
//! URDF that does not parse or has a zero axis, and RON syntax errors are worded in our
//! (and the RON format's) words, errors on one line with the line and column kept.
#![cfg(feature = "cli")]

use std::path::{Path, PathBuf};
use std::process::Output;

use armature_testdata::armature_cli;

use armature_testdata::skip_without_adapter;

fn armature(args: &[&str]) -> Output {
    armature_cli!().run(args)
}

/// What a Rust `Debug` rendering leaves in text, and no sentence of ours contains.
const DEBUG_LIKE: &[&str] = &[
    "Some(",
    "None",
    "{ ",
    "::",
    "Backends(",
    "Ok(",
    "Err(",
    "\\\"",
];

/// Names a user cannot act on, which no message of ours contains: Rust API paths (the
/// CLI user has flags and environment variables instead), Rust names of the RON
/// format's serde types, and the prefixes and internals of other crates' errors.
const INTERNAL: &[&str] = &[
    "LoadOptions",
    "UrdfOptions",
    "package_paths",
    "custom: ",
    "ChunkType",
    "Format error",
    "ImageError",
    "SceneFile",
    "NodeDef",
    "MeshDef",
    "JointDef",
    "MimicDef",
    "PositionDef",
    "GltfMeshKey",
    "RawRotation",
    "AnimationDef",
    "ChannelDef",
    "NodeRefDef",
    "PropertyDef",
    "InterpolationDef",
    "EulerOrder",
    "untagged",
    "struct `",
    "[0.0,",
];

/// `line` (one line of stderr, after its `warning: ` or `error: `) reads like a sentence
/// of ours: no `Debug` rendering, no internal name.
fn assert_readable(args: &[&str], line: &str) {
    for pattern in DEBUG_LIKE.iter().chain(INTERNAL) {
        assert!(!line.contains(pattern), "{args:?}: {pattern:?} in {line}");
    }
}

/// Runs `args`, which must fail with one line, `error: …`, that reads like a sentence of
/// ours; returns it without `error: `.
fn error_of(args: &[&str]) -> String {
    let out = armature(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{args:?} succeeds: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {stderr}");
    let e = lines[0]
        .strip_prefix("error: ")
        .unwrap_or_else(|| panic!("{args:?}: not an error line: {stderr}"));
    assert_readable(args, e);
    e.to_owned()
}

/// Runs `args`, which must succeed; returns its warning lines (without `warning: `),
/// after checking that every stderr line is a warning or the `wrote …` summary and that
/// no warning reads like a `Debug` value. `None`: no adapter, skipped.
fn warnings_of(args: &[&str]) -> Option<Vec<String>> {
    let out = armature(args);
    if skip_without_adapter(&out) {
        return None;
    }
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success() || nothing_drawn(&stderr),
        "{args:?}: {stderr}"
    );
    let mut warnings = Vec::new();
    for line in stderr.lines() {
        if let Some(w) = line.strip_prefix("warning: ") {
            assert_readable(args, w);
            assert!(!w.trim().is_empty(), "{args:?}: an empty warning");
            warnings.push(w.to_owned());
        } else {
            assert!(
                line.starts_with("wrote ") || nothing_drawn(line),
                "{args:?}: stray line {line:?}"
            );
        }
    }
    Some(warnings)
}

/// A render of a scene that draws nothing fails (issue 21) after its warnings: those
/// files' warnings are still checked.
fn nothing_drawn(stderr: &str) -> bool {
    stderr
        .lines()
        .any(|l| l.starts_with("error: nothing to draw"))
}

/// `args` with `--quiet` succeeds and prints no warning (at most the `wrote …` line).
fn quiet(args: &[&str]) {
    let mut args = args.to_vec();
    args.push("--quiet");
    let out = armature(&args);
    if skip_without_adapter(&out) {
        return;
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() || nothing_drawn(&stderr),
        "{args:?}: {stderr}"
    );
    assert!(
        stderr
            .lines()
            .all(|l| l.starts_with("wrote ") || nothing_drawn(l)),
        "{args:?} prints more than the summary: {stderr}"
    );
}

/// Each needle is in some warning of `warnings`.
fn assert_mentions(what: &str, warnings: &[String], needles: &[&str]) {
    for needle in needles {
        assert!(
            warnings.iter().any(|w| w.contains(needle)),
            "{what}: no warning mentions {needle:?}: {warnings:#?}"
        );
    }
}

/// Every subcommand on `file` warns about each needle, readably, and is silent with
/// `--quiet`.
fn check_every_subcommand(file: &Path, out_dir: &Path, needles: &[&str]) {
    let f = file.to_str().unwrap();
    let png = out_dir.join("w.png");
    let glb = out_dir.join("w.glb");
    let (png, glb) = (png.to_str().unwrap(), glb.to_str().unwrap());
    let inspect = ["inspect", f];
    let render = ["render", f, "-o", png, "--size", "16x16", "--software"];
    let convert = ["convert", f, glb];
    for args in [&inspect[..], &render[..], &convert[..]] {
        let Some(w) = warnings_of(args) else { continue };
        assert_mentions(&format!("{args:?}"), &w, needles);
        quiet(args);
    }
    // inspect --json: the warnings are in the object, stderr stays empty (as for render
    // and convert --json).
    let out = armature(&["inspect", f, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let listed: Vec<String> = json["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap().to_owned())
        .collect();
    for w in &listed {
        assert_readable(&["inspect", f, "--json"], w);
    }
    assert_mentions("inspect --json", &listed, needles);
}

fn temp_dir(tag: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("armature-cli-warnings-{tag}-"))
        .tempdir()
        .unwrap()
}

/// A glTF file with one animated node and an extension Armature does not read: its
/// buffer (beside it, `anim.bin`) holds the key times 0 and 1 and two translations.
fn animated_gltf(dir: &Path) -> PathBuf {
    let mut bin = Vec::new();
    for f in [0.0f32, 1.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0] {
        bin.extend_from_slice(&f.to_le_bytes());
    }
    std::fs::write(dir.join("anim.bin"), &bin).unwrap();
    let path = dir.join("anim.gltf");
    let text = r#"{
      "asset": {"version": "2.0"},
      "extensionsUsed": ["EXT_armature_test_unknown"],
      "scene": 0,
      "scenes": [{"nodes": [0]}],
      "nodes": [{"name": "mover"}],
      "buffers": [{"uri": "anim.bin", "byteLength": 32}],
      "bufferViews": [
        {"buffer": 0, "byteOffset": 0, "byteLength": 8},
        {"buffer": 0, "byteOffset": 8, "byteLength": 24}
      ],
      "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR",
         "min": [0], "max": [1]},
        {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"}
      ],
      "animations": [{
        "name": "slide",
        "samplers": [{"input": 0, "output": 1}],
        "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]
      }]
    }"#;
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_gltf_with_an_unsupported_extension() {
    let dir = temp_dir("gltf");
    let file = animated_gltf(dir.path());
    check_every_subcommand(&file, dir.path(), &["EXT_armature_test_unknown"]);
}

#[test]
fn a_urdf_with_a_missing_mesh_and_a_texture() {
    let dir = temp_dir("urdf");
    let urdf = dir.path().join("robot.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="r">
          <link name="base">
            <visual><geometry><mesh filename="missing_part.stl"/></geometry></visual>
          </link>
          <material name="painted"><color rgba="1 0 0 1"/><texture filename="paint.png"/></material>
          <link name="arm"><visual><geometry><box size="1 1 1"/></geometry>
            <material name="painted"/></visual></link>
          <joint name="j" type="revolute">
            <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
            <limit lower="-1" upper="1" effort="1" velocity="1"/>
          </joint>
        </robot>"#,
    )
    .unwrap();
    check_every_subcommand(&urdf, dir.path(), &["missing_part.stl", "has a texture"]);
}

#[test]
fn a_ron_file_that_drops_an_included_animation() {
    let dir = temp_dir("ron");
    animated_gltf(dir.path());
    let ron = dir.path().join("scene.ron");
    std::fs::write(
        &ron,
        r#"(version: 2, nodes: [(name: "holder", include: "anim.gltf")])"#,
    )
    .unwrap();
    check_every_subcommand(
        &ron,
        dir.path(),
        &[
            "animations of included glTF files",
            "EXT_armature_test_unknown",
        ],
    );
}

#[test]
fn converting_to_ron_names_what_is_left_out() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let dir = temp_dir("to-ron");
    let file = root.join("glTF-Sample-Models/BoxTextured/glTF/BoxTextured.gltf");
    let out = dir.path().join("box.ron");
    let args = ["convert", file.to_str().unwrap(), out.to_str().unwrap()];
    let w = warnings_of(&args).unwrap();
    assert_mentions("BoxTextured to RON", &w, &["base colour texture"]);
    quiet(&args);
    // A skinned glTF's skins are not written to RON.
    let skinned = root.join("glTF-Asset-Generator/Animation_Skin/Animation_Skin_01.gltf");
    if skinned.is_file() {
        let args = ["convert", skinned.to_str().unwrap(), out.to_str().unwrap()];
        let w = warnings_of(&args).unwrap();
        assert_mentions(
            "Animation_Skin_01 to RON",
            &w,
            &["skin 0", "RON format has no skins"],
        );
        quiet(&args);
    }
}

#[test]
fn a_corrupt_texture_is_named_by_its_file_and_described_in_our_words() {
    let dir = temp_dir("corrupt-png");
    // A PNG signature, then a chunk the decoder chokes on (before any IHDR).
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend_from_slice(b"\x00\x00\x00\x04garbDATA\x00\x00\x00\x00 and garbage after it");
    std::fs::write(dir.path().join("checker.png"), &png).unwrap();
    let gltf = dir.path().join("textured.gltf");
    std::fs::write(
        &gltf,
        r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
            "nodes": [{"name": "n"}],
            "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
            "textures": [{"source": 0}], "images": [{"uri": "checker.png"}]}"#,
    )
    .unwrap();
    check_every_subcommand(
        &gltf,
        dir.path(),
        &[
            "images[0] (checker.png): cannot decode the image: the PNG data is corrupt or truncated; materials using it fall back to their factors",
        ],
    );
}

#[test]
fn a_missing_ros_package_names_the_flag_and_the_environment_variable() {
    let dir = temp_dir("nopkg");
    let urdf = dir.path().join("robot.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="r"><link name="base"><visual><geometry>
             <mesh filename="package://nopkg/meshes/base.stl"/>
           </geometry></visual></link></robot>"#,
    )
    .unwrap();
    // A ROS_PACKAGE_PATH of the machine running the tests must not find it.
    let f = urdf.to_str().unwrap();
    let out = armature_cli!()
        .env_remove("ROS_PACKAGE_PATH")
        .run(["inspect", f]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let warnings: Vec<&str> = stderr
        .lines()
        .filter_map(|l| l.strip_prefix("warning: "))
        .collect();
    assert_eq!(warnings.len(), 1, "{stderr}");
    assert_readable(&["inspect", f], warnings[0]);
    for needle in [
        "package `nopkg` not found",
        "--package nopkg=DIR",
        "ROS_PACKAGE_PATH",
    ] {
        assert!(warnings[0].contains(needle), "{needle:?}: {}", warnings[0]);
    }
}

#[test]
fn urdf_errors_have_no_serde_prefix_and_print_vectors_as_vectors() {
    let dir = temp_dir("urdf-errors");
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_owned()
    };
    let wobbly = write(
        "wobbly.urdf",
        r#"<robot name="r"><link name="a"/><link name="b"/>
           <joint name="j" type="wobbly"><parent link="a"/><child link="b"/></joint></robot>"#,
    );
    let e = error_of(&["inspect", &wobbly]);
    assert!(
        e.contains("wobbly.urdf: not a valid URDF: unknown variant `wobbly`, expected one of"),
        "{e}"
    );
    let zero = write(
        "zero_axis.urdf",
        r#"<robot name="r"><link name="a"/><link name="b"/>
           <joint name="j" type="continuous"><parent link="a"/><child link="b"/>
           <axis xyz="0 0 0"/></joint></robot>"#,
    );
    let e = error_of(&["inspect", &zero]);
    assert!(
        e.contains("joint \"j\": the axis (0, 0, 0) cannot be normalised"),
        "{e}"
    );
}

#[test]
fn ron_syntax_errors_speak_the_format_s_words_and_keep_line_and_column() {
    let dir = temp_dir("ron-errors");
    let path = dir.path().join("bad.ron");
    let f = path.to_str().unwrap();
    let error_for = |text: &str| {
        std::fs::write(&path, text).unwrap();
        error_of(&["inspect", f])
    };
    let e = error_for("(nodes: [");
    assert!(
        e.ends_with("bad.ron:1:9: expected opening `(` for a node"),
        "{e}"
    );
    let e = error_for("Scene(version: 9)");
    assert!(
        e.ends_with("bad.ron:1:1: unexpected name `Scene` before the `(` of the scene file: the format writes it without a name, as `(…)`"),
        "{e}"
    );
    let e = error_for(r#"(version: 2, nodes: [(name: "j", joint: (type: Revolute, mimic: 3))])"#);
    assert!(
        e.ends_with(":1:64: expected opening `(` for a mimic relation"),
        "{e}"
    );
    let e = error_for(r#"(version: 2, nodes: [(rotation: Quat(1, 2))])"#);
    assert!(
        e.ends_with(":1:42: expected `Quat(…)` with 4 elements but found 2 elements"),
        "{e}"
    );
    let e = error_for(r#"(version: 2, nodes: [(joint: (type: Revolute, position: "x"))])"#);
    assert!(
        e.ends_with(":1:58: a joint position is a number or a list of numbers"),
        "{e}"
    );
    // Every other message that names a serde type: no Rust name is left (error_of
    // checks), and each keeps its line and column.
    for text in [
        "(version: 2, nodes: [Node(name: \"a\")])",
        "(version: 2, nodes: [(mesh: Gltf(path: \"a.glb\", mesh: 1.5))])",
        "(version: 2, nodes: [(rotation: Euler(order: ABC, degrees: (1, 2, 3)))])",
        "(version: 2, nodes: [(mesh: Parts([5]))])",
        "(version: 2, animations: [5])",
        "(version: 2, animations: [(channels: [(node: 1.5, property: Translation, times: [0], values: [0])])])",
        "(version: 2, animations: [(channels: [(node: 0, property: Move, times: [0], values: [0])])])",
        "(version: 2, animations: [(channels: [(node: 0, property: Translation, interpolation: Cubic, times: [0], values: [0])])])",
    ] {
        let e = error_for(text);
        assert!(e.contains("bad.ron:1:"), "{text}: {e}");
    }
}
