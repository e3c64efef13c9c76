//! Animation channels the loaded scene cannot play: a channel without a target node
//! (allowed by glTF 2.0) is ignored with a warning instead of failing the file, in
//! `.gltf` and `.glb`; a channel whose target is outside the loaded scene is a warning
//! naming it; and a skin joint outside the scene is still posed by the clip through its
//! own parent chain ([`UnloadedRig`], [`Loaded::pose_unloaded_joints`]).

use armature_testdata::glb;
use std::f32::consts::FRAC_1_SQRT_2;

use armature_loader::gltf::skin::UnloadedRig;
use armature_loader::{LoadError, LoadOptions, Loaded, load_bytes};
use base64::Engine;
use glam::{Mat4, Vec3};
use serde_json::{Value, json};

use armature_testdata::rig::{rig_bin as rigged_bin, rig_json};

/// The shared out-of-scene rig ([`armature_testdata::rig`]); `uri` is the buffer's URI
/// (`None`: the GLB BIN chunk).
fn rigged(uri: Option<String>) -> Value {
    rig_json(uri.as_deref())
}

/// [`rigged`] as a `.gltf` with its buffer in a data URI.
fn rigged_gltf() -> Value {
    let data = base64::engine::general_purpose::STANDARD.encode(rigged_bin());
    rigged(Some(format!("data:application/octet-stream;base64,{data}")))
}

fn load(v: &Value) -> Result<Loaded, LoadError> {
    load_bytes(v.to_string().as_bytes(), &LoadOptions::default())
}

/// [`rigged_gltf`] with, in front of animation 0's channels, a channel whose target has
/// no node, and animation 1 "extension" whose only channel has none.
fn with_targetless_channels() -> Value {
    let mut v = rigged_gltf();
    let anim = &mut v["animations"][0];
    let channels = anim["channels"].as_array_mut().unwrap();
    channels.insert(
        1,
        json!({"sampler": 0, "target": {"path": "translation", "extensions": {"EXT_x": {}}}}),
    );
    // A duplicate of channel 0 at file index 3: its warning names index 3, not the
    // index it has once channel 1 is removed.
    channels.push(json!({"sampler": 0, "target": {"node": 1, "path": "translation"}}));
    v["animations"].as_array_mut().unwrap().push(json!({
        "name": "extension",
        "channels": [{"sampler": 0, "target": {"path": "rotation"}}],
        "samplers": [{"input": 4, "output": 6}]
    }));
    v
}

