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

/// A robot whose links have: both kinds (`base`), visuals only (`arm`), collision only
/// (`tool`).
const KINDS: &str = r#"<robot name="kinds">
  <link name="base">
    <visual><geometry><box size="1 1 1"/></geometry></visual>
    <collision><origin xyz="0 0 1"/><geometry><box size="4 2 2"/></geometry></collision>
  </link>
  <link name="arm"><visual><geometry><sphere radius="0.5"/></geometry></visual></link>
  <link name="tool"><collision><geometry><box size="1 1 1"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 5"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="k" type="fixed"><parent link="arm"/><child link="tool"/><origin xyz="0 0 2"/></joint>
</robot>"#;

/// The view's collision key, without a window: visual → collision (loaded on a thread of
/// its own, the first time) → both → visual, each link's mesh exactly the kind asked for.
#[test]
fn the_collision_key_cycles_visual_collision_and_both() {
    use armature_loader::link_geometry::{COLLISION_COLOR, GeometryToggle, LinkGeometry, Toggled};
    use armature_scenegraph::{AlphaMode, MeshRef, Scene};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("kinds.urdf");
    std::fs::write(&path, KINDS).unwrap();
    let opts = LoadOptions::default();
    let mut loaded = load(&path, &opts).unwrap();
    let node = |s: &Scene, n: &str| s.find_by_name(n).unwrap();
    let mesh = |s: &Scene, n: &str| s.get::<MeshRef>(node(s, n)).ok().map(|m| m.0);
    let bounds = |s: &Scene, n: &str| s.node_bounds(node(s, n)).unwrap().map(|b| (b.min, b.max));
    let visual = ["base", "arm", "tool"].map(|n| mesh(&loaded.scene, n));
    assert!(visual[0].is_some() && visual[1].is_some() && visual[2].is_none());
    let mut toggle = GeometryToggle::new(&loaded, &path, &opts).unwrap();
    assert_eq!(toggle.shown(), LinkGeometry::Visual);
    let s = &mut loaded.scene;
    // The first press starts the load and returns: nothing changes until it is done.
    assert_eq!(toggle.status(), "");
    let t = toggle.press(s);
    assert_eq!(t, Toggled::Loading(LinkGeometry::Collision));
    assert_eq!(
        t.to_string(),
        "loading the collision geometry (shown when ready)"
    );
    assert_eq!(toggle.status(), " — loading collision…");
    assert!(toggle.is_loading());
    assert_eq!(["base", "arm", "tool"].map(|n| mesh(s, n)), visual);
    assert_eq!(
        toggle.wait(s),
        Some(Toggled::Shown(LinkGeometry::Collision))
    );
    assert!(!toggle.is_loading() && toggle.poll(s).is_none());
    let base = bounds(s, "base").unwrap();
    assert!(
        close(base.0, Vec3::new(-2.0, -1.0, 0.0)) && close(base.1, Vec3::new(2.0, 1.0, 2.0)),
        "{base:?}"
    );
    assert_eq!(mesh(s, "arm"), None, "the arm has no collision geometry");
    let tool = bounds(s, "tool").unwrap();
    assert!(close(tool.0, Vec3::new(-0.5, -0.5, 6.5)), "{tool:?}");
    // Both: the visual primitives, then the collision ones, translucent orange.
    assert_eq!(toggle.press(s), Toggled::Shown(LinkGeometry::Both));
    assert_eq!(toggle.status(), " — visual + collision");
    let both = &s.assets.meshes[mesh(s, "base").unwrap()];
    let vis = &s.assets.meshes[visual[0].unwrap()];
    assert_eq!(both.primitives.len(), vis.primitives.len() + 1);
    assert_eq!(both.primitives[0].positions, vis.primitives[0].positions);
    let tint = &s.assets.materials[both.primitives.last().unwrap().material.unwrap()];
    assert_eq!(
        (tint.base_color, tint.alpha_mode),
        (COLLISION_COLOR, AlphaMode::Blend)
    );
    let base = bounds(s, "base").unwrap();
    assert!(
        close(base.0, Vec3::new(-2.0, -1.0, -0.5)) && close(base.1, Vec3::new(2.0, 1.0, 2.0)),
        "{base:?}"
    );
    assert_eq!(mesh(s, "arm"), visual[1]);
    assert!(mesh(s, "tool").is_some());
    // And back: the very meshes of the load.
    assert_eq!(toggle.press(s), Toggled::Shown(LinkGeometry::Visual));
    assert_eq!(["base", "arm", "tool"].map(|n| mesh(s, n)), visual);
    // Not a URDF robot: no toggle.
    let ron = armature_loader::ron::from_str("(version: 1, nodes: [(name: \"a\")])", None, &opts)
        .unwrap();
    assert!(GeometryToggle::new(&ron, &path, &opts).is_none());
}

