//! `armature inspect` on RON and URDF files with `--joints`, `armature convert` round
//! trips, and error exit codes.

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

fn fails(args: &[&str], needle: &str) {
    armature_testdata::error_line(&armature(args), needle);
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
    // Its COLLADA visuals load: no warning, every link with a visual draws a mesh.
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(!by_name(&json, "base_link")["mesh"].is_null());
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

/// A two-link arm whose forearm mesh is `package://parts/m.stl`, 1 m above the base
/// along z; `j1` (revolute about z, ±1) and `m` (mimics `j1` ×−2).
const PKG_ARM: &str = "<robot name='arm'>
  <link name='base'/>
  <link name='fore'><visual><geometry><mesh filename='package://parts/m.stl'/></geometry></visual></link>
  <link name='tip'/>
  <joint name='j1' type='revolute'><parent link='base'/><child link='fore'/>
    <origin xyz='0 0 1'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint>
  <joint name='m' type='revolute'><parent link='fore'/><child link='tip'/>
    <axis xyz='0 0 1'/><limit lower='-3' upper='3' effort='1' velocity='1'/><mimic joint='j1' multiplier='-2'/></joint>
</robot>";

/// The arm in `robot/`, its mesh in a package folder `parts/` elsewhere.
fn pkg_arm(tmp: &Path) -> (String, String) {
    let robot = tmp.join("robot");
    let parts = tmp.join("elsewhere/parts");
    std::fs::create_dir_all(&robot).unwrap();
    std::fs::create_dir_all(&parts).unwrap();
    std::fs::write(
        parts.join("m.stl"),
        armature_testdata::stl_triangle([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
    )
    .unwrap();
    let urdf = robot.join("arm.urdf");
    std::fs::write(&urdf, PKG_ARM).unwrap();
    (
        urdf.to_str().unwrap().to_owned(),
        format!("parts={}", parts.display()),
    )
}

#[test]
fn package_flags_resolve_meshes_and_quiet_silences_the_warning() {
    let tmp = tempfile::tempdir().unwrap();
    let (urdf, package) = pkg_arm(tmp.path());
    // Without --package: the mesh is skipped with a warning naming the flag (on stderr;
    // with --json in the object's list instead).
    let out = armature(&["inspect", &urdf]);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning:") && err.contains("--package parts=DIR"),
        "{err}"
    );
    let out = armature(&["inspect", &urdf, "--json"]);
    assert!(out.status.success());
    let json: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(by_name(&json, "fore")["mesh"].is_null());
    assert!(
        json["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("--package parts=DIR")),
        "{json}"
    );
    // --quiet: no line on stderr.
    let out = armature(&["inspect", &urdf, "--quiet"]);
    assert!(out.status.success());
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // --package: resolved, drawn, no warning; on every subcommand that reads files.
    let out = armature(&["inspect", &urdf, "--json", "--package", &package]);
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(by_name(&json, "fore")["mesh"], 0);
    let glb = tmp.path().join("arm.glb");
    let out = armature(&[
        "convert",
        &urdf,
        glb.to_str().unwrap(),
        "--package",
        &package,
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    // The only warnings: glTF has no joints.
    assert!(out.status.success(), "{err}");
    assert!(
        err.lines()
            .filter(|l| l.starts_with("warning:"))
            .all(|l| l.contains("glTF has no joints")),
        "{err}"
    );
    let json = ok_json(&["inspect", glb.to_str().unwrap(), "--json"]);
    assert_eq!(by_name(&json, "fore")["mesh"], 0);
    // A bad flag is a usage error naming the form.
    fails(&["inspect", &urdf, "--package", "parts"], "NAME=DIR");
}

#[test]
fn inspect_lists_the_joints_in_the_tree_and_in_json() {
    let tmp = tempfile::tempdir().unwrap();
    let (urdf, package) = pkg_arm(tmp.path());
    let args = [
        "inspect",
        urdf.as_str(),
        "--package",
        &package,
        "--joints",
        r#"{"j1": 0.5}"#,
    ];
    let json = ok_json(&[&args[..], &["--json"]].concat());
    let joints = json["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 2);
    let j1 = &joints[0];
    assert_eq!(j1["name"], "j1");
    assert_eq!(j1["type"], "revolute");
    assert_eq!(j1["axis"], serde_json::json!([0.0, 0.0, 1.0]));
    assert_eq!(
        (j1["lower"].as_f64(), j1["upper"].as_f64()),
        (Some(-1.0), Some(1.0))
    );
    assert_eq!(j1["position"], serde_json::json!([0.5]));
    assert!(j1["mimic"].is_null());
    // Parent and child are node indices of "nodes".
    let index = |name: &str| by_name(&json, name)["index"].clone();
    assert_eq!(j1["parent"], index("base"));
    assert_eq!(j1["child"], index("fore"));
    let m = &joints[1];
    assert_eq!(m["mimic"]["joint"], "j1");
    assert_eq!(m["mimic"]["multiplier"], -2.0);
    assert_eq!(m["position"], serde_json::json!([-1.0]));
    assert_eq!(
        (m["parent"].clone(), m["child"].clone()),
        (index("fore"), index("tip"))
    );
    // The tree: one note per joint.
    let out = armature(&args);
    let tree = String::from_utf8_lossy(&out.stdout);
    assert!(
        tree.contains(r#"joint "j1" (revolute, axis (0, 0, 1), [-1, 1], q 0.5)"#),
        "{tree}"
    );
    assert!(
        tree.contains(r#"joint "m" (revolute, axis (0, 0, 1), [-3, 3], q -1, mimics j1 ×-2 +0)"#),
        "{tree}"
    );
}

#[test]
fn convert_urdf_to_gltf_stands_it_upright_unless_z_up_and_says_what_it_wrote() {
    let tmp = tempfile::tempdir().unwrap();
    let (urdf, package) = pkg_arm(tmp.path());
    let fore_world = |file: &str| {
        let json = ok_json(&["inspect", file, "--json"]);
        world(by_name(&json, "fore"))[12..15].to_vec()
    };
    for (flags, up) in [
        (&[][..], [0.0, 1.0, 0.0]),
        (&["--z-up"][..], [0.0, 0.0, 1.0]),
    ] {
        let glb = tmp.path().join("arm.glb");
        let glb = glb.to_str().unwrap();
        let out = armature(&[&["convert", &urdf, glb, "--package", &package][..], flags].concat());
        assert!(out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        let last = err.lines().last().unwrap_or("");
        assert_eq!(last, format!("wrote {glb} (3 nodes, 1 mesh)"), "{flags:?}");
        // The forearm lies 1 m above the base: +y in glTF, +z with --z-up.
        assert!(
            close(&fore_world(glb), &up, 1e-6),
            "{flags:?}: {:?}",
            fore_world(glb)
        );
    }
}

/// A COLLADA part in centimetres, z up: one triangle 100 units along x and z.
const PART_DAE: &str = r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><created>2020-01-01T00:00:00</created><modified>2020-01-01T00:00:00</modified>
    <unit name="centimeter" meter="0.01"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 100 0 0 0 0 100</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##;

#[test]
fn mesh_files_open_on_their_own() {
    let tmp = tempfile::tempdir().unwrap();
    let t = |n: &str| tmp.path().join(n).to_str().unwrap().to_owned();
    std::fs::write(t("part.dae"), PART_DAE).unwrap();
    std::fs::write(
        t("part.stl"),
        armature_testdata::stl_triangle([[0., 0., 0.], [1., 0., 0.], [0., 0., 1.]]),
    )
    .unwrap();
    std::fs::write(
        t("part.obj"),
        "mtllib part.mtl\nv 0 0 0\nv 1 0 0\nv 0 0 1\nusemtl red\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(t("part.mtl"), "newmtl red\nKd 1 0 0\n").unwrap();
    for (file, format) in [
        ("part.dae", "collada"),
        ("part.stl", "stl"),
        ("part.obj", "obj"),
    ] {
        let json = ok_json(&["inspect", &t(file), "--json"]);
        assert_eq!(json["format"], format);
        assert_eq!(json["nodes"][0]["name"], "part");
        assert_eq!(json["nodes"][0]["mesh"], 0);
        assert!(json["warnings"].as_array().unwrap().is_empty(), "{json}");
        // Converted to glTF; the positions survive (COLLADA in y-up metres).
        let glb = t(&format!("{format}.glb"));
        let out = armature(&["convert", &t(file), &glb]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            String::from_utf8_lossy(&out.stderr)
                .starts_with(&format!("wrote {glb} (1 node, 1 mesh)"))
        );
        let doc = gltf_positions(&glb);
        let want: Vec<[f32; 3]> = if format == "collada" {
            // cm → m, z up → y up: (1, 0, 0) and (0, 1, 0) metres.
            vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]
        } else {
            vec![[0., 0., 0.], [1., 0., 0.], [0., 0., 1.]]
        };
        assert_eq!(doc.len(), 3, "{format}");
        for (g, w) in doc.iter().zip(&want) {
            assert!(
                g.iter().zip(w).all(|(a, b)| (a - b).abs() < 1e-6),
                "{format}: {doc:?}"
            );
        }
    }
    // Named by a bare file name from its own folder, the OBJ still reads its `mtllib`
    // (the folder of `part.obj` is the empty path, which is the current folder).
    let json = armature_cli!()
        .current_dir(tmp.path())
        .json(["inspect", "part.obj", "--json"]);
    assert!(json["warnings"].as_array().unwrap().is_empty(), "{json}");
    assert_eq!(
        json["materials"].as_array().map(Vec::len),
        Some(1),
        "{json}"
    );
    // A malformed mesh is one error line.
    std::fs::write(t("bad.dae"), "<COLLADA version='1.4.1'><nope/></COLLADA>").unwrap();
    fails(&["inspect", &t("bad.dae")], "COLLADA mesh");
}

/// The positions of the first primitive of a written .glb, read back by the loader.
fn gltf_positions(glb: &str) -> Vec<[f32; 3]> {
    let loaded = armature_loader::load(glb, &armature_loader::LoadOptions::default()).unwrap();
    let mesh = loaded.scene.assets.meshes.iter().next().unwrap().1;
    mesh.primitives[0]
        .positions
        .iter()
        .map(|v| v.to_array())
        .collect()
}

#[test]
fn convert_urdf_to_ron_keeps_shapes_and_refers_to_mesh_files() {
    let tmp = tempfile::tempdir().unwrap();
    // Outputs in a folder beside the package (not above it).
    std::fs::create_dir(tmp.path().join("out")).unwrap();
    let t = |n: &str| tmp.path().join("out").join(n).to_str().unwrap().to_owned();
    // Inside the package: the RON beside the URDF refers to the mesh by relative path.
    let pkg = tmp.path().join("pkg");
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    std::fs::write(
        pkg.join("meshes/m.stl"),
        armature_testdata::stl_triangle([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]),
    )
    .unwrap();
    std::fs::write(
        pkg.join("r.urdf"),
        "<robot name='r'><link name='a'>
          <visual><geometry><box size='1 2 3'/></geometry></visual>
          <visual><origin xyz='0 0 1'/><geometry><mesh filename='meshes/m.stl' scale='2 2 2'/></geometry></visual>
        </link></robot>",
    )
    .unwrap();
    let urdf = pkg.join("r.urdf");
    let urdf = urdf.to_str().unwrap();
    let inside = pkg.join("r.ron");
    let out = armature(&["convert", urdf, inside.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&inside).unwrap();
    assert!(
        text.contains("Box(") && text.contains("File(") && text.contains("path: \"meshes/m.stl\""),
        "{text}"
    );
    assert!(
        !text.contains("positions") && !pkg.join("r_meshes").exists(),
        "{text}"
    );
    // Elsewhere: the mesh is copied beside the RON, which loads from there.
    let out = armature(&["convert", urdf, &t("away.ron")]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(t("away.ron")).unwrap();
    assert!(text.contains("path: \"away_meshes/m.stl\""), "{text}");
    assert!(tmp.path().join("out/away_meshes/m.stl").is_file());
    // --embed: the vertices instead.
    let out = armature(&["convert", urdf, &t("embedded.ron"), "--embed"]);
    assert!(out.status.success());
    let embedded = std::fs::read_to_string(t("embedded.ron")).unwrap();
    assert!(embedded.contains("positions") && !embedded.contains("File("));
    // All three draw the same: the URDF's vertices, as inspect and convert read them.
    let reference = ok_json(&["inspect", urdf, "--json"]);
    for ron in [
        inside.to_str().unwrap().to_owned(),
        t("away.ron"),
        t("embedded.ron"),
    ] {
        let json = ok_json(&["inspect", &ron, "--json"]);
        assert!(
            json["warnings"].as_array().unwrap().is_empty(),
            "{ron}: {json}"
        );
        assert_eq!(json["nodes"][0]["mesh"], 0, "{ron}");
        assert!(close(
            &world(&json["nodes"][0]),
            &world(&reference["nodes"][0]),
            0.0
        ));
        let glb = format!("{ron}.glb");
        assert!(
            armature(&["convert", &ron, &glb, "--quiet"])
                .status
                .success()
        );
        let mut got = gltf_positions(&glb);
        got.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let glb_ref = t("reference.glb");
        assert!(
            armature(&["convert", urdf, &glb_ref, "--z-up", "--quiet"])
                .status
                .success()
        );
        let mut want = gltf_positions(&glb_ref);
        want.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(got, want, "{ron}");
    }
}
