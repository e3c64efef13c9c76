//! The glTF writer keeps animations: every animated corpus sample (Asset-Generator
//! `Animation_Node*`, `Animation_NodeMisc*`, `Animation_Skin*`, AnimatedMorphCube,
//! SimpleMorph) written with its clips and loaded back poses the same at every probe
//! time (world matrices and morph weights within 1e-6), the clips keep their names,
//! interpolation and keys, what cannot be written is a warning naming it, and the
//! Khronos glTF-Validator (when installed) reports no errors on the written files.

mod validator;

use validator::Validator;

use std::path::PathBuf;

use armature_animation::{Channel, Clip, Interpolation, LoopMode, Player, Property, Sampler};
use armature_loader::gltf::write::{export_with_animations, write_with_animations};
use armature_loader::{LoadOptions, Loaded, load, load_bytes};
use armature_scenegraph::{MorphWeights, Scene, Transform};
use glam::{Mat4, Vec3};

fn animated_samples() -> Option<Vec<PathBuf>> {
    let root = armature_testdata::shared_dir("gltf-samples")?;
    let mut files = Vec::new();
    for folder in ["Animation_Node", "Animation_NodeMisc", "Animation_Skin"] {
        let mut v: Vec<PathBuf> = std::fs::read_dir(root.join("glTF-Asset-Generator").join(folder))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "gltf"))
            .collect();
        v.sort();
        files.extend(v);
    }
    files.push(root.join("glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf"));
    files.push(root.join("glTF-Sample-Models/SimpleMorph/glTF/SimpleMorph.gltf"));
    Some(files)
}

fn no_images() -> LoadOptions {
    LoadOptions {
        skip_images: true,
        ..Default::default()
    }
}

/// World matrices (pre-order) and morph weights of `loaded` posed by clip `clip` at `t`.
fn posed(loaded: &mut Loaded, clip: usize, t: f32) -> Vec<(Mat4, Option<Vec<f32>>)> {
    let mut player = Player::new(&loaded.scene, vec![loaded.animations[clip].clone()]).unwrap();
    let layer = player.add_layer(0).unwrap();
    player.set_loop_mode(layer, LoopMode::Once).unwrap();
    player.seek(layer, t).unwrap();
    player.evaluate();
    player.apply(&mut loaded.scene).unwrap();
    loaded.scene.update();
    let scene = &loaded.scene;
    scene
        .iter_pre_order()
        .map(|id| {
            let weights = player.weights(id).map(<[f32]>::to_vec).or_else(|| {
                scene
                    .get::<MorphWeights>(id)
                    .ok()
                    .map(|w| w.as_slice().to_vec())
            });
            (Mat4::from(scene.world(id).unwrap()), weights)
        })
        .collect()
}

fn same_clip(a: &Clip, b: &Clip, what: &str) {
    assert_eq!(a.name(), b.name(), "{what}");
    assert_eq!(a.channels().len(), b.channels().len(), "{what}");
    assert_eq!(a.duration(), b.duration(), "{what}");
    for (ca, cb) in a.channels().iter().zip(b.channels()) {
        assert_eq!(ca.property(), cb.property(), "{what}");
        let (sa, sb) = (ca.sampler(), cb.sampler());
        assert_eq!(sa.interpolation(), sb.interpolation(), "{what}");
        assert_eq!(sa.times(), sb.times(), "{what}");
        // Bit for bit, but for rotation keys: the loader normalises them again, which may
        // move a unit quaternion by an ulp.
        assert_eq!(sa.values().len(), sb.values().len(), "{what}");
        let tol = if ca.property() == Property::Rotation {
            2e-7
        } else {
            0.0
        };
        for (x, y) in sa.values().iter().zip(sb.values()) {
            assert!(
                (x - y).abs() <= tol,
                "{what}: {:?} vs {:?}",
                sa.values(),
                sb.values()
            );
        }
    }
}