/// Loaded with `--collision`, the first press shows both (the visuals loaded in the
/// background); presses during the load choose what is shown when it is done; a load
/// that fails is told, once per press, and the scene keeps what it draws.
#[test]
fn the_collision_key_from_collision_geometry_and_a_failed_load() {
    use armature_loader::link_geometry::{GeometryToggle, LinkGeometry, Toggled};
    use armature_scenegraph::MeshRef;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("kinds.urdf");
    std::fs::write(&path, KINDS).unwrap();
    let opts = LoadOptions {
        collision: true,
        ..LoadOptions::default()
    };
    let mut loaded = load(&path, &opts).unwrap();
    let s = &mut loaded.scene;
    let base = s.find_by_name("base").unwrap();
    let collision = s.get::<MeshRef>(base).unwrap().0;
    let mut toggle = GeometryToggle::new(&loaded, &path, &opts).unwrap();
    let s = &mut loaded.scene;
    assert_eq!(toggle.shown(), LinkGeometry::Collision);
    assert_eq!(toggle.press(s), Toggled::Loading(LinkGeometry::Both));
    assert_eq!(toggle.press(s), Toggled::Loading(LinkGeometry::Visual));
    assert_eq!(toggle.wait(s), Some(Toggled::Shown(LinkGeometry::Visual)));
    let b = s.node_bounds(base).unwrap().unwrap();
    assert!(close(b.max, Vec3::splat(0.5)), "{b:?}");
    assert_eq!(toggle.press(s), Toggled::Shown(LinkGeometry::Collision));
    assert_eq!(s.get::<MeshRef>(base).unwrap().0, collision);
    // The file is gone before the first press: the load fails, nothing changes.
    let mut loaded = load(&path, &LoadOptions::default()).unwrap();
    let mut toggle = GeometryToggle::new(&loaded, &path, &LoadOptions::default()).unwrap();
    std::fs::remove_file(&path).unwrap();
    let s = &mut loaded.scene;
    let base = s.find_by_name("base").unwrap();
    let before = s.get::<MeshRef>(base).unwrap().0;
    assert_eq!(toggle.press(s), Toggled::Loading(LinkGeometry::Collision));
    let Some(Toggled::Failed(e)) = toggle.wait(s) else {
        panic!("the load did not fail")
    };
    assert!(e.contains("kinds.urdf"), "{e}");
    let said = Toggled::Failed(e.clone()).to_string();
    assert!(
        said.starts_with("cannot load the other geometry: "),
        "{said}"
    );
    assert_eq!(toggle.press(s), Toggled::Failed(e));
    assert_eq!(toggle.shown(), LinkGeometry::Visual);
    assert_eq!(s.get::<MeshRef>(base).unwrap().0, before);
}

/// The switch refuses a second load with other links, and a kind not attached yet,
/// leaving the scene as it was.
#[test]
fn the_geometry_switch_refuses_other_links_and_kinds_not_loaded() {
    use armature_loader::link_geometry::{GeometrySwitch, LinkGeometry, LinkGeometryError};
    use armature_loader::urdf::UrdfOptions;
    let opts = LoadOptions::default();
    let mut loaded = armature_loader::urdf::from_str(KINDS, None, &UrdfOptions::for_load(&opts))
        .unwrap()
        .into_loaded();
    let mut switch = GeometrySwitch::new(&loaded, &opts).unwrap();
    assert!(matches!(
        switch.show(&mut loaded.scene, LinkGeometry::Both),
        Err(LinkGeometryError::NotAttached(LinkGeometry::Both))
    ));
    let other = armature_loader::urdf::from_str(
        ICUB_LIKE,
        None,
        &UrdfOptions::for_load(&switch.other_options(&opts)),
    )
    .unwrap()
    .into_loaded();
    let meshes = loaded.scene.assets.meshes.len();
    assert!(matches!(
        switch.attach(&mut loaded.scene, &other),
        Err(LinkGeometryError::OtherLinks { .. })
    ));
    assert_eq!(loaded.scene.assets.meshes.len(), meshes);
    assert!(!switch.is_attached());
    // Showing the kind loaded needs nothing attached.
    switch
        .show(&mut loaded.scene, LinkGeometry::Visual)
        .unwrap();
}
