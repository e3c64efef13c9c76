use super::*;
use crate::{Channel, Interpolation, Sampler};
use armature_kinematics::Joint;
use armature_scenegraph::Transform;
use glam::{Quat, Vec3};
use proptest::prelude::*;

/// A scene with two nodes: `a` at rest translation (0, 1, 0) rotated 0.3 about x, scale 2;
/// `b` a child of `a`.
fn scene() -> (Scene, NodeId, NodeId) {
    let mut s = Scene::new();
    let a = s
        .spawn(
            None,
            Transform::from_trs(Vec3::Y, Quat::from_rotation_x(0.3), Vec3::splat(2.0)),
        )
        .unwrap();
    let b = s.spawn(Some(a), Transform::IDENTITY).unwrap();
    s.update();
    (s, a, b)
}

fn slide(node: NodeId, to: Vec3) -> Clip {
    let t = Sampler::vec3(Interpolation::Linear, vec![0.0, 2.0], &[Vec3::ZERO, to]).unwrap();
    Clip::new(
        "slide",
        vec![Channel::new(node, Property::Translation, t).unwrap()],
    )
    .unwrap()
}

#[test]
fn unanimated_properties_keep_their_rest_values() {
    let (mut s, a, b) = scene();
    let mut p = Player::new(&s, vec![slide(a, Vec3::new(4.0, 0.0, 0.0))]).unwrap();
    p.add_layer(0).unwrap();
    p.update(&mut s, 1.5).unwrap();
    let (t, r, sc) = s.local(a).unwrap().to_trs();
    assert_eq!(t, Vec3::new(3.0, 0.0, 0.0));
    assert_eq!(r, Quat::from_rotation_x(0.3));
    assert_eq!(sc, Vec3::splat(2.0));
    assert_eq!(
        s.local(b).unwrap(),
        Transform::IDENTITY,
        "b is not animated"
    );
    assert_eq!(p.value(a, Property::Translation).unwrap(), &[3.0, 0.0, 0.0]);
    assert_eq!(p.value(a, Property::Rotation), None);
    // Outside code turns `a`; the player keeps its captured rest rotation until told.
    s.set_local(a, Transform::from_rotation(Quat::from_rotation_y(1.0)))
        .unwrap();
    p.update(&mut s, 0.0).unwrap();
    assert_eq!(s.local(a).unwrap().to_trs().1, Quat::from_rotation_x(0.3));
    s.set_local(a, Transform::from_rotation(Quat::from_rotation_y(1.0)))
        .unwrap();
    p.capture_rest(&s).unwrap();
    p.update(&mut s, 0.0).unwrap();
    let (t, r, sc) = s.local(a).unwrap().to_trs();
    assert_eq!(
        (t, r, sc),
        (
            Vec3::new(3.0, 0.0, 0.0),
            Quat::from_rotation_y(1.0),
            Vec3::ONE
        )
    );
}

#[test]
fn loop_modes_map_the_clock() {
    let (mut s, a, _) = scene();
    let mut p = Player::new(&s, vec![slide(a, Vec3::X)]).unwrap();
    let l = p.add_layer(0).unwrap();
    let mut at = |mode, clock: f32| {
        p.set_loop_mode(l, mode).unwrap();
        p.seek(l, clock).unwrap();
        p.time(l).unwrap()
    };
    assert_eq!(at(LoopMode::Repeat, 2.5), 0.5);
    assert_eq!(at(LoopMode::Repeat, -0.5), 1.5);
    assert_eq!(at(LoopMode::Once, 2.5), 2.0);
    assert_eq!(at(LoopMode::Once, -1.0), 0.0);
    assert_eq!(at(LoopMode::PingPong, 2.5), 1.5);
    assert_eq!(at(LoopMode::PingPong, 4.5), 0.5);
    // Paused layers keep their time; speed scales dt; negative speed runs backwards.
    p.set_loop_mode(l, LoopMode::Once).unwrap();
    p.seek(l, 1.0).unwrap();
    p.set_speed(l, -0.5).unwrap();
    p.advance(1.0).unwrap();
    assert_eq!(p.time(l).unwrap(), 0.5);
    p.pause(l).unwrap();
    p.advance(1.0).unwrap();
    assert_eq!(p.time(l).unwrap(), 0.5);
    p.play(l).unwrap();
    p.update(&mut s, 0.5).unwrap();
    assert_eq!(
        s.local(a).unwrap().translation(),
        Vec3::new(0.125, 0.0, 0.0)
    );
}

