//! Issue 21, "Robots" and "Files": what a newcomer hit, through the `armature` binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use armature_testdata::{one_line_error, skip_without_adapter, stl_triangle};
use serde_json::Value;

fn armature(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armature"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn ok(args: &[&str]) -> Output {
    let out = armature(args);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    out
}

fn ok_json(args: &[&str]) -> Value {
    serde_json::from_slice(&ok(args).stdout).unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn robot_ron() -> PathBuf {
    armature_testdata::workspace_root().join("examples/scenes/robot.ron")
}

/// A URDF: a base box (1 m) with a collision sphere (radius 2); `j4` revolute in
/// [−3, −1] (its zero outside), `finger` prismatic [0, 0.04] and `mimic` following it.
const ARM: &str = r#"<robot name="arm">
  <link name="base"><visual><geometry><box size="1 1 1"/></geometry></visual>
    <collision><geometry><sphere radius="2"/></geometry></collision></link>
  <link name="l4"/><link name="f"/><link name="m"/>
  <joint name="j4" type="revolute"><parent link="base"/><child link="l4"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="-1" effort="1" velocity="1"/></joint>
  <joint name="finger" type="prismatic"><parent link="l4"/><child link="f"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
  <joint name="mimic" type="prismatic"><parent link="l4"/><child link="m"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/><mimic joint="finger"/></joint>
</robot>"#;

fn arm(dir: &Path) -> PathBuf {
    let p = dir.join("arm.urdf");
    std::fs::write(&p, ARM).unwrap();
    p
}

#[test]
fn convert_refuses_to_overwrite_its_input_even_through_a_link() {
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("x.glb");
    ok(&["convert", s(&robot_ron()), s(&glb)]);
    let before = std::fs::read(&glb).unwrap();
    let e = one_line_error(&armature(&["convert", s(&glb), s(&glb)]));
    assert!(e.contains("is the input file"), "{e}");
    #[cfg(unix)]
    {
        let link = dir.path().join("link.glb");
        std::os::unix::fs::symlink(&glb, &link).unwrap();
        let e = one_line_error(&armature(&["convert", s(&glb), s(&link)]));
        assert!(e.contains("is the input file"), "{e}");
    }
    assert_eq!(
        std::fs::read(&glb).unwrap(),
        before,
        "the input is untouched"
    );
}

#[test]
fn small_slips_read_right() {
    let dir = tempfile::tempdir().unwrap();
    // A folder says it is one.
    let e = one_line_error(&armature(&["inspect", s(dir.path())]));
    assert!(e.contains("is a folder"), "{e}");
    // The readable formats include the mesh files.
    let ply = dir.path().join("x.ply");
    std::fs::write(&ply, "ply\n").unwrap();
    let e = one_line_error(&armature(&["inspect", s(&ply)]));
    for ext in [".stl", ".obj", ".dae", ".xacro", ".urdf"] {
        assert!(e.contains(ext), "{e}");
    }
    // An unknown clip is named, with the clips the file has.
    let e = one_line_error(&armature(&[
        "inspect",
        s(&robot_ron()),
        "--animation",
        "Walk",
    ]));
    assert!(e.contains("\"Walk\""), "{e}");
    assert!(e.contains("the file has 1 animation: 0 \"wave\""), "{e}");
    // A missing file is named once.
    let missing = dir.path().join("missing.glb");
    let e = one_line_error(&armature(&[
        "render",
        s(&missing),
        "-o",
        s(&dir.path().join("o.png")),
    ]));
    assert_eq!(e.matches("missing.glb").count(), 1, "{e}");
    assert!(e.starts_with("error: cannot read "), "{e}");
    // Singular and plural: one node, one mesh.
    let stl = dir.path().join("t.stl");
    std::fs::write(
        &stl,
        stl_triangle([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
    )
    .unwrap();
    let glb = dir.path().join("t.glb");
    let out = ok(&["convert", s(&stl), s(&glb)]);
    assert_eq!(
        stderr(&out).trim(),
        format!("wrote {} (1 node, 1 mesh)", s(&glb))
    );
}

#[test]
fn urdf_to_gltf_says_once_that_joints_are_not_written() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = arm(dir.path());
    let glb = dir.path().join("arm.glb");
    let out = ok(&["convert", s(&urdf), s(&glb)]);
    let err = stderr(&out);
    let lines: Vec<&str> = err.lines().collect();
    let joint_lines: Vec<&&str> = lines.iter().filter(|l| l.contains("not written")).collect();
    assert_eq!(
        joint_lines,
        [
            &"warning: 3 joints (3 movable) are not written (glTF has no joints): each node keeps its joint's current pose as a fixed transform"
        ],
        "{err}"
    );
    assert_eq!(
        lines.last().unwrap(),
        &format!("wrote {} (4 nodes, 1 mesh)", s(&glb)),
        "{err}"
    );
    // To RON the joints are written, and said.
    let ron = dir.path().join("arm.ron");
    let out = ok(&["convert", s(&urdf), s(&ron)]);
    let err = stderr(&out);
    assert!(
        err.ends_with(&format!(
            "wrote {} (4 nodes, 1 mesh, 3 joints, 3 movable)\n",
            s(&ron)
        )),
        "{err}"
    );
}

#[test]
fn joint_errors_list_settable_joints_and_name_the_leader_of_a_mimic() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = arm(dir.path());
    let e = one_line_error(&armature(&[
        "inspect",
        s(&urdf),
        "--joints",
        r#"{"nope": 1}"#,
    ]));
    assert!(e.contains("(movable joints: finger, j4)"), "{e}");
    let e = one_line_error(&armature(&[
        "inspect",
        s(&urdf),
        "--joints",
        r#"{"mimic": 0.01}"#,
    ]));
    assert!(e.contains("\"mimic\" mimics \"finger\""), "{e}");
    assert!(e.contains("set \"finger\" instead"), "{e}");
    let e = one_line_error(&armature(&[
        "inspect",
        s(&robot_ron()),
        "--joints",
        r#"{"nope": 1}"#,
    ]));
    assert!(e.contains("(movable joints: alpha, beta)"), "{e}");
    let stl = dir.path().join("t.stl");
    std::fs::write(
        &stl,
        stl_triangle([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
    )
    .unwrap();
    let e = one_line_error(&armature(&[
        "inspect",
        s(&stl),
        "--joints",
        r#"{"nope": 1}"#,
    ]));
    assert!(e.contains("it has no movable joints"), "{e}");
}

#[test]
fn a_zero_outside_the_limits_is_a_warning_for_inspect_and_json_prints_short_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = arm(dir.path());
    let json = ok_json(&["inspect", s(&urdf), "--json"]);
    let warnings = json["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let w = warnings[0].as_str().unwrap();
    assert!(
        w.starts_with("joint \"j4\": its zero lies outside its limits [-3, -1]"),
        "{w}"
    );
    let j4 = &json["joints"][0];
    assert_eq!(
        (j4["name"].as_str(), j4["position"][0].as_f64()),
        (Some("j4"), Some(0.0))
    );
    // The finger's 0.04 limit as written, not as its widened f32.
    let out = ok(&["inspect", s(&urdf), "--json"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("\"upper\":0.04"), "{text}");
    assert!(!text.contains("0.03999999910593033"), "{text}");
}

#[test]
fn render_starts_such_a_joint_mid_range_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = arm(dir.path());
    let png = dir.path().join("arm.png");
    let out = armature(&[
        "render",
        s(&urdf),
        "-o",
        s(&png),
        "--size",
        "64x48",
        "--samples",
        "1",
    ]);
    if skip_without_adapter(&out) {
        return;
    }
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "no warning for the joint: {err}");
    assert!(lines[0].ends_with("starts mid-range: j4 = -2"), "{err}");
    assert!(lines[0].contains("1 draw call,"), "{err}");
    let json = ok_json(&[
        "render",
        s(&urdf),
        "-o",
        s(&png),
        "--size",
        "64x48",
        "--json",
    ]);
    assert_eq!(
        json["joints_started_mid_range"],
        serde_json::json!(["j4 = -2"])
    );
    assert_eq!(json["warnings"], serde_json::json!([]));
}

#[test]
fn collision_geometry_is_drawn_instead_with_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = arm(dir.path());
    let max = |flags: &[&str]| {
        let json = ok_json(&[&["inspect", s(&urdf), "--json"][..], flags].concat());
        json["bounds"]["max"][0].as_f64().unwrap()
    };
    assert!((max(&[]) - 0.5).abs() < 1e-6);
    assert!((max(&["--collision"]) - 2.0).abs() < 1e-5);
}

/// A package of an iCub-like robot whose head mesh declares `Y_UP`, in centimetres:
/// one triangle (0,0,0), (1,0,0), (0,2,3) 1 m above the base.
fn icub_like(dir: &Path) -> PathBuf {
    let root = dir.join("bot");
    std::fs::create_dir_all(root.join("meshes")).unwrap();
    std::fs::write(
        root.join("package.xml"),
        "<package><name>bot</name></package>",
    )
    .unwrap();
    std::fs::write(
        root.join("meshes/head.dae"),
        r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><created>2020-01-01T00:00:00</created><modified>2020-01-01T00:00:00</modified><unit name="cm" meter="0.01"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 1 0 0 0 2 3</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##,
    )
    .unwrap();
    let urdf = root.join("bot.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="bot"><link name="base"/>
  <link name="head"><visual><geometry><mesh filename="package://bot/meshes/head.dae"/></geometry></visual></link>
  <joint name="neck" type="fixed"><parent link="base"/><child link="head"/><origin xyz="0 0 1"/></joint></robot>"#,
    )
    .unwrap();
    urdf
}

#[test]
fn collada_up_axis_flag_turns_an_icub_like_head_and_the_default_hints_at_it() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = icub_like(dir.path());
    let bounds = |flags: &[&str]| {
        let json = ok_json(&[&["inspect", s(&urdf), "--json"][..], flags].concat());
        let v = |k: &str| -> Vec<f64> {
            json["bounds"][k]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        (v("min"), v("max"), json["warnings"].clone())
    };
    let (min, max, warnings) = bounds(&[]);
    assert_eq!((min, max), (vec![0.0, 0.0, 1.0], vec![0.01, 0.02, 1.03]));
    let w = warnings[0].as_str().unwrap();
    assert!(
        w.contains("1 COLLADA mesh declares Y_UP") && w.contains("--collada-up-axis honor"),
        "{w}"
    );
    let (min, max, warnings) = bounds(&["--collada-up-axis", "honor"]);
    assert_eq!((min, max), (vec![0.0, -0.03, 1.0], vec![0.01, 0.0, 1.02]));
    assert_eq!(warnings, serde_json::json!([]));
    let e = one_line_error(&armature(&["inspect", s(&urdf), "--collada-up-axis", "up"]));
    assert!(e.contains("rviz") && e.contains("honor"), "{e}");
}

#[test]
fn a_missing_package_is_one_line_and_nothing_to_draw_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut links = String::new();
    for i in 0..34 {
        links.push_str(&format!(
            r#"<link name="l{i}"><visual><geometry><mesh filename="package://solo_description/m{i}.stl"/></geometry></visual>
              <collision><geometry><mesh filename="package://solo_description/c{i}.stl"/></geometry></collision></link>
              <joint name="j{i}" type="fixed"><parent link="base"/><child link="l{i}"/></joint>"#
        ));
    }
    let urdf = dir.path().join("solo.urdf");
    std::fs::write(
        &urdf,
        format!(r#"<robot name="solo"><link name="base"/>{links}</robot>"#),
    )
    .unwrap();
    let png = dir.path().join("solo.png");
    let out = Command::new(env!("CARGO_BIN_EXE_armature"))
        .args(["render", s(&urdf), "-o", s(&png)])
        .env_remove("ROS_PACKAGE_PATH")
        .output()
        .unwrap();
    let e = one_line_error(&out);
    assert!(e.contains("nothing to draw"), "{e}");
    let err = stderr(&out);
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning: ")).collect();
    assert_eq!(
        warnings,
        [
            "warning: 34 meshes of package `solo_description` not found: pass --package solo_description=DIR or set ROS_PACKAGE_PATH"
        ],
        "{err}"
    );
    assert!(!png.exists(), "no blank image");
}

#[test]
fn a_trajectory_with_a_byte_order_mark_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("t.csv");
    std::fs::write(&csv, "\u{feff}time,alpha\n0,0\n1,0.5\n").unwrap();
    let png = dir.path().join("t.png");
    let out = armature(&[
        "render",
        s(&robot_ron()),
        "--trajectory",
        s(&csv),
        "--time",
        "1",
        "-o",
        s(&png),
        "--size",
        "32x24",
        "--samples",
        "1",
    ]);
    if skip_without_adapter(&out) {
        return;
    }
    assert!(out.status.success(), "{}", stderr(&out));
}

