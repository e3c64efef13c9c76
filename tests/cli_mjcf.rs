//! The CLI on MJCF models: `inspect --json` with `--qpos` and `--keyframe` against
//! MuJoCo's body poses in `../shared/mjcf-samples`, `--joints` on MJCF joints,
//! `--mjcf-groups`, `convert model.xml out.glb`, and one-line errors.

use std::path::{Path, PathBuf};
use std::process::Output;

use armature_testdata::armature_cli;

use serde_json::Value;

fn armature(args: &[&str]) -> Output {
    armature_cli!().run(args)
}

fn ok_json(args: &[&str]) -> Value {
    armature_cli!().json(args)
}

fn fails(args: &[&str], needle: &str) -> String {
    let out = armature(args);
    assert!(out.stdout.is_empty(), "{args:?}");
    armature_testdata::error_line(&out, needle);
    String::from_utf8_lossy(&out.stderr).into_owned()
}

use armature_testdata::mjcf_samples as samples;

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The node index of each body of `bodies` (MuJoCo's list): the node of that name
/// whose parent is the parent body's node.
fn body_nodes(out: &Value, bodies: &[Value]) -> Vec<usize> {
    let nodes = out["nodes"].as_array().unwrap();
    let mut found: Vec<usize> = Vec::new();
    for (i, b) in bodies.iter().enumerate() {
        let name = b["name"].as_str().unwrap();
        let parent = if i == 0 {
            None
        } else {
            let p = b["parent"].as_str().unwrap();
            let pi = bodies.iter().position(|x| x["name"] == p).unwrap();
            Some(nodes[found[pi]]["index"].as_u64().unwrap())
        };
        let k = nodes
            .iter()
            .position(|n| n["name"] == name && n["parent"].as_u64() == parent)
            .unwrap_or_else(|| panic!("no node {name:?} under {parent:?}"));
        found.push(k);
    }
    found
}

fn assert_poses(out: &Value, case: &Value, what: &str) {
    let bodies = case["bodies"].as_array().unwrap();
    let nodes = out["nodes"].as_array().unwrap();
    for (b, k) in bodies.iter().zip(body_nodes(out, bodies)) {
        let got = numbers(&nodes[k]["world"]);
        let expected = numbers(&b["world"]);
        for i in 0..16 {
            let tol = if (12..15).contains(&i) {
                1e-5 * expected[i].abs().max(1.0)
            } else {
                1e-5
            };
            assert!(
                (got[i] - expected[i]).abs() <= tol,
                "{what}: body {} entry {i}: {} vs MuJoCo's {}",
                b["name"],
                got[i],
                expected[i]
            );
        }
    }
}

#[test]
fn inspect_matches_mujoco_for_every_sample_case() {
    let Some(root) = samples() else { return };
    let mut models = 0;
    let mut stack = vec![root.join("expected")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let expected: Value =
                serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            let model = root.join(expected["model"].as_str().unwrap());
            let model = model.to_str().unwrap();
            for case in expected["cases"].as_array().unwrap() {
                let mut args = vec!["inspect", "--json", model];
                let extra: Vec<&str> = case["args"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|a| a.as_str().unwrap())
                    .collect();
                args.extend(&extra);
                let out = ok_json(&args);
                assert_eq!(out["format"], "mjcf");
                assert_poses(&out, case, &format!("{model} {}", case["label"]));
            }
            models += 1;
        }
    }
    assert_eq!(models, 13);
}

#[test]
fn keyframes_by_name_with_spaces_and_by_index() {
    let Some(root) = samples() else { return };
    let model = root.join("menagerie/shadow_hand/right_hand_keyframes.xml");
    let model = model.to_str().unwrap();
    let expected: Value = serde_json::from_str(
        &std::fs::read_to_string(
            root.join("expected/menagerie/shadow_hand/right_hand_keyframes.xml.json"),
        )
        .unwrap(),
    )
    .unwrap();
    let keys = expected["keyframes"].as_array().unwrap();
    let named = keys
        .iter()
        .find(|k| k["name"].as_str().is_some_and(|n| n.contains(' ')))
        .expect("a keyframe name with a space");
    let name = named["name"].as_str().unwrap();
    let by_name = ok_json(&["inspect", "--json", model, "--keyframe", name]);
    let index = named["index"].as_u64().unwrap().to_string();
    let by_index = ok_json(&["inspect", "--json", model, "--keyframe", &index]);
    let qpos = serde_json::to_string(&named["qpos"]).unwrap();
    let by_qpos = ok_json(&["inspect", "--json", model, "--qpos", &qpos]);
    assert_eq!(by_name["nodes"], by_index["nodes"]);
    for (a, b) in by_name["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .zip(by_qpos["nodes"].as_array().unwrap())
    {
        let (a, b) = (numbers(&a["world"]), numbers(&b["world"]));
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-6));
    }
    fails(
        &["inspect", model, "--keyframe", "no such key"],
        "keyframe \"no such key\": the model's keyframes are 0 ",
    );
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const ARM: &str = r#"<mujoco model="arm">
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="upper" pos="0 0 1">
      <joint name="shoulder" axis="0 1 0" range="-90 90"/>
      <geom name="upper" type="capsule" fromto="0 0 0 0.5 0 0" size="0.05"/>
      <geom type="sphere" size="0.08" group="3"/>
      <body name="lower" pos="0.5 0 0">
        <joint name="elbow" axis="0 1 0"/>
        <geom type="box" size="0.2 0.03 0.03" pos="0.2 0 0"/>
      </body>
    </body>
  </worldbody>
  <keyframe><key name="bent" qpos="0 1.5707963267948966"/></keyframe>