#[test]
fn two_layers_blend_by_the_documented_rule() {
    let (mut s, a, _) = scene();
    let clips = vec![
        slide(a, Vec3::new(4.0, 0.0, 0.0)),
        slide(a, Vec3::new(0.0, 8.0, 0.0)),
    ];
    let mut p = Player::new(&s, clips).unwrap();
    let l0 = p.add_layer(0).unwrap();
    let l1 = p.add_layer(1).unwrap();
    p.seek(l0, 2.0).unwrap();
    p.seek(l1, 1.0).unwrap();
    p.set_loop_mode(l0, LoopMode::Once).unwrap();
    // W = 1 + 1 = 2: (4, 0, 0) and (0, 4, 0) averaged.
    p.update(&mut s, 0.0).unwrap();
    assert_eq!(s.local(a).unwrap().translation(), Vec3::new(2.0, 2.0, 0.0));
    // W = 0.25 + 0.25: 0.25·(4,0,0) + 0.25·(0,4,0) + 0.5·rest (0,1,0).
    p.set_weight(l0, 0.25).unwrap();
    p.set_weight(l1, 0.25).unwrap();
    p.update(&mut s, 0.0).unwrap();
    assert_eq!(s.local(a).unwrap().translation(), Vec3::new(1.0, 1.5, 0.0));
    // W = 0: the rest value.
    p.set_weight(l0, 0.0).unwrap();
    p.set_weight(l1, 0.0).unwrap();
    p.update(&mut s, 0.0).unwrap();
    assert_eq!(s.local(a).unwrap().translation(), Vec3::Y);
}

#[test]
fn crossfade_ends_on_the_target() {
    let (mut s, a, _) = scene();
    let clips = vec![
        slide(a, Vec3::new(4.0, 0.0, 0.0)),
        slide(a, Vec3::new(0.0, 8.0, 0.0)),
    ];
    let mut p = Player::new(&s, clips).unwrap();
    let l0 = p.add_layer(0).unwrap();
    let l1 = p.add_layer(1).unwrap();
    p.set_weight(l1, 0.0).unwrap();
    p.crossfade(l0, l1, 1.0).unwrap();
    p.advance(0.25).unwrap();
    assert_eq!(p.layer(l0).unwrap().weight(), 0.75);
    assert_eq!(p.layer(l1).unwrap().weight(), 0.25);
    p.advance(1.0).unwrap();
    assert_eq!(p.layer(l0).unwrap().weight(), 0.0);
    assert_eq!(p.layer(l1).unwrap().weight(), 1.0);
    assert!(!p.layer(l0).unwrap().is_playing());
    p.update(&mut s, 0.0).unwrap();
    // Layer 1 has run 1.25 s: (0, 5, 0).
    assert_eq!(s.local(a).unwrap().translation(), Vec3::new(0.0, 5.0, 0.0));
    assert!(p.crossfade(l0, l0, 1.0).is_err());
    assert!(p.crossfade(l0, l1, -1.0).is_err());
    assert!(p.crossfade(l0, LayerId(9), 1.0).is_err());
}