#[test]
fn a_channel_without_a_target_node_is_ignored_with_a_warning() {
    // The glTF crate alone refuses the file: the loader's own fallback reads it.
    let v = with_targetless_channels();
    assert!(gltf::Gltf::from_slice(v.to_string().as_bytes()).is_err());
    let l = load(&v).unwrap();
    let w = &l.warnings;
    let mentions = |needle: &str| w.iter().filter(|x| x.contains(needle)).count();
    assert_eq!(
        mentions(r#"animation 0 ("move"): channel 1 has no target node; ignored"#),
        1,
        "{w:?}"
    );
    assert_eq!(
        mentions(r#"animation 1 ("extension"): channel 0 has no target node; ignored"#),
        1,
        "{w:?}"
    );
    assert_eq!(mentions("has no target node"), 2, "{w:?}");
    // Later messages name channels by their index in the file: 0, 2 and 3 are outside
    // scene 0 (1 was removed)...
    for c in [0, 2, 3] {
        let needle = format!(r#"animation 0 ("move"): channel {c} targets node 1, which"#);
        assert_eq!(mentions(&needle), 1, "{needle}: {w:?}");
    }
    // ... and with scene 1 loaded, channel 3 repeats channel 0.
    let opts = LoadOptions {
        scene: armature_loader::SceneSelection::Index(1),
        ..LoadOptions::default()
    };
    let l1 = load_bytes(v.to_string().as_bytes(), &opts).unwrap();
    let skipped: Vec<&String> = l1
        .warnings
        .iter()
        .filter(|x| x.contains("is skipped"))
        .collect();
    assert_eq!(
        skipped,
        [
            "animations[0].channels[3] is skipped: an earlier channel already animates the translation of node 1"
        ],
        "{:?}",
        l1.warnings
    );
    assert_eq!(l1.animations[0].channels().len(), 2);
    // Animation indices do not shift: the second animation stays, without channels, its
    // duration still the largest key time of its samplers.
    assert_eq!(l.animations.len(), 2);
    assert_eq!(l.animations[1].name(), "extension");
    assert!(l.animations[1].channels().is_empty());
    assert_eq!(l.animations[1].duration(), 1.0);
    assert_eq!(l.animations[0].duration(), 1.0);
}

#[test]
fn a_glb_with_a_channel_without_a_target_node_loads_too() {
    let mut v = with_targetless_channels();
    v["buffers"] = json!([{"byteLength": rigged_bin().len()}]);
    let bytes = glb::join(&v, &rigged_bin());
    let l = load_bytes(&bytes, &LoadOptions::default()).unwrap();
    assert_eq!(l.format, armature_loader::Format::Glb);
    assert_eq!(
        l.warnings
            .iter()
            .filter(|x| x.contains("has no target node; ignored"))
            .count(),
        2,
        "{:?}",
        l.warnings
    );
    assert_eq!(l.animations.len(), 2);
    // The BIN chunk is read as it is: the skin's inverse bind matrix came from it.
    assert_eq!(
        l.skins[0].inverse_bind_matrices[0],
        Mat4::from_translation(Vec3::new(-1., -2., 0.))
    );
}

#[test]
fn other_json_errors_are_reported_as_before() {
    // No channel without a node: the parser's own error, with its line and column.
    let text = "{\"asset\": {\"version\": \"2.0\"},\n \"nodes\": [{\"mesh\": \"zero\"}]}";
    match load_bytes(text.as_bytes(), &LoadOptions::default()) {
        Err(LoadError::Json { line, message, .. }) => {
            assert_eq!(line, 2);
            assert!(message.contains("invalid type"), "{message}");
        }
        other => panic!("expected a JSON error, got {other:?}"),
    }
    // A target node of the wrong type is not a missing node: the parser's error.
    let mut v = rigged_gltf();
    v["animations"][0]["channels"][0]["target"]["node"] = json!("one");
    assert!(matches!(load(&v), Err(LoadError::Json { .. })));
    // A channel without a node and, after it, another problem: that problem is the error.
    let mut v = with_targetless_channels();
    v["animations"][1]["samplers"][0]["interpolation"] = json!(7);
    match load(&v) {
        Err(LoadError::Invalid { problem, .. }) => {
            assert!(problem.contains("invalid type"), "{problem}");
            assert!(problem.contains("without a target node"), "{problem}");
        }
        other => panic!("expected the later problem, got {other:?}"),
    }
}

#[test]
fn a_channel_targeting_a_node_outside_the_loaded_scene_is_a_warning() {
    let l = load(&rigged_gltf()).unwrap();
    for (c, _) in ["translation", "rotation"].iter().enumerate() {
        let needle = format!(
            r#"animation 0 ("move"): channel {c} targets node 1, which is outside the loaded scene"#
        );
        assert_eq!(
            l.warnings.iter().filter(|w| w.contains(&needle)).count(),
            1,
            "{needle}: {:?}",
            l.warnings
        );
    }
    assert!(l.animations[0].channels().is_empty());
    // Loading scene 1, where the hip is, binds both channels and warns about neither.
    let opts = LoadOptions {
        scene: armature_loader::SceneSelection::Index(1),
        ..LoadOptions::default()
    };
    let l = load_bytes(rigged_gltf().to_string().as_bytes(), &opts).unwrap();
    assert_eq!(l.animations[0].channels().len(), 2);
    assert!(
        !l.warnings
            .iter()
            .any(|w| w.contains("outside the loaded scene")),
        "{:?}",
        l.warnings
    );
    assert!(l.unloaded_rig().is_none());
}

/// `a` and `b` agree to 1e-5 in every entry.
fn assert_close(a: Mat4, b: Mat4, what: &str) {
    let (x, y) = (a.to_cols_array(), b.to_cols_array());
    assert!(
        x.iter().zip(&y).all(|(p, q)| (p - q).abs() < 1e-5),
        "{what}: {x:?} != {y:?}"
    );
}

#[test]
fn a_joint_outside_the_scene_follows_the_clip_through_its_own_parent_chain() {
    let mut l = load(&rigged_gltf()).unwrap();
    let rig: &UnloadedRig = l.unloaded_rig().expect("the joint is outside scene 0");
    let indices: Vec<usize> = rig.nodes().iter().map(|n| n.index).collect();
    assert_eq!(indices, [1, 2], "the joint and its parent");
    assert_eq!(rig.channels(0).len(), 2);
    assert!(rig.channels(1).is_empty());
    // At rest the joint matrix is the identity (the inverse bind matrix undoes T(1, 2, 0)).
    let m = l.skins[0].joint_matrices(&l.scene).unwrap();
    assert_close(m[0], Mat4::IDENTITY, "rest");

    // t = 0.5: hip translation (2, 0, 0), rotation 45° about z (slerp halfway). The
    // joint's world is T(2,0,0)·Rz(45°)·T(0,2,0); times T(−1,−2,0) that is
    // T(2,0,0)·Rz(45°)·T(−1,0,0): rotation Rz(45°), translation (2 − c, −s, 0).
    let (c, s) = (FRAC_1_SQRT_2, FRAC_1_SQRT_2);
    #[rustfmt::skip]
    let half = Mat4::from_cols_array(&[
        c,       s,  0., 0.,
        -s,      c,  0., 0.,
        0.,      0., 1., 0.,
        2. - c, -s,  0., 1.,
    ]);
    let world = rig.world(2, Some(0), 0.5).unwrap();
    #[rustfmt::skip]
    let joint_world = Mat4::from_cols_array(&[
        c,           s,      0., 0.,
        -s,          c,      0., 0.,
        0.,          0.,     1., 0.,
        2. - 2. * s, 2. * c, 0., 1.,
    ]);
    assert_close(world, joint_world, "world of the joint at 0.5");
    l.pose_unloaded_joints(Some(0), 0.5);
    let m = l.skins[0].joint_matrices(&l.scene).unwrap();
    assert_close(m[0], half, "joint matrix at 0.5");
    assert_close(
        l.skins[0].unloaded_joint_worlds[0].unwrap(),
        joint_world,
        "the loader skin's record",
    );

    // After the last key: translation (3, 0, 0), rotation 90°: T(3,0,0)·Rz(90°)·T(−1,0,0).
    #[rustfmt::skip]
    let end = Mat4::from_cols_array(&[
        0.,  1., 0., 0.,
        -1., 0., 0., 0.,
        0.,  0., 1., 0.,
        3., -1., 0., 1.,
    ]);
    l.pose_unloaded_joints(Some(0), 7.0);
    assert_close(
        l.skins[0].joint_matrices(&l.scene).unwrap()[0],
        end,
        "after the last key",
    );
    // Before the first key: the first keys, which are the rest pose here.
    l.pose_unloaded_joints(Some(0), -1.0);
    assert_close(
        l.skins[0].joint_matrices(&l.scene).unwrap()[0],
        Mat4::IDENTITY,
        "before the first key",
    );
    // `None`: the rest pose again; a node outside the rig has no world here.
    l.pose_unloaded_joints(Some(0), 0.5);
    l.pose_unloaded_joints(None, 0.0);
    assert_close(
        l.skins[0].joint_matrices(&l.scene).unwrap()[0],
        Mat4::IDENTITY,
        "rest",
    );
    assert!(l.unloaded_rig().unwrap().world(0, Some(0), 0.5).is_none());
}
