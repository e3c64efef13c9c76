//! Skinning and morphing in the vertex shader against the CPU reference: each sample is
//! posed at several animation times and drawn twice, once as loaded (deformed on the GPU)
//! and once with every deformed mesh replaced by its CPU-deformed copy drawn as a static
//! mesh (`armature_scenegraph::deform::deformed_mesh`). The two images must agree per
//! pixel up to rasterisation differences at edges; the GPU image must also differ from the
//! undeformed mesh wherever the pose moves it, so a renderer that ignores skins or morph
//! targets fails.

mod common;

use std::path::{Path, PathBuf};

use armature_render::{HeadlessRenderer, RenderCamera};
use armature_scenegraph::deform::{deformed_mesh, is_deformed};
use armature_scenegraph::{MaterialRef, MeshRef, NodeId, Scene, SkinRef, Transform};
use image::RgbaImage;

const W: u32 = 128;
const H: u32 = 96;

fn samples() -> Option<PathBuf> {
    armature_testdata::shared_dir("gltf-samples")
}

/// The file's scene with its first animation (if any) applied at `time`.
fn posed(path: &Path, time: Option<f32>) -> Scene {
    let mut loaded = armature_loader::load(path, &armature_loader::LoadOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    if let (Some(t), false) = (time, loaded.animations.is_empty()) {
        loaded.pose(0, f64::from(t)).unwrap();
    }
    loaded.scene
}

/// The deformed nodes of `scene`.
fn deformed_nodes(scene: &Scene) -> Vec<NodeId> {
    scene
        .iter::<MeshRef>()
        .filter(|(id, m)| {
            scene
                .assets
                .meshes
                .get(m.0)
                .is_some_and(|mesh| is_deformed(scene, *id, mesh))
        })
        .map(|(id, _)| id)
        .collect()
}

/// `scene` with every deformed mesh replaced by a static copy in its current pose
/// (`cpu: true`), or by the undeformed mesh drawn with the node's matrix (`cpu: false`).
fn static_twin(mut scene: Scene, cpu: bool) -> Scene {
    for id in deformed_nodes(&scene) {
        let (mesh, placement) = if cpu {
            deformed_mesh(&scene, id).unwrap()
        } else {
            let m = scene.get::<MeshRef>(id).unwrap().0;
            let mut mesh = scene.assets.meshes[m].clone();
            for p in &mut mesh.primitives {
                p.morph_targets.clear();
                p.joints.clear();
                p.weights.clear();
            }
            mesh.weights.clear();
            (mesh, scene.world(id).unwrap())
        };
        let material = scene.get::<MaterialRef>(id).ok().copied();
        scene.remove::<MeshRef>(id).unwrap();
        scene.remove::<SkinRef>(id).unwrap();
        let mesh = scene.assets.meshes.insert(mesh);
        let n = scene
            .spawn(None, Transform::from_affine(placement))
            .unwrap();
        scene.insert(n, MeshRef(mesh)).unwrap();
        if let Some(m) = material {
            scene.insert(n, m).unwrap();
        }
    }
    scene.update();
    scene
}

fn draw(r: &mut HeadlessRenderer, scene: &Scene, camera: &RenderCamera) -> RgbaImage {
    let (img, stats) = r.render_with_stats(scene, camera).unwrap();
    assert!(stats.warnings.is_empty(), "{:?}", stats.warnings);
    img
}

/// Draws `file` at each time on the GPU and as the CPU twin; returns the largest fraction
/// of pixels in which the GPU image differs from the undeformed mesh.
fn check(r: &mut HeadlessRenderer, file: &Path, times: &[Option<f32>]) -> f64 {
    let mut moved: f64 = 0.0;
    for &t in times {
        let gpu_scene = posed(file, t);
        assert!(!deformed_nodes(&gpu_scene).is_empty(), "{}", file.display());
        let camera = RenderCamera::default_for(&gpu_scene, W as f32 / H as f32);
        let gpu = draw(r, &gpu_scene, &camera);
        let (gpu_stats, _) = (r.renderer().last_stats().clone(), ());
        assert!(gpu_stats.deformed_nodes > 0);
        let cpu = draw(r, &static_twin(posed(file, t), true), &camera);
        let bare = draw(r, &static_twin(posed(file, t), false), &camera);
        let name = file.file_stem().unwrap().to_string_lossy();
        let diff = common::differing_fraction(&gpu, &cpu, 24);
        if diff > 0.01 {
            let out = std::env::temp_dir();
            gpu.save(out.join(format!("{name}_{t:?}_gpu.png"))).ok();
            cpu.save(out.join(format!("{name}_{t:?}_cpu.png"))).ok();
        }
        assert!(
            diff <= 0.01,
            "{name} at {t:?}: {:.2} % of the pixels differ between the GPU and the CPU reference",
            diff * 100.0
        );
        let background = RgbaImage::from_pixel(W, H, image::Rgba([0, 0, 0, 255]));
        assert!(
            common::differing_fraction(&gpu, &background, 8) > 0.01,
            "{name} at {t:?}: nothing drawn"
        );
        moved = moved.max(common::differing_fraction(&gpu, &bare, 24));
    }
    moved
}

fn renderer() -> Option<HeadlessRenderer> {
    common::software(W, H, common::exact())
}

#[test]
fn skins_match_the_cpu_reference() {
    let Some(dir) = samples() else { return };
    let Some(mut r) = renderer() else { return };
    let times = [None, Some(0.0), Some(0.7), Some(1.6), Some(3.3)];
    for k in 0..10 {
        let file = dir.join(format!(
            "glTF-Asset-Generator/Animation_Skin/Animation_Skin_{k:02}.gltf"
        ));
        let moved = check(&mut r, &file, &times);
        // Skin_00, 03, 04, 07 and 09 are not animated; 04 (no inverse bind matrices) and
        // 07 (rotated joints) are bent by their skin even at rest.
        if [1, 2, 5, 6, 8].contains(&k) || [4, 7].contains(&k) {
            assert!(
                moved > 0.005,
                "Animation_Skin_{k:02}: the skin moved nothing ({moved})"
            );
        }
    }
}

#[test]
fn skin_component_types_match_the_cpu_reference() {
    let Some(dir) = samples() else { return };
    let Some(mut r) = renderer() else { return };
    for k in 0..4 {
        let file = dir.join(format!(
            "glTF-Asset-Generator/Animation_SkinType/Animation_SkinType_{k:02}.gltf"
        ));
        let moved = check(&mut r, &file, &[Some(0.5), Some(1.5)]);
        assert!(
            moved > 0.005,
            "Animation_SkinType_{k:02}: the skin moved nothing"
        );
    }
}

#[test]
fn morph_targets_match_the_cpu_reference() {
    let Some(dir) = samples() else { return };
    let Some(mut r) = renderer() else { return };
    let m = dir.join("glTF-Sample-Models");
    let cases = [
        (
            "AnimatedMorphCube/glTF/AnimatedMorphCube.gltf",
            vec![Some(0.5), Some(1.2)],
        ),
        (
            "SimpleMorph/glTF/SimpleMorph.gltf",
            vec![Some(0.5), Some(1.5), Some(2.5)],
        ),
        (
            "MorphPrimitivesTest/glTF/MorphPrimitivesTest.gltf",
            vec![None],
        ),
    ];
    for (file, times) in cases {
        let moved = check(&mut r, &m.join(file), &times);
        assert!(
            moved > 0.005,
            "{file}: the morph targets moved nothing ({moved})"
        );
    }
}

/// A cube skinned to one joint, with the joint and the mesh node given separate
/// transforms.
fn skinned_cube(joint: Transform, mesh_node: Transform) -> Scene {
    use armature_scenegraph::Skin;
    use glam::Vec4;
    let mut scene = Scene::new();
    let mut mesh = common::unit_cube();
    let p = &mut mesh.primitives[0];
    p.joints = vec![[0; 4]; p.positions.len()];
    p.weights = vec![Vec4::X; p.positions.len()];
    let j = scene.spawn(None, joint).unwrap();
    let skin = scene.assets.skins.insert(Skin::new(vec![j], None));
    let m = scene.assets.meshes.insert(mesh);
    let n = scene.spawn(None, mesh_node).unwrap();
    scene.insert(n, MeshRef(m)).unwrap();
    scene.insert(n, SkinRef(skin)).unwrap();
    scene.update();
    scene
}

/// The plain cube under one node with `t`.
fn static_cube(t: Transform) -> Scene {
    let mut scene = Scene::new();
    let m = scene.assets.meshes.insert(common::unit_cube());
    let n = scene.spawn(None, t).unwrap();
    scene.insert(n, MeshRef(m)).unwrap();
    scene.update();
    scene
}

#[test]
fn skinned_winding_follows_the_joint_matrices_not_the_mesh_node() {
    let Some(mut r) = renderer() else { return };
    use glam::{Quat, Vec3};
    let mirror = Transform::from_scale(Vec3::new(-1.0, 1.0, 1.0))
        .with_rotation(Quat::from_rotation_y(0.6))
        .with_translation(Vec3::new(0.3, 0.0, 0.0));
    let camera = RenderCamera::look_at(
        Vec3::new(2.0, 1.5, 2.5),
        Vec3::ZERO,
        armature_scenegraph::Projection::Perspective {
            yfov: 0.8,
            aspect_ratio: None,
            znear: 0.1,
            zfar: Some(20.0),
        },
    );
    let expected_mirrored = draw(&mut r, &static_cube(mirror), &camera);
    let expected_plain = draw(&mut r, &static_cube(Transform::IDENTITY), &camera);
    assert!(common::differing_fraction(&expected_mirrored, &expected_plain, 8) > 0.01);
    // The joint mirrors, the mesh node does not: drawn as the mirrored static cube.
    let a = draw(&mut r, &skinned_cube(mirror, Transform::IDENTITY), &camera);
    assert!(common::differing_fraction(&a, &expected_mirrored, 24) < 0.005);
    // The mesh node mirrors, the joint does not: the node's mirror has no effect.
    let b = draw(&mut r, &skinned_cube(Transform::IDENTITY, mirror), &camera);
    assert!(common::differing_fraction(&b, &expected_plain, 24) < 0.005);
}

#[test]
fn joint_matrices_are_uploaded_only_for_skins_whose_joints_moved() {
    use armature_scenegraph::Skin;
    use glam::{Vec3, Vec4};
    let Some(mut r) = renderer() else { return };
    let mut scene = Scene::new();
    let mut mesh = common::unit_cube();
    let p = &mut mesh.primitives[0];
    p.joints = vec![[0; 4]; p.positions.len()];
    p.weights = vec![Vec4::X; p.positions.len()];
    let m = scene.assets.meshes.insert(mesh);
    let mut joints = Vec::new();
    for x in [-1.0, 1.0] {
        let j = scene
            .spawn(None, Transform::from_translation(Vec3::X * x))
            .unwrap();
        let skin = scene.assets.skins.insert(Skin::new(vec![j], None));
        let n = scene.spawn(None, Transform::IDENTITY).unwrap();
        scene.insert(n, MeshRef(m)).unwrap();
        scene.insert(n, SkinRef(skin)).unwrap();
        joints.push(j);
    }
    scene.update();
    let camera = RenderCamera::default_for(&scene, W as f32 / H as f32);
    let first = r.render_only(&scene, &camera).unwrap();
    assert!(first.regrouped && first.deformed_nodes == 2);
    // Both skins share one mesh: one instanced draw of two posed instances.
    assert_eq!((first.draw_calls, first.instances), (1, 2));
    let idle = r.render_only(&scene, &camera).unwrap();
    assert_eq!(idle.uploaded_bytes, 0, "nothing moved, nothing uploaded");
    scene
        .set_local(
            joints[1],
            Transform::from_translation(Vec3::new(1.0, 0.5, 0.0)),
        )
        .unwrap();
    scene.update();
    let moved = r.render_only(&scene, &camera).unwrap();
    // One node's matrices (96 bytes) and one skin's one joint matrix (64 bytes).
    assert_eq!(moved.uploaded_bytes, 96 + 64);
    assert!(!moved.regrouped);
}