#[test]
fn joints_are_animated_clamped_and_mimics_follow() {
    let mut s = Scene::new();
    let base = s.spawn(None, Transform::IDENTITY).unwrap();
    let l1 = s.spawn(Some(base), Transform::IDENTITY).unwrap();
    s.insert(l1, Joint::revolute("j1", Vec3::Z, -1.0, 1.0).unwrap())
        .unwrap();
    let l2 = s.spawn(Some(l1), Transform::IDENTITY).unwrap();
    let follower = Joint::revolute("j2", Vec3::Z, -5.0, 5.0)
        .unwrap()
        .with_mimic(l1, 2.0, 0.0)
        .unwrap();
    s.insert(l2, follower).unwrap();
    // A cubic track that overshoots the upper limit 1 between its keys.
    let q = Sampler::scalars(
        Interpolation::CubicSpline,
        1,
        vec![0.0, 1.0],
        vec![0.0, 0.0, 4.0, -4.0, 1.0, 0.0],
    )
    .unwrap();
    let clip = Clip::new(
        "wave",
        vec![Channel::new(l1, Property::JointPosition, q).unwrap()],
    )
    .unwrap();
    let mut p = Player::new(&s, vec![clip]).unwrap();
    let layer = p.add_layer(0).unwrap();
    p.set_loop_mode(layer, LoopMode::Once).unwrap();
    // s = 0.25: h10 = 0.140625, h01 = 0.15625, h11 = −0.046875:
    // 0.140625·4 + 0.15625·1 + (−0.046875)·(−4) = 0.90625.
    p.update(&mut s, 0.25).unwrap();
    assert_eq!(p.value(l1, Property::JointPosition).unwrap(), &[0.90625]);
    assert_eq!(s.get::<Joint>(l1).unwrap().value(), 0.90625);
    assert_eq!(
        s.get::<Joint>(l2).unwrap().value(),
        1.8125,
        "mimic: 2 × leader"
    );
    let expected = Quat::from_rotation_z(0.90625);
    let (_, r, _) = s.local(l1).unwrap().to_trs();
    assert!(r.abs_diff_eq(expected, 1e-6));
    // s = 0.75: h10 = 0.046875, h01 = 0.84375, h11 = −0.140625:
    // 0.1875 + 0.84375 + 0.5625 = 1.59375, above the upper limit 1.
    p.update(&mut s, 0.5).unwrap();
    assert_eq!(p.value(l1, Property::JointPosition).unwrap(), &[1.59375]);
    assert_eq!(
        s.get::<Joint>(l1).unwrap().value(),
        1.0,
        "clamped into the limits"
    );
    // The follower loses its joint: the next write is refused and changes nothing.
    s.remove::<Joint>(l2).unwrap();
    let before = s.local(l1).unwrap();
    p.seek(layer, 0.25).unwrap();
    let e = p.update(&mut s, 0.0).unwrap_err();
    assert!(matches!(e, AnimationError::JointsChanged { .. }), "{e}");
    assert_eq!(s.local(l1).unwrap(), before);
    assert_eq!(s.get::<Joint>(l1).unwrap().value(), 1.0);
}

#[test]
fn binding_errors_are_typed() {
    let (mut s, a, b) = scene();
    s.insert(b, Joint::floating("free")).unwrap();
    let one = Sampler::scalars(Interpolation::Linear, 1, vec![0.0], vec![0.0]).unwrap();
    let joint_clip = |n| {
        Clip::new(
            "j",
            vec![Channel::new(n, Property::JointPosition, one.clone()).unwrap()],
        )
        .unwrap()
    };
    assert!(matches!(
        Player::new(&s, vec![joint_clip(a)]),
        Err(AnimationError::BadJointChannel { channel: 0, .. })
    ));
    let err = Player::new(&s, vec![joint_clip(b)]).unwrap_err();
    assert!(err.to_string().contains("floating"), "{err}");
    // Joint and transform channels on one node.
    let seven = Sampler::new(
        Interpolation::Linear,
        crate::ValueKind::Floating,
        vec![0.0],
        vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    )
    .unwrap();
    let both = vec![
        Clip::new(
            "j",
            vec![Channel::new(b, Property::JointPosition, seven).unwrap()],
        )
        .unwrap(),
        slide(b, Vec3::X),
    ];
    assert!(matches!(
        Player::new(&s, both),
        Err(AnimationError::ConflictingChannels { .. })
    ));
    // A target from another scene.
    let (other, foreign, _) = scene();
    drop(other);
    assert!(matches!(
        Player::new(&s, vec![slide(foreign, Vec3::X)]),
        Err(AnimationError::BadTarget { .. })
    ));
    assert!(matches!(
        Player::new(&s, vec![]).unwrap().add_layer(0),
        Err(AnimationError::NoSuchClip { index: 0, len: 0 })
    ));
}

