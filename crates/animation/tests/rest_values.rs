//! Rest values come from the scene when binding: properties that the playing layers do
//! not touch keep the node's current value, morph weights included (issue 11: "Layers
//! that do not touch a property leave the node's rest value").

use armature_animation::{Channel, Clip, Interpolation, Player, Property, Sampler};
use armature_scenegraph::{Mesh, MeshRef, MorphWeights, NodeId, Scene, Transform};
use glam::{Quat, Vec3};

fn weights_of(scene: &Scene, node: NodeId) -> Vec<f32> {
    scene.get::<MorphWeights>(node).unwrap().0.clone()
}

/// A node resting at `t`, `r` and weights [0.25, 0.5]; clip 0 moves it only, clip 1
/// animates its weights only.
fn scene_and_clips() -> (Scene, NodeId, Vec<Clip>, Vec3, Quat) {
    let mut scene = Scene::new();
    let t = Vec3::new(1.0, 2.0, 3.0);
    let r = Quat::from_rotation_z(0.5);
    let node = scene
        .spawn(None, Transform::from_trs(t, r, Vec3::splat(2.0)))
        .unwrap();
    scene.insert(node, MorphWeights(vec![0.25, 0.5])).unwrap();
    scene.update();
    let lin = Interpolation::Linear;
    let moves = Sampler::vec3(lin, vec![0.0, 1.0], &[Vec3::ZERO, Vec3::X]).unwrap();
    let weights = Sampler::scalars(lin, 2, vec![0.0, 1.0], vec![1.0, 0.0, 0.0, 1.0]).unwrap();
    let clips = vec![
        Clip::new(
            "move",
            vec![Channel::new(node, Property::Translation, moves).unwrap()],
        )
        .unwrap(),
        Clip::new(
            "morph",
            vec![Channel::new(node, Property::Weights, weights).unwrap()],
        )
        .unwrap(),
    ];
    (scene, node, clips, t, r)
}

#[test]
fn a_clip_that_does_not_animate_weights_leaves_the_nodes_rest_weights() {
    let (mut scene, node, clips, _, r) = scene_and_clips();
    let mut player = Player::new(&scene, clips).unwrap();
    assert_eq!(player.binding().rest().len(), 3 + 2);
    let moving = player.add_layer(0).unwrap();
    let morphing = player.add_layer(1).unwrap();
    // Only "move" plays (as `armature view` does with every clip on one player).
    player.set_weight(morphing, 0.0).unwrap();
    player.seek(moving, 0.5).unwrap();
    player.evaluate();
    player.apply(&mut scene).unwrap();
    assert_eq!(weights_of(&scene, node), [0.25, 0.5]);
    let local = scene.local(node).unwrap();
    assert!(
        local
            .translation()
            .abs_diff_eq(Vec3::new(0.5, 0.0, 0.0), 1e-6)
    );
    // The unanimated rotation and scale are the node's too.
    let (_, rot, scale) = local.to_trs();
    assert!(rot.abs_diff_eq(r, 1e-6), "{rot:?}");
    assert!(scale.abs_diff_eq(Vec3::splat(2.0), 1e-6), "{scale:?}");

    // The other clip animates the weights...
    player.set_weight(moving, 0.0).unwrap();
    player.set_weight(morphing, 1.0).unwrap();
    player.seek(morphing, 0.25).unwrap();
    player.evaluate();
    player.apply(&mut scene).unwrap();
    assert_eq!(weights_of(&scene, node), [0.75, 0.25]);
    // ...and switching back restores them, however often the clips change.
    player.set_weight(moving, 1.0).unwrap();
    player.set_weight(morphing, 0.0).unwrap();
    player.evaluate();
    player.apply(&mut scene).unwrap();
    assert_eq!(weights_of(&scene, node), [0.25, 0.5]);
    // Half a layer blends half-way towards the rest weights.
    player.set_weight(moving, 0.0).unwrap();
    player.set_weight(morphing, 0.5).unwrap();
    player.seek(morphing, 0.0).unwrap();
    player.evaluate();
    player.apply(&mut scene).unwrap();
    assert_eq!(weights_of(&scene, node), [0.625, 0.25]);
}

#[test]
fn without_a_weights_component_the_rest_is_the_meshs_default_else_zeros() {
    let (mut scene, node, clips, _, _) = scene_and_clips();
    scene.remove::<MorphWeights>(node).unwrap();
    let bound = Player::new(&scene, clips.clone()).unwrap();
    assert_eq!(bound.binding().rest()[3..], [0.0, 0.0]);
    let mesh = scene.assets.meshes.insert(Mesh {
        weights: vec![0.125, 0.375],
        ..Default::default()
    });
    scene.insert(node, MeshRef(mesh)).unwrap();
    let bound = Player::new(&scene, clips.clone()).unwrap();
    assert_eq!(bound.binding().rest()[3..], [0.125, 0.375]);
    // A component of another length is cut or padded; a non-finite value reads as 0.
    scene
        .insert(node, MorphWeights(vec![0.5, 0.75, 1.0]))
        .unwrap();
    let bound = Player::new(&scene, clips.clone()).unwrap();
    assert_eq!(bound.binding().rest()[3..], [0.5, 0.75]);
    scene.insert(node, MorphWeights(vec![f32::NAN])).unwrap();
    let bound = Player::new(&scene, clips).unwrap();
    assert_eq!(bound.binding().rest()[3..], [0.0, 0.0]);
}
