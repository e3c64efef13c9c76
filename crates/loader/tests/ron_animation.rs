//! The RON format's `animations` section (version 2): clips load bound to the file's
//! nodes (by name, path or position) and sample to hand-computed values; every broken
//! rule is an error naming the line and column (keyframes) or the animation and channel
//! (what needs the scene); saving is stable and exact; glTF clips survive a trip through
//! RON with the same poses.

use armature_animation::{
    Channel, Clip, Interpolation, LoopMode, Player, Property, Sampler, ValueKind,
};
use armature_loader::ron::{self, RonError};
use armature_loader::{LoadError, LoadOptions, Loaded};
use armature_scenegraph::glam::{Mat4, Quat, Vec3};
use armature_scenegraph::{NodeId, Scene, Transform};
use proptest::prelude::*;

const SCENE: &str = r#"(
    version: 2,
    nodes: [
        (
            name: "base",
            children: [
                (
                    name: "arm",
                    translation: (0, 1, 0),
                    joint: (name: "shoulder", type: Revolute, axis: (0, 0, 1), limits: (-2, 2)),
                ),
            ],
        ),
        (name: "box", mesh: Box(size: (1, 1, 1))),
        (),
    ],
    animations: [
        (
            name: "wave",
            channels: [
                (node: "arm", property: Joint, times: [0, 1, 2], values: [0, 1.5, 0]),
                (
                    node: "base",
                    property: Translation,
                    interpolation: Step,
                    times: [0.5, 1],
                    values: [(0, 0, 0), (1, 2, 3)],
                ),
                (node: 3, property: Rotation, times: [0, 2], values: [(0, 0, 0, 1), (0, 0, 1, 0)]),
                (
                    node: "box",
                    property: Scale,
                    interpolation: CubicSpline,
                    times: [0, 1],
                    // in-tangent, value, out-tangent per key
                    values: [(0, 0, 0), (1, 1, 1), (1, 1, 1), (1, 1, 1), (3, 3, 3), (0, 0, 0)],
                ),
            ],
        ),
        (name: "hold", duration: 5, channels: [(node: "base/arm", property: Joint, times: [1], values: [0.5])]),
    ],
)"#;

fn opts() -> LoadOptions {
    LoadOptions::default()
}

fn load_str(text: &str) -> Result<Loaded, LoadError> {
    ron::from_str(text, None, &opts())
}

fn ron_err(text: &str) -> RonError {
    match load_str(text) {
        Err(LoadError::Ron(e)) => e,
        Err(other) => panic!("not a RON error: {other:?}"),
        Ok(_) => panic!("loaded, but should have failed:\n{text}"),
    }
}

/// The value of `property` of `node` that clip `clip` gives at time `t`.
fn value_at(loaded: &Loaded, clip: usize, t: f32, node: NodeId, property: Property) -> Vec<f32> {
    let mut player = Player::new(&loaded.scene, vec![loaded.animations[clip].clone()]).unwrap();
    let layer = player.add_layer(0).unwrap();
    player.set_loop_mode(layer, LoopMode::Once).unwrap();
    player.seek(layer, t).unwrap();
    player.evaluate();
    player.value(node, property).unwrap().to_vec()
}

fn close(a: &[f32], b: &[f32]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6)
}

