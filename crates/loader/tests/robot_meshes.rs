//! The sample robots whose visuals are COLLADA (UR5, Panda, iCub, Romeo) load their
//! visual meshes, and their world-space bounds agree with yourdfpy's (trimesh) within
//! 1 mm at the same joint configurations (fixtures/robot_bounds.json, made by
//! fixtures/robot_bounds.py).

use armature_kinematics::{self as kinematics, Joint};
use armature_loader::urdf::{self, UrdfOptions};
use armature_scenegraph::glam::Vec3;
use armature_scenegraph::{MeshRef, NodeId, Scene};
use serde_json::Value;

fn fixture() -> Value {
    let text = include_str!("fixtures/robot_bounds.json");
    serde_json::from_str(text).unwrap()
}

/// The exact box around every vertex of every drawn mesh, in world space.
fn world_bounds(scene: &Scene) -> (Vec3, Vec3) {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for (id, MeshRef(m)) in scene.iter::<MeshRef>() {
        let world = scene.world(id).unwrap();
        for p in &scene.assets.meshes[*m].primitives {
            for v in &p.positions {
                let w = world.transform_point3(*v);
                lo = lo.min(w);
                hi = hi.max(w);
            }
        }
    }
    (lo, hi)
}

fn triangles(scene: &Scene) -> usize {
    scene
        .iter::<MeshRef>()
        .flat_map(|(_, MeshRef(m))| &scene.assets.meshes[*m].primitives)
        .map(|p| p.indices.as_ref().map_or(p.positions.len(), Vec::len) / 3)
        .sum()
}

/// Sets the leaders' positions by name (mimic joints follow).
fn pose(scene: &mut Scene, joints: &serde_json::Map<String, Value>) {
    let mut writes: Vec<(NodeId, Vec<f32>)> = Vec::new();
    for (name, v) in joints {
        let node = kinematics::find_joint(scene, name).unwrap_or_else(|| panic!("{name}"));
        if scene.get::<Joint>(node).unwrap().mimic().is_some() {
            continue;
        }
        writes.push((node, vec![v.as_f64().unwrap() as f32]));
    }
    let values: Vec<(NodeId, &[f32])> = writes.iter().map(|(n, v)| (*n, v.as_slice())).collect();
    kinematics::set_joint_positions(scene, &values).unwrap();
    scene.update();
}

