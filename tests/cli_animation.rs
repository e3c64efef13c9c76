//! `armature inspect --animation A --time T` and `convert` with animations, on the
//! built binary: the pose, the `animation`, per-node `weights` and `skins` JSON fields
//! against values worked out by hand from the samples' keyframes (listed beside each
//! check), negative times, the error contract (exit 1, one line on stderr), the readable
//! tree's clip and skin lists, and a glTF → glTF round trip that keeps the output.

use std::path::PathBuf;
use std::process::Output;

use armature_testdata::armature_cli;

use glam::{Mat4, Quat, Vec3};
use serde_json::Value;

fn armature(args: &[&str]) -> Output {
    armature_cli!().run(args)
}

fn sample(rel: &str) -> Option<PathBuf> {
    Some(armature_testdata::shared_dir("gltf-samples")?.join(rel))
}

fn json(args: &[&str]) -> Value {
    armature_cli!().json(args)
}

fn mat(v: &Value) -> Mat4 {
    let a: Vec<f32> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect();
    Mat4::from_cols_slice(&a)
}

fn floats(v: &Value) -> Vec<f32> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect()
}

/// Animation_Node_01: one LINEAR rotation channel on node 0, keys at t = 0..4:
/// +90° about y, identity, −90° about y, identity, +90° about y.
#[test]
fn rotation_pose_at_keys_between_keys_and_outside() {
    let Some(f) = sample("glTF-Asset-Generator/Animation_Node/Animation_Node_01.gltf") else {
        return;
    };
    let f = f.to_str().unwrap();
    let deg = |d: f32| d.to_radians();
    for (time, angle) in [
        ("-0.45", 90.0), // before the first key: the first value
        ("0", 90.0),     // at a key
        ("0.5", 45.0),   // slerp half-way from 90° to 0°
        ("2.25", -67.5), // a quarter of the way from −90° to 0°
        ("3", 0.0),      // at a key
        ("9", 90.0),     // after the last key: the last value
    ] {
        let v = json(&["inspect", f, "--json", "--animation", "0", "--time", time]);
        let want = Mat4::from_quat(Quat::from_rotation_y(deg(angle)));
        let local = mat(&v["nodes"][0]["local"]);
        let world = mat(&v["nodes"][0]["world"]);
        assert!(local.abs_diff_eq(want, 1e-6), "t = {time}: {local:?}");
        assert!(world.abs_diff_eq(want, 1e-6), "t = {time}: {world:?}");
        // A rotation: the normal matrix is the rotation itself, det 1.
        let normal = floats(&v["nodes"][0]["normal"]);
        assert!(
            glam::Mat3::from_cols_slice(&normal).abs_diff_eq(glam::Mat3::from_mat4(want), 1e-6),
            "t = {time}: normal {normal:?}"
        );
        assert!((v["nodes"][0]["world_det"].as_f64().unwrap() - 1.0).abs() < 1e-6);
        let a = &v["animation"];
        assert_eq!(a["index"], 0);
        assert_eq!(a["name"], Value::Null);
        assert_eq!(a["time"].as_f64().unwrap(), time.parse::<f64>().unwrap());
        assert_eq!(a["duration"], 4.0);
        // No morph targets, no skins.
        assert_eq!(v["nodes"][0]["weights"], Value::Null);
        assert_eq!(v["skins"], serde_json::json!([]));
    }
    // `--time=-0.45` works as well as `--time -0.45`.
    let a = json(&["inspect", f, "--json", "--animation", "0", "--time=-0.45"]);
    let b = json(&[
        "inspect",
        f,
        "--json",
        "--animation",
        "0",
        "--time",
        "-0.45",
    ]);
    assert_eq!(a["nodes"], b["nodes"]);
}

