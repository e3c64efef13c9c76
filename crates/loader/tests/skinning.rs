//! The CPU deformation reference on the Asset-Generator skin samples and the morph
//! samples: the bind pose reproduces the mesh, the four joint/weight component types
//! agree, transforms on the skinned node are ignored, joints outside the scene act as in
//! the scene, and skins and morph weights follow the animation.

use std::path::{Path, PathBuf};

use armature_scenegraph::deform::{deformed_mesh, is_deformed, node_world_bounds};
use armature_scenegraph::{MeshRef, MorphWeights, NodeId, Scene, SkinRef};
use glam::Vec3;

fn dir() -> Option<PathBuf> {
    armature_testdata::shared_dir("gltf-samples")
}

fn skin_file(d: &Path, k: u32) -> PathBuf {
    d.join(format!(
        "glTF-Asset-Generator/Animation_Skin/Animation_Skin_{k:02}.gltf"
    ))
}

/// The file's scene with its first animation applied at `time` (rest pose for `None`).
fn posed(path: &Path, time: Option<f32>) -> Scene {
    let mut loaded = armature_loader::load(path, &armature_loader::LoadOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    if let (Some(t), false) = (time, loaded.animations.is_empty()) {
        loaded.pose(0, f64::from(t)).unwrap();
    }
    loaded.scene
}

/// The skinned node and its deformed positions (world space).
fn skinned_positions(scene: &Scene) -> (NodeId, Vec<Vec3>) {
    let (id, _) = scene
        .iter::<SkinRef>()
        .find(|(id, _)| scene.get::<MeshRef>(*id).is_ok())
        .expect("a skinned mesh node");
    let (mesh, placement) = deformed_mesh(scene, id).unwrap();
    assert_eq!(placement, glam::Affine3A::IDENTITY, "skinned: world space");
    (id, mesh.primitives[0].positions.clone())
}

fn max_distance(a: &[Vec3], b: &[Vec3]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0, f32::max)
}

const TIMES: [f32; 4] = [0.0, 0.6, 1.25, 2.0];

/// The vertices whose only influence is `joint` (weight 1), by index.
fn bound_only_to(scene: &Scene, node: NodeId, joint: u16) -> Vec<usize> {
    let mesh = &scene.assets.meshes[scene.get::<MeshRef>(node).unwrap().0];
    let p = &mesh.primitives[0];
    (0..p.positions.len())
        .filter(|&v| {
            let inf = armature_scenegraph::deform::influences(p, v).unwrap();
            inf.iter().any(|&(j, w)| j == joint && w == 1.0)
        })
        .collect()
}

#[test]
fn vertices_bound_to_one_joint_move_rigidly() {
    let Some(d) = dir() else { return };
    let mut pairs = 0;
    for k in 0..10 {
        for t in TIMES {
            let scene = posed(&skin_file(&d, k), Some(t));
            let (id, p) = skinned_positions(&scene);
            let bind =
                &scene.assets.meshes[scene.get::<MeshRef>(id).unwrap().0].primitives[0].positions;
            for joint in 0..2 {
                let vs = bound_only_to(&scene, id, joint);
                for w in vs.windows(2) {
                    pairs += 1;
                    let (a, b) = (w[0], w[1]);
                    let (now, then) = (p[a].distance(p[b]), bind[a].distance(bind[b]));
                    assert!(
                        (now - then).abs() < 1e-5,
                        "Animation_Skin_{k:02} at {t}: {now} vs {then}"
                    );
                }
            }
        }
    }
    assert!(pairs > 100, "{pairs} pairs checked");
}

#[test]
fn transforms_of_the_skinned_node_and_its_parent_are_ignored() {
    let Some(d) = dir() else { return };
    // Skin_02 is Skin_00 with a transformed skinned node under a transformed parent; in
    // Skin_03 the joints are not nodes of the scene. All three draw the same.
    let (_, a) = skinned_positions(&posed(&skin_file(&d, 0), None));
    let (_, b) = skinned_positions(&posed(&skin_file(&d, 2), None));
    let (_, c) = skinned_positions(&posed(&skin_file(&d, 3), None));
    assert!(max_distance(&a, &b) < 1e-5);
    assert!(max_distance(&a, &c) < 1e-5);
}