#[test]
fn collada_robots_draw_their_visuals_within_a_millimetre_of_yourdfpy() {
    let Some(dir) = armature_testdata::urdf_samples() else {
        return;
    };
    let fixture = fixture();
    let mut failures = Vec::new();
    for (name, entry) in fixture["robots"].as_object().unwrap() {
        let path = dir.join(entry["urdf"].as_str().unwrap());
        let mut robot = urdf::load(&path, &UrdfOptions::default()).unwrap();
        // Every visual loads: no fallback to collision geometry, no warning but iCub's
        // hint that its meshes declare Y_UP (drawn raw, as RViz and yourdfpy do).
        // (Joints whose zero is outside their limits are told too: not about meshes.)
        let hints = usize::from(name == "icub");
        let meshes: Vec<&String> = robot
            .warnings
            .iter()
            .filter(|w| !w.starts_with("joint "))
            .collect();
        assert_eq!(meshes.len(), hints, "{name}: {meshes:#?}");
        assert!(
            meshes.iter().all(|w| w.contains("--collada-up-axis honor")),
            "{name}: {meshes:#?}"
        );
        // The same triangles as trimesh (COLLADA polygons fanned into triangles).
        assert_eq!(
            triangles(&robot.scene),
            entry["visual_faces"].as_u64().unwrap() as usize,
            "{name}"
        );
        for (config, want) in entry["configurations"].as_object().unwrap() {
            // Imported at q = 0 (also where that is outside a limit, as in iCub).
            robot = urdf::load(&path, &UrdfOptions::default()).unwrap();
            pose(&mut robot.scene, want["joints"].as_object().unwrap());
            let (lo, hi) = world_bounds(&robot.scene);
            let f = |k: &str| {
                let a: Vec<f32> = want[k]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap() as f32)
                    .collect();
                Vec3::new(a[0], a[1], a[2])
            };
            let (wlo, whi) = (f("min"), f("max"));
            let err = (lo - wlo).abs().max((hi - whi).abs()).max_element();
            if err >= 1e-3 {
                failures.push(format!(
                    "{name} at {config}: [{lo}, {hi}] vs yourdfpy [{wlo}, {whi}]: {err} m"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Romeo's collision meshes are missing from the samples: with the visuals loaded they
/// are not needed (nor told about, issue 21); drawn (`collision`), each is reported as a
/// missing file — the package resolved — with the flag that names a package folder.
#[test]
fn a_missing_mesh_file_is_reported_as_missing_not_as_a_missing_package() {
    let Some(dir) = armature_testdata::urdf_samples() else {
        return;
    };
    let romeo = dir.join("romeo/robots/romeo_description/urdf");
    let text = std::fs::read_to_string(romeo.join("romeo.urdf")).unwrap();
    let quiet = urdf::from_str(&text, Some(&romeo), &UrdfOptions::default()).unwrap();
    assert!(
        !quiet.warnings.iter().any(|w| w.contains("collision")),
        "{:#?}",
        quiet.warnings
    );
    let mut opts = UrdfOptions::default();
    opts.load.collision = true;
    let robot = urdf::from_str(&text, Some(&romeo), &opts).unwrap();
    let missing: Vec<&String> = robot
        .warnings
        .iter()
        .filter(|w| w.contains("collision") && w.contains(".dae"))
        .collect();
    assert!(!missing.is_empty(), "{:#?}", robot.warnings);
    for w in &missing {
        assert!(w.contains("does not exist"), "{w}");
        assert!(!w.contains("not found inside the root"), "{w}");
        assert!(w.contains("--package example-robot-data=DIR"), "{w}");
    }
}

/// Every drawn vertex in world space, node by node in pre-order.
fn world_vertices(scene: &Scene) -> Vec<Vec3> {
    let mut out = Vec::new();
    for id in scene.iter_pre_order() {
        let (Ok(MeshRef(m)), Ok(world)) = (scene.get::<MeshRef>(id), scene.world(id)) else {
            continue;
        };
        for p in &scene.assets.meshes[*m].primitives {
            out.extend(p.positions.iter().map(|v| world.transform_point3(*v)));
        }
    }
    out
}

fn assert_same_vertices(a: &Scene, b: &Scene, what: &str) {
    let (va, vb) = (world_vertices(a), world_vertices(b));
    assert_eq!(va.len(), vb.len(), "{what}");
    let worst = va
        .iter()
        .zip(&vb)
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-5, "{what}: {worst}");
}

/// URDF → RON keeps shapes as shapes and mesh files as references: small text, the
/// same vertices when loaded back.
#[test]
fn urdf_links_save_as_ron_parts_and_load_back_the_same() {
    use armature_loader::ron;
    let Some(dir) = armature_testdata::urdf_samples() else {
        return;
    };
    // Shapes only: no vertex lists at all.
    let zoo = urdf::load(
        dir.join("synthetic/joint_zoo.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap();
    let text = ron::to_string(&zoo.scene).unwrap().text;
    assert!(text.contains("Parts(") && text.contains("Box(") && text.contains("Cylinder("));
    assert!(!text.contains("positions"), "{text}");
    assert!(text.len() < 20_000, "{} bytes", text.len());
    let back = ron::from_str(&text, None, &Default::default()).unwrap();
    assert_same_vertices(&zoo.scene, &back.scene, "joint_zoo");

    // Mesh files outside the RON file's folder are copied beside it.
    let tmp = tempfile::tempdir().unwrap();
    let mut solo = urdf::load(
        dir.join("solo12/robots/solo_description/robots/solo12.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap();
    let out = tmp.path().join("solo.ron");
    // Without references (to_string has no folder): the vertices are written.
    assert!(
        ron::to_string(&solo.scene)
            .unwrap()
            .text
            .contains("positions")
    );
    let copies = ron::reference_mesh_files(&mut solo.scene, &out).unwrap();
    assert!(!copies.is_empty());
    assert!(
        copies
            .iter()
            .all(|c| c.starts_with(tmp.path().join("solo_meshes")))
    );
    ron::save(&solo.scene, &out).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("File(") && text.contains("\"solo_meshes/") && !text.contains("positions")
    );
    let back = armature_loader::load(&out, &Default::default()).unwrap();
    assert!(back.warnings.is_empty(), "{:?}", back.warnings);
    assert_same_vertices(&solo.scene, &back.scene, "solo12");
    // Saved again beside the copies, the references stay relative and nothing is copied.
    let mut reloaded = back.scene;
    let again = tmp.path().join("again.ron");
    assert!(
        ron::reference_mesh_files(&mut reloaded, &again)
            .unwrap()
            .is_empty()
    );
    ron::save(&reloaded, &again).unwrap();
    let text2 = std::fs::read_to_string(&again).unwrap();
    assert_eq!(text2, text);
}

/// A RON file's mesh files follow the trust policy like its glTF files.
#[test]
fn ron_mesh_files_outside_the_root_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let inner = tmp.path().join("scene");
    std::fs::create_dir(&inner).unwrap();
    for (mesh, needle) in [
        ("File(path: \"../outside.stl\")", "outside the root"),
        (
            "Parts([(mesh: File(path: \"/etc/passwd.stl\"))])",
            "absolute",
        ),
        ("File(path: \"package://p/x.stl\")", "package://"),
    ] {
        std::fs::write(tmp.path().join("outside.stl"), b"solid x\nendsolid x\n").unwrap();
        let ron = inner.join("s.ron");
        std::fs::write(
            &ron,
            format!("(version: 1, nodes: [(name: \"n\", mesh: {mesh})])"),
        )
        .unwrap();
        let err = armature_loader::load(&ron, &Default::default()).unwrap_err();
        assert!(err.to_string().contains(needle), "{mesh}: {err}");
    }
}

#[test]
fn a_mesh_files_own_warnings_reach_the_urdf_import() {
    // An OBJ visual whose material library is missing: the mesh still loads, and the
    // OBJ reader's warning names the library and the mesh file (once, though two links
    // use the mesh).
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("part.obj"),
        "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
    )
    .unwrap();
    let urdf = r#"<robot name="r">
  <link name="a"><visual><geometry><mesh filename="part.obj"/></geometry></visual></link>
  <link name="b"><visual><geometry><mesh filename="part.obj"/></geometry></visual></link>
  <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
</robot>"#;
    let robot = urdf::from_str(urdf, Some(tmp.path()), &UrdfOptions::default()).unwrap();
    let about: Vec<&String> = robot
        .warnings
        .iter()
        .filter(|w| w.contains("gone.mtl"))
        .collect();
    assert_eq!(about.len(), 1, "{:#?}", robot.warnings);
    assert!(about[0].contains("part.obj"), "{}", about[0]);
    assert_eq!(triangles(&robot.scene), 2);
}