/// Animation_NodeMisc_07: two animations; the second (index 1) translates node 0.
/// Choosing by index works; the unnamed clips cannot be chosen by name.
#[test]
fn animations_are_chosen_by_index() {
    let Some(f) = sample("glTF-Asset-Generator/Animation_NodeMisc/Animation_NodeMisc_07.gltf")
    else {
        return;
    };
    let f = f.to_str().unwrap();
    let rest = json(&["inspect", f, "--json"]);
    assert_eq!(rest.get("animation"), None);
    let v1 = json(&["inspect", f, "--json", "--animation", "1", "--time", "0.5"]);
    assert_eq!(v1["animation"]["index"], 1);
    // Translation moves, the rotation stays the rest one (the node's own).
    let (l0, l1) = (
        mat(&rest["nodes"][0]["local"]),
        mat(&v1["nodes"][0]["local"]),
    );
    assert!(l0.x_axis.abs_diff_eq(l1.x_axis, 1e-6));
    assert!(!l0.w_axis.abs_diff_eq(l1.w_axis, 1e-3));
}

/// SimpleMorph: mesh weights [0.5, 0.5], node without weights; the animation's keys at
/// t = 0..4 are (0, 0), (0, 1), (1, 1), (1, 0), (0, 0), LINEAR.
#[test]
fn morph_weights_at_rest_and_animated() {
    let Some(f) = sample("glTF-Sample-Models/SimpleMorph/glTF/SimpleMorph.gltf") else {
        return;
    };
    let f = f.to_str().unwrap();
    let rest = json(&["inspect", f, "--json"]);
    assert_eq!(floats(&rest["nodes"][0]["weights"]), [0.5, 0.5]);
    for (time, want) in [
        ("-0.45", [0.0, 0.0]),
        ("1.5", [0.5, 1.0]),
        ("2.75", [1.0, 0.25]),
        ("4", [0.0, 0.0]),
    ] {
        let v = json(&["inspect", f, "--json", "--animation", "0", "--time", time]);
        let got = floats(&v["nodes"][0]["weights"]);
        assert!(
            got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-6),
            "t = {time}: {got:?}"
        );
    }
}

/// Animation_Skin_01: joint0 (node 1, root) T(0, −0.5, 0) R(q0); joint1 (node 2) its child
/// T(0, 0, 0.5), animated: rotation keys at 0, 1, 2 s: identity, −45° about x, identity.
/// Inverse bind matrices: translate(0, 0, 0.5) and identity.
#[test]
#[allow(clippy::excessive_precision)] // the file's own literals
fn skins_list_joint_matrices_of_the_pose() {
    let Some(f) = sample("glTF-Asset-Generator/Animation_Skin/Animation_Skin_01.gltf") else {
        return;
    };
    let f = f.to_str().unwrap();
    let q0 = Quat::from_xyzw(-0.612372339, 0.353553355, 0.353553355, 0.612372458);
    let joint0 = Mat4::from_rotation_translation(q0, Vec3::new(0.0, -0.5, 0.0));
    let ibm0 = Mat4::from_translation(Vec3::new(0.0, 0.0, 0.5));
    for (time, angle) in [
        (None, None),
        (Some("1"), Some(-45.0f32)),
        (Some("0.5"), Some(-22.5)),
    ] {
        let mut args = vec!["inspect", f, "--json"];
        if let Some(t) = time {
            args.extend(["--animation", "0", "--time", t]);
        }
        let v = json(&args);
        let skins = v["skins"].as_array().unwrap();
        assert_eq!(skins.len(), 1);
        let s = &skins[0];
        assert_eq!(s["index"], 0);
        assert_eq!(s["name"], "skinA");
        assert_eq!(s["joints"], serde_json::json!([1, 2]));
        // The file's rest rotation of joint1 is −30° about x.
        let r1 = match angle {
            Some(a) => Quat::from_rotation_x(a.to_radians()),
            None => Quat::from_xyzw(-0.258819044, 0.0, 0.0, 0.9659258),
        };
        let joint1 = joint0 * Mat4::from_rotation_translation(r1, Vec3::new(0.0, 0.0, 0.5));
        let m = s["joint_matrices"].as_array().unwrap();
        assert!(
            mat(&m[0]).abs_diff_eq(joint0 * ibm0, 1e-6),
            "{time:?}: {:?}",
            m[0]
        );
        assert!(mat(&m[1]).abs_diff_eq(joint1, 1e-6), "{time:?}: {:?}", m[1]);
    }
}

