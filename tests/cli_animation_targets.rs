//! Animation channels the loaded scene cannot play, through the command line: `inspect
//! --json --animation A --time T` poses a skin joint outside the scene through its own
//! parent chain; a channel without a target node no longer fails `inspect`; `convert`
//! passes on the warning for a channel whose target is outside the loaded scene (on
//! stderr, and in the `--json` warnings list).
#![cfg(feature = "cli")]

use std::path::{Path, PathBuf};
use std::process::Output;

use armature_testdata::armature_cli;

use serde_json::{Value, json};

fn armature(args: &[&str]) -> Output {
    armature_cli!().run(args)
}

fn succeeds(args: &[&str]) -> Output {
    armature_cli!().succeed(args)
}

fn temp_dir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("armature-cli-animation-targets-")
        .tempdir()
        .unwrap()
}

/// Writes the shared out-of-scene rig ([`armature_testdata::rig`]) into `dir` as
/// `rig.gltf` with its buffer `rig.bin`; `edit` changes the JSON before it is written.
fn write_rig(dir: &Path, edit: impl FnOnce(&mut Value)) -> PathBuf {
    std::fs::write(dir.join("rig.bin"), armature_testdata::rig::rig_bin()).unwrap();
    let mut v = armature_testdata::rig::rig_json(Some("rig.bin"));
    edit(&mut v);
    let path = dir.join("rig.gltf");
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    path
}

/// `inspect FILE --json [--animation A --time T]`: skin 0's joint matrix 0.
fn joint_matrix(file: &Path, pose: Option<(&str, &str)>) -> Vec<f64> {
    let mut args = vec!["inspect", file.to_str().unwrap(), "--json"];
    if let Some((a, t)) = pose {
        args.extend(["--animation", a, "--time", t]);
    }
    let out = succeeds(&args);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["skins"][0]["joints"], json!([2]));
    v["skins"][0]["joint_matrices"][0]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn assert_close(a: &[f64], b: &[f64], what: &str) {
    assert!(
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5),
        "{what}: {a:?} != {b:?}"
    );
}

const IDENTITY: [f64; 16] = [
    1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.,
];

#[test]
fn inspect_poses_a_joint_outside_the_scene_through_its_own_parent_chain() {
    let dir = temp_dir();
    let file = write_rig(dir.path(), |_| {});
    // Rest: the inverse bind matrix undoes the joint's world.
    assert_close(&joint_matrix(&file, None), &IDENTITY, "rest");
    // t = 0.5: hip T(2, 0, 0)·Rz(45°); joint matrix T(2,0,0)·Rz(45°)·T(0,2,0)·T(−1,−2,0)
    // = T(2,0,0)·Rz(45°)·T(−1,0,0): columns (c, s), (−s, c), translation (2 − c, −s).
    let c = std::f64::consts::FRAC_1_SQRT_2;
    #[rustfmt::skip]
    let half = [
        c, c, 0., 0.,
        -c, c, 0., 0.,
        0., 0., 1., 0.,
        2. - c, -c, 0., 1.,
    ];
    assert_close(
        &joint_matrix(&file, Some(("move", "0.5"))),
        &half,
        "t = 0.5",
    );
    // After the last key: T(3,0,0)·Rz(90°)·T(−1,0,0).
    #[rustfmt::skip]
    let end = [
        0., 1., 0., 0.,
        -1., 0., 0., 0.,
        0., 0., 1., 0.,
        3., -1., 0., 1.,
    ];
    assert_close(&joint_matrix(&file, Some(("0", "4"))), &end, "t = 4");
    // Before the first key: the first keys, the rest pose here.
    assert_close(
        &joint_matrix(&file, Some(("0", "-0.45"))),
        &IDENTITY,
        "t = -0.45",
    );
}

#[test]
fn inspect_reads_a_file_with_a_channel_without_a_target_node() {
    let dir = temp_dir();
    let file = write_rig(dir.path(), |v| {
        let channels = v["animations"][0]["channels"].as_array_mut().unwrap();
        channels.push(json!({"sampler": 0, "target": {"path": "scale"}}));
    });
    let f = file.to_str().unwrap();
    let out = succeeds(&["inspect", f]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(r#"animation 0 ("move"): channel 2 has no target node; ignored"#),
        "{stderr}"
    );
    // The remaining channels still pose the joint.
    let m = joint_matrix(&file, Some(("move", "4")));
    assert_close(&m[12..14], &[3., -1.], "t = 4");
}

#[test]
fn convert_passes_on_the_warning_for_a_channel_outside_the_loaded_scene() {
    let dir = temp_dir();
    let file = write_rig(dir.path(), |_| {});
    let out_glb = dir.path().join("out.glb");
    let (f, o) = (file.to_str().unwrap(), out_glb.to_str().unwrap());
    let needles = [
        r#"animation 0 ("move"): channel 0 targets node 1, which is outside the loaded scene"#,
        r#"animation 0 ("move"): channel 1 targets node 1, which is outside the loaded scene"#,
    ];
    let out = succeeds(&["convert", f, o]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    for n in needles {
        assert_eq!(stderr.matches(n).count(), 1, "{n}: {stderr}");
    }
    assert!(out_glb.exists());
    let out = succeeds(&["convert", f, o, "--json"]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let listed: Vec<&str> = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_str)
        .collect();
    for n in needles {
        assert_eq!(
            listed.iter().filter(|w| w.contains(n)).count(),
            1,
            "{n}: {listed:?}"
        );
    }
}

#[test]
fn render_poses_a_joint_outside_the_scene_too() {
    let dir = temp_dir();
    let file = write_rig(dir.path(), |_| {});
    let frame = |t: &str| {
        let out = dir.path().join(format!("t{t}.png"));
        let run = armature(&[
            "render",
            file.to_str().unwrap(),
            "--animation",
            "0",
            "--time",
            t,
            "--size",
            "64x64",
            "-o",
            out.to_str().unwrap(),
        ]);
        if armature_testdata::skip_without_adapter(&run) {
            return None;
        }
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        Some(image::open(&out).unwrap().to_rgba8())
    };
    // The camera frames the whole motion, so both stills share it; the triangle, skinned
    // to the out-of-scene joint, moves between them (it stood still at its rest pose).
    let (Some(a), Some(b)) = (frame("0"), frame("1")) else {
        return;
    };
    let differing = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(
        differing > 20,
        "the joint moved the triangle: {differing} pixels differ"
    );
}