#[test]
fn clips_load_bound_by_name_path_and_position_and_sample_as_computed_by_hand() {
    let l = load_str(SCENE).unwrap();
    let s = &l.scene;
    let (base, arm, boxed) = (
        s.find_by_name("base").unwrap(),
        s.find_by_name("arm").unwrap(),
        s.find_by_name("box").unwrap(),
    );
    let unnamed = s.roots().nth(2).unwrap();
    assert_eq!(l.animations.len(), 2);
    let wave = &l.animations[0];
    assert_eq!(wave.name(), "wave");
    assert_eq!(wave.duration(), 2.0);
    let targets: Vec<(NodeId, Property)> = wave
        .channels()
        .iter()
        .map(|c| (c.target(), c.property()))
        .collect();
    assert_eq!(
        targets,
        [
            (arm, Property::JointPosition),
            (base, Property::Translation),
            (unnamed, Property::Rotation),
            (boxed, Property::Scale),
        ]
    );
    assert_eq!(
        wave.channels()[1].sampler().interpolation(),
        Interpolation::Step
    );
    // Joint: linear, 0 → 1.5 over the first second.
    assert!(close(
        &value_at(&l, 0, 0.5, arm, Property::JointPosition),
        &[0.75]
    ));
    assert!(close(
        &value_at(&l, 0, 1.5, arm, Property::JointPosition),
        &[0.75]
    ));
    // Step: the first value before the first key (0.5 s) and until the second.
    assert!(close(
        &value_at(&l, 0, 0.2, base, Property::Translation),
        &[0.0; 3]
    ));
    assert!(close(
        &value_at(&l, 0, 0.75, base, Property::Translation),
        &[0.0; 3]
    ));
    assert!(close(
        &value_at(&l, 0, 1.2, base, Property::Translation),
        &[1.0, 2.0, 3.0]
    ));
    // Slerp halfway from identity to 180° about z: 90° about z.
    let h = std::f32::consts::FRAC_1_SQRT_2;
    assert!(close(
        &value_at(&l, 0, 1.0, unnamed, Property::Rotation),
        &[0.0, 0.0, h, h]
    ));
    // Hermite at s = 0.5, t_d = 1: 0.5·1 + 0.125·1 + 0.5·3 − 0.125·1 = 2.
    assert!(close(
        &value_at(&l, 0, 0.5, boxed, Property::Scale),
        &[2.0; 3]
    ));
    // The second clip holds its one key and lasts 5 s.
    let hold = &l.animations[1];
    assert_eq!((hold.name(), hold.duration()), ("hold", 5.0));
    assert_eq!(hold.channels()[0].target(), arm);
    assert!(close(
        &value_at(&l, 1, 4.0, arm, Property::JointPosition),
        &[0.5]
    ));
    // The rest pose is the file's: loading animations moves nothing.
    assert_eq!(
        s.get::<armature_kinematics::Joint>(arm).unwrap().position(),
        &[0.0]
    );
    assert_eq!(s.local(base).unwrap(), Transform::IDENTITY);
}

#[test]
fn version_1_files_still_load_and_cannot_have_animations() {
    let l = load_str("(version: 1, nodes: [(name: \"a\")])").unwrap();
    assert!(l.animations.is_empty());
    let e = ron_err(
        "(version: 1, nodes: [(name: \"a\")], animations: [(name: \"x\", channels: [(node: \"a\", property: Scale, times: [0], values: [(1, 1, 1)])])])",
    );
    assert_eq!(
        e.to_string(),
        "<string>: animation 0 \"x\": `animations` needs `version: 2`"
    );
}

/// A one-channel file around `channel`, on line 5.
fn with_channel(channel: &str) -> String {
    format!(
        "(\n    version: 2,\n    nodes: [(name: \"a\", joint: (type: Revolute, limits: (-1, 1))), (name: \"b\", mesh: Box(size: (1, 1, 1))), (name: \"a2\", children: [(name: \"b\")]), (name: \"fixed\", joint: (type: Fixed)), (name: \"follower\", joint: (type: Revolute, mimic: (joint: \"a\")))],\n    animations: [(name: \"c\", channels: [\n{channel}\n    ])],\n)"
    )
}