/// Animation_Skin_03 has the same joints as Skin_01, but in no scene (only the mesh node
/// is): their joint matrices still come from their own parent chain.
#[test]
fn joints_outside_the_scene_use_their_own_chain() {
    let (Some(inside), Some(outside)) = (
        sample("glTF-Asset-Generator/Animation_Skin/Animation_Skin_01.gltf"),
        sample("glTF-Asset-Generator/Animation_Skin/Animation_Skin_03.gltf"),
    ) else {
        return;
    };
    let a = json(&["inspect", inside.to_str().unwrap(), "--json"]);
    let b = json(&["inspect", outside.to_str().unwrap(), "--json"]);
    assert_eq!(b["unreachable"], serde_json::json!([1, 2]));
    let (ma, mb) = (
        &a["skins"][0]["joint_matrices"],
        &b["skins"][0]["joint_matrices"],
    );
    for j in 0..2 {
        assert!(mat(&ma[j]).abs_diff_eq(mat(&mb[j]), 1e-7), "joint {j}");
    }
    assert!(!mat(&mb[1]).abs_diff_eq(Mat4::IDENTITY, 1e-3));
}

#[test]
fn the_tree_lists_clips_and_skins() {
    let Some(f) = sample("glTF-Asset-Generator/Animation_Skin/Animation_Skin_01.gltf") else {
        return;
    };
    let out = armature(&["inspect", f.to_str().unwrap()]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("animations:\n  [0] (unnamed)  2 s, 1 channel\n"),
        "{text}"
    );
    assert!(
        text.contains("skins:\n  [0] \"skinA\"  joints [1, 2]\n"),
        "{text}"
    );
    let out = armature(&[
        "inspect",
        f.to_str().unwrap(),
        "--animation",
        "0",
        "--time",
        "1",
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    // joint1 at t = 1: −45° about x.
    assert!(
        text.contains("[2] joint1  T(0, 0, 0.5) R(-0.38268, 0, 0, 0.92388)"),
        "{text}"
    );
    assert!(
        text.contains("posed by animation 0 (unnamed) at t = 1 s (of 2 s)"),
        "{text}"
    );
}

fn fails_with_one_line(args: &[&str], needle: &str) {
    let out = armature(args);
    assert!(out.stdout.is_empty(), "{args:?}");
    armature_testdata::sole_error_line(&out, needle);
}

#[test]
fn bad_animation_or_time_is_one_line_and_exit_1() {
    let (Some(node), Some(cameras)) = (
        sample("glTF-Asset-Generator/Animation_Node/Animation_Node_01.gltf"),
        sample("glTF-Sample-Models/Cameras/glTF/Cameras.gltf"),
    ) else {
        return;
    };
    let f = node.to_str().unwrap();
    let c = cameras.to_str().unwrap();
    fails_with_one_line(
        &["inspect", f, "--json", "--animation", "1"],
        "--animation 1",
    );
    fails_with_one_line(&["inspect", f, "--json", "--animation", "walk"], "\"walk\"");
    fails_with_one_line(&["inspect", f, "--json", "--animation", "-1"], "\"-1\"");
    for t in ["nan", "inf", "-inf", "abc", "1e39"] {
        fails_with_one_line(
            &["inspect", f, "--json", "--animation", "0", "--time", t],
            "--time",
        );
    }
    fails_with_one_line(
        &["inspect", f, "--json", "--time", "1"],
        "--time needs --animation",
    );
    fails_with_one_line(
        &["inspect", c, "--json", "--animation", "0"],
        "no animations",
    );
}

/// Every number of two JSON values within `tol` (relative to max(1, |x|)), the rest equal.
fn same_json(a: &Value, b: &Value, tol: f64, at: &str) -> Result<(), String> {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if (x - y).abs() <= tol * x.abs().max(1.0) {
                Ok(())
            } else {
                Err(format!("{at}: {x} vs {y}"))
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .try_for_each(|(i, (x, y))| same_json(x, y, tol, &format!("{at}[{i}]"))),
        (Value::Object(x), Value::Object(y)) if x.len() == y.len() => {
            x.iter().try_for_each(|(k, v)| {
                same_json(
                    v,
                    y.get(k).ok_or(format!("{at}.{k} missing"))?,
                    tol,
                    &format!("{at}.{k}"),
                )
            })
        }
        _ if a == b => Ok(()),
        _ => Err(format!("{at}: {a} vs {b}")),
    }
}

/// glTF → glTF keeps `inspect --json --animation A --time T` within 1e-6 (all but the
/// file name and the warnings), skins and their joint matrices included; the writer has
/// nothing to warn about on these samples.
#[test]
fn convert_round_trip_keeps_the_animated_output() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "glTF-Asset-Generator/Animation_Node/Animation_Node_04.gltf",
            0,
        ),
        (
            "glTF-Asset-Generator/Animation_Node/Animation_Node_05.gltf",
            0,
        ),
        (
            "glTF-Asset-Generator/Animation_NodeMisc/Animation_NodeMisc_02.gltf",
            0,
        ),
        (
            "glTF-Asset-Generator/Animation_NodeMisc/Animation_NodeMisc_07.gltf",
            1,
        ),
        (
            "glTF-Asset-Generator/Animation_Skin/Animation_Skin_01.gltf",
            0,
        ),
        (
            "glTF-Asset-Generator/Animation_Skin/Animation_Skin_05.gltf",
            0,
        ),
        (
            "glTF-Asset-Generator/Animation_Skin/Animation_Skin_08.gltf",
            0,
        ),
        (
            "glTF-Asset-Generator/Animation_Skin/Animation_Skin_06.gltf",
            0,
        ),
        (
            "glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf",
            0,
        ),
        ("glTF-Sample-Models/SimpleMorph/glTF/SimpleMorph.gltf", 0),
    ];
    for (i, (rel, anim)) in cases.iter().enumerate() {
        let input = root.join(rel);
        let output = dir.path().join(format!("{i}.gltf"));
        let conv = armature(&["convert", input.to_str().unwrap(), output.to_str().unwrap()]);
        assert!(
            conv.status.success(),
            "{rel}: {}",
            String::from_utf8_lossy(&conv.stderr)
        );
        let warned = String::from_utf8(conv.stderr).unwrap();
        assert!(!warned.contains("skin"), "{rel}: {warned}");
        for t in ["-0.45", "0.3", "1.25", "2.5", "100"] {
            let anim = anim.to_string();
            let args = |f: &PathBuf| {
                json(&[
                    "inspect",
                    f.to_str().unwrap(),
                    "--json",
                    "--animation",
                    &anim,
                    "--time",
                    t,
                ])
            };
            let (mut a, mut b) = (args(&input), args(&output));
            for v in [&mut a, &mut b] {
                let o = v.as_object_mut().unwrap();
                o.remove("file");
                o.remove("warnings");
                // How images are stored changes (convert writes them into the buffer), and
                // so do the file's attribute names, counts and accessor sizes (convert
                // writes the meshes as drawn: with the flat normals made, unwelded). The
                // drawn counts and GPU sizes must still agree.
                o.remove("textures");
                // The writer and the file's gltf-transform counts (of the unwelded meshes,
                // of the animations' accessors as written) are the output's own.
                for key in [
                    "generator",
                    "copyright",
                    "render_vertex_count",
                    "upload_vertex_count",
                    "upload_naive_vertex_count",
                ] {
                    o.remove(key);
                }
                for a in o["animations"].as_array_mut().unwrap() {
                    for key in ["sampler_count", "keyframe_count", "size_bytes"] {
                        a.as_object_mut().unwrap().remove(key);
                    }
                }
                let file_keys = [
                    "attributes",
                    "vertex_count",
                    "index_count",
                    "size_bytes",
                    "gl_primitives",
                    "index_type",
                    "mode",
                ];
                for m in o["meshes"].as_array_mut().unwrap() {
                    let m = m.as_object_mut().unwrap();
                    for key in file_keys {
                        m.remove(key);
                    }
                    for p in m["primitives"].as_array_mut().unwrap() {
                        for key in file_keys {
                            p.as_object_mut().unwrap().remove(key);
                        }
                    }
                }
            }
            if let Err(e) = same_json(&a, &b, 1e-6, rel) {
                panic!("{rel} at t = {t}: {e}");
            }
        }
    }
}
