//! `armature inspect` on RON and URDF files with `--joints`, `armature convert` round
//! trips, and error exit codes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn armature(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armature"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok_json(args: &[&str]) -> Value {
    let out = armature(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn fails(args: &[&str], needle: &str) {
    let out = armature(args);
    assert_eq!(out.status.code(), Some(1), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| !l.starts_with("warning:")).collect();
    assert_eq!(lines.len(), 1, "one error line: {err}");
    assert!(
        lines[0].starts_with("error: ") && lines[0].contains(needle),
        "{args:?}: {err} should mention {needle:?}"
    );
    assert!(!err.contains("panicked") && !err.contains("backtrace"));
}

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes")
}

fn world(node: &Value) -> Vec<f64> {
    node["world"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

fn by_name<'a>(json: &'a Value, name: &str) -> &'a Value {
    json["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|n| n["name"] == name)
        .unwrap_or_else(|| panic!("no node {name}"))
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= tol * y.abs().max(1.0))
}

#[test]
fn inspect_ron_with_joints() {
    let file = scenes().join("robot.ron");
    let file = file.to_str().unwrap();
    let json = ok_json(&[
        "inspect",
        file,
        "--json",
        "--joints",
        r#"{"alpha": 0.5, "beta": 0.2}"#,
    ]);
    assert_eq!(json["format"], "ron");
    let nodes = json["nodes"].as_array().unwrap();
    // index = depth-first position, parent = the parent's index.
    for (i, n) in nodes.iter().enumerate() {
        assert_eq!(n["index"].as_u64(), Some(i as u64));
        if let Some(p) = n["parent"].as_u64() {
            assert!((p as usize) < i);
            assert_eq!(
                nodes[p as usize]["depth"].as_u64().unwrap() + 1,
                n["depth"].as_u64().unwrap()
            );
        }
    }
    // hand = (4 cos α, 15, −4 sin α), rotated Ry(α)·Rx(β).
    let (a, b) = (0.5f64, 0.2f64);
    let (sa, ca, sb, cb) = (a.sin(), a.cos(), b.sin(), b.cos());
    let expected = [
        ca,
        0.0,
        -sa,
        0.0,
        sa * sb,
        cb,
        ca * sb,
        0.0,
        sa * cb,
        -sb,
        ca * cb,
        0.0,
        4.0 * ca,
        15.0,
        -4.0 * sa,
        1.0,
    ];
    assert!(
        close(&world(by_name(&json, "hand")), &expected, 1e-5),
        "{:?}",
        world(by_name(&json, "hand"))
    );
    // Without --joints: the file's positions (α = 30°).
    let json = ok_json(&["inspect", file, "--json"]);
    let h = world(by_name(&json, "hand"));
    assert!((h[12] - 4.0 * 30f64.to_radians().cos()).abs() < 1e-5);
}

#[test]
fn inspect_urdf_with_joints_matches_pinocchio() {
    let Some(dir) = armature_testdata::shared_dir("urdf-samples") else {
        return;
    };
    let expected: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("expected/synthetic/joint_zoo.urdf.2.json")).unwrap(),
    )
    .unwrap();
    // Independent joints only: the mimic joints must follow by themselves.
    let mut joints = serde_json::Map::new();
    for j in expected["joints"].as_array().unwrap() {
        if j["mimic"].is_null() {
            let name = j["name"].as_str().unwrap();
            joints.insert(name.to_owned(), expected["q_by_name"][name].clone());
        }
    }
    let joints = Value::Object(joints).to_string();
    let urdf = dir.join("synthetic/joint_zoo.urdf");
    let json = ok_json(&[
        "inspect",
        urdf.to_str().unwrap(),
        "--json",
        "--joints",
        &joints,
    ]);
    assert_eq!(json["format"], "urdf");
    let links = expected["links"].as_array().unwrap();
    assert_eq!(
        json["nodes"].as_array().unwrap().len(),
        links.len(),
        "one node per link"
    );
    for l in links {
        let exp: Vec<f64> = l["world"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let name = l["name"].as_str().unwrap();
        assert!(
            close(&world(by_name(&json, name)), &exp, 1e-5),
            "link {name}"
        );
        let parent = by_name(&json, name)["parent"].as_u64();
        match l["parent"].as_str() {
            Some(p) => assert_eq!(json["nodes"][parent.unwrap() as usize]["name"], p),
            None => assert!(parent.is_none()),
        }
    }
    // UR5 by name, with COLLADA meshes warned about on stderr but not failing.
    let ur5 = dir.join("ur5/robots/ur_description/urdf/ur5_robot.urdf");
    let out = armature(&[
        "inspect",
        ur5.to_str().unwrap(),
        "--json",
        "--joints",
        r#"{"shoulder_pan_joint": 1.0}"#,
    ]);
    assert!(out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("warning: link \"base_link\" visual 0: COLLADA mesh")
    );
}

