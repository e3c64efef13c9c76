//! The player's one-pass frame (issue 26): sampling checks what it samples, so `apply`
//! makes no pass of its own over the pose, and the pose write checks each value in the
//! task that writes it ([`PoseWriter::set_range_par_each`]). What the player samples
//! from validated finite keys is finite with unit rotations by construction, so the write
//! never refuses it; a sample that overflows `f32` is still refused before anything is
//! written. On local rayon pools of one and two threads, above the parallel thresholds.
//!
//! [`PoseWriter::set_range_par_each`]: armature_scenegraph::PoseWriter::set_range_par_each

use armature_animation::{
    AnimationError, Channel, Clip, DenseClip, Interpolation, Player, Property, Sampler, ValueKind,
    WritePath,
};
use armature_scenegraph::{NodeId, Scene, SceneError, Transform};
use glam::{Quat, Vec3};

/// Above the player's parallel sampling threshold and the scene's parallel write one.
const N: usize = 20_000;

/// A 4-ary tree of `n` nodes.
fn tree(n: usize) -> (Scene, Vec<NodeId>) {
    let mut s = Scene::new();
    let mut ids: Vec<NodeId> = Vec::new();
    for i in 0..n {
        let parent = (i > 0).then(|| ids[(i - 1) / 4]);
        let local = Transform::from_translation(Vec3::new(0.5, 0.1 * (i % 7) as f32, 0.0));
        ids.push(s.spawn(parent, local).unwrap());
    }
    s.update();
    (s, ids)
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

/// Every local and world matrix, in dense order.
fn state(s: &Scene) -> Vec<(Transform, [f32; 12])> {
    let frame = s.frame();
    (0..frame.len())
        .map(|i| {
            let id = frame.node_id(i).unwrap();
            (s.local(id).unwrap(), s.world(id).unwrap().to_cols_array())
        })
        .collect()
}

/// T, R and S channels on every node, by `interpolation` (STEP, LINEAR or CUBICSPLINE;
/// cubic rotations with tangents that take the spline far off the unit sphere), keys in
/// ordinary ranges.
fn clip(ids: &[NodeId], interpolation: Interpolation) -> Clip {
    let times = vec![0.0, 0.3, 1.0, 1.6];
    let mut channels = Vec::new();
    for (i, &id) in ids.iter().enumerate() {
        let a = (i % 101) as f32 * 0.03;
        let t = [Vec3::ZERO, Vec3::X, Vec3::new(a, 1.0, 0.0), Vec3::Y];
        let r = [
            Quat::IDENTITY,
            Quat::from_rotation_z(1.0 + a),
            Quat::from_rotation_x(-2.5),
            Quat::from_rotation_y(2.0 - a),
        ];
        let s = [Vec3::ONE, Vec3::splat(1.5), Vec3::splat(0.5), Vec3::ONE];
        let cubic = interpolation == Interpolation::CubicSpline;
        // Cubic: in-tangent, value, out-tangent per key.
        let flat = |values: Vec<Vec<f32>>| -> Vec<f32> {
            values
                .into_iter()
                .flat_map(|v| {
                    if cubic {
                        let tangent: Vec<f32> = v.iter().map(|x| 3.0 * x - a).collect();
                        [tangent.clone(), v, tangent].concat()
                    } else {
                        v
                    }
                })
                .collect()
        };
        let v3 = |v: &[Vec3]| flat(v.iter().map(|x| x.to_array().to_vec()).collect());
        let q = flat(r.iter().map(|x| x.to_array().to_vec()).collect());
        for (property, kind, values) in [
            (Property::Translation, ValueKind::Vec3, v3(&t)),
            (Property::Rotation, ValueKind::Quat, q),
            (Property::Scale, ValueKind::Vec3, v3(&s)),
        ] {
            let sampler = Sampler::new(interpolation, kind, times.clone(), values).unwrap();
            channels.push(Channel::new(id, property, sampler).unwrap());
        }
    }
    Clip::new("all", channels).unwrap()
}

/// Samples of validated finite keys are finite with unit rotations, whatever the
/// interpolation: the one-pass write takes every one of them, frame after frame, and two
/// threads give the bits of one.
#[test]
fn sampled_poses_are_never_refused_and_two_threads_match_one() {
    for interpolation in [
        Interpolation::Step,
        Interpolation::Linear,
        Interpolation::CubicSpline,
    ] {
        let (one, two) = (pool(1), pool(2));
        let (mut a, ids_a) = tree(N);
        let (mut b, ids_b) = tree(N);
        let mut pa = Player::new(&a, vec![clip(&ids_a, interpolation)]).unwrap();
        let mut pb = Player::new(&b, vec![clip(&ids_b, interpolation)]).unwrap();
        pa.add_layer(0).unwrap();
        pb.add_layer(0).unwrap();
        for frame in 0..5 {
            let dt = 0.37;
            one.install(|| pa.update(&mut a, dt)).unwrap();
            two.install(|| pb.update(&mut b, dt)).unwrap();
            assert_eq!(pb.last_write(), Some(WritePath::Dense));
            for (k, &id) in ids_b.iter().enumerate().step_by(37) {
                let r = Quat::from_slice(pb.value(id, Property::Rotation).unwrap());
                assert!(
                    (r.length_squared() - 1.0).abs() <= 4.0 * f32::EPSILON,
                    "{interpolation:?}, frame {frame}, node {k}: {r}"
                );
            }
            a.update();
            b.update();
            assert!(state(&a) == state(&b), "{interpolation:?}, frame {frame}");
        }
    }
}

/// A clip whose translation keys are finite but so far apart that the interpolation
/// overflows `f32` between them: the overflowing frame is refused before anything is
/// written (the check folded into sampling), on one thread and on two; a frame on a key
/// is written.
#[test]
fn an_overflowing_sample_is_refused_before_any_write() {
    for threads in [1, 2] {
        let p = pool(threads);
        let (mut s, ids) = tree(N);
        let mut channels = vec![];
        for (i, &id) in ids.iter().enumerate() {
            let far = if i == N / 2 { 3e38 } else { 1.0 };
            let keys = [Vec3::splat(-far), Vec3::splat(far)];
            let sampler = Sampler::vec3(Interpolation::Linear, vec![0.0, 1.0], &keys).unwrap();
            channels.push(Channel::new(id, Property::Translation, sampler).unwrap());
        }
        let mut player = Player::new(&s, vec![Clip::new("far", channels).unwrap()]).unwrap();
        let layer = player.add_layer(0).unwrap();
        let before = state(&s);
        // Half-way: -3e38 + 6e38 · 0.5 overflows to infinity and then NaN.
        let err = p.install(|| player.update(&mut s, 0.5)).unwrap_err();
        assert!(
            matches!(err, AnimationError::BadParameter { .. }),
            "{threads} threads: {err}"
        );
        s.update();
        assert!(state(&s) == before, "{threads} threads: the scene changed");
        // On the first key the values are finite: written, by the fast path.
        player.seek(layer, 0.0).unwrap();
        p.install(|| player.update(&mut s, 0.0)).unwrap();
        assert_eq!(player.last_write(), Some(WritePath::Dense));
        s.update();
        let mid = ids[N / 2];
        assert_eq!(s.local(mid).unwrap().translation(), Vec3::splat(-3e38));
        assert_eq!(s.local(ids[0]).unwrap().translation(), Vec3::NEG_ONE);
    }
}

/// `DenseClip::write` writes every valid row and refuses the bad ones (their nodes keep
/// their locals), naming the first; two threads give the bits of one.
#[test]
fn a_dense_write_with_bad_rows_writes_the_others() {
    let mut results = Vec::new();
    for threads in [1, 2] {
        let p = pool(threads);
        let (mut s, ids) = tree(N);
        let mut dense = DenseClip::new(&s, clip(&ids, Interpolation::Linear)).unwrap();
        let mut pose = dense.rest_pose();
        dense.sample(0.7, &mut pose).unwrap();
        let (bad, worse) = (N / 3, 2 * N / 3);
        pose[bad].0.x = f32::NAN;
        pose[worse].1 = Quat::from_xyzw(0.0, 0.0, 0.0, 2.0);
        let frame = s.frame();
        let (bad_id, worse_id) = (frame.node_id(bad).unwrap(), frame.node_id(worse).unwrap());
        let (bad_local, worse_local) = (s.local(bad_id).unwrap(), s.local(worse_id).unwrap());
        let mut writer = s.pose_writer(dense.order_generation()).unwrap();
        let err = p.install(|| dense.write(&mut writer, &pose)).unwrap_err();
        drop(writer);
        match err {
            AnimationError::Scene(SceneError::InvalidTransform { node, .. }) => {
                assert_eq!(node, Some(bad_id), "{threads} threads: the first bad row")
            }
            other => panic!("{threads} threads: {other}"),
        }
        s.update();
        assert_eq!(s.local(bad_id).unwrap(), bad_local);
        assert_eq!(s.local(worse_id).unwrap(), worse_local);
        let frame = s.frame();
        for k in [0, bad - 1, bad + 1, worse + 1, N - 1] {
            let (t, r, sc) = pose[k];
            let id = frame.node_id(k).unwrap();
            assert_eq!(
                s.local(id).unwrap(),
                Transform::from_trs(t, r, sc),
                "row {k}"
            );
        }
        results.push(state(&s));
    }
    assert!(results[0] == results[1], "two threads differ from one");
}

/// A clip of LINEAR translations on every node, ordinary keys except for a few nodes whose
/// keys are near ±3e38 (their interpolation overflows between the keys).
fn far_clip(ids: &[NodeId], far: &[usize]) -> Clip {
    let channels = ids
        .iter()
        .enumerate()
        .map(|(i, &id)| {
            let x = if far.contains(&i) {
                3e38
            } else {
                1.0 + (i % 5) as f32
            };
            let keys = [Vec3::splat(-x), Vec3::new(x, 0.5, -x)];
            let sampler = Sampler::vec3(Interpolation::Linear, vec![0.0, 0.8], &keys).unwrap();
            Channel::new(id, Property::Translation, sampler).unwrap()
        })
        .collect();
    Clip::new("far", channels).unwrap()
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(6))]

    /// With or without overflowing nodes, at any time: a frame on two threads gives what
    /// it gives on one (the same error, or the same scene), and a refused frame leaves the
    /// scene as it was.
    #[test]
    fn refusals_and_writes_are_the_same_on_one_and_two_threads(
        far in proptest::collection::vec(0..N, 0..3),
        dts in proptest::collection::vec(0.0f32..0.5, 3),
    ) {
        let (one, two) = (pool(1), pool(2));
        let (mut a, ids_a) = tree(N);
        let (mut b, ids_b) = tree(N);
        let mut pa = Player::new(&a, vec![far_clip(&ids_a, &far)]).unwrap();
        let mut pb = Player::new(&b, vec![far_clip(&ids_b, &far)]).unwrap();
        pa.add_layer(0).unwrap();
        pb.add_layer(0).unwrap();
        for (f, &dt) in dts.iter().enumerate() {
            let before = state(&b);
            let ra = one.install(|| pa.update(&mut a, dt));
            let rb = two.install(|| pb.update(&mut b, dt));
            proptest::prop_assert_eq!(
                format!("{:?}", ra.as_ref().err()),
                format!("{:?}", rb.as_ref().err()),
                "frame {}", f
            );
            a.update();
            b.update();
            if rb.is_err() {
                proptest::prop_assert!(state(&b) == before, "frame {}: the scene changed", f);
            }
            proptest::prop_assert!(state(&a) == state(&b), "frame {}", f);
        }
    }
}
