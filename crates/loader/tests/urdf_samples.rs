//! Every URDF in ../shared/urdf-samples imports with the right joints, and every link's
//! world pose matches Pinocchio's (expected/*.json, four configurations per robot).

use std::path::{Path, PathBuf};

use armature_kinematics::{Joint, JointKind};
use armature_loader::urdf::{self, UrdfError, UrdfOptions};
use armature_scenegraph::glam::{Affine3A, Mat4, Vec3};
use armature_scenegraph::{Mesh, MeshRef};
use serde_json::Value;

fn expected_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.join("expected")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "json") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

fn f(v: &Value) -> f32 {
    v.as_f64().unwrap() as f32
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

fn no_meshes() -> UrdfOptions {
    UrdfOptions {
        load_meshes: false,
        ..Default::default()
    }
}

#[test]
fn every_sample_matches_pinocchio_in_every_configuration() {
    let Some(dir) = armature_testdata::urdf_samples() else {
        return;
    };
    let files = expected_files(&dir);
    assert!(
        files.len() >= 32,
        "expected 4 configurations × 8 URDFs, found {}",
        files.len()
    );
    let mut checked_links = 0;
    for file in &files {
        let exp: Value = serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
        let urdf_path = dir.join(exp["urdf"].as_str().unwrap());
        let imported = urdf::load(&urdf_path, &no_meshes())
            .unwrap_or_else(|e| panic!("{}: {e}", urdf_path.display()));
        let scene = &imported.scene;
        let mut robot = imported.robot().unwrap();
        let ctx = file.file_name().unwrap().to_string_lossy().into_owned();

        // Joints: count, types, axes, limits, mimic relations.
        let joints = exp["joints"].as_array().unwrap();
        let links = exp["links"].as_array().unwrap();
        assert_eq!(robot.joints().len(), joints.len(), "{ctx}: movable joints");
        assert_eq!(scene.node_count(), links.len(), "{ctx}: one node per link");
        let fixed = scene
            .iter::<Joint>()
            .filter(|(_, j)| j.kind() == JointKind::Fixed)
            .count();
        assert_eq!(
            fixed,
            links.len() - exp["root_links"].as_array().unwrap().len() - joints.len(),
            "{ctx}: fixed joints"
        );
        let q_len: usize = joints
            .iter()
            .filter(|j| j["mimic"].is_null())
            .map(|j| j["nq"].as_u64().unwrap() as usize)
            .sum();
        assert_eq!(
            robot.position_len(),
            q_len,
            "{ctx}: independent position values"
        );
        for j in joints {
            let name = j["name"].as_str().unwrap();
            let node = imported.joints[name];
            let joint = scene.get::<Joint>(node).unwrap();
            assert_eq!(
                joint.kind().name(),
                j["type"].as_str().unwrap(),
                "{ctx}: {name} type"
            );
            assert_eq!(
                scene.name(node).unwrap(),
                j["child"].as_str(),
                "{ctx}: {name} child link"
            );
            let parent = scene.parent(node).unwrap().unwrap();
            assert_eq!(
                scene.name(parent).unwrap(),
                j["parent"].as_str(),
                "{ctx}: {name} parent link"
            );
            if joint.kind().uses_axis() {
                let a: Vec<f32> = j["axis"].as_array().unwrap().iter().map(f).collect();
                let a = Vec3::new(a[0], a[1], a[2]).normalize();
                assert!(
                    joint.axis().abs_diff_eq(a, 1e-6),
                    "{ctx}: {name} axis {} vs {a}",
                    joint.axis()
                );
            }
            match (j["lower"].as_f64(), j["upper"].as_f64()) {
                (Some(lo), Some(hi)) => {
                    let l = joint
                        .limits()
                        .unwrap_or_else(|| panic!("{ctx}: {name} has no limits"));
                    assert!(
                        close(l.lower, lo as f32, 1e-6) && close(l.upper, hi as f32, 1e-6),
                        "{ctx}: {name} limits"
                    );
                }
                _ => assert!(
                    joint.limits().is_none(),
                    "{ctx}: {name} should have no limits"
                ),
            }
            match j["mimic"].as_object() {
                None => assert!(joint.mimic().is_none(), "{ctx}: {name} is no mimic joint"),
                Some(m) => {
                    let mm = joint
                        .mimic()
                        .unwrap_or_else(|| panic!("{ctx}: {name} should mimic"));
                    let leader = scene.get::<Joint>(mm.leader).unwrap();
                    assert_eq!(
                        leader.name(),
                        m["joint"].as_str().unwrap(),
                        "{ctx}: {name} leader"
                    );
                    assert_eq!(
                        mm.multiplier,
                        f(&m["multiplier"]),
                        "{ctx}: {name} multiplier"
                    );
                    assert_eq!(mm.offset, f(&m["offset"]), "{ctx}: {name} offset");
                }
            }
        }

        // Positions by name (mimic joints follow their leaders).
        let q_by_name = exp["q_by_name"].as_object().unwrap();
        let mut q = robot.positions().to_vec();
        for j in joints.iter().filter(|j| j["mimic"].is_null()) {
            let name = j["name"].as_str().unwrap();
            let values: Vec<f32> = match &q_by_name[name] {
                Value::Array(a) => a.iter().map(f).collect(),
                v => vec![f(v)],
            };
            let i = robot.joints()[robot.joint(name).unwrap()].q_index.unwrap();
            q[i..i + values.len()].copy_from_slice(&values);
        }
        if ctx.contains(".zero.") {
            // All zeros: outside some limits (iCub's elbows start at 0.096 rad).
            robot.set_positions_unchecked(&q).unwrap();
        } else {
            // Random configurations within the limits: the checked setter accepts them.
            robot
                .set_positions(&q)
                .unwrap_or_else(|e| panic!("{ctx}: {e}"));
        }
        for j in joints.iter().filter(|j| !j["mimic"].is_null()) {
            let name = j["name"].as_str().unwrap();
            let got = robot.joint_position(robot.joint(name).unwrap()).unwrap()[0];
            assert!(
                close(got, f(&q_by_name[name]), 1e-5),
                "{ctx}: mimic {name}: {got}"
            );
        }

        // World poses of every link, by FK and through the scene.
        let poses = robot.forward_kinematics().to_vec();
        let mut scene = imported.scene;
        robot.apply(&mut scene).unwrap();
        scene.update();
        for l in links {
            let name = l["name"].as_str().unwrap();
            let li = robot
                .link(name)
                .unwrap_or_else(|| panic!("{ctx}: no link {name}"));
            let cols: Vec<f32> = l["world"].as_array().unwrap().iter().map(f).collect();
            let expected = Affine3A::from_mat4(Mat4::from_cols_slice(&cols));
            let got = Mat4::from(poses[li]).to_cols_array();
            for k in 0..16 {
                assert!(
                    close(got[k], cols[k], 1e-5),
                    "{ctx}: link {name} entry {k}: {} vs {}",
                    got[k],
                    cols[k]
                );
            }
            let via_scene = scene.world(robot.links()[li].node).unwrap();
            assert!(
                via_scene.abs_diff_eq(expected, 2e-5),
                "{ctx}: link {name} through the scene"
            );
            match l["parent"].as_str() {
                Some(p) => assert_eq!(
                    robot.links()[robot.links()[li].parent.unwrap()]
                        .name
                        .as_deref(),
                    Some(p)
                ),
                None => assert!(robot.links()[li].parent.is_none()),
            }
            checked_links += 1;
        }
    }
    assert!(checked_links > 1000, "{checked_links}");
}

#[test]
fn collada_and_stl_meshes_load_without_warnings() {
    let Some(dir) = armature_testdata::urdf_samples() else {
        return;
    };
    // UR5: visual meshes are COLLADA, drawn (robot_meshes.rs checks their bounds).
    let ur5 = urdf::load(
        dir.join("ur5/robots/ur_description/urdf/ur5_robot.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap();
    assert!(ur5.warnings.is_empty(), "{:?}", ur5.warnings);
    assert_eq!(ur5.scene.iter::<MeshRef>().count(), 7);
    // Solo12: STL meshes through package:// paths.
    let solo = urdf::load(
        dir.join("solo12/robots/solo_description/robots/solo12.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap();
    assert!(solo.warnings.is_empty(), "{:?}", solo.warnings);
    let with_mesh = solo.scene.iter::<MeshRef>().count();
    assert!(with_mesh >= 13, "{with_mesh} links with meshes");
    for (_, m) in solo.scene.iter::<MeshRef>() {
        let mesh: &Mesh = &solo.scene.assets.meshes[m.0];
        for p in &mesh.primitives {
            p.validate().unwrap();
            assert!(p.element_count() >= 3);
        }
    }
    // The synthetic file's primitives: a cylinder of radius 0.02, length 0.3 along z,
    // lifted 0.15: it spans z 0..0.3 in the link frame.
    let zoo = urdf::load(
        dir.join("synthetic/joint_zoo.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap();
    let arm1 = zoo.links["arm1"];
    let mesh = &zoo.scene.assets.meshes[zoo.scene.get::<MeshRef>(arm1).unwrap().0];
    let b = mesh.bounds().unwrap();
    assert!(
        b.min.abs_diff_eq(Vec3::new(-0.02, -0.02, 0.0), 1e-5)
            && b.max.abs_diff_eq(Vec3::new(0.02, 0.02, 0.3), 1e-5),
        "{b:?}"
    );
    let base = &zoo.scene.assets.meshes[zoo.scene.get::<MeshRef>(zoo.links["base"]).unwrap().0];
    assert!(
        base.bounds()
            .unwrap()
            .max
            .abs_diff_eq(Vec3::new(0.1, 0.1, 0.05), 1e-6)
    );
}

#[test]
fn the_generic_loader_dispatches_urdf() {
    let Some(dir) = armature_testdata::urdf_samples() else {
        return;
    };
    let loaded =
        armature_loader::load(dir.join("synthetic/joint_zoo.urdf"), &Default::default()).unwrap();
    assert_eq!(loaded.format, armature_loader::Format::Urdf);
    assert_eq!(loaded.scene.node_count(), 11);
    assert_eq!(loaded.nodes.len(), 11);
}

fn import(text: &str) -> Result<urdf::Imported, UrdfError> {
    urdf::from_str(text, None, &UrdfOptions::default())
}

/// Which kind of [`UrdfError`] an import failed with; a kinematics error must carry the
/// [`KinematicsError`](armature_kinematics::KinematicsError) as its source.
#[derive(Debug, PartialEq, Eq)]
enum Kind {
    Parse,
    Structure,
    Joint,
    Kinematics,
    Other,
}

impl Kind {
    fn of(e: &UrdfError) -> Kind {
        let kinematics_source = std::error::Error::source(e)
            .is_some_and(|s| s.is::<armature_kinematics::KinematicsError>());
        match e {
            UrdfError::Parse { .. } => Kind::Parse,
            UrdfError::Structure { .. } => Kind::Structure,
            UrdfError::Joint { .. } => Kind::Joint,
            UrdfError::Kinematics { .. } if kinematics_source => Kind::Kinematics,
            _ => Kind::Other,
        }
    }
}

#[test]
fn malformed_files_are_clear_errors() {
    let cases = [
        ("<robot name='r'><link name='a'/>", "not a valid URDF", Kind::Parse),
        (
            "<robot name='r'><link name='a'/><joint name='j' type='fixed'><parent link='a'/><child link='b'/></joint></robot>",
            "\"b\", which does not exist",
            Kind::Structure,
        ),
        (
            "<robot name='r'><link name='a'/><link name='b'/><link name='c'/>
             <joint name='j1' type='fixed'><parent link='a'/><child link='c'/></joint>
             <joint name='j2' type='fixed'><parent link='b'/><child link='c'/></joint></robot>",
            "child of two joints",
            Kind::Structure,
        ),
        (
            "<robot name='r'><link name='a'/><link name='b'/>
             <joint name='j1' type='fixed'><parent link='a'/><child link='b'/></joint>
             <joint name='j2' type='fixed'><parent link='b'/><child link='a'/></joint></robot>",
            "cycle",
            Kind::Structure,
        ),
        (
            "<robot name='r'><link name='a'/><link name='b'/>
             <joint name='j' type='revolute'><parent link='a'/><child link='b'/><limit lower='0' upper='1' effort='1' velocity='1'/>
             <mimic joint='nope'/></joint></robot>",
            "mimics \"nope\"",
            Kind::Joint,
        ),
        (
            "<robot name='r'><link name='a'/><link name='b'/>
             <joint name='j' type='continuous'><parent link='a'/><child link='b'/><axis xyz='0 0 0'/></joint></robot>",
            "cannot be normalised",
            Kind::Kinematics,
        ),
        (
            "<robot name='r'><link name='a'/><link name='b'/>
             <joint name='j' type='revolute'><parent link='a'/><child link='b'/><limit lower='1' upper='-1' effort='1' velocity='1'/></joint></robot>",
            "lower limit is above",
            Kind::Kinematics,
        ),
    ];
    for (text, needle, kind) in cases {
        let e = import(text).map(|_| ()).unwrap_err();
        assert_eq!(Kind::of(&e), kind, "{e:?}");
        let e = e.to_string();
        assert!(e.contains(needle), "{e:?} should mention {needle:?}");
    }
    let missing = urdf::load("/nonexistent/robot.urdf", &UrdfOptions::default()).unwrap_err();
    assert!(matches!(missing, UrdfError::Io { .. }));
}

#[test]
fn missing_meshes_and_unresolved_packages_are_warnings() {
    let text = "<robot name='r'><link name='a'><visual><geometry><mesh filename='package://nowhere/m.stl'/></geometry></visual>
        <visual><geometry><mesh filename='missing.stl'/></geometry></visual>
        <visual><geometry><box size='1 2 3'/></geometry><material name='red'><color rgba='1 0 0 1'/></material></visual></link></robot>";
    let dir = std::env::temp_dir();
    let r = urdf::from_str(text, Some(&dir), &UrdfOptions::default()).unwrap();
    assert_eq!(r.warnings.len(), 2, "{:?}", r.warnings);
    // The missing file first, then (at the end, one line per package) the package.
    assert!(r.warnings[0].contains("missing.stl"));
    assert!(r.warnings[1].contains("1 mesh of package `nowhere` not found"));
    let mesh = &r.scene.assets.meshes[r.scene.get::<MeshRef>(r.root).unwrap().0];
    assert_eq!(mesh.primitives.len(), 1, "the box is still there");
    let mat = &r.scene.assets.materials[mesh.primitives[0].material.unwrap()];
    assert_eq!(mat.base_color.x, 1.0);
    assert_eq!(mat.base_color.y, 0.0);
}

#[test]
fn package_paths_resolve_inside_the_package_and_by_option() {
    let tmp = tempfile::tempdir().unwrap();
    let pkg = tmp.path().join("share/my_robot");
    std::fs::create_dir_all(pkg.join("urdf")).unwrap();
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    std::fs::write(pkg.join("meshes/m.stl"), b"").unwrap();
    let urdf_dir = pkg.join("urdf");
    let opts = UrdfOptions {
        use_ros_package_path: false,
        ..Default::default()
    };
    // Without a package.xml the trust root is the URDF's folder: the package folder
    // above it is not searched.
    let e = urdf::resolve_package("package://my_robot/meshes/m.stl", Some(&urdf_dir), &opts)
        .unwrap_err();
    assert!(e.contains("package \"my_robot\" not found"), "{e}");
    // With one, the package is the root, found by its folder name.
    std::fs::write(
        pkg.join("package.xml"),
        "<package><name>my_robot</name></package>",
    )
    .unwrap();
    let m = pkg.join("meshes/m.stl").canonicalize().unwrap();
    let p =
        urdf::resolve_package("package://my_robot/meshes/m.stl", Some(&urdf_dir), &opts).unwrap();
    assert_eq!(p, m);
    // Three slashes (a leading '/' in the package name) are tolerated.
    let p =
        urdf::resolve_package("package:///my_robot/meshes/m.stl", Some(&urdf_dir), &opts).unwrap();
    assert_eq!(p, m);
    // `..` may not climb out of the package.
    let e =
        urdf::resolve_package("package://my_robot/../x.stl", Some(&urdf_dir), &opts).unwrap_err();
    assert!(e.contains("outside the package"), "{e}");
    // An explicit package folder wins.
    let mut opts = opts.clone();
    opts.package_paths
        .insert("other".into(), PathBuf::from("/opt/other"));
    let p = urdf::resolve_package("package://other/x.stl", Some(&urdf_dir), &opts).unwrap();
    assert_eq!(p, PathBuf::from("/opt/other/x.stl"));
    // file:// and absolute paths only with the trust rules lifted.
    let e = urdf::resolve_package("file:///abs/x.stl", None, &opts).unwrap_err();
    assert!(e.contains("absolute paths"), "{e}");
    opts.load.allow_outside_root = true;
    assert_eq!(
        urdf::resolve_package("file:///abs/x.stl", None, &opts).unwrap(),
        PathBuf::from("/abs/x.stl")
    );
    assert_eq!(
        urdf::resolve_package("rel/x.stl", Some(Path::new("/d")), &opts).unwrap(),
        PathBuf::from("/d/rel/x.stl")
    );
}

#[test]
fn y_up_turns_the_root_only() {
    let Some(dir) = armature_testdata::urdf_samples() else {
        return;
    };
    let path = dir.join("ur5/robots/ur_description/urdf/ur5_robot.urdf");
    let z_up = urdf::load(&path, &no_meshes()).unwrap();
    let y_up = urdf::load(
        &path,
        &UrdfOptions {
            y_up: true,
            ..no_meshes()
        },
    )
    .unwrap();
    let tool_z = z_up.scene.world(z_up.links["tool0"]).unwrap();
    let tool_y = y_up.scene.world(y_up.links["tool0"]).unwrap();
    let turn = Affine3A::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    assert!(tool_y.abs_diff_eq(turn * tool_z, 1e-6));
    // URDF's up (+z) is now +y.
    assert!(turn.transform_vector3(Vec3::Z).abs_diff_eq(Vec3::Y, 1e-6));
}

#[test]
fn gltf_meshes_are_loaded_and_placed_by_the_visual_origin() {
    use armature_scenegraph::shapes::Shape;
    use armature_scenegraph::{Scene, Transform};
    let tmp = tempfile::tempdir().unwrap();
    // A glTF with one unit box, 2 along x inside the file.
    let mut s = Scene::new();
    let n = s
        .spawn_named("part", None, Transform::from_translation(Vec3::X * 2.0))
        .unwrap();
    let m = s
        .assets
        .meshes
        .insert(Shape::cuboid(Vec3::ONE).mesh().unwrap());
    s.insert(n, MeshRef(m)).unwrap();
    s.update();
    armature_loader::gltf::write::write(&s, tmp.path().join("part.glb")).unwrap();
    let text =
        "<robot name='r'><link name='a'><visual><origin xyz='0 0 1' rpy='0 0 1.5707963267948966'/>
        <geometry><mesh filename='part.glb' scale='2 2 2'/></geometry></visual></link></robot>";
    let r = urdf::from_str(text, Some(tmp.path()), &UrdfOptions::default()).unwrap();
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    let mesh = &r.scene.assets.meshes[r.scene.get::<MeshRef>(r.root).unwrap().0];
    // origin · scale · (file transform) · box: the box centre (2, 0, 0) → scaled (4, 0, 0)
    // → turned 90° about z (0, 4, 0) → lifted (0, 4, 1); size 2.
    let b = mesh.bounds().unwrap();
    assert!(
        b.center().abs_diff_eq(Vec3::new(0.0, 4.0, 1.0), 1e-5),
        "{b:?}"
    );
    assert!((b.max - b.min).abs_diff_eq(Vec3::splat(2.0), 1e-5), "{b:?}");
    for p in &mesh.primitives {
        p.validate().unwrap();
        for n in &p.normals {
            assert!((n.length() - 1.0).abs() < 1e-5);
        }
    }
}

/// A link whose visuals all fail to load (an unknown format) is drawn with its collision
/// mesh instead, with a warning saying so, rather than not at all.
#[test]
fn links_with_unloadable_visuals_fall_back_to_collision_geometry() {
    let dir = tempfile::tempdir().unwrap();
    // One binary STL triangle.
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&1u32.to_le_bytes());
    stl.extend_from_slice(&[0u8; 12]);
    for c in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        stl.extend_from_slice(&c.to_le_bytes());
    }
    stl.extend_from_slice(&[0, 0]);
    std::fs::write(dir.path().join("c.stl"), stl).unwrap();
    let text = "<robot name='r'><link name='a'>
        <visual><geometry><mesh filename='v.ply'/></geometry></visual>
        <collision><geometry><mesh filename='c.stl'/></geometry></collision></link></robot>";
    let robot = urdf::from_str(text, Some(dir.path()), &UrdfOptions::default()).unwrap();
    assert!(
        robot.warnings.iter().any(|w| w.contains("\"ply\"")),
        "{:#?}",
        robot.warnings
    );
    assert!(
        robot
            .warnings
            .iter()
            .any(|w| w.contains("collision geometry is drawn instead")),
        "{:#?}",
        robot.warnings
    );
    let (_, MeshRef(m)) = robot.scene.iter::<MeshRef>().next().unwrap();
    let mesh: &Mesh = &robot.scene.assets.meshes[*m];
    assert_eq!(mesh.primitives.len(), 1);
    assert_eq!(
        mesh.primitives[0].positions,
        vec![Vec3::ZERO, Vec3::X, Vec3::Y]
    );
}

#[test]
fn a_mimic_cycle_is_a_kinematics_error_with_its_source() {
    let text = "<robot name='r'><link name='a'/><link name='b'/><link name='c'/>
        <joint name='j1' type='revolute'><parent link='a'/><child link='b'/><limit lower='-1' upper='1' effort='1' velocity='1'/><mimic joint='j2'/></joint>
        <joint name='j2' type='revolute'><parent link='b'/><child link='c'/><limit lower='-1' upper='1' effort='1' velocity='1'/><mimic joint='j1'/></joint></robot>";
    let e = import(text).unwrap_err();
    assert_eq!(Kind::of(&e), Kind::Kinematics, "{e:?}");
    let source = std::error::Error::source(&e)
        .and_then(|s| s.downcast_ref::<armature_kinematics::KinematicsError>())
        .unwrap();
    assert!(source.to_string().contains("cycle"), "{source}");
    // Through the generic loader it stays a URDF error with the same source.
    let e = armature_loader::load_bytes_as(
        text.as_bytes(),
        armature_loader::Format::Urdf,
        None,
        &Default::default(),
    )
    .unwrap_err();
    assert!(
        matches!(&e, armature_loader::LoadError::Urdf(u) if Kind::of(u) == Kind::Kinematics),
        "{e:?}"
    );
}

#[test]
fn invalid_utf8_is_a_urdf_error_not_a_gltf_one() {
    let bytes = b"<robot name='\xC3'><link name='a'/></robot>";
    let e = armature_loader::load_bytes_as(
        bytes,
        armature_loader::Format::Urdf,
        None,
        &Default::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            &e,
            armature_loader::LoadError::Urdf(UrdfError::NotUtf8 { source, .. }) if source.valid_up_to() == 13
        ),
        "{e:?}"
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.urdf");
    std::fs::write(&path, bytes).unwrap();
    let e = urdf::load(&path, &UrdfOptions::default()).unwrap_err();
    assert!(matches!(e, UrdfError::NotUtf8 { .. }), "{e:?}");
}

/// An ASCII STL file with one triangle in the plane x = 2, its normal +x.
const FLAT_X_STL: &str = "solid t
facet normal 1 0 0
outer loop
vertex 2 0 0
vertex 2 1 0
vertex 2 0 1
endloop
endfacet
endsolid t
";

#[test]
fn a_zero_mesh_scale_flattens_the_mesh_without_nan_normals() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tri.stl"), FLAT_X_STL).unwrap();
    let mesh_of = |scale: &str| {
        let text = format!(
            "<robot name='r'><link name='a'><visual><geometry><mesh filename='tri.stl' scale='{scale}'/></geometry></visual></link></robot>"
        );
        let imported = urdf::from_str(&text, Some(dir.path()), &UrdfOptions::default()).unwrap();
        assert!(imported.warnings.is_empty(), "{:?}", imported.warnings);
        let id = imported
            .scene
            .get::<MeshRef>(imported.links["a"])
            .unwrap()
            .0;
        imported.scene.assets.meshes[id].primitives[0].clone()
    };
    // Scale x by 0: the triangle (already perpendicular to x) moves to x = 0 and keeps
    // its normal +x; the old inverse-transpose gave NaN, normalised to zero.
    let p = mesh_of("0 1 1");
    assert_eq!(p.positions, vec![Vec3::ZERO, Vec3::Y, Vec3::Z]);
    assert_eq!(p.normals, vec![Vec3::X; 3]);
    // Scale y by 0: the triangle collapses to a segment; its normal (across no flattened
    // axis) has no defined direction and becomes zero, not NaN.
    let p = mesh_of("1 0 1");
    assert!(
        p.normals.iter().all(|n| *n == Vec3::ZERO),
        "{:?}",
        p.normals
    );
    // A mirroring scale flips the normal and the winding.
    let p = mesh_of("-1 1 1");
    assert_eq!(p.normals, vec![-Vec3::X; 3]);
    assert_eq!(p.indices, Some(vec![0, 2, 1]));
}

#[test]
fn links_with_the_same_material_share_one_asset() {
    let text = "<robot name='r'>
        <material name='red'><color rgba='1 0 0 1'/></material>
        <link name='a'><visual><geometry><box size='1 1 1'/></geometry><material name='red'/></visual></link>
        <link name='b'><visual><geometry><box size='1 1 1'/></geometry><material name='red'><color rgba='1 0 0 1'/></material></visual></link>
        <link name='c'><visual><geometry><box size='1 1 1'/></geometry><material name='red'><color rgba='1 0 0 0.5'/></material></visual></link>
        <joint name='ab' type='fixed'><parent link='a'/><child link='b'/></joint>
        <joint name='bc' type='fixed'><parent link='b'/><child link='c'/></joint></robot>";
    let imported = import(text).unwrap();
    let material_of = |link: &str| {
        let id = imported
            .scene
            .get::<MeshRef>(imported.links[link])
            .unwrap()
            .0;
        imported.scene.assets.meshes[id].primitives[0]
            .material
            .unwrap()
    };
    // The named reference and the identical inline definition are one material; the
    // half-transparent one is another.
    assert_eq!(material_of("a"), material_of("b"));
    assert_ne!(material_of("b"), material_of("c"));
    assert_eq!(imported.scene.assets.materials.len(), 2);
    let c = &imported.scene.assets.materials[material_of("c")];
    assert_eq!(c.base_color.w, 0.5);
}