#[test]
fn the_animation_bends_the_skin_and_the_bounds_follow() {
    let Some(d) = dir() else { return };
    let rest = posed(&skin_file(&d, 1), None);
    let (id, bind) = skinned_positions(&rest);
    let rest_bounds = node_world_bounds(&rest, id).unwrap();
    let mut bent = false;
    for t in TIMES {
        let scene = posed(&skin_file(&d, 1), Some(t));
        let (id, p) = skinned_positions(&scene);
        // Vertices bound to the root joint alone (the bottom row, y = 0) never move.
        for (q, b) in p.iter().zip(&bind) {
            if b.y == 0.0 {
                assert!(q.abs_diff_eq(*b, 1e-5), "t = {t}: {q} vs {b}");
            }
        }
        let bounds = node_world_bounds(&scene, id).unwrap();
        let expected = armature_scenegraph::Aabb::from_points(p.iter().copied()).unwrap();
        assert_eq!(bounds, expected);
        bent |= max_distance(&p, &bind) > 0.1 && bounds != rest_bounds;
    }
    assert!(bent, "the rotation of joint1 bends the plane");
}

#[test]
fn every_joint_and_weight_component_type_gives_the_same_pose() {
    let Some(d) = dir() else { return };
    let file = |k: u32| {
        d.join(format!(
            "glTF-Asset-Generator/Animation_SkinType/Animation_SkinType_{k:02}.gltf"
        ))
    };
    for t in TIMES {
        let (_, reference) = skinned_positions(&posed(&file(0), Some(t)));
        for k in 1..4 {
            let (_, p) = skinned_positions(&posed(&file(k), Some(t)));
            // Normalized u8 weights are quantised to 1/255.
            let tolerance = if k == 1 { 2e-2 } else { 1e-4 };
            let err = max_distance(&reference, &p);
            assert!(err < tolerance, "SkinType_{k:02} at {t}: {err}");
        }
    }
}

#[test]
fn animated_morph_weights_reach_the_node_and_move_the_vertices() {
    let Some(d) = dir() else { return };
    let file = d.join("glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf");
    let rest = posed(&file, None);
    let (id, _) = rest.iter::<MeshRef>().next().unwrap();
    assert!(is_deformed(
        &rest,
        id,
        &rest.assets.meshes[rest.get::<MeshRef>(id).unwrap().0]
    ));
    let (rest_mesh, _) = deformed_mesh(&rest, id).unwrap();
    let mut moved = false;
    for t in [0.5, 1.0, 1.5] {
        let scene = posed(&file, Some(t));
        let (id, _) = scene.iter::<MeshRef>().next().unwrap();
        let w = scene.get::<MorphWeights>(id).unwrap().0.clone();
        assert_eq!(w.len(), 2);
        let (mesh, _) = deformed_mesh(&scene, id).unwrap();
        // The reference: base + Σ wₜ · Δₜ by hand from the mesh's targets.
        let base = &scene.assets.meshes[scene.get::<MeshRef>(id).unwrap().0].primitives[0];
        for (v, p) in mesh.primitives[0].positions.iter().enumerate() {
            let mut e = base.positions[v];
            for (target, wt) in base.morph_targets.iter().zip(&w) {
                e += target.positions[v] * *wt;
            }
            assert!(p.abs_diff_eq(e, 1e-6));
        }
        moved |= max_distance(
            &mesh.primitives[0].positions,
            &rest_mesh.primitives[0].positions,
        ) > 0.01;
    }
    assert!(moved);
}