#[test]
fn broken_keyframes_are_errors_with_line_and_column() {
    let cases = [
        (
            "(node: \"a\", property: Joint, times: [0, 1, 1], values: [0, 0.5, 1]),",
            "keyframe 2: time 1 is not after the previous key's 1",
        ),
        (
            "(node: \"a\", property: Joint, times: [0, 1], values: [0]),",
            "2 times need 2 values, not 1",
        ),
        (
            "(node: \"a\", property: Joint, interpolation: CubicSpline, times: [0, 1], values: [0, 0, 0, 0]),",
            "2 times need 6 values (in-tangent, value, out-tangent per key), not 4",
        ),
        (
            "(node: \"b\", property: Translation, times: [0, 1], values: [(0, 0, 0), (1, 1)]),",
            "value 0 has 3, value 1 has 2",
        ),
        (
            "(node: \"b\", property: Rotation, times: [0], values: [(0, 0, 1)]),",
            "a Rotation channel's values have 4 numbers (x, y, z, w) each, not 3",
        ),
        (
            "(node: \"b\", property: Rotation, times: [0], values: [(0, 0, 0, 0)]),",
            "keyframe 0: the rotation quaternion has zero length",
        ),
        (
            "(node: \"b\", property: Scale, times: [], values: []),",
            "a channel needs at least one key",
        ),
        (
            "(node: \"b\", property: Scale, times: [0], values: [(1, 1, 1)], speed: 2),",
            "unknown field \"speed\" in an animation channel",
        ),
        (
            "(node: \"b\", property: Colour, times: [0], values: [1]),",
            "unknown variant \"Colour\"",
        ),
        (
            "(node: \"b\", property: Scale, times: [0, inf], values: [(1, 1, 1), (1, 1, 1)]),",
            "time inf is not a finite number",
        ),
    ];
    for (channel, expected) in cases {
        let e = ron_err(&with_channel(channel));
        let RonError::Syntax { line, message, .. } = &e else {
            panic!("{channel}: not a syntax error: {e}");
        };
        assert_eq!(*line, 5, "{channel}: {e}");
        assert!(message.contains(expected), "{channel}: {e}");
        assert!(e.to_string().starts_with("<string>:5:"), "{e}");
    }
}

#[test]
fn channels_that_do_not_fit_the_scene_name_the_animation_and_channel() {
    let cases = [
        (
            "(node: \"nobody\", property: Scale, times: [0], values: [(1, 1, 1)]),",
            "animation 0 \"c\": channel 0 (node \"nobody\", Scale): no node is named \"nobody\"",
        ),
        (
            "(node: \"b\", property: Scale, times: [0], values: [(1, 1, 1)]),",
            "channel 0 (node \"b\", Scale): 2 nodes are named \"b\": name the node by its path",
        ),
        (
            "(node: 9, property: Scale, times: [0], values: [(1, 1, 1)]),",
            "channel 0 (node #9, Scale): there is no node 9: the file defines 6 nodes (0 to 5)",
        ),
        (
            "(node: \"a2/c\", property: Scale, times: [0], values: [(1, 1, 1)]),",
            "no node is named \"a2/c\" and no node is at that path",
        ),
        (
            "(node: \"b\", property: Weights, times: [0], values: [1]),",
            "2 nodes are named",
        ),
        (
            "(node: 1, property: Weights, times: [0], values: [1]),",
            "channel 0 (node #1, Weights): the channel has 1 weights per key, but the node's mesh has 0 morph targets",
        ),
        (
            "(node: 1, property: Joint, times: [0], values: [1]),",
            "channel 0: node \"b\" has no Joint component to animate",
        ),
        (
            "(node: \"fixed\", property: Joint, times: [0], values: [1]),",
            "channel 0: node \"fixed\" carries the fixed joint \"fixed\", which cannot move",
        ),
        (
            "(node: \"follower\", property: Joint, times: [0], values: [1]),",
            "carries the mimic joint \"follower\", which follows its leader",
        ),
        (
            "(node: \"a\", property: Joint, times: [0], values: [(1, 2, 3)]),",
            "takes 1 number(s) per key, but the channel holds 3 number(s) per key",
        ),
        (
            "(node: \"a\", property: Joint, times: [0], values: [1]), (node: 0, property: Rotation, times: [0], values: [(0, 0, 0, 1)]),",
            "node \"a\" has both a Joint channel and Translation/Rotation/Scale channels",
        ),
        (
            "(node: \"a2/b\", property: Scale, times: [0], values: [(1, 1, 1)]), (node: 3, property: Scale, times: [1], values: [(2, 2, 2)]),",
            "channel 1 (node #3, Scale): channel 0 already animates the scale of that node",
        ),
    ];
    for (channel, expected) in cases {
        let e = ron_err(&with_channel(channel));
        assert!(matches!(e, RonError::Animation { .. }), "{channel}: {e}");
        assert!(e.to_string().contains(expected), "{channel}: {e}");
    }
    // A path finds the second "b"; a duration shorter than the last key is refused.
    let l = load_str(&with_channel(
        "(node: \"a2/b\", property: Scale, times: [0, 2], values: [(1, 1, 1), (2, 2, 2)]),",
    ))
    .unwrap();
    assert_eq!(
        l.animations[0].channels()[0].target(),
        l.scene.find_path("a2/b").unwrap()
    );
    let short = with_channel(
        "(node: \"a2/b\", property: Scale, times: [0, 2], values: [(1, 1, 1), (2, 2, 2)]),",
    )
    .replace("(name: \"c\",", "(name: \"c\", duration: 1,");
    assert!(
        ron_err(&short)
            .to_string()
            .contains("at least the channels' last key time")
    );
}

