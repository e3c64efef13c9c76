//! `armature convert` carries animations between RON and glTF both ways: an animated
//! glTF sample converted to RON and back to GLB poses the same under `inspect
//! --animation --time` as the original, and a RON robot's clip reaches glTF with a
//! warning naming each joint-position channel, which glTF cannot hold.
#![cfg(feature = "cli")]

use std::path::Path;
use std::process::Output;

use armature_testdata::armature_cli;

use serde_json::Value;

fn armature(args: &[&str]) -> Output {
    armature_cli!().run(args)
}

fn succeeds(args: &[&str]) -> Output {
    armature_cli!().succeed(args)
}

/// A node of `inspect --json`: its name, local and world matrices.
type NodePose = (Value, Vec<f64>, Vec<f64>);

/// `inspect FILE --json --animation A --time T`: the animation record and every node.
fn posed(file: &Path, animation: &str, time: f32) -> (Value, Vec<NodePose>) {
    let t = time.to_string();
    let out = succeeds(&[
        "inspect",
        file.to_str().unwrap(),
        "--json",
        "--animation",
        animation,
        "--time",
        &t,
    ]);
    let json: Value = serde_json::from_slice(&out.stdout).unwrap();
    let numbers = |v: &Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let nodes = json["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| {
            (
                n["name"].clone(),
                numbers(&n["local"]),
                numbers(&n["world"]),
            )
        })
        .collect();
    (json["animation"].clone(), nodes)
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5)
}

#[test]
fn gltf_animations_survive_gltf_to_ron_to_glb() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let folder = root.join("glTF-Asset-Generator/Animation_Node");
    for n in ["00", "03", "05"] {
        let src = folder.join(format!("Animation_Node_{n}.gltf"));
        let ron = tmp.path().join(format!("node_{n}.ron"));
        let glb = tmp.path().join(format!("node_{n}.glb"));
        let out = succeeds(&["convert", src.to_str().unwrap(), ron.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !err.contains("animation"),
            "nothing about animations is lost: {err}"
        );
        let text = std::fs::read_to_string(&ron).unwrap();
        assert!(
            text.contains("version: 2") && text.contains("animations: ["),
            "{text}"
        );
        succeeds(&["convert", ron.to_str().unwrap(), glb.to_str().unwrap()]);
        let (record, _) = posed(&src, "0", 0.0);
        let duration = record["duration"].as_f64().unwrap() as f32;
        assert!(duration > 0.0);
        for t in [
            -0.5,
            0.3 * duration,
            0.5 * duration,
            0.77 * duration,
            duration + 1.0,
        ] {
            let (ra, a) = posed(&src, "0", t);
            for file in [&ron, &glb] {
                let (rb, b) = posed(file, "0", t);
                assert_eq!(ra["duration"], rb["duration"], "{}", file.display());
                assert_eq!(a.len(), b.len());
                for ((name, _, wa), (_, _, wb)) in a.iter().zip(&b) {
                    assert!(
                        close(wa, wb),
                        "{} t {t} node {name}: {wa:?} vs {wb:?}",
                        file.display()
                    );
                }
            }
        }
        // The clip moves something (the comparison is not between rest poses).
        let (_, start) = posed(&src, "0", 0.0);
        let (_, middle) = posed(&src, "0", 0.5 * duration);
        assert!(start.iter().zip(&middle).any(|(a, b)| !close(&a.2, &b.2)));
    }
}

#[test]
fn the_robot_clip_reaches_gltf_without_its_joint_channel_and_back() {
    let tmp = tempfile::tempdir().unwrap();
    let robot = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/robot.ron");
    let glb = tmp.path().join("robot.glb");
    let again = tmp.path().join("robot_again.ron");
    let out = succeeds(&["convert", robot.to_str().unwrap(), glb.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(
            "warning: animation 0 \"wave\" channel 0 (joint position) is not written: glTF has no joints"
        ),
        "{err}"
    );
    assert!(!err.contains("channel 1"), "{err}");
    // The hand's rotation channel is kept: its local transform follows the clip.
    for t in [0.0, 0.4, 1.3, 2.9] {
        let (record, ours) = posed(&robot, "wave", t);
        assert_eq!(record["name"], "wave");
        let (_, theirs) = posed(&glb, "wave", t);
        let hand = |nodes: &[NodePose]| nodes.iter().find(|n| n.0 == "hand").unwrap().1.clone();
        assert!(close(&hand(&ours), &hand(&theirs)), "t {t}");
    }
    let (_, rest) = posed(&robot, "wave", 0.0);
    let (_, waved) = posed(&robot, "wave", 0.25);
    let hand = |nodes: &[NodePose]| nodes.iter().find(|n| n.0 == "hand").unwrap().1.clone();
    assert!(!close(&hand(&rest), &hand(&waved)));
    // GLB → RON keeps the (one-channel) clip.
    succeeds(&["convert", glb.to_str().unwrap(), again.to_str().unwrap()]);
    let text = std::fs::read_to_string(&again).unwrap();
    assert!(
        text.contains("name: \"wave\"") && text.contains("property: Rotation"),
        "{text}"
    );
    assert!(!text.contains("property: Joint"), "{text}");
}

/// An output path without an extension: one error line that says which extensions
/// there are, and nothing is written.
#[test]
fn an_output_without_an_extension_names_the_formats() {
    let tmp = tempfile::tempdir().unwrap();
    let robot = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/robot.ron");
    let o = tmp.path().join("o");
    let out = armature(&["convert", robot.to_str().unwrap(), o.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err,
        format!(
            "error: cannot tell the output format of {:?}: give it an extension (.gltf, .glb or .ron)\n",
            o.display().to_string()
        )
    );
    assert!(!o.exists());
    let dot = tmp.path().join("o.");
    let out = armature(&["convert", robot.to_str().unwrap(), dot.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot tell the output format of"), "{err}");
    // An extension that is not a format still says which ones are.
    let obj = tmp.path().join("o.obj");
    let out = armature(&["convert", robot.to_str().unwrap(), obj.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cannot write \"obj\" files: the output must end in .ron, .gltf or .glb"),
        "{err}"
    );
}