#[test]
fn convert_round_trips() {
    let tmp = tempfile::tempdir().unwrap();
    let t = |n: &str| tmp.path().join(n).to_str().unwrap().to_owned();
    let robot = scenes().join("robot.ron");
    let robot = robot.to_str().unwrap();
    let reference = ok_json(&["inspect", robot, "--json"]);

    // RON → glTF: the shapes become real meshes, the world matrices stay.
    for out in ["robot.glb", "robot.gltf"] {
        let o = armature(&["convert", robot, &t(out)]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let json = ok_json(&["inspect", &t(out), "--json"]);
        assert_eq!(
            json["format"],
            if out.ends_with("glb") { "glb" } else { "gltf" }
        );
        for n in reference["nodes"].as_array().unwrap() {
            let name = n["name"].as_str().unwrap();
            assert!(
                close(&world(by_name(&json, name)), &world(n), 1e-6),
                "{out}: {name}"
            );
            let drawn = [
                "base_geometry",
                "upper_arm_geometry",
                "shoulder",
                "lower_arm_geometry",
                "elbow",
                "hand",
                "floor",
            ];
            assert_eq!(
                !by_name(&json, name)["mesh"].is_null(),
                drawn.contains(&name),
                "{out}: {name} mesh"
            );
        }
    }
    // glTF → RON beside it refers to the glTF's meshes; RON → RON is byte-stable.
    let o = armature(&["convert", &t("robot.glb"), &t("from_glb.ron")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(t("from_glb.ron")).unwrap();
    assert!(
        text.contains("Gltf(") && text.contains("\"robot.glb\""),
        "{text}"
    );
    let json = ok_json(&["inspect", &t("from_glb.ron"), "--json"]);
    for n in reference["nodes"].as_array().unwrap() {
        let name = n["name"].as_str().unwrap();
        assert!(
            close(&world(by_name(&json, name)), &world(n), 1e-6),
            "glb→ron: {name}"
        );
    }
    assert!(armature(&["convert", robot, &t("a.ron")]).status.success());
    assert!(
        armature(&["convert", &t("a.ron"), &t("b.ron")])
            .status
            .success()
    );
    assert_eq!(
        std::fs::read(t("a.ron")).unwrap(),
        std::fs::read(t("b.ron")).unwrap()
    );
    // --joints applies before writing.
    assert!(
        armature(&[
            "convert",
            robot,
            &t("moved.ron"),
            "--joints",
            r#"{"alpha": 1.0}"#
        ])
        .status
        .success()
    );
    assert!(
        std::fs::read_to_string(t("moved.ron"))
            .unwrap()
            .contains("position: 1.0")
    );
}

#[test]
fn errors_exit_1_with_one_line() {
    let robot = scenes().join("robot.ron");
    let robot = robot.to_str().unwrap();
    fails(
        &["inspect", robot, "--joints", r#"{"gamma": 1}"#],
        "no joint named \"gamma\" (movable joints: alpha, beta)",
    );
    fails(
        &["inspect", robot, "--joints", "{oops"],
        "--joints is not valid JSON",
    );
    fails(
        &["inspect", robot, "--joints", "[1, 2]"],
        "must be a JSON object",
    );
    fails(
        &["inspect", robot, "--joints", r#"{"alpha": 9}"#],
        "outside the limits",
    );
    fails(
        &["inspect", robot, "--joints", r#"{"alpha": "x"}"#],
        "expected a number",
    );
    fails(&["inspect", "/nonexistent/robot.ron"], "cannot read");
    fails(&["inspect", "/nonexistent/robot.urdf"], "cannot read");
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.ron");
    std::fs::write(&bad, "(version: 1, nodes: [(rotaton: Quat(0, 0, 0, 1))])").unwrap();
    fails(
        &["inspect", bad.to_str().unwrap()],
        "bad.ron:1:23: unknown field \"rotaton\"",
    );
    let out = tmp.path().join("x.obj");
    fails(
        &["convert", robot, out.to_str().unwrap()],
        "cannot write \"obj\" files",
    );
    let out = tmp.path().join("x.urdf");
    fails(
        &["convert", robot, out.to_str().unwrap()],
        "writing URDF is not supported",
    );
}