/// A clip's name, duration and channels (target path, property, keys).
type Described = (String, f32, Vec<(String, Property, Sampler)>);

/// Every clip of `l` with its channels' targets as paths, for comparing across scenes.
fn described(l: &Loaded) -> Vec<Described> {
    l.animations
        .iter()
        .map(|c| {
            let channels = c
                .channels()
                .iter()
                .map(|ch| {
                    (
                        l.scene.path_of(ch.target()).unwrap(),
                        ch.property(),
                        ch.sampler().clone(),
                    )
                })
                .collect();
            (c.name().to_owned(), c.duration(), channels)
        })
        .collect()
}

fn save(l: &Loaded) -> ron::Saved {
    ron::to_string_with_animations(&l.scene, &l.animations).unwrap()
}

#[test]
fn saving_is_stable_and_loads_back_the_same_clips() {
    let l = load_str(SCENE).unwrap();
    let saved = save(&l);
    assert!(saved.warnings.is_empty(), "{:?}", saved.warnings);
    assert!(saved.text.contains("version: 2"), "{}", saved.text);
    // Unique names are written as names, the unnamed node by its position.
    assert!(saved.text.contains("node: \"arm\""), "{}", saved.text);
    assert!(saved.text.contains("node: 3,"), "{}", saved.text);
    assert!(saved.text.contains("duration: 5"), "{}", saved.text);
    let again = load_str(&saved.text).unwrap();
    assert_eq!(described(&again), described(&l));
    assert_eq!(save(&again).text, saved.text);
    // Without animations the writer keeps writing version 1.
    assert!(
        ron::to_string(&l.scene)
            .unwrap()
            .text
            .contains("version: 1")
    );
}

#[test]
fn clips_made_in_code_are_written_and_what_cannot_be_written_is_a_warning() {
    let mut scene = Scene::new();
    let a = scene.spawn_named("x", None, Transform::IDENTITY).unwrap();
    let b = scene
        .spawn_named("x", Some(a), Transform::IDENTITY)
        .unwrap();
    let c = scene
        .spawn_named("x", Some(a), Transform::IDENTITY)
        .unwrap();
    let gone = scene
        .spawn_named("gone", None, Transform::IDENTITY)
        .unwrap();
    let t = Sampler::vec3(
        Interpolation::Linear,
        vec![0.0, 1.0],
        &[Vec3::ZERO, Vec3::X],
    )
    .unwrap();
    let w = Sampler::scalars(Interpolation::Linear, 2, vec![0.0], vec![0.5, 0.5]).unwrap();
    let clip = Clip::new(
        "",
        vec![
            Channel::new(a, Property::Translation, t.clone()).unwrap(),
            Channel::new(b, Property::Translation, t.clone()).unwrap(),
            Channel::new(c, Property::Translation, t.clone()).unwrap(),
            Channel::new(gone, Property::Translation, t.clone()).unwrap(),
            Channel::new(a, Property::Weights, w).unwrap(),
        ],
    )
    .unwrap()
    .with_duration(3.0)
    .unwrap();
    scene.despawn(gone).unwrap();
    let saved = ron::to_string_with_animations(&scene, &[clip]).unwrap();
    // Three nodes are named "x": the root by its position (its path "x" is that
    // ambiguous name), the first child by its path, the second child (whose path finds
    // the first) by its position.
    assert!(saved.text.contains("node: 0,"), "{}", saved.text);
    assert!(saved.text.contains("node: \"x/x\""), "{}", saved.text);
    assert!(saved.text.contains("node: 2,"), "{}", saved.text);
    assert_eq!(saved.warnings.len(), 2, "{:?}", saved.warnings);
    assert!(saved.warnings[0].starts_with(
        "animation 0 channel 3 (translation) is not written: its target node is not in the scene"
    ));
    assert!(saved.warnings[1].contains("channel 4 (weights) is not written"));
    let l = load_str(&saved.text).unwrap();
    let clip = &l.animations[0];
    assert_eq!((clip.name(), clip.duration()), ("", 3.0));
    let targets: Vec<NodeId> = clip.channels().iter().map(Channel::target).collect();
    let ids: Vec<NodeId> = l.scene.iter_pre_order().collect();
    assert_eq!(targets, ids);
}