#[test]
fn a_despawned_target_changes_nothing() {
    let (mut s, a, b) = scene();
    let clips = vec![slide(a, Vec3::X), slide(b, Vec3::X)];
    let mut p = Player::new(
        &s,
        vec![
            Clip::new(
                "both",
                clips
                    .into_iter()
                    .flat_map(|c| c.channels().to_vec())
                    .collect(),
            )
            .unwrap(),
        ],
    )
    .unwrap();
    p.add_layer(0).unwrap();
    s.despawn(b).unwrap();
    let before = s.local(a).unwrap();
    assert!(matches!(
        p.update(&mut s, 1.0),
        Err(AnimationError::TargetGone { node, .. }) if node == b
    ));
    assert_eq!(s.local(a).unwrap(), before);
    assert!(p.advance(f32::NAN).is_err());
    assert!(p.set_weight(LayerId(0), -1.0).is_err());
}

#[test]
fn weights_are_blended_and_rest_weights_used() {
    let (s, a, _) = scene();
    let w = Sampler::scalars(
        Interpolation::Linear,
        2,
        vec![0.0, 1.0],
        vec![0.0, 1.0, 1.0, 0.0],
    )
    .unwrap();
    let clip = Clip::new(
        "morph",
        vec![Channel::new(a, Property::Weights, w).unwrap()],
    )
    .unwrap();
    let mut p = Player::new(&s, vec![clip]).unwrap();
    let l = p.add_layer(0).unwrap();
    p.set_rest_weights(a, &[0.5, 0.5]).unwrap();
    assert!(p.set_rest_weights(a, &[0.5]).is_err());
    p.seek(l, 0.25).unwrap();
    p.set_weight(l, 0.5).unwrap();
    p.evaluate();
    // 0.5·(0.25, 0.75) + 0.5·(0.5, 0.5).
    assert_eq!(p.weights(a).unwrap(), &[0.375, 0.625]);
}

/// A random clip on nodes `a` and `b`: T, R and S LINEAR tracks.
fn random_clip(a: NodeId, b: NodeId, vals: &[f32]) -> Clip {
    let mut channels = Vec::new();
    for (i, node) in [a, b].into_iter().enumerate() {
        let v = &vals[i * 12..];
        let t = Sampler::vec3(
            Interpolation::Linear,
            vec![0.0, 1.0],
            &[Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5])],
        )
        .unwrap();
        let r = Sampler::quat(
            Interpolation::Linear,
            vec![0.0, 1.0],
            &[Quat::from_rotation_x(v[6]), Quat::from_rotation_y(v[7])],
        )
        .unwrap();
        let sc = Sampler::vec3(
            Interpolation::Linear,
            vec![0.0, 0.5],
            &[Vec3::splat(1.0 + v[8].abs()), Vec3::splat(1.0 + v[9].abs())],
        )
        .unwrap();
        channels.push(Channel::new(node, Property::Translation, t).unwrap());
        channels.push(Channel::new(node, Property::Rotation, r).unwrap());
        channels.push(Channel::new(node, Property::Scale, sc).unwrap());
    }
    Clip::new("random", channels).unwrap()
}