#[test]
fn written_clips_load_back_and_pose_the_same() {
    let Some(files) = animated_samples() else {
        return;
    };
    let mut poses = 0;
    for file in &files {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let original = load(file, &no_images()).unwrap();
        let export = export_with_animations(&original.scene, &original.animations).unwrap();
        let glb = export.to_glb().unwrap();
        let back = load_bytes(&glb, &no_images()).unwrap();
        assert_eq!(back.animations.len(), original.animations.len(), "{name}");
        for (a, (ca, cb)) in original.animations.iter().zip(&back.animations).enumerate() {
            same_clip(ca, cb, &format!("{name} animation {a}"));
        }
        for a in 0..original.animations.len() {
            let d = original.animations[a].duration();
            for t in [-0.45, 0.0, 0.37 * d, 0.5 * d, 0.81 * d, d, d + 2.0] {
                let mut x = load(file, &no_images()).unwrap();
                let mut y = load_bytes(&glb, &no_images()).unwrap();
                let (px, py) = (posed(&mut x, a, t), posed(&mut y, a, t));
                assert_eq!(px.len(), py.len(), "{name}");
                for (i, ((wx, mx), (wy, my))) in px.iter().zip(&py).enumerate() {
                    assert!(
                        wx.abs_diff_eq(*wy, 1e-6),
                        "{name} animation {a} t = {t} node {i}: {wx:?} vs {wy:?}"
                    );
                    assert_eq!(mx, my, "{name} animation {a} t = {t} node {i} weights");
                }
                poses += 1;
            }
        }
        // Skins are written: the same joint matrices in the loaded-back rest pose (a skin
        // with joints outside the scene is not, and the writer says so).
        let in_scene = |l: &armature_loader::Loaded| {
            l.skins
                .iter()
                .filter(|s| s.joint_nodes.iter().all(Option::is_some))
                .map(|s| s.joint_matrices(&l.scene).unwrap())
                .collect::<Vec<_>>()
        };
        let (sx, sy) = (in_scene(&original), in_scene(&back));
        assert_eq!(sx.len(), sy.len(), "{name}");
        for (mx, my) in sx.iter().zip(&sy) {
            for (x, y) in mx.iter().zip(my) {
                assert!(x.abs_diff_eq(*y, 1e-6), "{name}: {x} vs {y}");
            }
        }
        if sx.len() < original.skins.len() {
            assert!(
                export.warnings.iter().any(|w| w.contains("skin")),
                "{name}: {:?}",
                export.warnings
            );
        }
    }
    assert_eq!(poses, 21 * 7, "21 animations, 7 times each");
}

#[test]
fn what_glb_cannot_hold_is_a_warning_naming_it() {
    let mut scene = Scene::new();
    let a = scene.spawn_named("a", None, Transform::IDENTITY).unwrap();
    let gone = scene
        .spawn_named("gone", None, Transform::IDENTITY)
        .unwrap();
    let slide = Sampler::vec3(
        Interpolation::Linear,
        vec![0.0, 1.0],
        &[Vec3::ZERO, Vec3::X],
    )
    .unwrap();
    let weights = Sampler::scalars(Interpolation::Step, 2, vec![0.0], vec![0.5, 0.5]).unwrap();
    let clip = Clip::new(
        "walk",
        vec![
            Channel::new(a, Property::Translation, slide.clone()).unwrap(),
            Channel::new(a, Property::Weights, weights).unwrap(),
            Channel::new(gone, Property::Translation, slide).unwrap(),
        ],
    )
    .unwrap();
    scene.despawn(gone).unwrap();
    let only_gone = Clip::new("empty", vec![]).unwrap();
    let held = clip.clone().with_duration(3.0).unwrap();
    let e = export_with_animations(&scene, &[clip, only_gone, held]).unwrap();
    let w = &e.warnings;
    assert_eq!(w.len(), 6, "{w:?}");
    assert!(
        w[0].contains("animation 0 \"walk\" channel 1 (weights)")
            && w[0].contains("0 morph targets"),
        "{w:?}"
    );
    assert!(
        w[1].contains("channel 2 (translation)") && w[1].contains("not in the scene"),
        "{w:?}"
    );
    assert!(
        w[2].contains("animation 1 \"empty\" is not written"),
        "{w:?}"
    );
    // The clip held to 3 s: the same two channel warnings, then its shorter duration.
    assert!(
        w[5].contains("animation 2 \"walk\": its duration 3 s") && w[5].contains("(1 s)"),
        "{w:?}"
    );
    let back = load_bytes(&e.to_glb().unwrap(), &LoadOptions::default()).unwrap();
    assert_eq!(back.animations.len(), 2);
    assert_eq!(back.animations[1].duration(), 1.0);
    assert_eq!(back.animations[0].name(), "walk");
    assert_eq!(back.animations[0].channels().len(), 1);
    assert_eq!(
        back.animations[0].channels()[0].property(),
        Property::Translation
    );
}