fn unit_quat() -> impl Strategy<Value = Quat> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("not zero", |(x, y, z, w)| {
            x * x + y * y + z * z + w * w > 0.01
        })
        .prop_map(|(x, y, z, w)| Quat::from_xyzw(x, y, z, w).normalize())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Any keys written and read back are the same numbers, bit for bit, and the text is
    /// the same when written again.
    #[test]
    fn any_keys_round_trip_exactly(
        steps in prop::collection::vec(0.001f32..10.0, 1..12),
        start in -5.0f32..5.0,
        quats in prop::collection::vec(unit_quat(), 12),
        moves in prop::collection::vec((-1e4f32..1e4, -1e-3f32..1e-3, -7.0f32..7.0), 36),
        cubic in any::<bool>(),
    ) {
        let times: Vec<f32> = steps.iter().scan(start, |t, s| { *t += s; Some(*t) }).collect();
        let n = times.len();
        let interp = if cubic { Interpolation::CubicSpline } else { Interpolation::Linear };
        let per = if cubic { 3 } else { 1 };
        let mut scene = Scene::new();
        let node = scene.spawn_named("n", None, Transform::IDENTITY).unwrap();
        let tr: Vec<Vec3> = moves.iter().cycle().take(n * per).map(|&(a, b, c)| Vec3::new(a, b, c)).collect();
        let rot: Vec<Quat> = quats.iter().cycle().take(n * per).copied().collect();
        let clip = Clip::new("p", vec![
            Channel::new(node, Property::Translation, Sampler::vec3(interp, times.clone(), &tr).unwrap()).unwrap(),
            Channel::new(node, Property::Rotation, Sampler::quat(interp, times.clone(), &rot).unwrap()).unwrap(),
        ]).unwrap();
        let saved = ron::to_string_with_animations(&scene, std::slice::from_ref(&clip)).unwrap();
        let l = load_str(&saved.text).unwrap();
        let back = &l.animations[0];
        for (a, b) in back.channels().iter().zip(clip.channels()) {
            prop_assert_eq!(a.sampler().times(), b.sampler().times());
            let bits = |s: &Sampler| s.values().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(a.sampler()), bits(b.sampler()));
            prop_assert_eq!(a.sampler().kind(), b.sampler().kind());
        }
        prop_assert_eq!(ron::to_string_with_animations(&l.scene, &l.animations).unwrap().text, saved.text);
    }
}

