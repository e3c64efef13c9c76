//! Issue 21, "Robots": what a newcomer hit with URDF files, through the library (no
//! binary): the COLLADA up-axis policy (an iCub-like robot whose meshes declare `Y_UP`,
//! both settings), one warning per missing package with collision meshes neither read
//! nor told, and drawing collision geometry instead of the visuals.

use std::path::Path;

use armature_loader::{ColladaUpAxis, LoadOptions, load};
use glam::Vec3;

/// A COLLADA file of one triangle (0,0,0), (1,0,0), (0,2,3) in units of `meter` metres,
/// declaring `up` (no `<up_axis>` when `None`: COLLADA's default, Y_UP).
fn triangle_dae(up: Option<&str>, meter: &str) -> String {
    let up = up.map_or(String::new(), |u| format!("<up_axis>{u}</up_axis>"));
    format!(
        r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><created>2020-01-01T00:00:00</created><modified>2020-01-01T00:00:00</modified><unit name="u" meter="{meter}"/>{up}</asset>
  <library_geometries>
    <geometry id="g"><mesh>
      <source id="p"><float_array id="pa" count="9">0 0 0 1 0 0 0 2 3</float_array>
        <technique_common><accessor source="#pa" count="3" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
      <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##
    )
}

/// A package `bot` (with `package.xml`) holding `urdf/bot.urdf` and `meshes/`.
fn package(dir: &Path, urdf: &str, meshes: &[(&str, String)]) -> std::path::PathBuf {
    let root = dir.join("bot");
    std::fs::create_dir_all(root.join("urdf")).unwrap();
    std::fs::create_dir_all(root.join("meshes")).unwrap();
    std::fs::write(
        root.join("package.xml"),
        "<package><name>bot</name></package>",
    )
    .unwrap();
    for (name, text) in meshes {
        std::fs::write(root.join("meshes").join(name), text).unwrap();
    }
    let path = root.join("urdf/bot.urdf");
    std::fs::write(&path, urdf).unwrap();
    path
}

/// An iCub-like robot: a torso and a head 1 m above it, each drawing a COLLADA mesh
/// that declares `Y_UP` (the head's in centimetres, the torso's without a unit).
const ICUB_LIKE: &str = r#"<robot name="icub_like">
  <link name="torso"><visual><geometry><mesh filename="package://bot/meshes/torso.dae"/></geometry></visual></link>
  <link name="head"><visual><geometry><mesh filename="package://bot/meshes/head.dae"/></geometry></visual></link>
  <joint name="neck" type="fixed"><parent link="torso"/><child link="head"/><origin xyz="0 0 1"/></joint>
</robot>"#;

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

#[test]
fn collada_up_axis_rviz_keeps_raw_axes_and_the_unit_and_honor_turns_to_z_up() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = package(
        dir.path(),
        ICUB_LIKE,
        &[
            ("torso.dae", triangle_dae(None, "1")),
            ("head.dae", triangle_dae(Some("Y_UP"), "0.01")),
        ],
    );
    let bounds = |policy| {
        let opts = LoadOptions {
            collada_up_axis: policy,
            ..LoadOptions::default()
        };
        let loaded = load(&urdf, &opts).unwrap();
        let s = &loaded.scene;
        let head = s
            .node_bounds(s.find_by_name("head").unwrap())
            .unwrap()
            .unwrap();
        let torso = s
            .node_bounds(s.find_by_name("torso").unwrap())
            .unwrap()
            .unwrap();
        (head, torso, loaded.warnings)
    };
    // As RViz: the raw coordinates, the head's scaled from centimetres to metres.
    let (head, torso, warnings) = bounds(ColladaUpAxis::Rviz);
    assert!(close(head.min, Vec3::new(0.0, 0.0, 1.0)), "{head:?}");
    assert!(close(head.max, Vec3::new(0.01, 0.02, 1.03)), "{head:?}");
    assert!(close(torso.max, Vec3::new(1.0, 2.0, 3.0)), "{torso:?}");
    // One hint for both meshes, naming the flag.
    assert_eq!(
        warnings,
        [
            "2 COLLADA meshes declare Y_UP, ignored as RViz ignores it (raw coordinates); if the robot looks broken apart, try --collada-up-axis honor"
        ]
    );
    // Honoured: Y_UP → z-up, (x, y, z) → (x, −z, y), the unit kept.
    let (head, torso, warnings) = bounds(ColladaUpAxis::Honor);
    assert!(close(head.min, Vec3::new(0.0, -0.03, 1.0)), "{head:?}");
    assert!(close(head.max, Vec3::new(0.01, 0.0, 1.02)), "{head:?}");
    assert!(close(torso.min, Vec3::new(0.0, -3.0, 0.0)), "{torso:?}");
    assert!(close(torso.max, Vec3::new(1.0, 0.0, 2.0)), "{torso:?}");
    assert!(warnings.is_empty(), "{warnings:?}");
    // A Z_UP mesh is the same under both, and gives no hint.
    let dir = tempfile::tempdir().unwrap();
    let one = ICUB_LIKE.replace(
        r#"<link name="torso"><visual><geometry><mesh filename="package://bot/meshes/torso.dae"/></geometry></visual></link>"#,
        r#"<link name="torso"/>"#,
    );
    let urdf = package(
        dir.path(),
        &one,
        &[("head.dae", triangle_dae(Some("Z_UP"), "0.01"))],
    );
    for policy in [ColladaUpAxis::Rviz, ColladaUpAxis::Honor] {
        let opts = LoadOptions {
            collada_up_axis: policy,
            ..LoadOptions::default()
        };
        let loaded = load(&urdf, &opts).unwrap();
        let b = loaded.scene.bounds().unwrap();
        assert!(
            close(b.max, Vec3::new(0.01, 0.02, 1.03)),
            "{policy:?}: {b:?}"
        );
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    }
}