proptest! {
    #[test]
    fn the_single_layer_path_equals_the_blend(
        vals in prop::collection::vec(-2.0f32..2.0, 48),
        t in 0.0f32..1.5,
    ) {
        let (mut s, a, b) = scene();
        // Clip 1 animates only `a`: in the single-layer path `b` must keep its rest pose.
        let only_a = Clip::new(
            "a",
            random_clip(a, b, &vals[24..]).channels()[..3].to_vec(),
        )
        .unwrap();
        let clips = vec![random_clip(a, b, &vals), only_a];
        let mut single = Player::new(&s, clips.clone()).unwrap();
        let mut halves = Player::new(&s, clips).unwrap();
        for clip in [0, 1] {
            let l = single.add_layer(clip).unwrap();
            single.seek(l, t).unwrap();
            let h1 = halves.add_layer(clip).unwrap();
            let h2 = halves.add_layer(clip).unwrap();
            for h in [h1, h2] {
                halves.seek(h, t).unwrap();
                halves.set_weight(h, 0.5).unwrap();
            }
            if clip == 0 {
                single.set_weight(l, 0.0).unwrap();
                halves.set_weight(h1, 0.0).unwrap();
                halves.set_weight(h2, 0.0).unwrap();
            }
        }
        single.update(&mut s, 0.0).unwrap();
        let fast = [s.local(a).unwrap(), s.local(b).unwrap()];
        halves.update(&mut s, 0.0).unwrap();
        let blended = [s.local(a).unwrap(), s.local(b).unwrap()];
        prop_assert_eq!(fast[1], Transform::IDENTITY);
        for (f, b) in fast.iter().zip(&blended) {
            prop_assert!(f.to_affine().abs_diff_eq(b.to_affine(), 1e-5), "{:?} vs {:?}", f, b);
        }
    }

}

proptest! {
    #[test]
    fn a_layer_of_weight_zero_changes_nothing(
        vals in prop::collection::vec(-2.0f32..2.0, 48),
        t in 0.0f32..1.5,
        w in 0.1f32..2.0,
    ) {
        let (mut s, a, b) = scene();
        let clips = vec![random_clip(a, b, &vals), random_clip(a, b, &vals[24..])];
        // Both players bind before either writes, so they share the rest pose.
        let mut alone = Player::new(&s, clips.clone()).unwrap();
        let mut with_zero = Player::new(&s, clips).unwrap();
        let l = alone.add_layer(0).unwrap();
        alone.set_weight(l, w).unwrap();
        let z = with_zero.add_layer(1).unwrap();
        with_zero.set_weight(z, 0.0).unwrap();
        let l2 = with_zero.add_layer(0).unwrap();
        with_zero.set_weight(l2, w).unwrap();
        alone.update(&mut s, t).unwrap();
        let first = [s.local(a).unwrap(), s.local(b).unwrap()];
        with_zero.update(&mut s, t).unwrap();
        prop_assert_eq!(first, [s.local(a).unwrap(), s.local(b).unwrap()]);
    }

    #[test]
    fn crossfade_weights_sum_to_one(
        start in 0.0f32..1.5,
        seconds in 0.0f32..3.0,
        steps in prop::collection::vec(0.0f32..0.7, 1..20),
    ) {
        let (s, a, _) = scene();
        let mut p = Player::new(&s, vec![slide(a, Vec3::X), slide(a, Vec3::Y)]).unwrap();
        let from = p.add_layer(0).unwrap();
        let to = p.add_layer(1).unwrap();
        p.set_weight(from, start).unwrap();
        p.crossfade(from, to, seconds).unwrap();
        let mut prev_to = 0.0;
        for dt in steps {
            p.advance(dt).unwrap();
            let (wf, wt) = (p.layer(from).unwrap().weight(), p.layer(to).unwrap().weight());
            prop_assert!((wf + wt - 1.0).abs() < 1e-6, "{} + {}", wf, wt);
            prop_assert!(wt >= prev_to, "the target's weight only grows");
            prev_to = wt;
        }
    }

    #[test]
    fn rotation_blend_of_two_at_equal_weight_is_the_slerp_midpoint(
        a in -3.0f32..3.0, b in -3.0f32..3.0, flip in any::<bool>(),
    ) {
        let qa = Quat::from_rotation_y(a);
        let qb = Quat::from_rotation_x(b) * Quat::from_rotation_z(a);
        let qb_given = if flip { -qb } else { qb };
        let mid = crate::blend::blend_rotations(&[(qa, 0.7), (qb_given, 0.7)]).unwrap();
        let slerp = crate::sampler::slerp_unit(qa, qb, 0.5);
        prop_assert!(mid.abs_diff_eq(slerp, 1e-5) || mid.abs_diff_eq(-slerp, 1e-5));
    }
}

