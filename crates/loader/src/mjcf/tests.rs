//! Unit tests of the MJCF importer: structure and naming, defaults and frames, joints
//! and qpos by hand, includes, meshes, errors and hostile input.

use std::f64::consts::FRAC_PI_2;
use std::path::Path;

use armature_kinematics::{Joint, JointId, JointKind};
use armature_scenegraph::{MeshRef, NodeId, Scene};
use glam::{DVec3, Vec3, Vec3A};

use super::*;
use crate::{LoadError, LoadOptions};

fn load_str(xml: &str) -> Loaded {
    from_str(xml, None, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn err_str(xml: &str) -> String {
    match from_str(xml, None, &LoadOptions::default()) {
        Ok(_) => panic!("loaded: {xml}"),
        Err(e) => e.to_string(),
    }
}

fn node(scene: &Scene, parent: NodeId, name: &str) -> NodeId {
    scene
        .children(parent)
        .unwrap()
        .find(|&c| scene.name(c).unwrap() == Some(name))
        .unwrap_or_else(|| panic!("no child {name:?}"))
}

fn names(scene: &Scene, parent: NodeId) -> Vec<String> {
    scene
        .children(parent)
        .unwrap()
        .map(|c| scene.name(c).unwrap().unwrap().to_owned())
        .collect()
}

fn world_pos(l: &Loaded, id: NodeId) -> Vec3A {
    l.scene.world(id).unwrap().translation
}

fn near(a: Vec3A, b: [f32; 3]) -> bool {
    (a - Vec3A::from(b)).length() < 1e-5
}

#[test]
fn structure_and_names() {
    let l = load_str(
        r#"<mujoco model="m"><worldbody>
            <geom type="plane" size="1 1 0.1"/>
            <body name="torso" pos="0 0 1">
              <geom name="torso" size="0.1"/>
              <geom type="box" size="0.1 0.2 0.3"/>
              <site name="hand"/>
              <site/>
              <body name="arm"><geom size="0.05"/></body>
            </body>
          </worldbody></mujoco>"#,
    );
    let s = &l.scene;
    let m = model(s).unwrap();
    assert_eq!(m.name(), Some("m"));
    let world = m.body_node(0).unwrap();
    assert_eq!(s.roots().collect::<Vec<_>>(), vec![world]);
    assert_eq!(s.name(world).unwrap(), Some("world"));
    assert_eq!(names(s, world), ["torso", "world/geom0"]);
    let torso = node(s, world, "torso");
    // Child bodies first, then geoms, then sites; the body comes before its namesake geom.
    assert_eq!(
        names(s, torso),
        ["arm", "torso", "torso/geom1", "hand", "torso/site1"]
    );
    assert_eq!(names(s, node(s, torso, "arm")), ["arm/geom0"]);
    assert!(near(world_pos(&l, torso), [0.0, 0.0, 1.0]));
    assert_eq!(l.format, crate::Format::Mjcf);
    // Geoms draw, sites and bodies do not.
    let geom = s.children(torso).unwrap().nth(2).unwrap();
    assert!(s.has::<MeshRef>(geom).unwrap());
    assert!(!s.has::<MeshRef>(torso).unwrap());
    assert!(!s.has::<MeshRef>(node(s, torso, "hand")).unwrap());
}

#[test]
fn defaults_classes_childclass_and_frames() {
    let l = load_str(
        r#"<mujoco>
          <compiler angle="radian"/>
          <default>
            <joint type="slide" axis="1 0 0"/>
            <default class="a"><joint axis="0 1 0" range="-1 1"/>
              <default class="b"><joint type="hinge" ref="0.5"/></default>
            </default>
          </default>
          <worldbody>
            <body name="p" childclass="b">
              <joint name="j0"/>
              <body name="q"><joint name="j1" class="a"/><joint name="j2" type="ball" range="0 1"/></body>
              <frame pos="1 0 0" euler="0 0 1.5707963267948966" childclass="a">
                <body name="r" pos="1 0 0"><joint name="j3" pos="0 1 0"/></body>
              </frame>
            </body>
            <body name="s" class="a"><body name="t"><joint name="j4"/>
              <frame euler="0 0 1.5707963267948966" pos="0 0 1"><joint name="jf" axis="1 0 0" pos="1 0 0"/></frame>
            </body></body>
          </worldbody></mujoco>"#,
    );
    let m = model(&l.scene).unwrap();
    let j = |n: &str| {
        m.joints()
            .iter()
            .find(|j| j.name.as_deref() == Some(n))
            .unwrap()
    };
    // childclass b applies to the body's own joint: hinge, y axis, ref, range inherited.
    assert_eq!(j("j0").kind, JointType::Hinge);
    assert_eq!(j("j0").axis, [0.0, 1.0, 0.0]);
    assert_eq!(j("j0").qpos0, [0.5]);
    assert_eq!(j("j0").range, Some([-1.0, 1.0]));
    // Its own class a: a slide (from main), y axis.
    assert_eq!(j("j1").kind, JointType::Slide);
    assert_eq!(j("j1").qpos0, [0.0]);
    assert_eq!(j("j2").kind, JointType::Ball);
    assert_eq!(j("j2").axis, [0.0, 0.0, 1.0]);
    // The frame's childclass a reaches the body inside it: slide, y axis (in r's own
    // frame: the frame placed r, not r's joints).
    assert_eq!(j("j3").kind, JointType::Slide);
    assert_eq!(j("j3").axis, [0.0, 1.0, 0.0]);
    // A joint inside a frame: the frame turns its axis and moves its anchor.
    let a = DVec3::from(j("jf").axis);
    assert!((a - DVec3::new(0.0, 1.0, 0.0)).length() < 1e-12, "{a}");
    let p = DVec3::from(j("jf").pos);
    assert!((p - DVec3::new(0.0, 1.0, 1.0)).length() < 1e-12, "{p}");
    // A body's class is its children's default when it has no childclass.
    assert_eq!(j("j4").kind, JointType::Slide);
    assert_eq!(j("j4").axis, [0.0, 1.0, 0.0]);
    // qpos order: bodies in pre-order, joints in order: p, q, q, r, t.
    let order: Vec<&str> = m
        .joints()
        .iter()
        .map(|j| j.name.as_deref().unwrap())
        .collect();
    assert_eq!(order, ["j0", "j1", "j2", "j3", "j4", "jf"]);
    let adr: Vec<usize> = m.joints().iter().map(|j| j.qpos_adr).collect();
    assert_eq!(adr, [0, 1, 2, 6, 7, 8]);
    assert_eq!(m.nq(), 9);
    // The frame composes onto the body: frame (1,0,0) turned 90° about z, body at
    // (1,0,0) in it → (1,1,0) in p.
    let p = m.body_node(1).unwrap();
    let r = node(&l.scene, p, "r");
    assert!(near(world_pos(&l, r), [1.0, 1.0, 0.0]));
}

#[test]
fn joint_motion_by_hand() {
    // Hinge about y through (0, 0, 0.5) with ref 90°: at qpos0 the body is at its XML
    // pose; at q = ref + 90° the body origin swings from 0.5 below the anchor to 0.5 in −x.
    let xml = r#"<mujoco><worldbody>
        <body name="a" pos="0 0 1">
          <joint name="h" axis="0 1 0" pos="0 0 0.5" ref="90"/>
          <body name="b" pos="0 0 -1"><joint name="s" type="slide" axis="0 0 2" ref="0.25"/></body>
        </body>
        <body name="f" pos="1 2 3"><freejoint name="free"/></body>
      </worldbody></mujoco>"#;
    let mut l = load_str(xml);
    let m = model(&l.scene).unwrap().clone();
    assert_eq!(m.qpos0()[..2], [FRAC_PI_2, 0.25]);
    assert_eq!(m.qpos0()[2..], [1.0, 2.0, 3.0, 1.0, 0.0, 0.0, 0.0]);
    let (a, b, f) = (
        m.body_node(1).unwrap(),
        m.body_node(2).unwrap(),
        m.body_node(3).unwrap(),
    );
    assert!(near(world_pos(&l, a), [0.0, 0.0, 1.0]));
    assert!(near(world_pos(&l, b), [0.0, 0.0, 0.0]));
    set_qpos(
        &mut l.scene,
        &[FRAC_PI_2 * 2.0, 0.75, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0],
    )
    .unwrap();
    l.scene.update();
    assert!(near(world_pos(&l, a), [-0.5, 0.0, 1.5]));
    // b: 1 below a, then 0.5 along the (unit) axis; a turned by 90° about y: a's −z
    // is world +x... a's frame: x→−z, z→x. b at a + R·(0, 0, −1 + 0.5) = a + (−0.5, 0, 0).
    assert!(near(world_pos(&l, b), [-1.0, 0.0, 1.5]));
    // Free: quaternion (0, 0, 0, 2) normalised: 180° about z, at the origin.
    let w = l.scene.world(f).unwrap();
    assert!(near(w.translation, [0.0, 0.0, 0.0]));
    assert!(
        w.transform_vector3a(Vec3A::X)
            .abs_diff_eq(Vec3A::NEG_X, 1e-6)
    );
}

#[test]
fn armature_joints_agree_with_qpos() {
    let xml = r#"<mujoco><worldbody>
        <body name="a" pos="0 0 1" euler="10 20 30">
          <joint name="h" axis="1 1 0" range="-90 90" ref="15"/>
          <body name="b" pos="0.3 0 0"><joint name="s" type="slide" axis="0 1 1" ref="0.1"/>
            <body name="c"><joint name="c1"/><joint name="c2" axis="1 0 0"/></body>
            <body name="d"><joint name="anchored" pos="0 0 1"/></body>
          </body>
        </body>
        <body name="f" pos="1 2 3"><freejoint name="free"/></body>
      </worldbody></mujoco>"#;
    let mut l = load_str(xml);
    let m = model(&l.scene).unwrap().clone();
    let names: Vec<String> = m
        .armature_joints()
        .iter()
        .map(|&(j, _)| m.joints()[j].name.clone().unwrap())
        .collect();
    assert_eq!(
        names,
        ["h", "s", "c1", "c2", "anchored", "free"],
        "every joint, anchored or not, several in a body or one, is an Armature joint"
    );
    let c = m.body_node(3).unwrap();
    assert_eq!(
        m.armature_joints()[2..4]
            .iter()
            .map(|&(_, id)| id)
            .collect::<Vec<_>>(),
        [JointId::new(c, 0), JointId::new(c, 1)],
        "c2 is stacked on c1, on body c's node"
    );
    let kind = |n: &str| {
        l.scene
            .iter::<Joint>()
            .find(|(_, j)| j.name() == n)
            .map(|(_, j)| j.kind())
    };
    assert_eq!(kind("h"), Some(JointKind::Revolute));
    assert_eq!(kind("s"), Some(JointKind::Prismatic));
    assert_eq!(kind("free"), Some(JointKind::Floating));
    assert_eq!(kind("anchored"), Some(JointKind::Continuous));
    let qpos = [0.4, -0.2, 0.1, 0.2, 0.3, 1.0, 2.0, 3.0, 0.0, 1.0, 0.0, 0.0];
    assert_eq!(qpos.len(), m.nq());
    set_qpos(&mut l.scene, &qpos).unwrap();
    for &(ji, id) in m.armature_joints() {
        let node = id.node;
        let joint = l.scene.get::<Joint>(node).unwrap();
        let local = l.scene.local(node).unwrap().to_affine();
        assert!(
            joint.local_transform().to_affine().abs_diff_eq(local, 1e-5),
            "joint {:?}",
            m.joints()[ji].name
        );
        if m.joints()[ji].kind != JointType::Free {
            let p = armature_kinematics::get_joint(&l.scene, id)
                .unwrap()
                .position()[0];
            assert_eq!(p, qpos[m.joints()[ji].qpos_adr] as f32);
        }
    }
    // And at qpos0, the Armature position is qpos0 (ref, not 0).
    let l = load_str(xml);
    let h = l
        .scene
        .iter::<Joint>()
        .find(|(_, j)| j.name() == "h")
        .unwrap()
        .1;
    assert!((h.value() - 15f32.to_radians()).abs() < 1e-6);
    let a = model(&l.scene).unwrap().body_node(1).unwrap();
    assert!(
        h.local_transform()
            .to_affine()
            .abs_diff_eq(l.scene.local(a).unwrap().to_affine(), 1e-6)
    );
}

#[test]
fn fromto_geoms() {
    let l = load_str(
        r#"<mujoco><worldbody><body name="b">
          <geom name="c" type="capsule" fromto="0 0 0 0 0 -2" size="0.1"/>
          <geom name="x" type="box" fromto="0 0 0 2 0 0" size="0.1"/>
        </body></worldbody></mujoco>"#,
    );
    let m = model(&l.scene).unwrap();
    let b = m.body_node(1).unwrap();
    let c = node(&l.scene, b, "c");
    let w = l.scene.world(c).unwrap();
    assert!(near(w.translation, [0.0, 0.0, -1.0]));
    // The geom's z is MuJoCo's `from − to` direction: (0, 0, 2), so +z.
    assert!(w.transform_vector3a(Vec3A::Z).abs_diff_eq(Vec3A::Z, 1e-6));
    let x = node(&l.scene, b, "x");
    let wx = l.scene.world(x).unwrap();
    assert!(
        wx.transform_vector3a(Vec3A::Z)
            .abs_diff_eq(Vec3A::NEG_X, 1e-6)
    );
    let bounds = |id| armature_scenegraph::deform::node_world_bounds(&l.scene, id).unwrap();
    let bc = bounds(c);
    assert!(
        (bc.min.z + 2.1).abs() < 1e-4 && (bc.max.z - 0.1).abs() < 1e-4,
        "{bc:?}"
    );
    // A box by fromto: half-sizes (0.1, 0.1, half-length 1), along x.
    let bx = bounds(node(&l.scene, b, "x"));
    assert!(
        (bx.max.x - 2.0).abs() < 1e-5 && bx.min.x.abs() < 1e-5,
        "{bx:?}"
    );
    assert!(
        (bx.max.y - 0.1).abs() < 1e-5 && (bx.max.z - 0.1).abs() < 1e-5,
        "{bx:?}"
    );
}

#[test]
fn colours_from_rgba_material_or_grey() {
    let l = load_str(
        r#"<mujoco>
          <asset><material name="red" rgba="1 0 0 1"/></asset>
          <worldbody>
            <geom name="a" size="1" material="red"/>
            <geom name="b" size="1" material="red" rgba="0 0 1 0.5"/>
            <geom name="c" size="1"/>
          </worldbody></mujoco>"#,
    );
    let s = &l.scene;
    let world = model(s).unwrap().body_node(0).unwrap();
    let colour = |n: &str| {
        let MeshRef(m) = *s.get::<MeshRef>(node(s, world, n)).unwrap();
        let mat = s.assets.meshes[m].primitives[0].material.unwrap();
        s.assets.materials[mat].base_color.to_array()
    };
    assert_eq!(colour("a"), [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(colour("b"), [0.0, 0.0, 1.0, 0.5]);
    assert_eq!(colour("c"), [0.5, 0.5, 0.5, 1.0]);
}

#[test]
fn geom_groups_choose_what_is_drawn() {
    let xml = r#"<mujoco><worldbody>
        <geom name="g0" size="1"/><geom name="g3" size="1" group="3"/>
      </worldbody></mujoco>"#;
    let opts = LoadOptions {
        mjcf_groups: Some(vec![0, 1, 2]),
        ..Default::default()
    };
    let l = from_str(xml, None, &opts).unwrap();
    let s = &l.scene;
    let w = model(s).unwrap().body_node(0).unwrap();
    assert!(s.has::<MeshRef>(node(s, w, "g0")).unwrap());
    assert!(
        !s.has::<MeshRef>(node(s, w, "g3")).unwrap(),
        "node kept, not drawn"
    );
    let all = load_str(xml);
    let w = model(&all.scene).unwrap().body_node(0).unwrap();
    assert!(all.scene.has::<MeshRef>(node(&all.scene, w, "g3")).unwrap());
}

#[test]
fn qpos_and_keyframes() {
    let xml = r#"<mujoco><worldbody>
        <body name="a"><joint name="h" ref="30"/><joint name="s" type="slide"/></body>
      </worldbody>
      <keyframe><key name="k" qpos="0.1"/><key/></keyframe></mujoco>"#;
    let mut l = load_str(xml);
    let m = model(&l.scene).unwrap().clone();
    assert_eq!(m.keyframes()[0].qpos, [0.1, 0.0]);
    assert_eq!(m.keyframes()[1].qpos, m.qpos0());
    assert_eq!(m.keyframe("k").unwrap().qpos, [0.1, 0.0]);
    assert_eq!(m.keyframe("1").unwrap().name, None);
    let e = m.keyframe("nope").unwrap_err().to_string();
    assert!(e.contains("\"nope\"") && e.contains("0 \"k\", 1"), "{e}");
    assert_eq!(
        m.keyframes_available(),
        "the model's keyframes are 0 \"k\", 1"
    );
    let none = load_str(r#"<mujoco><worldbody><body/></worldbody></mujoco>"#);
    let none = model(&none.scene).unwrap();
    assert_eq!(none.keyframes_available(), "the model has no keyframes");
    let a = m.body_node(1).unwrap();
    let before = l.scene.local(a).unwrap();
    for bad in [vec![0.0], vec![0.0, f64::NAN], vec![0.0; 3]] {
        assert!(matches!(
            set_qpos(&mut l.scene, &bad),
            Err(MjcfError::Pose(_))
        ));
        assert_eq!(
            l.scene.local(a).unwrap(),
            before,
            "a refused qpos changes nothing"
        );
    }
    assert!(set_keyframe(&mut l.scene, "x").is_err());
    set_keyframe(&mut l.scene, "k").unwrap();
    assert!(model(&l.scene).is_some(), "the model stays on the scene");
    assert!(matches!(
        set_qpos(&mut Scene::new(), &[]),
        Err(MjcfError::NoModel)
    ));
}

#[test]
fn bad_input_is_one_line_naming_file_and_element() {
    let cases = [
        (
            r#"<mujoco><worldbody><body name="b"><joint name="j" type="screw"/></body></worldbody></mujoco>"#,
            r#"<joint name="j">: unknown joint type "screw""#,
        ),
        (
            r#"<mujoco><worldbody><body name="b" quat="1 0 0"/></worldbody></mujoco>"#,
            r#"<body name="b">: quat takes 4 numbers, not 3"#,
        ),
        (
            r#"<mujoco><worldbody><body name="b" quat="1 0 0 0" euler="0 0 1"/></worldbody></mujoco>"#,
            "multiple orientation specifiers",
        ),
        (
            r#"<mujoco><worldbody><body name="b" quat="0 0 0 0"/></worldbody></mujoco>"#,
            "zero quaternion",
        ),
        (
            r#"<mujoco><worldbody><geom class="nope"/></worldbody></mujoco>"#,
            r#"unknown default class "nope""#,
        ),
        (
            r#"<mujoco><worldbody><joint/></worldbody></mujoco>"#,
            "world body cannot have joints",
        ),
        (r#"<mujoco><compiler angle="grad"/></mujoco>"#, "angle is"),
        (r#"<mujoco><compiler eulerseq="xyw"/></mujoco>"#, "eulerseq"),
        (
            r#"<mujoco><worldbody><body><joint type="ball"/><joint/></body></worldbody></mujoco>"#,
            "ball followed by rotation",
        ),
        (
            r#"<mujoco><worldbody><body><freejoint/><joint/></body></worldbody></mujoco>"#,
            "free joint must be the only joint",
        ),
        (
            r#"<mujoco><worldbody><geom type="sphere" fromto="0 0 0 1 0 0"/></worldbody></mujoco>"#,
            "fromto requires",
        ),
        (
            r#"<mujoco><worldbody><body pos="1 x 0"/></worldbody></mujoco>"#,
            "not a finite number",
        ),
        (
            r#"<robot name="r"/>"#,
            "root element of an MJCF file is <mujoco>",
        ),
        (r#"<mujoco><worldbody></mujoco>"#, "malformed XML"),
        (
            r#"<mujoco><worldbody/><keyframe><key qpos="1 2"/></keyframe></mujoco>"#,
            "more than the model's nq = 0",
        ),
        (
            r#"<mujoco><compiler autolimits="false"/><worldbody><body><joint range="0 1"/></body></worldbody></mujoco>"#,
            "range but no limited",
        ),
    ];
    for (xml, expected) in cases {
        let e = err_str(xml);
        assert!(e.contains(expected), "{e}\n  does not contain {expected:?}");
        assert!(e.starts_with("<string>:"), "{e}: names the file");
        assert!(!e.contains('\n'), "{e}: one line");
    }
}

fn write(dir: &Path, name: &str, text: &str) {
    let p = dir.join(name);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(p, text).unwrap();
}

fn load_file(path: &Path) -> Result<Loaded, LoadError> {
    crate::load(path, &LoadOptions::default())
}

#[test]
fn includes_are_relative_to_the_main_file_and_cycles_refused() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    write(
        root,
        "main.xml",
        r#"<mujoco><include file="parts/a.xml"/><worldbody><body name="m"><include file="parts/body.xml"/></body></worldbody></mujoco>"#,
    );
    // a.xml includes parts/b.xml: relative to the main file's folder, not a.xml's.
    write(
        root,
        "parts/a.xml",
        r#"<mujoco><include file="parts/b.xml"/></mujoco>"#,
    );
    write(
        root,
        "parts/b.xml",
        r#"<mujoco><default><joint type="slide"/></default></mujoco>"#,
    );
    write(
        root,
        "parts/body.xml",
        r#"<mujoco><joint name="j"/><geom size="1"/></mujoco>"#,
    );
    let l = load_file(&root.join("main.xml")).unwrap();
    let m = model(&l.scene).unwrap();
    assert_eq!(m.joints()[0].kind, JointType::Slide);
    assert_eq!(m.joints()[0].name.as_deref(), Some("j"));

    write(
        root,
        "cycle.xml",
        r#"<mujoco><include file="c2.xml"/></mujoco>"#,
    );
    write(
        root,
        "c2.xml",
        r#"<mujoco><include file="cycle.xml"/></mujoco>"#,
    );
    let e = load_file(&root.join("cycle.xml")).unwrap_err().to_string();
    assert!(
        e.contains("include cycle") && e.contains("c2.xml:1: <include file=\"cycle.xml\">"),
        "{e}"
    );

    write(
        root,
        "missing.xml",
        r#"<mujoco><include file="nope.xml"/></mujoco>"#,
    );
    let e = load_file(&root.join("missing.xml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("missing.xml:1: <include file=\"nope.xml\">") && e.contains("does not exist"),
        "{e}"
    );

    write(
        root,
        "out.xml",
        r#"<mujoco><include file="../elsewhere.xml"/></mujoco>"#,
    );
    let e = load_file(&root.join("out.xml")).unwrap_err().to_string();
    assert!(
        e.contains("<include file=\"../elsewhere.xml\">") && e.contains("refused"),
        "{e}"
    );
}

#[test]
fn xml_extension_is_sniffed_and_mjcf_extension_known() {
    let d = tempfile::tempdir().unwrap();
    write(
        d.path(),
        "a.xml",
        "<?xml version='1.0'?>\n<!-- x -->\n<mujoco><worldbody/></mujoco>",
    );
    write(d.path(), "b.MJCF", "<mujoco/>");
    write(d.path(), "c.xml", "<scene/>");
    assert_eq!(
        load_file(&d.path().join("a.xml")).unwrap().format,
        crate::Format::Mjcf
    );
    assert_eq!(
        load_file(&d.path().join("b.MJCF")).unwrap().format,
        crate::Format::Mjcf
    );
    let e = load_file(&d.path().join("c.xml")).unwrap_err().to_string();
    assert!(e.contains("<scene>"), "{e}");
    assert!(is_mjcf(
        b"\xEF\xBB\xBF <?xml?><!DOCTYPE x><mujoco model='x'>"
    ));
    assert!(!is_mjcf(b"<mujocoX/>"));
    let l = crate::load_bytes(
        b"<mujoco><worldbody><body name='b'/></worldbody></mujoco>",
        &LoadOptions::default(),
    )
    .unwrap();
    assert_eq!(l.format, crate::Format::Mjcf);
}

#[test]
fn stl_meshes_with_scale_refpos_refquat_and_trust() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 2 0 0\nvertex 1 1 0\nendloop\nendfacet\nendsolid t\n";
    write(root, "assets/tri.stl", stl);
    write(
        root,
        "m.xml",
        r#"<mujoco><compiler meshdir="assets"/>
          <asset><mesh file="tri.stl" scale="2 3 1" refpos="1 0 0" refquat="0.7071067811865476 0 0 0.7071067811865476"/></asset>
          <worldbody><geom name="g" type="mesh" mesh="tri" pos="0 0 5"/></worldbody></mujoco>"#,
    );
    let l = load_file(&root.join("m.xml")).unwrap();
    let s = &l.scene;
    let w = model(s).unwrap().body_node(0).unwrap();
    let g = node(s, w, "g");
    let MeshRef(mesh) = *s.get::<MeshRef>(g).unwrap();
    let mut got: Vec<[i32; 3]> = s.assets.meshes[mesh].primitives[0]
        .positions
        .iter()
        .map(|p| (*p * 1000.0).round().as_ivec3().to_array())
        .collect();
    got.sort_unstable();
    got.dedup();
    // v' = scale ⊙ (R(refquat)ᵀ (v − refpos)), R = 90° about z: Rᵀ(x, y) = (y, −x).
    // (1,0,0) → (0,0) → (0,0,0); (2,0,0) → (1,0) → (0,−1) → (0,−3); (1,1,0) → (0,1) → (1,0) → (2,0).
    assert_eq!(got, [[0, -3000, 0], [0, 0, 0], [2000, 0, 0]]);
    let _ = Vec3::ZERO;

    // A mesh outside the root is refused, naming the file and the element.
    write(
        root,
        "bad.xml",
        r#"<mujoco><asset><mesh name="x" file="../../etc/x.stl"/></asset><worldbody><geom type="mesh" mesh="x"/></worldbody></mujoco>"#,
    );
    let e = load_file(&root.join("bad.xml")).unwrap_err().to_string();
    assert!(
        e.contains("bad.xml:1: <mesh name=\"x\">") && e.contains("refused"),
        "{e}"
    );
    // A missing mesh file is a warning.
    write(
        root,
        "missing.xml",
        r#"<mujoco><asset><mesh name="x" file="gone.stl"/></asset><worldbody><geom type="mesh" mesh="x"/></worldbody></mujoco>"#,
    );
    let l = load_file(&root.join("missing.xml")).unwrap();
    assert!(
        l.warnings.iter().any(|w| w.contains("gone.stl")),
        "{:?}",
        l.warnings
    );
}

#[test]
fn hostile_input() {
    // Deep nesting: refused before it is parsed further.
    let deep = format!(
        "<mujoco><worldbody>{}{}</worldbody></mujoco>",
        "<body>".repeat(500),
        "</body>".repeat(500)
    );
    assert!(err_str(&deep).contains("deeper than"));
    // A budget too small for the tree.
    let opts = LoadOptions {
        limits: crate::Limits {
            max_memory_bytes: 100,
            ..Default::default()
        },
        ..Default::default()
    };
    let e = from_str(
        "<mujoco><worldbody><geom size='1'/></worldbody></mujoco>",
        None,
        &opts,
    )
    .unwrap_err();
    assert!(
        matches!(e.cause(), LoadError::Mjcf(m) if matches!(**m, MjcfError::Budget { .. })),
        "{e}"
    );
    // Includes that multiply (each file includes the next twice) run into the budget.
    let d = tempfile::tempdir().unwrap();
    for i in 0..40 {
        write(
            d.path(),
            &format!("f{i}.xml"),
            &format!(
                "<mujoco><include file=\"f{0}.xml\"/><include file=\"f{0}.xml\"/></mujoco>",
                i + 1
            ),
        );
    }
    write(
        d.path(),
        "f40.xml",
        "<mujoco><worldbody><geom size='1'/></worldbody></mujoco>",
    );
    let opts = LoadOptions {
        limits: crate::Limits {
            max_memory_bytes: 64 << 20,
            ..Default::default()
        },
        ..Default::default()
    };
    let e = crate::load(d.path().join("f0.xml"), &opts).unwrap_err();
    assert!(
        matches!(e.cause(), LoadError::Mjcf(m) if matches!(**m, MjcfError::Budget { .. })),
        "{e}"
    );
    // Garbage never panics.
    for bad in [
        "",
        "<",
        "<mujoco",
        "<mujoco><worldbody><body pos='nan nan nan'/></worldbody></mujoco>",
        "\u{0}\u{1}",
    ] {
        assert!(
            from_str(bad, None, &LoadOptions::default()).is_err(),
            "{bad:?}"
        );
    }
}

/// The node of the Armature joint named `name`.
fn joint_node(scene: &Scene, name: &str) -> NodeId {
    armature_kinematics::find_joint(scene, name).unwrap_or_else(|| panic!("no joint {name:?}"))
}

#[test]
fn anchored_hinge_and_ball_by_hand_through_the_joint_api() {
    // A hinge about y through (0, 0, 0.5) of a body at (0, 0, 1); a ball about (0, 0, 1)
    // of a body at (1, 0, 0) (children of the world, so local = world).
    let xml = r#"<mujoco><worldbody>
        <body name="arm" pos="0 0 1">
          <joint name="shoulder" axis="0 1 0" pos="0 0 0.5" ref="30"/>
        </body>
        <body name="b" pos="1 0 0"><joint name="ball" type="ball" pos="0 0 1"/></body>
      </worldbody></mujoco>"#;
    let mut l = load_str(xml);
    let m = model(&l.scene).unwrap().clone();
    assert_eq!(m.armature_joints().len(), 2);
    let (arm, b) = (m.body_node(1).unwrap(), m.body_node(2).unwrap());
    // At qpos0 (hinge at its ref, ball at the identity) the bodies sit at their XML pose.
    let p = l.scene.world(arm).unwrap().translation;
    assert!(p.abs_diff_eq(Vec3A::new(0.0, 0.0, 1.0), 1e-6), "{p}");
    let s = joint_node(&l.scene, "shoulder");
    let ball = joint_node(&l.scene, "ball");
    assert_eq!((s, ball), (arm, b), "the joints are on the body nodes");
    let j = l.scene.get::<Joint>(ball).unwrap();
    assert_eq!(j.kind(), JointKind::Ball);
    assert_eq!(j.anchor(), Vec3::new(0.0, 0.0, 1.0));
    assert_eq!(j.position(), &[0.0, 0.0, 0.0, 1.0]);
    // Hinge q = ref + 90°: the origin swings from 0.5 below the anchor (0, 0, 1.5) to
    // 0.5 in −x (Ry(90°) takes −z to −x). Ball: 90° about x ([qx, qy, qz, qw]): the
    // origin, 1 below the anchor (1, 0, 1), goes to 1 in +y: (1, 1, 1).
    let h = (30f32 + 90.0).to_radians();
    let r = std::f32::consts::FRAC_1_SQRT_2;
    armature_kinematics::set_joint_positions(&mut l.scene, &[(s, &[h]), (ball, &[r, 0.0, 0.0, r])])
        .unwrap();
    l.scene.update();
    let w = l.scene.world(arm).unwrap();
    assert!(
        w.translation.abs_diff_eq(Vec3A::new(-0.5, 0.0, 1.5), 1e-6),
        "{}",
        w.translation
    );
    assert!(w.transform_vector3a(Vec3A::Z).abs_diff_eq(Vec3A::X, 1e-6));
    let w = l.scene.world(b).unwrap();
    assert!(
        w.translation.abs_diff_eq(Vec3A::new(1.0, 1.0, 1.0), 1e-6),
        "{}",
        w.translation
    );
    assert!(w.transform_vector3a(Vec3A::Y).abs_diff_eq(Vec3A::Z, 1e-6));
    // The same through qpos (ball w x y z), and the qpos read back from the joints.
    let mj = m.qpos(&l.scene);
    assert!((mj[0] - f64::from(h)).abs() < 1e-6);
    assert!(
        mj[1..]
            .iter()
            .zip([r, r, 0.0, 0.0])
            .all(|(a, b)| (a - f64::from(b)).abs() < 1e-6),
        "{mj:?}"
    );
    let mut l2 = load_str(xml);
    set_qpos(&mut l2.scene, &mj).unwrap();
    l2.scene.update();
    let m2 = model(&l2.scene).unwrap();
    for i in 1..3 {
        let (a, b) = (m.body_node(i).unwrap(), m2.body_node(i).unwrap());
        let (wa, wb) = (l.scene.world(a).unwrap(), l2.scene.world(b).unwrap());
        assert!(wa.abs_diff_eq(wb, 1e-6), "body {i}: {wa:?} vs {wb:?}");
    }
    assert_eq!(
        m.qpos_names(),
        ["shoulder", "ball[w]", "ball[x]", "ball[y]", "ball[z]"]
    );
}

#[test]
fn two_anchored_hinges_in_one_body_by_hand() {
    // Two hinges about z in one body at the origin, through (1, 0, 0) then (0, 1, 0):
    // MuJoCo turns the body about the first, then about the second anchor as moved.
    let xml = r#"<mujoco><compiler angle="radian"/><worldbody>
        <body name="b"><joint name="h1" axis="0 0 1" pos="1 0 0"/>
          <joint name="h2" axis="0 0 1" pos="0 1 0"/></body>
      </worldbody></mujoco>"#;
    let mut l = load_str(xml);
    set_qpos(&mut l.scene, &[FRAC_PI_2, FRAC_PI_2]).unwrap();
    l.scene.update();
    let b = model(&l.scene).unwrap().body_node(1).unwrap();
    // h1: the origin turns 90° about (1, 0, 0): to (1, −1, 0), frame turned 90°.
    // h2: its anchor (0, 1, 0) of the body is now at (1, −1, 0) + Rz(90°)(0, 1, 0) =
    // (0, −1, 0); the origin, at −Rz(90°)(0, 1, 0) = (1, 0, 0) from it, turns to
    // (0, 1, 0) from it: (0, 0, 0), frame turned 180°.
    let w = l.scene.world(b).unwrap();
    assert!(
        w.translation.abs_diff_eq(Vec3A::ZERO, 1e-6),
        "{}",
        w.translation
    );
    assert!(
        w.transform_vector3a(Vec3A::X)
            .abs_diff_eq(Vec3A::NEG_X, 1e-6)
    );
    let m = model(&l.scene).unwrap();
    assert_eq!(m.qpos(&l.scene), [FRAC_PI_2, FRAC_PI_2]);
    // The same through the joint API: h2 is stacked on h1, both found by name.
    let mut j = load_str(xml);
    let ids = ["h1", "h2"].map(|n| armature_kinematics::find_joint_id(&j.scene, n).unwrap());
    let node = model(&j.scene).unwrap().body_node(1).unwrap();
    assert_eq!(ids, [JointId::new(node, 0), JointId::new(node, 1)]);
    armature_kinematics::set_joints(
        &mut j.scene,
        &[(ids[0], &[FRAC_PI_2 as f32]), (ids[1], &[FRAC_PI_2 as f32])],
    )
    .unwrap();
    j.scene.update();
    let wj = j.scene.world(node).unwrap();
    assert!(
        wj.translation.abs_diff_eq(Vec3A::ZERO, 1e-6),
        "{}",
        wj.translation
    );
    assert!(
        wj.transform_vector3a(Vec3A::X)
            .abs_diff_eq(Vec3A::NEG_X, 1e-6)
    );
    // Only h2 at 90°: about (0, 1, 0) alone, the origin goes to (1, 1, 0).
    armature_kinematics::set_joints(&mut j.scene, &[(ids[0], &[0.0])]).unwrap();
    j.scene.update();
    let p = j.scene.world(node).unwrap().translation;
    assert!(p.abs_diff_eq(Vec3A::new(1.0, 1.0, 0.0), 1e-6), "{p}");
    // And the qpos reads back from the joints.
    let back = model(&j.scene).unwrap().qpos(&j.scene);
    assert!(
        (back[0] - 0.0).abs() < 1e-7 && (back[1] - FRAC_PI_2).abs() < 1e-6,
        "{back:?}"
    );
}

#[test]
fn y_up_turns_the_world_node_upright() {
    let xml = r#"<mujoco><worldbody>
        <body name="a" pos="1 2 3"><joint type="slide" axis="0 0 1"/></body>
      </worldbody></mujoco>"#;
    let opts = LoadOptions::default().with_y_up(true);
    let mut l = from_str(xml, None, &opts).unwrap();
    let a = model(&l.scene).unwrap().body_node(1).unwrap();
    // Rx(−90°): (x, y, z) → (x, z, −y).
    let p = l.scene.world(a).unwrap().translation;
    assert!(p.abs_diff_eq(Vec3A::new(1.0, 3.0, -2.0), 1e-6), "{p}");
    // Posing keeps the world node's turn: the slide along MuJoCo's z is along +y.
    set_qpos(&mut l.scene, &[0.5]).unwrap();
    l.scene.update();
    let p = l.scene.world(a).unwrap().translation;
    assert!(p.abs_diff_eq(Vec3A::new(1.0, 3.5, -2.0), 1e-6), "{p}");
    // Without it the poses are MuJoCo's.
    let l = from_str(xml, None, &LoadOptions::default()).unwrap();
    let a = model(&l.scene).unwrap().body_node(1).unwrap();
    assert_eq!(
        l.scene.world(a).unwrap().translation,
        Vec3A::new(1.0, 2.0, 3.0)
    );
}

#[test]
fn the_issues_errors_name_the_file_and_element_inside_includes_too() {
    let d = tempfile::tempdir().unwrap();
    let root = d.path();
    let one_line = |e: &str| assert!(!e.contains('\n'), "{e}: one line");
    // (main file, included file, what the message holds)
    let cases: [(&str, &str, &[&str]); 7] = [
        (
            r#"<mujoco><include file="inc.xml"/><worldbody/></mujoco>"#,
            r#"<mujoco><default><default class="c"><geom quat="1 0 0"/></default></default></mujoco>"#,
            &["inc.xml:1: <geom>", "quat takes 4 numbers, not 3"],
        ),
        // An unknown joint type inside an included body, and in a default class.
        (
            r#"<mujoco><worldbody><body name="b"><include file="inc.xml"/></body></worldbody></mujoco>"#,
            "<mujoco>\n<joint name=\"j\" type=\"screw\"/></mujoco>",
            &[
                "inc.xml:2: <joint name=\"j\">",
                "unknown joint type \"screw\"",
            ],
        ),
        (
            r#"<mujoco><include file="inc.xml"/><worldbody/></mujoco>"#,
            r#"<mujoco><default><joint type="cylindrical"/></default></mujoco>"#,
            &["inc.xml:1: <joint", "unknown joint type \"cylindrical\""],
        ),
        // A quat of three numbers on an included geom and on a site.
        (
            r#"<mujoco><worldbody><include file="inc.xml"/></worldbody></mujoco>"#,
            r#"<mujoco><geom name="g" size="1" quat="1 0 0"/></mujoco>"#,
            &[
                "inc.xml:1: <geom name=\"g\">",
                "quat takes 4 numbers, not 3",
            ],
        ),
        (
            r#"<mujoco><worldbody><site name="s" quat="0 1 0"/></worldbody></mujoco>"#,
            "<mujoco/>",
            &[
                "main.xml:1: <site name=\"s\">",
                "quat takes 4 numbers, not 3",
            ],
        ),
        // A missing include inside an include; a file including itself.
        (
            r#"<mujoco><include file="inc.xml"/></mujoco>"#,
            r#"<mujoco><include file="gone.xml"/></mujoco>"#,
            &["inc.xml:1: <include file=\"gone.xml\">", "does not exist"],
        ),
        (
            r#"<mujoco><include file="inc.xml"/></mujoco>"#,
            r#"<mujoco><include file="inc.xml"/></mujoco>"#,
            &["inc.xml:1: <include file=\"inc.xml\">", "include cycle"],
        ),
    ];
    for (main, inc, needles) in cases {
        write(root, "main.xml", main);
        write(root, "inc.xml", inc);
        let e = load_file(&root.join("main.xml")).unwrap_err().to_string();
        for n in needles {
            assert!(e.contains(n), "{e}\n  does not contain {n:?}");
        }
        one_line(&e);
    }
    // A mesh outside the root: through meshdir, and by an absolute path.
    write(root, "m/ok.stl", "solid x\nendsolid x\n");
    for (meshdir, file) in [("../", "x.stl"), ("", "/etc/passwd.stl")] {
        let xml = format!(
            r#"<mujoco><compiler meshdir="{meshdir}"/><asset><mesh name="x" file="{file}"/></asset><worldbody><geom type="mesh" mesh="x"/></worldbody></mujoco>"#
        );
        write(root, "main.xml", &xml);
        let e = load_file(&root.join("main.xml")).unwrap_err().to_string();
        assert!(
            e.contains("main.xml:1: <mesh name=\"x\">") && e.contains("refused"),
            "{e}"
        );
        one_line(&e);
    }
}

#[test]
fn ball_and_anchored_joints_survive_a_ron_round_trip() {
    let xml = r#"<mujoco><worldbody>
        <body name="a" pos="0 0 1"><joint name="h" axis="0 1 0" pos="0 0 0.5" range="-90 90"/>
          <body name="b" pos="1 0 0"><joint name="ball" type="ball" pos="0 0.2 0"/></body>
        </body>
      </worldbody></mujoco>"#;
    let mut l = load_str(xml);
    let r = std::f64::consts::FRAC_1_SQRT_2;
    set_qpos(&mut l.scene, &[0.3, r, 0.0, r, 0.0]).unwrap();
    l.scene.update();
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("m.ron");
    crate::save(&mut l, None, &out, &crate::SaveOptions::default()).unwrap();
    let back = crate::load(&out, &LoadOptions::default()).unwrap();
    for name in ["h", "ball"] {
        let (a, b) = (joint_node(&l.scene, name), joint_node(&back.scene, name));
        let (ja, jb) = (
            l.scene.get::<Joint>(a).unwrap(),
            back.scene.get::<Joint>(b).unwrap(),
        );
        assert_eq!(ja.kind(), jb.kind(), "{name}");
        assert_eq!(ja.anchor(), jb.anchor(), "{name}");
        assert_eq!(ja.limits(), jb.limits(), "{name}");
        assert_eq!(ja.position(), jb.position(), "{name}");
        let (wa, wb) = (l.scene.world(a).unwrap(), back.scene.world(b).unwrap());
        assert!(wa.abs_diff_eq(wb, 1e-5), "{name}: {wa:?} vs {wb:?}");
    }
}

#[test]
fn inspect_lists_a_bodys_stacked_joints() {
    let xml = r#"<mujoco><compiler angle="radian"/><worldbody>
        <body name="hip" pos="0 0 1"><joint name="hip_x" axis="1 0 0" range="-1 1"/>
          <joint name="hip_z" axis="0 0 1" pos="0 0 0.1"/>
          <joint name="hip_s" type="slide" axis="0 1 0"/></body>
      </worldbody></mujoco>"#;
    let mut l = load_str(xml);
    let id = armature_kinematics::find_joint_id(&l.scene, "hip_z").unwrap();
    armature_kinematics::set_joints(&mut l.scene, &[(id, &[0.5])]).unwrap();
    let inspection = crate::inspect::Inspection::new("hip.xml", &l);
    let json = inspection.to_json();
    let joints = json["joints"].as_array().unwrap();
    let names: Vec<&str> = joints.iter().map(|j| j["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["hip_x", "hip_z", "hip_s"]);
    let types: Vec<&str> = joints.iter().map(|j| j["type"].as_str().unwrap()).collect();
    assert_eq!(types, ["revolute", "continuous", "prismatic"]);
    assert_eq!(joints[1]["position"], serde_json::json!([0.5]));
    assert_eq!(joints[0]["child"], joints[2]["child"], "one body node");
    let tree = inspection.to_tree();
    let line = tree
        .lines()
        .find(|l| l.contains("joint \"hip_x\""))
        .unwrap();
    assert!(
        line.contains("joint \"hip_z\" (continuous, axis (0, 0, 1), q 0.5)")
            && line.contains("joint \"hip_s\" (prismatic"),
        "{line}"
    );
}

#[test]
fn stacked_joints_go_to_ron_welded_at_their_pose_with_a_warning() {
    // RON holds one joint per node: a body with two joints keeps its pose, not its joints.
    let xml = r#"<mujoco><worldbody>
        <body name="a" pos="0 0 1"><joint name="h1" axis="0 1 0" pos="0 0 0.5"/>
          <joint name="h2" axis="1 0 0" pos="0.2 0 0"/>
          <body name="b" pos="1 0 0"><joint name="h3" axis="0 0 1"/></body>
        </body>
      </worldbody></mujoco>"#;
    let mut l = load_str(xml);
    set_qpos(&mut l.scene, &[0.3, -0.4, 0.5]).unwrap();
    l.scene.update();
    let saved = crate::ron::to_string(&l.scene).unwrap();
    assert!(
        saved
            .warnings
            .iter()
            .any(|w| w.contains("h1, h2") && w.contains("current pose")),
        "{:?}",
        saved.warnings
    );
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("m.ron");
    std::fs::write(&out, &saved.text).unwrap();
    let back = crate::load(&out, &LoadOptions::default()).unwrap();
    assert!(armature_kinematics::find_joint(&back.scene, "h1").is_none());
    assert!(armature_kinematics::find_joint(&back.scene, "h3").is_some());
    for name in ["a", "b"] {
        let (a, b) = (
            l.scene.find_by_name(name).unwrap(),
            back.scene.find_by_name(name).unwrap(),
        );
        let (wa, wb) = (l.scene.world(a).unwrap(), back.scene.world(b).unwrap());
        assert!(wa.abs_diff_eq(wb, 1e-5), "{name}: {wa:?} vs {wb:?}");
    }
}
