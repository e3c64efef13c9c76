//! `Loaded::pose` and `ClipPose`: the one way a loaded file is posed with its clips.
//! Values by hand from armature_testdata::rig (a joint outside the loaded scene) and from
//! the AnimatedMorphCube sample's JSON.

use armature_loader::{ClipPose, LoadOptions, PoseError, load_bytes};
use armature_scenegraph::MorphWeights;
use armature_testdata::rig::{rig_bin, rig_json};
use base64::Engine;
use glam::{Mat4, Vec3};

fn rig() -> armature_loader::Loaded {
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(rig_bin())
    );
    let json = rig_json(Some(&uri)).to_string();
    load_bytes(json.as_bytes(), &LoadOptions::default()).unwrap()
}

#[test]
fn choosing_a_clip_by_index_or_name() {
    let loaded = rig();
    assert_eq!(loaded.find_animation("move"), Ok(0));
    assert_eq!(loaded.find_animation("0"), Ok(0));
    assert_eq!(loaded.check_animation(0), Ok(0));
    let e = loaded.find_animation("1").unwrap_err();
    assert_eq!(
        e,
        PoseError::NoSuchIndex {
            index: 1,
            count: 1,
            available: "0 \"move\"".into()
        }
    );
    assert_eq!(
        e.to_string(),
        "animation 1: out of range; the file has 1 animation: 0 \"move\""
    );
    let e = loaded.find_animation("walk").unwrap_err().to_string();
    assert_eq!(
        e,
        "animation \"walk\": no animation has that name; the file has 1 animation: 0 \"move\""
    );
    let empty = load_bytes(br#"{"asset":{"version":"2.0"}}"#, &LoadOptions::default()).unwrap();
    assert_eq!(empty.find_animation("0"), Err(PoseError::NoAnimations));
}

#[test]
fn pose_moves_joints_outside_the_scene_and_reports_the_clip() {
    let mut loaded = rig();
    let info = loaded.pose(0, 0.5).unwrap();
    assert_eq!(info.index, 0);
    assert_eq!(info.name.as_deref(), Some("move"));
    assert_eq!((info.time, info.duration), (0.5, 1.0));
    // At t = 0.5 the hip is at (2, 0, 0) turned 45° about z; the joint sits (0, 2, 0)
    // below it: world = T(2,0,0)·Rz(45°)·T(0,2,0), joint matrix = world · T(-1,-2,0).
    let world = Mat4::from_translation(Vec3::new(2.0, 0.0, 0.0))
        * Mat4::from_rotation_z(std::f32::consts::FRAC_PI_4)
        * Mat4::from_translation(Vec3::new(0.0, 2.0, 0.0));
    let expected = world * Mat4::from_translation(Vec3::new(-1.0, -2.0, 0.0));
    let got = loaded.skins[0].joint_matrices(&loaded.scene).unwrap()[0];
    assert!(got.abs_diff_eq(expected, 1e-5), "{got} vs {expected}");
    // Before the first key the first pose holds (the rest pose: joint matrix = identity).
    loaded.pose(0, -3.0).unwrap();
    let rest = loaded.skins[0].joint_matrices(&loaded.scene).unwrap()[0];
    assert!(rest.abs_diff_eq(Mat4::IDENTITY, 1e-6), "{rest}");
}

#[test]
fn a_refused_pose_changes_nothing() {
    let mut loaded = rig();
    let body = loaded.nodes.node(0).unwrap();
    let before = Mat4::from(loaded.scene.world(body).unwrap());
    assert!(matches!(
        loaded.pose(0, f64::NAN),
        Err(PoseError::NonFiniteTime(t)) if t.is_nan()
    ));
    assert!(matches!(
        loaded.pose(0, 1e300),
        Err(PoseError::NonFiniteTime(_))
    ));
    assert!(matches!(
        loaded.pose(3, 0.0),
        Err(PoseError::NoSuchIndex { .. })
    ));
    assert_eq!(Mat4::from(loaded.scene.world(body).unwrap()), before);
    let m = loaded.skins[0].joint_matrices(&loaded.scene).unwrap()[0];
    assert!(m.abs_diff_eq(Mat4::IDENTITY, 1e-6));
}

#[test]
fn a_looping_clip_pose_wraps_and_a_clip_pose_is_reused() {
    let mut loaded = rig();
    let mut once = ClipPose::new(&loaded, 0, false).unwrap();
    let mut looped = ClipPose::new(&loaded, 0, true).unwrap();
    assert_eq!((once.duration(), once.animation()), (1.0, Some(0)));
    once.pose(&mut loaded, 1.25).unwrap();
    let held = loaded.skins[0].joint_matrices(&loaded.scene).unwrap()[0];
    looped.pose(&mut loaded, 1.25).unwrap();
    let wrapped = loaded.skins[0].joint_matrices(&loaded.scene).unwrap()[0];
    once.pose(&mut loaded, 0.25).unwrap();
    let quarter = loaded.skins[0].joint_matrices(&loaded.scene).unwrap()[0];
    assert!(wrapped.abs_diff_eq(quarter, 1e-5), "{wrapped} vs {quarter}");
    assert!(!held.abs_diff_eq(quarter, 1e-3));
}

#[test]
fn morph_weights_are_written_by_the_pose() {
    // AnimatedMorphCube: animation 0 drives the weights of node 0's mesh (2 targets).
    let Some(dir) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let path = dir.join("glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf");
    let mut loaded = armature_loader::load(&path, &LoadOptions::default()).unwrap();
    let node = loaded.nodes.node(0).unwrap();
    let target = loaded.animations[0].channels()[0].target();
    assert_eq!(target, node);
    // Key 1 at t = 1/30 s holds the weights (0.0012839989, 0); halfway to key 2
    // (0.005063657, 0) at 1/15 s is their mean.
    loaded.pose(0, 0.033_333_335).unwrap();
    let MorphWeights(w) = loaded.scene.get::<MorphWeights>(node).unwrap().clone();
    assert_eq!(w.len(), 2);
    assert!((w[0] - 0.001_284).abs() < 1e-5 && w[1] == 0.0, "{w:?}");
    loaded.pose(0, 0.05).unwrap();
    let MorphWeights(w) = loaded.scene.get::<MorphWeights>(node).unwrap().clone();
    assert!(
        (w[0] - (0.001_284 + 0.005_063_657) / 2.0).abs() < 1e-5,
        "{w:?}"
    );
}