/// `convert model.xml out.ron --qpos …` with a qpos outside a joint's range (which MuJoCo
/// allows) writes a RON file that loads back at that pose, with a warning for the joint.
#[test]
fn an_mjcf_qpos_outside_a_range_converts_to_ron_and_loads_back() {
    let dir = tempfile::tempdir().unwrap();
    let xml = dir.path().join("arm.xml");
    std::fs::write(
        &xml,
        r#"<mujoco><worldbody><body name="arm"><joint name="hinge" axis="0 0 1" range="-30 30" limited="true"/>
          <geom type="box" size=".1 .2 .3"/><body name="tip" pos="1 0 0"><geom type="sphere" size=".1"/></body></body>
        </worldbody></mujoco>"#,
    )
    .unwrap();
    let ron = dir.path().join("arm.ron");
    ok(&["convert", s(&xml), s(&ron), "--qpos", "[1.0]"]);
    let out = ok(&["inspect", "--json", s(&ron)]);
    let doc: Value = serde_json::from_slice(&out.stdout).unwrap();
    let hinge = doc["joints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|j| j["name"] == "hinge")
        .unwrap();
    assert_eq!(hinge["position"][0].as_f64(), Some(1.0), "{hinge}");
    let warnings = doc["warnings"].to_string();
    assert!(
        warnings.contains("its position 1 lies outside its limits"),
        "{warnings}"
    );
    // The tip is where MuJoCo puts it: 1 m along the arm turned by 1 rad.
    let tip = ok_json(&["inspect", "--json", s(&xml), "--qpos", "[1.0]"]);
    let world = |d: &Value| -> Vec<f64> {
        let tip = d["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|n| n["name"] == "tip");
        let m = tip.unwrap()["world"].as_array().unwrap().clone();
        m.iter().map(|v| v.as_f64().unwrap()).collect()
    };
    let (a, b) = (world(&doc), world(&tip));
    assert!(
        a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-6),
        "{a:?} vs {b:?}"
    );
    assert!(
        (a[12] - 1f64.cos()).abs() < 1e-6 && (a[13] - 1f64.sin()).abs() < 1e-6,
        "{a:?}"
    );
}