#[test]
fn validator_accepts_the_written_animations() {
    let Some(files) = animated_samples() else {
        return;
    };
    let Some(validator) = Validator::find() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let mut written = Vec::new();
    for (i, file) in files.iter().enumerate() {
        let l = load(file, &no_images()).unwrap();
        let stem = file.file_stem().unwrap().to_str().unwrap();
        for ext in ["gltf", "glb"] {
            let out = dir.path().join(format!("{i}_{stem}.{ext}"));
            write_with_animations(&l.scene, &l.animations, &out).unwrap();
            written.push(out);
        }
    }
    let reports = validator.reports(&written);
    let failures: Vec<String> = reports
        .iter()
        .filter(|r| r["errors"].as_u64().unwrap() > 0)
        .map(|r| format!("{}: {}", r["file"], r["messages"]))
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A random sampler: 1–6 keys at increasing times from `start`, `width` numbers per
/// value (three runs per key for CUBICSPLINE).
fn arb_sampler(
    kind: armature_animation::ValueKind,
) -> impl proptest::strategy::Strategy<Value = Sampler> {
    use proptest::prelude::*;
    let interp = prop_oneof![
        Just(Interpolation::Step),
        Just(Interpolation::Linear),
        Just(Interpolation::CubicSpline)
    ];
    (
        interp,
        0.0f32..3.0,
        prop::collection::vec(0.01f32..2.0, 1..6),
    )
        .prop_flat_map(move |(interp, start, gaps)| {
            let mut t = start;
            let times: Vec<f32> = gaps
                .iter()
                .map(|g| {
                    let now = t;
                    t += g;
                    now
                })
                .collect();
            let per_key = if interp == Interpolation::CubicSpline {
                3
            } else {
                1
            };
            let n = times.len() * per_key * kind.width();
            // Rotation values away from zero length (the sampler rejects zero quaternions).
            prop::collection::vec(0.1f32..1.0, n)
                .prop_map(move |values| Sampler::new(interp, kind, times.clone(), values).unwrap())
        })
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 64, ..Default::default() })]

    /// Any clip of translation, rotation and scale channels is written and read back
    /// bit for bit (times, values, interpolation, name; rotation keys to an ulp).
    #[test]
    fn any_clip_survives_the_writer(
        t in arb_sampler(armature_animation::ValueKind::Vec3),
        r in arb_sampler(armature_animation::ValueKind::Quat),
        s in arb_sampler(armature_animation::ValueKind::Vec3),
        name in "[a-z]{0,8}",
    ) {
        let mut scene = Scene::new();
        let root = scene.spawn_named("root", None, Transform::IDENTITY).unwrap();
        let child = scene.spawn_named("child", Some(root), Transform::IDENTITY).unwrap();
        let clip = Clip::new(
            name,
            vec![
                Channel::new(child, Property::Translation, t).unwrap(),
                Channel::new(root, Property::Rotation, r).unwrap(),
                Channel::new(child, Property::Scale, s).unwrap(),
            ],
        )
        .unwrap();
        let e = export_with_animations(&scene, std::slice::from_ref(&clip)).unwrap();
        proptest::prop_assert!(e.warnings.is_empty(), "{:?}", e.warnings);
        let back = load_bytes(&e.to_glb().unwrap(), &LoadOptions::default()).unwrap();
        proptest::prop_assert_eq!(back.animations.len(), 1);
        same_clip(&clip, &back.animations[0], "random clip");
        // The targets are the same nodes (by name).
        for (a, b) in clip.channels().iter().zip(back.animations[0].channels()) {
            proptest::prop_assert_eq!(scene.name(a.target()).unwrap(), back.scene.name(b.target()).unwrap());
        }
    }
}