/// A clip animating T, R and S of every node of a small tree (uneven key times).
fn trs_clip(nodes: &[NodeId]) -> Clip {
    let mut channels = Vec::new();
    for (i, &n) in nodes.iter().enumerate() {
        let f = i as f32;
        let times = vec![0.0, 0.3 + 0.1 * f, 1.1, 2.0];
        let t = [
            Vec3::ZERO,
            Vec3::new(f, 1.0, 0.0),
            Vec3::Y,
            Vec3::new(0.0, 0.0, f),
        ];
        let r = [0.0, 1.0 + f, -2.0, 0.5].map(Quat::from_rotation_z);
        let s = [
            Vec3::ONE,
            Vec3::splat(2.0),
            Vec3::new(1.0, -1.0, 0.5),
            Vec3::ONE,
        ];
        let lin = Interpolation::Linear;
        channels.push(
            Channel::new(
                n,
                Property::Translation,
                Sampler::vec3(lin, times.clone(), &t).unwrap(),
            )
            .unwrap(),
        );
        channels.push(
            Channel::new(
                n,
                Property::Rotation,
                Sampler::quat(lin, times.clone(), &r).unwrap(),
            )
            .unwrap(),
        );
        channels.push(
            Channel::new(n, Property::Scale, Sampler::vec3(lin, times, &s).unwrap()).unwrap(),
        );
    }
    Clip::new("trs", channels).unwrap()
}

fn tree(n: usize) -> (Scene, Vec<NodeId>) {
    let mut s = Scene::new();
    let mut ids: Vec<NodeId> = Vec::new();
    for i in 0..n {
        let parent = (i > 0).then(|| ids[(i - 1) / 2]);
        ids.push(
            s.spawn(parent, Transform::from_translation(Vec3::X))
                .unwrap(),
        );
    }
    s.update();
    (s, ids)
}

/// The bulk path (order unchanged) and the `set_local` fallback (order not yet rebuilt)
/// write the same locals, and after the update the same worlds, bit for bit; after a
/// reorder the player rebinds its dense indices and still writes the right nodes.
#[test]
fn bulk_and_fallback_writes_agree_and_rebinding_follows_the_order() {
    let (mut bulk, ids_a) = tree(7);
    let (mut each, ids_b) = tree(7);
    let mut pa = Player::new(&bulk, vec![trs_clip(&ids_a)]).unwrap();
    let mut pb = Player::new(&each, vec![trs_clip(&ids_b)]).unwrap();
    pa.add_layer(0).unwrap();
    pb.add_layer(0).unwrap();
    for step in 0..6 {
        // B's order is stale when it applies (a spawn since its last update): fallback.
        let extra_b = each.spawn(None, Transform::IDENTITY).unwrap();
        pa.update(&mut bulk, 0.37).unwrap();
        pb.update(&mut each, 0.37).unwrap();
        assert_eq!(pa.last_write(), Some(WritePath::Dense), "step {step}");
        assert_eq!(pb.last_write(), Some(WritePath::PerNode), "step {step}");
        let extra_a = bulk.spawn(None, Transform::IDENTITY).unwrap();
        for (&a, &b) in ids_a.iter().zip(&ids_b) {
            assert_eq!(
                bulk.local(a).unwrap(),
                each.local(b).unwrap(),
                "step {step}"
            );
            // What the player sampled is what the scene holds.
            let t = pa.value(a, Property::Translation).unwrap();
            assert_eq!(bulk.local(a).unwrap().translation().to_array(), t);
        }
        bulk.update();
        each.update();
        for (&a, &b) in ids_a.iter().zip(&ids_b) {
            assert_eq!(bulk.world(a).unwrap(), each.world(b).unwrap());
        }
        // Move the new root first: every dense index shifts by one.
        bulk.set_sibling_index(extra_a, 0).unwrap();
        each.set_sibling_index(extra_b, 0).unwrap();
        bulk.update();
        each.update();
    }
    // The extra roots were never animated.
    for id in bulk.roots().collect::<Vec<_>>() {
        if !ids_a.contains(&id) {
            assert_eq!(bulk.local(id).unwrap(), Transform::IDENTITY);
        }
    }
}