/// A robot of `n` links, each drawing `package://ghost/m{i}.stl` as its visual and
/// `package://ghost/c{i}.stl` as its collision geometry, and a box.
fn ghost_robot(n: usize) -> String {
    let mut links = String::new();
    let mut joints = String::new();
    for i in 0..n {
        links.push_str(&format!(
            r#"<link name="l{i}"><visual><geometry><mesh filename="package://ghost/m{i}.stl"/></geometry></visual>
               <collision><geometry><mesh filename="package://ghost/c{i}.stl"/></geometry></collision></link>"#
        ));
        joints.push_str(&format!(
            r#"<joint name="j{i}" type="fixed"><parent link="base"/><child link="l{i}"/></joint>"#
        ));
    }
    format!(
        r#"<robot name="ghost"><link name="base"><visual><geometry><box size="1 1 1"/></geometry></visual>
           <collision><geometry><sphere radius="2"/></geometry></collision></link>{links}{joints}</robot>"#
    )
}

#[test]
fn a_missing_package_is_one_warning_and_collision_meshes_are_not_told() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("ghost.urdf");
    std::fs::write(&urdf, ghost_robot(34)).unwrap();
    let opts = LoadOptions {
        ignore_ros_package_path: true,
        ..LoadOptions::default()
    };
    let loaded = load(&urdf, &opts).unwrap();
    assert_eq!(
        loaded.warnings,
        [
            "34 meshes of package `ghost` not found: pass --package ghost=DIR or set ROS_PACKAGE_PATH"
        ]
    );
    // The box is drawn: 1 m wide.
    let b = loaded.scene.bounds().unwrap();
    assert!(close(b.max, Vec3::splat(0.5)), "{b:?}");
    // One mesh: the singular.
    std::fs::write(&urdf, ghost_robot(1)).unwrap();
    let loaded = load(&urdf, &opts).unwrap();
    assert_eq!(
        loaded.warnings,
        ["1 mesh of package `ghost` not found: pass --package ghost=DIR or set ROS_PACKAGE_PATH"]
    );
}

#[test]
fn collision_geometry_is_drawn_instead_of_the_visuals_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("ghost.urdf");
    std::fs::write(&urdf, ghost_robot(2)).unwrap();
    let opts = LoadOptions {
        ignore_ros_package_path: true,
        collision: true,
        ..LoadOptions::default()
    };
    let loaded = load(&urdf, &opts).unwrap();
    // The base's collision sphere (radius 2) instead of its 1 m box.
    let b = loaded.scene.bounds().unwrap();
    assert!(close(b.max, Vec3::splat(2.0)), "{b:?}");
    // The collision meshes are drawn now, so their missing package is told.
    assert_eq!(
        loaded.warnings,
        ["2 meshes of package `ghost` not found: pass --package ghost=DIR or set ROS_PACKAGE_PATH"]
    );
}