#[test]
fn gltf_sample_clips_pose_the_same_after_a_trip_through_ron() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let mut files: Vec<_> = ["Animation_Node", "Animation_NodeMisc", "Animation_Skin"]
        .iter()
        .flat_map(|f| {
            std::fs::read_dir(root.join("glTF-Asset-Generator").join(f))
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|e| e == "gltf"))
        })
        .collect();
    files.sort();
    assert!(files.len() >= 10, "{files:?}");
    let opts = LoadOptions {
        skip_images: true,
        ..Default::default()
    };
    let mut clips = 0;
    for f in &files {
        let mut gltf = armature_loader::load(f, &opts).unwrap();
        let saved = save(&gltf);
        let mut back = ron::from_str(&saved.text, None, &opts)
            .unwrap_or_else(|e| panic!("{}: {e}\n{}", f.display(), saved.text));
        assert_eq!(
            back.animations.len(),
            gltf.animations.len(),
            "{}",
            f.display()
        );
        for c in 0..gltf.animations.len() {
            let (a, b) = (&gltf.animations[c], &back.animations[c]);
            assert_eq!((a.name(), a.duration()), (b.name(), b.duration()));
            // Weights channels are left out (inline meshes have no morph targets here).
            let kept = a
                .channels()
                .iter()
                .filter(|ch| ch.property() != Property::Weights);
            assert_eq!(kept.count(), b.channels().len(), "{}", f.display());
            let d = a.duration();
            for t in [-0.5, 0.0, d * 0.3, d * 0.5, d * 0.71, d, d + 1.0] {
                let pa = worlds(&mut gltf, c, t);
                let pb = worlds(&mut back, c, t);
                assert_eq!(pa.len(), pb.len());
                for (x, y) in pa.iter().zip(&pb) {
                    assert!(
                        x.abs_diff_eq(*y, 1e-6),
                        "{} clip {c} t {t}: {x} vs {y}",
                        f.display()
                    );
                }
            }
            clips += 1;
        }
    }
    assert!(clips >= 10, "{clips}");
}

/// World matrices in pre-order with clip `clip` applied at `t` (then the rest pose again).
fn worlds(l: &mut Loaded, clip: usize, t: f32) -> Vec<Mat4> {
    let mut player = Player::new(&l.scene, vec![l.animations[clip].clone()]).unwrap();
    let layer = player.add_layer(0).unwrap();
    player.set_loop_mode(layer, LoopMode::Once).unwrap();
    player.seek(layer, t).unwrap();
    player.evaluate();
    let before: Vec<(NodeId, Transform)> = l
        .scene
        .iter_pre_order()
        .map(|n| (n, l.scene.local(n).unwrap()))
        .collect();
    player.apply(&mut l.scene).unwrap();
    l.scene.update();
    let out = l
        .scene
        .iter_pre_order()
        .map(|n| Mat4::from(l.scene.world(n).unwrap()))
        .collect();
    for (n, local) in before {
        l.scene.set_local(n, local).unwrap();
    }
    l.scene.update();
    out
}

#[test]
fn value_kinds_follow_the_property_and_width() {
    let l = load_str(&with_channel(
        "(node: \"a\", property: Joint, times: [0], values: [0.5]), (node: 1, property: Rotation, times: [0], values: [(0, 0, 0, 2)]),",
    ))
    .unwrap();
    let ch = l.animations[0].channels();
    assert_eq!(ch[0].sampler().kind(), ValueKind::Scalars(1));
    assert_eq!(ch[1].sampler().kind(), ValueKind::Quat);
    // Key rotations are normalised when read, as in glTF.
    assert_eq!(ch[1].sampler().values(), &[0.0, 0.0, 0.0, 1.0]);
}

