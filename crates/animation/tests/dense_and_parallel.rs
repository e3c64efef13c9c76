//! The dense sampling path ([`DenseClip`]) against the player, and parallel sampling
//! against serial sampling (bit for bit, on local rayon pools of one and two threads).

mod common;

use armature_animation::parallel::PARALLEL_MIN_ITEMS;
use armature_animation::{
    AnimationError, Channel, Clip, DenseClip, Interpolation, Player, Property, Sampler,
};
use armature_scenegraph::{NodeId, Scene, Transform};
use common::Rng;
use glam::{Quat, Vec3};
use proptest::prelude::*;

/// A 4-ary tree of `n` nodes (spawned in depth-first order or not, by `shuffle`).
fn tree(n: usize) -> (Scene, Vec<NodeId>) {
    let mut s = Scene::new();
    let mut ids: Vec<NodeId> = Vec::new();
    for i in 0..n {
        let parent = (i > 0).then(|| ids[(i - 1) / 4]);
        ids.push(
            s.spawn(parent, Transform::from_translation(Vec3::X))
                .unwrap(),
        );
    }
    (s, ids)
}

/// T, R and S channels (LINEAR, uneven keys) on every `every`-th node.
fn clip(ids: &[NodeId], seed: u64, every: usize) -> Clip {
    let mut rng = Rng(seed | 1);
    let lin = Interpolation::Linear;
    let mut channels = Vec::new();
    for &id in ids.iter().step_by(every) {
        let k = 2 + (rng.f() * 6.0) as usize;
        let t: Vec<Vec3> = (0..k).map(|_| rng.v(-1.0, 1.0)).collect();
        let r: Vec<Quat> = (0..k).map(|_| rng.q()).collect();
        let s: Vec<Vec3> = (0..k).map(|_| rng.v(0.5, 1.5)).collect();
        let (tt, tr, ts) = (rng.times(k), rng.times(k), rng.times(k));
        channels.push(
            Channel::new(
                id,
                Property::Translation,
                Sampler::vec3(lin, tt, &t).unwrap(),
            )
            .unwrap(),
        );
        channels.push(
            Channel::new(id, Property::Rotation, Sampler::quat(lin, tr, &r).unwrap()).unwrap(),
        );
        channels
            .push(Channel::new(id, Property::Scale, Sampler::vec3(lin, ts, &s).unwrap()).unwrap());
    }
    Clip::new("c", channels).unwrap()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn worlds(s: &Scene) -> Vec<[f32; 12]> {
    s.frame()
        .world_matrices()
        .iter()
        .map(|m| {
            let mut a = [0.0; 12];
            a.copy_from_slice(&m.to_cols_array());
            a
        })
        .collect()
}

/// The dense path writes what the player writes, bit for bit: locals and world matrices,
/// frame after frame, with gaps in the animated nodes (several runs).
#[test]
fn a_dense_clip_writes_what_the_player_writes() {
    for every in [1, 3] {
        let (mut a, ids_a) = tree(200);
        let (mut b, ids_b) = tree(200);
        a.update();
        b.update();
        let mut player = Player::new(&a, vec![clip(&ids_a, 7, every)]).unwrap();
        let layer = player.add_layer(0).unwrap();
        let mut dense = DenseClip::new(&b, clip(&ids_b, 7, every)).unwrap();
        assert_eq!(dense.len(), 200usize.div_ceil(every));
        let runs = dense.runs().len();
        assert!(
            if every == 1 { runs == 1 } else { runs > 10 },
            "{runs} runs"
        );
        assert_eq!(
            dense.runs().map(|(_, r)| r.len()).sum::<usize>(),
            dense.len()
        );
        let mut pose = dense.rest_pose();
        for _ in 0..12 {
            player.advance(0.37).unwrap();
            player.evaluate();
            player.apply(&mut a).unwrap();
            // The player's clip repeats; sample the dense clip at the same clip time.
            let time = player.time(layer).unwrap();
            dense.sample(time, &mut pose).unwrap();
            let mut writer = b.pose_writer(dense.order_generation()).unwrap();
            assert_eq!(dense.write(&mut writer, &pose).unwrap(), dense.len());
            drop(writer);
            a.update();
            b.update();
            for (&x, &y) in ids_a.iter().zip(&ids_b) {
                assert_eq!(a.local(x).unwrap(), b.local(y).unwrap());
            }
            assert_eq!(worlds(&a), worlds(&b));
        }
    }
}

#[test]
fn dense_clip_errors_are_typed_and_rebinding_follows_the_order() {
    let (mut s, ids) = tree(20);
    assert_eq!(
        DenseClip::new(&s, clip(&ids, 3, 1)).unwrap_err(),
        AnimationError::OrderOutOfDate
    );
    s.update();
    let weights = Sampler::scalars(Interpolation::Linear, 1, vec![0.0, 1.0], vec![0.0, 1.0]);
    let w = Channel::new(ids[0], Property::Weights, weights.unwrap()).unwrap();
    let err = DenseClip::new(&s, Clip::new("w", vec![w]).unwrap()).unwrap_err();
    assert!(matches!(err, AnimationError::BadParameter { .. }), "{err}");
    let mut dense = DenseClip::new(&s, clip(&ids, 3, 2)).unwrap();
    let mut short = vec![(Vec3::ZERO, Quat::IDENTITY, Vec3::ONE); dense.len() - 1];
    assert!(matches!(
        dense.sample(0.5, &mut short),
        Err(AnimationError::OutputLength { .. })
    ));
    // An unanimated node between two runs keeps its local.
    let mut pose = dense.rest_pose();
    dense.sample(0.5, &mut pose).unwrap();
    let mut writer = s.pose_writer(dense.order_generation()).unwrap();
    dense.write(&mut writer, &pose).unwrap();
    drop(writer);
    s.update();
    assert_eq!(
        s.local(ids[1]).unwrap(),
        Transform::from_translation(Vec3::X)
    );
    // A new root in front shifts every dense index: after an update, rebind.
    let front = s.spawn(None, Transform::IDENTITY).unwrap();
    s.set_sibling_index(front, 0).unwrap();
    s.update();
    assert!(s.pose_writer(dense.order_generation()).is_none());
    dense.rebind(&s).unwrap();
    assert_eq!(dense.dense_indices()[0], 1);
    let mut pose = dense.rest_pose();
    dense.sample(0.9, &mut pose).unwrap();
    let mut writer = s.pose_writer(dense.order_generation()).unwrap();
    dense.write(&mut writer, &pose).unwrap();
    drop(writer);
    s.update();
    let (t, r, sc) = pose[0];
    assert_eq!(s.local(ids[0]).unwrap(), Transform::from_trs(t, r, sc));
    assert_eq!(s.local(front).unwrap(), Transform::IDENTITY);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    /// Sampling on two threads (split into ranges) gives the serial result bit for bit,
    /// for the player and the dense clip, in scenes above the parallel threshold.
    #[test]
    fn parallel_sampling_is_bit_identical_to_serial(seed in any::<u64>(), dt in 0.01f32..0.7) {
        let n = PARALLEL_MIN_ITEMS + 1_000; // rows (and channels): above the threshold
        let (one, two) = (pool(1), pool(2));
        let (mut a, ids_a) = tree(n);
        let (mut b, ids_b) = tree(n);
        a.update();
        b.update();
        let mut pa = Player::new(&a, vec![clip(&ids_a, seed, 1)]).unwrap();
        let mut pb = Player::new(&b, vec![clip(&ids_b, seed, 1)]).unwrap();
        pa.add_layer(0).unwrap();
        pb.add_layer(0).unwrap();
        let mut da = DenseClip::new(&a, clip(&ids_a, seed, 1)).unwrap();
        let mut db = da.clone();
        let (mut xa, mut xb) = (da.rest_pose(), db.rest_pose());
        prop_assert!(da.len() >= PARALLEL_MIN_ITEMS);
        for f in 0..4 {
            one.install(|| pa.update(&mut a, dt)).unwrap();
            two.install(|| pb.update(&mut b, dt)).unwrap();
            a.update();
            b.update();
            prop_assert!(worlds(&a) == worlds(&b), "player, frame {}", f);
            let time = f as f32 * dt;
            one.install(|| da.sample(time, &mut xa)).unwrap();
            two.install(|| db.sample(time, &mut xb)).unwrap();
            prop_assert!(xa == xb, "dense clip, frame {}", f);
        }
    }
}

/// `n` characters, each a root with a 4-ary skeleton of `joints` nodes, a player each.
fn characters(n: usize, joints: usize, seed: u64) -> (Scene, Vec<Vec<NodeId>>, Vec<Player>) {
    let mut s = Scene::new();
    let mut all = Vec::new();
    for _ in 0..n {
        let mut ids: Vec<NodeId> = Vec::new();
        for i in 0..joints {
            let parent = (i > 0).then(|| ids[(i - 1) / 4]);
            ids.push(
                s.spawn(parent, Transform::from_translation(Vec3::Y))
                    .unwrap(),
            );
        }
        all.push(ids);
    }
    s.update();
    let players = all
        .iter()
        .enumerate()
        .map(|(c, ids)| {
            let mut p = Player::new(&s, vec![clip(ids, seed ^ c as u64, 1)]).unwrap();
            let layer = p.add_layer(0).unwrap();
            p.set_speed(layer, 0.5 + (c % 5) as f32 * 0.25).unwrap();
            p
        })
        .collect();
    (s, all, players)
}

/// A crowd on two threads (sampled in parallel, written in dense order, pushed in
/// reverse) moves every character exactly as its player alone on one thread does.
#[test]
fn a_crowd_is_its_players_one_by_one_bit_for_bit() {
    let n = PARALLEL_MIN_ITEMS / (3 * 9) + 40; // characters of 9 joints: above the threshold
    let (mut a, _, players_a) = characters(n, 9, 11);
    let (mut b, _, players_b) = characters(n, 9, 11);
    let mut crowd = armature_animation::Crowd::new();
    for p in players_a.into_iter().rev() {
        crowd.push(p);
    }
    let mut alone = players_b;
    let (one, two) = (pool(1), pool(2));
    for dt in [0.1, 0.33, 0.02, 0.7] {
        two.install(|| crowd.update(&mut a, dt)).unwrap();
        one.install(|| {
            for p in &mut alone {
                p.update(&mut b, dt).unwrap();
            }
        });
        a.update();
        b.update();
        assert_eq!(worlds(&a), worlds(&b));
    }
    assert!(
        crowd
            .players()
            .iter()
            .all(|p| p.last_write() == Some(armature_animation::WritePath::Dense))
    );
}

/// A removed target in one character rejects the crowd's frame before anything is written.
#[test]
fn a_crowd_frame_with_a_gone_target_changes_nothing() {
    let (mut s, ids, players) = characters(4, 5, 3);
    let mut crowd = armature_animation::Crowd::new();
    for p in players {
        crowd.push(p);
    }
    crowd.update(&mut s, 0.2).unwrap();
    s.update();
    s.despawn(ids[2][4]).unwrap();
    s.update();
    let before: Vec<Transform> = ids[..2]
        .iter()
        .flatten()
        .map(|&i| s.local(i).unwrap())
        .collect();
    let err = crowd.update(&mut s, 0.3).unwrap_err();
    assert!(matches!(err, AnimationError::TargetGone { .. }), "{err}");
    let after: Vec<Transform> = ids[..2]
        .iter()
        .flatten()
        .map(|&i| s.local(i).unwrap())
        .collect();
    assert_eq!(before, after);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    /// Blending on two threads (ranges of slots) and the parallel pose write (ranges of
    /// dense nodes, above the scene's threshold of 16 384) give the serial result bit for
    /// bit: the blended pose, the written locals and the world matrices, frame after
    /// frame, for one layer at weight 1 and for blends of two and three layers.
    #[test]
    fn parallel_blending_and_writes_are_bit_identical_to_serial(
        seed in any::<u64>(),
        n in 17_000usize..22_000,
        dt in 0.01f32..0.7,
        weights in prop::collection::vec(0.0f32..1.5, 3),
        every in prop_oneof![3 => Just(1usize), 1 => Just(2usize)],
    ) {
        let (one, two) = (pool(1), pool(2));
        let (mut a, ids_a) = tree(n);
        let (mut b, ids_b) = tree(n);
        a.update();
        b.update();
        let clips = |ids: &[NodeId]| {
            (0..3).map(|k| clip(ids, seed.wrapping_add(k), every)).collect::<Vec<_>>()
        };
        let mut pa = Player::new(&a, clips(&ids_a)).unwrap();
        let mut pb = Player::new(&b, clips(&ids_b)).unwrap();
        let mut layers = Vec::new();
        for p in [&mut pa, &mut pb] {
            for c in 0..3 {
                let layer = p.add_layer(c).unwrap();
                // Frames 0–1: the first layer alone at weight 1; then the blend.
                p.set_weight(layer, if c == 0 { 1.0 } else { 0.0 }).unwrap();
                layers.push(layer);
            }
        }
        for f in 0..4 {
            if f == 2 {
                for p in [&mut pa, &mut pb] {
                    for (&layer, &w) in layers.iter().zip(&weights) {
                        p.set_weight(layer, w).unwrap();
                    }
                }
            }
            one.install(|| pa.update(&mut a, dt)).unwrap();
            two.install(|| pb.update(&mut b, dt)).unwrap();
            prop_assert_eq!(pa.last_write(), Some(armature_animation::WritePath::Dense));
            for (&x, &y) in ids_a.iter().zip(&ids_b).step_by(every) {
                prop_assert_eq!(pa.value(x, Property::Rotation), pb.value(y, Property::Rotation));
                prop_assert_eq!(pa.value(x, Property::Scale), pb.value(y, Property::Scale));
            }
            a.update();
            b.update();
            for (&x, &y) in ids_a.iter().zip(&ids_b) {
                prop_assert_eq!(a.local(x).unwrap(), b.local(y).unwrap());
            }
            prop_assert!(worlds(&a) == worlds(&b), "frame {}", f);
        }
    }
}