/// Issue 21, "Files": RON written with inline meshes (glTF → RON elsewhere than the glTF
/// file's folder) writes each mesh several nodes share once: 2CylinderEngine keeps its
/// 29 meshes (and so its 34 distinct primitives, the renderer's 34 draw calls) through
/// the round trip, instead of one copy per node (67 meshes, 115 draw calls).
#[test]
fn ron_with_inline_meshes_writes_each_shared_mesh_once() {
    let Some(samples) = armature_testdata::gltf_samples() else {
        return;
    };
    let glb = samples.join("glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb");
    let opts = LoadOptions {
        skip_images: true,
        ..LoadOptions::default()
    };
    let mut loaded = load(&glb, &opts).unwrap();
    // Distinct primitives (what the renderer batches into one draw call each).
    let primitives = |s: &armature_scenegraph::Scene| -> usize {
        s.assets.meshes.values().map(|m| m.primitives.len()).sum()
    };
    assert_eq!(loaded.scene.assets.meshes.len(), 29);
    let drawn = primitives(&loaded.scene);
    assert_eq!(drawn, 34);
    let dir = tempfile::tempdir().unwrap();
    let ron = dir.path().join("engine.ron");
    armature_loader::save(&mut loaded, Some(&glb), &ron, &Default::default()).unwrap();
    let text = std::fs::read_to_string(&ron).unwrap();
    assert!(text.contains("Shared("), "shared meshes are referred to");
    assert!(text.contains("\n    version: 3,\n"), "{}", &text[..60]);
    let back = load(&ron, &LoadOptions::default()).unwrap();
    assert_eq!(back.scene.assets.meshes.len(), 29);
    assert_eq!(primitives(&back.scene), drawn);
    // The same world-space geometry.
    let (a, b) = (loaded.scene.bounds().unwrap(), back.scene.bounds().unwrap());
    let near = |x: Vec3, y: Vec3| (x - y).abs().max_element() < 1e-3;
    assert!(near(a.min, b.min) && near(a.max, b.max), "{a:?} vs {b:?}");
}

/// An MJCF model posed at a qpos outside its joints' ranges (MuJoCo does not enforce
/// `range` on qpos) writes a RON file that reads back at the same pose: the reader keeps
/// a stated position outside the limits, with one warning per joint, as the URDF
/// importer keeps a zero outside the limits.
#[cfg(feature = "mjcf")]
#[test]
fn mjcf_qpos_outside_the_ranges_round_trips_through_ron() {
    use armature_kinematics::Joint;
    let xml = r#"<mujoco><worldbody>
      <body name="arm" pos="0 0 1"><joint name="hinge" type="hinge" axis="0 0 1" range="-30 30" limited="true"/>
        <geom type="box" size=".1 .2 .3"/>
        <body name="slider" pos="1 0 0"><joint name="slide" type="slide" axis="1 0 0" range="0 0.1" limited="true"/>
          <geom type="sphere" size=".1"/></body></body>
    </worldbody></mujoco>"#;
    let opts = LoadOptions::default();
    let mut loaded = armature_loader::mjcf::from_str(xml, None, &opts).unwrap();
    // 1 rad is past 30°, 0.5 m past 0.1 m.
    armature_loader::mjcf::set_qpos(&mut loaded.scene, &[1.0, 0.5]).unwrap();
    loaded.scene.update();
    let text = armature_loader::ron::to_string(&loaded.scene).unwrap().text;
    let back = armature_loader::ron::from_str(&text, None, &opts).unwrap();
    for (name, value) in [("hinge", 1.0f32), ("slide", 0.5)] {
        let node = armature_kinematics::find_joint(&back.scene, name).unwrap();
        let j = back.scene.get::<Joint>(node).unwrap();
        assert_eq!(j.value(), value, "{name}");
        let src = loaded
            .scene
            .world(armature_kinematics::find_joint(&loaded.scene, name).unwrap())
            .unwrap();
        assert!(
            back.scene.world(node).unwrap().abs_diff_eq(src, 1e-6),
            "{name}"
        );
        let told: Vec<_> = back
            .warnings
            .iter()
            .filter(|w| {
                w.starts_with(&format!(
                    "joint {name:?}: its position {value} lies outside its limits"
                ))
            })
            .collect();
        assert_eq!(told.len(), 1, "{name}: {:?}", back.warnings);
    }
    assert_eq!(back.warnings.len(), 2, "{:?}", back.warnings);
    // The slider sits 1 m + 0.5 m along the arm turned by 1 rad about z, 1 m up.
    let slider = back.scene.find_by_name("slider").unwrap();
    let at = back.scene.world(slider).unwrap().translation;
    let expected = Vec3::new(1.5 * 1f32.cos(), 1.5 * 1f32.sin(), 1.0);
    assert!(close(Vec3::from(at), expected), "{at} vs {expected}");
    // Inside the limits nothing is told; a position that is not a number is still refused.
    let ok = "(version: 1, nodes: [(name: \"j\", joint: (type: Revolute, limits: (-1, 1), position: 0.5))])";
    assert!(
        armature_loader::ron::from_str(ok, None, &opts)
            .unwrap()
            .warnings
            .is_empty()
    );
    let bad = "(version: 1, nodes: [(name: \"j\", joint: (type: Revolute, limits: (-1, 1), position: inf))])";
    assert!(armature_loader::ron::from_str(bad, None, &opts).is_err());
}