#[test]
fn the_example_robot_waves_in_a_seamless_loop_from_its_rest_pose() {
    let path = armature_testdata::workspace_root().join("examples/scenes/robot.ron");
    let l = ron::load(&path, &opts()).unwrap();
    assert_eq!(l.animations.len(), 1);
    let wave = &l.animations[0];
    assert_eq!((wave.name(), wave.duration()), ("wave", 3.0));
    let s = &l.scene;
    let (arm, hand) = (
        s.find_by_name("upper_arm").unwrap(),
        s.find_by_name("hand").unwrap(),
    );
    let alpha = 30f32.to_radians();
    let sweep = |t: f32| value_at(&l, 0, t, arm, Property::JointPosition)[0];
    // The hand's angle about z (its rotation stays about z).
    let flap = |t: f32| {
        let q = value_at(&l, 0, t, hand, Property::Rotation);
        assert!(q[0] == 0.0 && q[1] == 0.0, "{q:?}");
        2.0 * q[2].atan2(q[3])
    };
    // Starts and ends at the file's rest pose, which loading leaves in place.
    for t in [0.0, 3.0] {
        assert!((sweep(t) - alpha).abs() < 1e-6 && flap(t).abs() < 1e-6);
    }
    assert_eq!(
        s.get::<armature_kinematics::Joint>(arm).unwrap().position(),
        &[alpha]
    );
    assert_eq!(s.local(hand).unwrap().to_trs().1, Quat::IDENTITY);
    // Close to the sines everywhere (the splines' error is under 1.5 % of the
    // amplitude), inside the joint's limits, and as fast leaving t = 0 as arriving at
    // t = 3 (a seamless loop).
    let tau = std::f32::consts::TAU;
    let forty = 40f32.to_radians();
    for i in 0..=300 {
        let t = i as f32 * 0.01;
        let (a, f) = (sweep(t), flap(t));
        let a_expected = alpha + 0.6 * (tau * t / 1.5).sin();
        assert!((a - a_expected).abs() < 0.6 * 0.015, "t {t}: {a}");
        assert!(
            (f - forty * (tau * t).sin()).abs() < forty * 0.015,
            "t {t}: {f}"
        );
        assert!(a.abs() < std::f32::consts::PI);
    }
    let h = 1e-3;
    for speed in [&|t| sweep(t), &|t| flap(t)] as [&dyn Fn(f32) -> f32; 2] {
        let leaving = (speed(h) - speed(0.0)) / h;
        let arriving = (speed(3.0) - speed(3.0 - h)) / h;
        assert!((leaving - arriving).abs() < 0.02, "{leaving} vs {arriving}");
    }
}

#[test]
fn morph_weight_channels_survive_through_gltf_mesh_references() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let src = root.join("glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf");
    let opts = LoadOptions {
        skip_images: true,
        allow_outside_root: true,
        ..Default::default()
    };
    let mut gltf = armature_loader::load(&src, &opts).unwrap();
    let weights = |l: &Loaded| {
        l.animations[0]
            .channels()
            .iter()
            .find(|c| c.property() == Property::Weights)
            .map(|c| (l.scene.path_of(c.target()).unwrap(), c.sampler().clone()))
    };
    let before = weights(&gltf).expect("the sample animates morph weights");
    // Written inline, the mesh loses its morph targets, so the channel is left out.
    let inline = save(&gltf);
    assert!(
        inline
            .warnings
            .iter()
            .any(|w| w.contains("(weights) is not written")),
        "{:?}",
        inline.warnings
    );
    // Referring to the glTF file's meshes, as `armature convert` does, keeps it.
    let tmp = tempfile::tempdir().unwrap();
    let canonical = std::fs::canonicalize(&src).unwrap();
    let depth = std::fs::canonicalize(tmp.path())
        .unwrap()
        .components()
        .count()
        - 1;
    let relative = format!(
        "{}{}",
        "../".repeat(depth),
        canonical.to_str().unwrap().trim_start_matches('/')
    );
    let tagged: Vec<(NodeId, usize)> = gltf
        .scene
        .iter::<armature_scenegraph::MeshRef>()
        .filter_map(|(id, m)| gltf.mesh_index(m.0).map(|i| (id, i)))
        .collect();
    for (id, index) in tagged {
        let key = ron::GltfMeshKey::Index(index);
        let tag = ron::GltfMesh {
            path: relative.clone(),
            mesh: key,
        };
        gltf.scene.insert(id, tag).unwrap();
    }
    let file = tmp.path().join("cube.ron");
    let warnings = ron::save_with_animations(&gltf.scene, &gltf.animations, &file).unwrap();
    assert!(
        !warnings.iter().any(|w| w.contains("weights")),
        "{warnings:?}"
    );
    let back = ron::load(&file, &opts).unwrap();
    assert_eq!(weights(&back), Some(before));
    let (node, _) = weights(&back).unwrap();
    let node = back.scene.find_path(&node).unwrap();
    let gltf_node = gltf
        .scene
        .find_path(&back.scene.path_of(node).unwrap())
        .unwrap();
    for t in [0.0, 0.4, 1.1, 9.0] {
        let a = value_at(&gltf, 0, t, gltf_node, Property::Weights);
        let b = value_at(&back, 0, t, node, Property::Weights);
        assert_eq!(a, b, "t {t}");
    }
}