</mujoco>"#;

fn node<'a>(out: &'a Value, name: &str) -> &'a Value {
    out["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|n| n["name"] == name)
        .unwrap()
}

#[test]
fn joints_groups_and_convert() {
    let d = tempfile::tempdir().unwrap();
    let f = write(d.path(), "arm.xml", ARM);
    let f = f.to_str().unwrap();
    let out = ok_json(&["inspect", "--json", f]);
    let joints: Vec<&str> = out["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["name"].as_str().unwrap())
        .collect();
    assert_eq!(joints, ["shoulder", "elbow"]);
    assert_eq!(out["joints"][0]["type"], "revolute");
    assert_eq!(out["joints"][1]["type"], "continuous");
    // --joints moves MJCF joints by name, as --qpos does.
    let by_joints = ok_json(&[
        "inspect",
        "--json",
        f,
        "--joints",
        r#"{"elbow": 1.5707963267948966}"#,
    ]);
    let by_key = ok_json(&["inspect", "--json", f, "--keyframe", "bent"]);
    let (a, b) = (
        numbers(&node(&by_joints, "lower")["world"]),
        numbers(&node(&by_key, "lower")["world"]),
    );
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-6));
    // The elbow turned by 90° about y: the lower arm's x axis points down (−z).
    let w = numbers(&node(&by_key, "lower")["world"]);
    assert!((w[2] + 1.0).abs() < 1e-6, "{w:?}");
    // --qpos then --joints: --joints wins for the joints it names.
    let both = ok_json(&[
        "inspect",
        "--json",
        f,
        "--qpos",
        "[0.5, 0.0]",
        "--joints",
        r#"{"elbow": 1.5707963267948966}"#,
    ]);
    assert!((numbers(&node(&both, "upper")["world"])[0] - 0.5f64.cos()).abs() < 1e-6);
    // Groups: the group-3 sphere keeps its node but draws nothing.
    let all = ok_json(&["inspect", "--json", f]);
    let some = ok_json(&["inspect", "--json", f, "--mjcf-groups", "0,1,2"]);
    assert_eq!(
        all["nodes"].as_array().unwrap().len(),
        some["nodes"].as_array().unwrap().len()
    );
    assert!(node(&all, "upper/geom1")["mesh"].is_number());
    assert!(node(&some, "upper/geom1")["mesh"].is_null());
    // convert writes a glTF scene.
    let glb = d.path().join("arm.glb");
    let out = armature(&["convert", f, glb.to_str().unwrap(), "--keyframe", "bent"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let back = ok_json(&["inspect", "--json", glb.to_str().unwrap()]);
    assert_eq!(back["format"], "glb");
    let names: Vec<&str> = back["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|n| n["name"].as_str())
        .collect();
    for n in ["world", "upper", "lower", "floor", "lower/geom0"] {
        assert!(names.contains(&n), "{n} in {names:?}");
    }
    // glTF is y-up: the library's LoadOptions::y_up turned the world node Rx(−90°)
    // (MuJoCo's z is glTF's y); --z-up keeps MuJoCo's axes.
    let rx = [
        1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ];
    let w = numbers(&node(&back, "world")["world"]);
    assert!(w.iter().zip(rx).all(|(a, b)| (a - b).abs() < 1e-6), "{w:?}");
    let zup = d.path().join("arm_z.glb");
    let out = armature(&["convert", f, zup.to_str().unwrap(), "--z-up"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let back = ok_json(&["inspect", "--json", zup.to_str().unwrap()]);
    let w = numbers(&node(&back, "world")["world"]);
    let id = [
        1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ];
    assert!(w.iter().zip(id).all(|(a, b)| (a - b).abs() < 1e-6), "{w:?}");
    // An .mjcf file loads the same.
    let m = write(d.path(), "arm.mjcf", ARM);
    let out = ok_json(&["inspect", "--json", m.to_str().unwrap()]);
    assert_eq!(out["format"], "mjcf");
}

#[test]
fn errors_are_one_line() {
    let d = tempfile::tempdir().unwrap();
    let f = write(d.path(), "arm.xml", ARM);
    let f = f.to_str().unwrap();
    fails(&["inspect", f, "--qpos", "[1, 2, 3]"], "model's nq is 2");
    fails(
        &["inspect", f, "--qpos", "1, 2"],
        "--qpos takes a JSON array",
    );
    fails(&["inspect", f, "--keyframe", "x"], "keyframe \"x\"");
    fails(&["inspect", f, "--mjcf-groups", "a"], "--mjcf-groups");
    let bad = write(
        d.path(),
        "bad.xml",
        "<mujoco>\n<worldbody>\n<body name=\"b\">\n<joint name=\"j\" type=\"screw\"/>\n</body></worldbody></mujoco>",
    );
    let e = fails(
        &["inspect", bad.to_str().unwrap()],
        "unknown joint type \"screw\"",
    );
    assert!(e.contains("bad.xml:4: <joint name=\"j\">"), "{e}");
    let q3 = write(
        d.path(),
        "q3.xml",
        "<mujoco><worldbody><body name=\"b\" quat=\"1 0 0\"/></worldbody></mujoco>",
    );
    fails(
        &["inspect", q3.to_str().unwrap()],
        "q3.xml:1: <body name=\"b\">: quat takes 4 numbers, not 3",
    );
    let inc = write(
        d.path(),
        "inc.xml",
        "<mujoco><include file=\"gone.xml\"/></mujoco>",
    );
    fails(
        &["inspect", inc.to_str().unwrap()],
        "<include file=\"gone.xml\">",
    );
    let gltf = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    if let Some(any) = std::fs::read_dir(&gltf).ok().and_then(|mut r| {
        r.find_map(|e| {
            e.ok()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        })
    }) {
        fails(
            &["inspect", any.to_str().unwrap(), "--qpos", "[]"],
            "--qpos applies to MJCF models",
        );
    }
}

/// Every humanoid joint (the hips' three hinges, the abdomen's and feet's two, stacked on
/// one body node each) through `--joints` by name gives the poses `--qpos` gives, and
/// inspect lists all 22 joints.
#[test]
fn joints_of_bodies_with_several_joints_through_the_cli() {
    let Some(root) = samples() else { return };
    let file = root.join("dm_control/suite/humanoid.xml");
    let loaded = armature::loader::load(&file, &armature::loader::LoadOptions::default()).unwrap();
    let model = armature::loader::mjcf::model(&loaded.scene).unwrap();
    // A configuration inside every range: hinges at 30 % of their range, the free
    // joint moved and turned.
    let mut qpos = model.qpos0().to_vec();
    for j in model.joints() {
        let a = j.qpos_adr;
        match j.range {
            Some([lo, hi]) => qpos[a] = lo + 0.3 * (hi - lo),
            None if j.kind == armature::loader::mjcf::JointType::Free => {
                qpos[a..a + 7].copy_from_slice(&[0.1, -0.2, 1.1, 0.9, 0.1, 0.3, -0.2]);
            }
            None => qpos[a] = 0.4,
        }
    }
    let mut joints = serde_json::Map::new();
    for (ji, name) in model.joint_names().into_iter().enumerate() {
        let p = model.joint_position(ji, &qpos).unwrap();
        let v: Value = if p.len() == 1 { p[0].into() } else { p.into() };
        joints.insert(name, v);
    }
    let f = file.to_str().unwrap();
    let q = serde_json::to_string(&qpos).unwrap();
    let j = Value::Object(joints).to_string();
    let by_qpos = ok_json(&["inspect", "--json", f, "--qpos", &q]);
    let by_joints = ok_json(&["inspect", "--json", f, "--joints", &j]);
    let listed: Vec<&str> = by_joints["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["name"].as_str().unwrap())
        .collect();
    assert_eq!(listed.len(), 22);
    for name in [
        "right_hip_x",
        "right_hip_z",
        "right_hip_y",
        "abdomen_y",
        "left_ankle_x",
    ] {
        assert!(listed.contains(&name), "{name} in {listed:?}");
    }
    let (a, b) = (
        by_qpos["nodes"].as_array().unwrap(),
        by_joints["nodes"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for (na, nb) in a.iter().zip(b) {
        let (wa, wb) = (numbers(&na["world"]), numbers(&nb["world"]));
        let near = wa.iter().zip(&wb).all(|(x, y)| (x - y).abs() < 1e-5);
        assert!(near, "{}: {wa:?} vs {wb:?}", na["name"]);
    }
    // A stacked joint out of its range is refused by name, in one line.
    fails(
        &[
            "inspect",
            "--json",
            f,
            "--joints",
            r#"{"right_hip_z": 5.0}"#,
        ],
        "right_hip_z",
    );
}
