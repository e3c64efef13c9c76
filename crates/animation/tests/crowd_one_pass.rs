//! A crowd's one-pass write ([`Crowd::apply`]: one `PoseWriter::set_sparse_par` over the
//! characters' dense span, in tasks of whole characters) on pools of two and one threads
//! against the players' own serial writes, player by player on a pool of one thread: the
//! same locals, world and normal matrices, bit for bit, and the same errors.

mod common;

use armature_animation::{Channel, Clip, Crowd, Interpolation, Player, Property, Sampler};
use armature_scenegraph::{NodeId, Scene, Transform};
use common::Rng;
use glam::{Quat, Vec3};
use proptest::prelude::*;

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

/// `characters` characters: an unanimated root (some mirrored, some given as a matrix),
/// then a ternary skeleton of 20–60 joints with rotation channels on every joint and
/// translation and scale channels on some; every `bystander`-th character is followed by
/// an unanimated root of its own. With [`Odd::Huge`], one character's translation keys
/// are beyond the writer's strict check (finite, so the crowd's check passes): the
/// parallel pass must then fall back to the serial writes; with [`Odd::Overflow`] they
/// overflow when interpolated (the crowd's check refuses the frame).
fn characters(seed: u64, characters: usize, bystander: usize, odd: Odd) -> (Scene, Vec<Player>) {
    let mut rng = Rng(seed | 1);
    let mut scene = Scene::new();
    let mut clips = Vec::new();
    let lin = Interpolation::Linear;
    for c in 0..characters {
        let place = rng.v(-50.0, 50.0);
        let root_local = match c % 3 {
            0 => Transform::from_translation(place),
            1 => Transform::from_trs(place, rng.q(), Vec3::new(-1.0, 1.0, 1.0)),
            _ => Transform::Matrix(glam::Affine3A::from_translation(place)),
        };
        let root = scene.spawn(None, root_local).unwrap();
        let joints = 20 + (rng.f() * 40.0) as usize;
        let mut ids: Vec<NodeId> = Vec::new();
        let mut channels = Vec::new();
        for j in 0..joints {
            let parent = if j == 0 { root } else { ids[(j - 1) / 3] };
            let rest = Transform::from_trs(Vec3::Y * 0.1, rng.q(), Vec3::ONE);
            let id = scene.spawn(Some(parent), rest).unwrap();
            ids.push(id);
            let k = 2 + (rng.f() * 6.0) as usize;
            let r: Vec<Quat> = (0..k).map(|_| rng.q()).collect();
            let rotation = Sampler::quat(lin, rng.times(k), &r).unwrap();
            channels.push(Channel::new(id, Property::Rotation, rotation).unwrap());
            if j % 4 == 1 {
                let mut t: Vec<Vec3> = (0..k).map(|_| rng.v(-1.0, 1.0)).collect();
                let mut times = rng.times(k);
                if c == characters / 2 {
                    match odd {
                        Odd::None => {}
                        Odd::Huge => t[k - 1] = Vec3::splat(3e30),
                        Odd::Overflow => {
                            t = vec![Vec3::splat(-3e38), Vec3::splat(3e38)];
                            times = vec![0.0, 100.0];
                        }
                    }
                }
                let translation = Sampler::vec3(lin, times, &t).unwrap();
                channels.push(Channel::new(id, Property::Translation, translation).unwrap());
            }
            if j % 5 == 2 {
                let s: Vec<Vec3> = (0..k).map(|_| rng.v(0.5, 1.5)).collect();
                let scale = Sampler::vec3(lin, rng.times(k), &s).unwrap();
                channels.push(Channel::new(id, Property::Scale, scale).unwrap());
            }
        }
        clips.push(Clip::new(format!("c{c}"), channels).unwrap());
        if c % bystander == 0 {
            scene
                .spawn(None, Transform::from_translation(place))
                .unwrap();
        }
    }
    scene.update();
    let mut players = Vec::new();
    for (c, clip) in clips.into_iter().enumerate() {
        let mut p = Player::new(&scene, vec![clip]).unwrap();
        let layer = p.add_layer(0).unwrap();
        p.set_speed(layer, 0.5 + (c % 4) as f32 * 0.25).unwrap();
        players.push(p);
    }
    (scene, players)
}