#[test]
fn simple_morph_blends_its_targets_with_the_default_weights() {
    let Some(d) = dir() else { return };
    let file = d.join("glTF-Sample-Models/SimpleMorph/glTF/SimpleMorph.gltf");
    let scene = posed(&file, None);
    let (id, m) = scene.iter::<MeshRef>().next().unwrap();
    let prim = &scene.assets.meshes[m.0].primitives[0];
    assert_eq!(prim.morph_targets.len(), 2);
    // SimpleMorph: a triangle whose targets leave some vertices in place.
    let moved: Vec<usize> = prim
        .morph_targets
        .iter()
        .map(|t| t.positions.iter().filter(|d| **d != Vec3::ZERO).count())
        .collect();
    assert!(
        moved.iter().all(|&n| n >= 1 && n < prim.positions.len()),
        "{moved:?}"
    );
    let (mesh, _) = deformed_mesh(&scene, id).unwrap();
    let w = &scene.get::<MorphWeights>(id).unwrap().0;
    for (v, p) in mesh.primitives[0].positions.iter().enumerate() {
        let e = prim.positions[v]
            + prim.morph_targets[0].positions[v] * w[0]
            + prim.morph_targets[1].positions[v] * w[1];
        assert!(p.abs_diff_eq(e, 1e-6));
    }
}

/// A SimpleSparseAccessor-like grid (7 × 2 points) whose one morph target is a sparse
/// accessor without a buffer view: zeros except vertices 8, 10 and 12, moved up by 1.
fn sparse_morph_gltf() -> Vec<u8> {
    use base64::Engine;
    let mut bin = Vec::new();
    for y in 0..2 {
        for x in 0..7 {
            for c in [x as f32, y as f32, 0.0] {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    for i in [8u16, 10, 12] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    bin.extend_from_slice(&[0, 0]);
    for _ in 0..3 {
        for c in [0.0f32, 1.0, 0.0] {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    let uri = base64::engine::general_purpose::STANDARD.encode(&bin);
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 0,
            "targets": [{"POSITION": 1}]}], "weights": [1.0]}],
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{uri}")}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 168},
            {"buffer": 0, "byteOffset": 168, "byteLength": 6},
            {"buffer": 0, "byteOffset": 176, "byteLength": 36}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 14, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [6.0, 1.0, 0.0]},
            {"componentType": 5126, "count": 14, "type": "VEC3",
             "min": [0.0, 0.0, 0.0], "max": [0.0, 1.0, 0.0],
             "sparse": {"count": 3, "indices": {"bufferView": 1, "componentType": 5123},
                        "values": {"bufferView": 2}}}
        ]
    });
    serde_json::to_vec(&json).unwrap()
}

#[test]
fn sparse_morph_targets_displace_only_their_vertices() {
    let loaded = armature_loader::load_bytes(
        &sparse_morph_gltf(),
        &armature_loader::LoadOptions::default(),
    )
    .unwrap();
    let mut scene = loaded.scene;
    scene.update();
    let (id, _) = scene.iter::<MeshRef>().next().unwrap();
    let (mesh, _) = deformed_mesh(&scene, id).unwrap();
    let p = &mesh.primitives[0].positions;
    for (v, q) in p.iter().enumerate() {
        let base = Vec3::new((v % 7) as f32, (v / 7) as f32, 0.0);
        let lift = if [8, 10, 12].contains(&v) {
            Vec3::Y
        } else {
            Vec3::ZERO
        };
        assert_eq!(*q, base + lift, "vertex {v}");
    }
    // Half the weight on the node: half the lift.
    scene.insert(id, MorphWeights(vec![0.5])).unwrap();
    let (mesh, _) = deformed_mesh(&scene, id).unwrap();
    assert_eq!(mesh.primitives[0].positions[10], Vec3::new(3.0, 1.5, 0.0));
    assert_eq!(
        node_world_bounds(&scene, id).unwrap().max,
        Vec3::new(6.0, 1.5, 0.0)
    );
}