/// The fast path is kept in every order of construction: a player built before the
/// scene's first update, and one used after a spawn and a despawn (which restore the same
/// tree but rebuild the dense order), write by dense index again once an update has
/// rebuilt the order; only the frame in between falls back to `set_local`. Both paths
/// write what a player built on the propagated scene writes, bit for bit.
#[test]
fn the_dense_path_is_kept_after_topology_changes() {
    let build = || {
        let mut s = Scene::new();
        let mut ids: Vec<NodeId> = Vec::new();
        for i in 0..7 {
            let parent = (i > 0).then(|| ids[(i - 1) / 2]);
            ids.push(
                s.spawn(parent, Transform::from_translation(Vec3::X))
                    .unwrap(),
            );
        }
        (s, ids)
    };
    // `early`: the player before the first update; `late`: the reference, after it.
    let (mut early, ids_e) = build();
    let mut pe = Player::new(&early, vec![trs_clip(&ids_e)]).unwrap();
    let (mut late, ids_l) = build();
    late.update();
    let mut pl = Player::new(&late, vec![trs_clip(&ids_l)]).unwrap();
    pe.add_layer(0).unwrap();
    pl.add_layer(0).unwrap();
    assert_eq!(pe.last_write(), None);
    let same = |a: &Scene, b: &Scene| {
        for (&x, &y) in ids_e.iter().zip(&ids_l) {
            assert_eq!(a.local(x).unwrap(), b.local(y).unwrap());
            assert_eq!(a.world(x).unwrap(), b.world(y).unwrap());
        }
    };
    // Frame 1: no order yet, so the per-node fallback.
    pe.update(&mut early, 0.25).unwrap();
    pl.update(&mut late, 0.25).unwrap();
    assert_eq!(pe.last_write(), Some(WritePath::PerNode));
    assert_eq!(pl.last_write(), Some(WritePath::Dense));
    early.update();
    late.update();
    same(&early, &late);
    // Frame 2: the order exists now, and the early player uses it.
    pe.update(&mut early, 0.25).unwrap();
    pl.update(&mut late, 0.25).unwrap();
    assert_eq!(pe.last_write(), Some(WritePath::Dense));
    assert_eq!(pe.rebind_count(), 1);
    early.update();
    late.update();
    same(&early, &late);
    // A spawn and a despawn: the same tree, a rebuilt order.
    for (scene, ids) in [(&mut early, &ids_e), (&mut late, &ids_l)] {
        let extra = scene.spawn(Some(ids[3]), Transform::IDENTITY).unwrap();
        scene.update();
        scene.despawn(extra).unwrap();
        scene.update();
    }
    for player in [&mut pe, &mut pl] {
        player.advance(0.3).unwrap();
        player.evaluate();
    }
    pe.apply(&mut early).unwrap();
    pl.apply(&mut late).unwrap();
    assert_eq!(pe.last_write(), Some(WritePath::Dense));
    assert_eq!(pl.last_write(), Some(WritePath::Dense));
    assert_eq!((pe.rebind_count(), pl.rebind_count()), (2, 1));
    early.update();
    late.update();
    same(&early, &late);
    // And many frames later it is still the dense path, with no further rebinds.
    for _ in 0..5 {
        pe.update(&mut early, 0.1).unwrap();
        pl.update(&mut late, 0.1).unwrap();
        early.update();
        late.update();
    }
    assert_eq!(pe.last_write(), Some(WritePath::Dense));
    assert_eq!(pe.rebind_count(), 2);
    same(&early, &late);
}