fn crowd(players: Vec<Player>) -> Crowd {
    let mut crowd = Crowd::new();
    // Pushed in reverse: the crowd writes in dense order whatever the push order.
    for p in players.into_iter().rev() {
        crowd.push(p);
    }
    crowd
}

#[derive(Clone, Copy, Debug)]
enum Odd {
    None,
    Huge,
    Overflow,
}

/// Everything a frame leaves in the scene, as bits: locals, world and normal matrices.
fn state(scene: &Scene) -> Vec<u32> {
    let frame = scene.frame();
    let mut out = Vec::new();
    for m in frame.world_matrices() {
        out.extend(m.to_cols_array().map(f32::to_bits));
    }
    for m in frame.normal_matrices().unwrap() {
        out.extend(m.to_cols_array().map(f32::to_bits));
    }
    for id in frame.ids() {
        let (t, r, s) = scene.local(id).unwrap().to_trs();
        out.extend(t.to_array().map(f32::to_bits));
        out.extend(r.to_array().map(f32::to_bits));
        out.extend(s.to_array().map(f32::to_bits));
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4))]
    #[test]
    fn one_pass_writes_are_the_serial_writes_bit_for_bit(
        seed in any::<u64>(),
        bystander in 1usize..6,
        huge in proptest::bool::weighted(0.25),
        dts in proptest::collection::vec(0.01f32..0.8, 3),
    ) {
        // About 40 nodes a character: 450 characters are above the 16 384-node threshold.
        let odd = if huge { Odd::Huge } else { Odd::None };
        let (mut a, players_a) = characters(seed, 450, bystander, odd);
        let (mut b, players_b) = characters(seed, 450, bystander, odd);
        let (mut c, mut alone) = characters(seed, 450, bystander, odd);
        let (mut crowd_a, mut crowd_b) = (crowd(players_a), crowd(players_b));
        let (one, two) = (pool(1), pool(2));
        for &dt in &dts {
            two.install(|| crowd_a.update(&mut a, dt)).unwrap();
            one.install(|| crowd_b.update(&mut b, dt)).unwrap();
            one.install(|| {
                for p in &mut alone {
                    p.update(&mut c, dt).unwrap();
                }
            });
            prop_assert!(crowd_a.wrote_one_pass() && crowd_b.wrote_one_pass());
            // Before the update too: what the writes streamed is the same.
            let reference = state(&c);
            prop_assert!(state(&a) == reference);
            prop_assert!(state(&b) == reference);
            two.install(|| a.update());
            one.install(|| b.update());
            one.install(|| c.update());
            let reference = state(&c);
            prop_assert!(state(&a) == reference);
            prop_assert!(state(&b) == reference);
        }
        for crowd in [&crowd_a, &crowd_b] {
            prop_assert!(crowd
                .players()
                .iter()
                .all(|p| p.last_write() == Some(armature_animation::WritePath::Dense)));
        }
    }
}

/// A pose value that overflows in one character rejects the whole frame on either path,
/// with the same error, before anything is written.
#[test]
fn a_bad_value_is_refused_alike_on_both_paths() {
    let (mut a, players_a) = characters(7, 450, 3, Odd::Overflow);
    let (mut b, players_b) = characters(7, 450, 3, Odd::Overflow);
    let (mut crowd_a, mut crowd_b) = (crowd(players_a), crowd(players_b));
    let before = state(&a);
    let (one, two) = (pool(1), pool(2));
    let ra = two.install(|| crowd_a.update(&mut a, 0.3)).unwrap_err();
    let rb = one.install(|| crowd_b.update(&mut b, 0.3)).unwrap_err();
    assert_eq!(format!("{ra:?}"), format!("{rb:?}"));
    assert!(ra.to_string().contains("finite"), "{ra}");
    assert_eq!(state(&a), before);
    assert_eq!(state(&b), before);
}
