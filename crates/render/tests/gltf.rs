//! glTF samples from `../shared/gltf-samples` through `armature_loader`: instancing,
//! mirrored nodes against their unmirrored twins, and golden images.

mod common;

use armature_render::{CameraSelector, RenderCamera, RendererOptions};
use armature_scenegraph::{Light, LightKind, MeshRef, Projection, Scene, Transform};
use glam::Vec3;

fn load(path: &std::path::Path) -> Scene {
    let mut scene = armature_loader::load(path, &armature_loader::LoadOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .scene;
    scene.update();
    scene
}

#[test]
fn simple_meshes_draws_one_mesh_twice_in_one_call() {
    let Some(dir) = armature_testdata::gltf_samples() else {
        return;
    };
    let scene = load(&dir.join("glTF-Sample-Models/SimpleMeshes/glTF-Embedded/SimpleMeshes.gltf"));
    let meshes: Vec<_> = scene.iter::<MeshRef>().map(|(_, m)| m.0).collect();
    assert_eq!(meshes.len(), 2);
    assert_eq!(meshes[0], meshes[1], "both nodes share the mesh");
    let Some(mut r) = common::software(128, 128, RendererOptions::default()) else {
        return;
    };
    let camera = RenderCamera::default_for(&scene, 1.0);
    let (img, stats) = r.render_with_stats(&scene, &camera).unwrap();
    assert_eq!(
        (stats.draw_calls, stats.instances, stats.triangles),
        (1, 2, 2)
    );
    common::check_golden("simple_meshes", &img);
}

/// Node_NegativeScale_NN with its mirrored child and, as the twin, the same file with the
/// child's mirror taken out (its transform replaced by the translation alone). The
/// reference node 0 is hidden so only the child is compared.
fn negative_scale_pair(dir: &std::path::Path, n: u32) -> (Scene, Scene) {
    let path = dir.join(format!(
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_{n:02}.gltf"
    ));
    let mirrored = load(&path);
    let mut twin = load(&path);
    let child = twin.find_by_name("Node1").expect("Node1");
    let t = twin.world(child).unwrap().translation;
    twin.set_local(child, Transform::from_translation(t.into()))
        .unwrap();
    let hide = |scene: &mut Scene| {
        let base = scene.find_by_name("Node0").expect("Node0");
        scene.remove::<MeshRef>(base).unwrap();
        // The files' metallic-roughness texture is not in the corpus, which leaves a fully
        // metallic, dark material; a dielectric one shows the shading better.
        for (_, m) in scene.assets.materials.iter_mut() {
            m.metallic = 0.0;
            m.roughness = 0.6;
        }
        // A light along the view axis, in the mirror plane (the files have no lights).
        let light = scene
            .spawn(None, Transform::from_rotation(camera().rotation))
            .unwrap();
        scene
            .insert(
                light,
                Light {
                    name: None,
                    color: Vec3::ONE,
                    intensity: 3.0,
                    range: None,
                    kind: LightKind::Directional,
                },
            )
            .unwrap();
        scene.update();
    };
    let mut mirrored = mirrored;
    hide(&mut mirrored);
    hide(&mut twin);
    (mirrored, twin)
}

/// A camera in the plane x = 0 (the mirror plane), so mirroring the scene mirrors the image.
fn camera() -> RenderCamera {
    RenderCamera::look_at(
        Vec3::new(0.0, 12.0, 24.0),
        Vec3::new(0.0, 2.0, 0.0),
        Projection::Perspective {
            yfov: 0.9,
            aspect_ratio: None,
            znear: 0.5,
            zfar: Some(100.0),
        },
    )
}

#[test]
fn negative_scale_is_lit_as_the_mirror_image_of_its_twin() {
    let Some(dir) = armature_testdata::gltf_samples() else {
        return;
    };
    let Some(mut r) = common::software(128, 128, common::exact()) else {
        return;
    };
    let camera = camera();
    // 01: matrix diag(-1, 1, 1) (flat normals); 04: scale (-1, 1, 1); 07: the same with
    // vertex normals.
    for n in [1, 4, 7] {
        let (mirrored, twin) = negative_scale_pair(&dir, n);
        let child = mirrored.find_by_name("Node1").unwrap();
        assert!(mirrored.is_mirrored(child).unwrap(), "file {n:02}");
        let (img, stats) = r.render_with_stats(&mirrored, &camera).unwrap();
        r.renderer().clear_cache();
        assert_eq!(stats.draw_calls, 1);
        let reference = r.render(&twin, &camera).unwrap();
        r.renderer().clear_cache();
        let covered = img
            .pixels()
            .filter(|p| p.0[..3].iter().any(|&c| c > 0))
            .count();
        assert!(covered > 1000, "file {n:02}: only {covered} pixels drawn");
        let flipped = image::imageops::flip_horizontal(&reference);
        let f = common::differing_fraction(&img, &flipped, 6);
        assert!(
            f < 0.01,
            "file {n:02}: {:.2} % of the pixels differ from the mirrored twin",
            f * 100.0
        );
        if n == 7 {
            common::check_golden("node_negative_scale_07", &img);
        }
    }
}

#[test]
fn two_cylinder_engine_golden() {
    let Some(dir) = armature_testdata::gltf_samples() else {
        return;
    };
    let scene =
        load(&dir.join("glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb"));
    let Some(mut r) = common::software(256, 192, RendererOptions::default()) else {
        return;
    };
    let camera = RenderCamera::default_for(&scene, 256.0 / 192.0);
    let (img, stats) = r.render_with_stats(&scene, &camera).unwrap();
    // One draw per distinct (mesh primitive, material, mirrored) group, fewer than nodes.
    let nodes = scene.iter::<MeshRef>().count();
    assert!(
        stats.draw_calls < nodes,
        "{} draws for {nodes} nodes",
        stats.draw_calls
    );
    assert!(stats.triangles > 100_000);
    common::check_golden("2cylinder_engine", &img);
}

#[test]
fn the_scenes_perspective_and_orthographic_cameras_frame_what_they_project() {
    let Some(dir) = armature_testdata::gltf_samples() else {
        return;
    };
    let scene = load(&dir.join("glTF-Sample-Models/Cameras/glTF/Cameras.gltf"));
    let Some(mut r) = common::software(96, 96, common::exact()) else {
        return;
    };
    let (id, mesh) = scene.iter::<MeshRef>().next().unwrap();
    let world = scene.world(id).unwrap();
    let corners: Vec<Vec3> = scene.assets.meshes[mesh.0].primitives[0]
        .positions
        .iter()
        .map(|&p| world.transform_point3(p))
        .collect();
    for index in [0, 1] {
        let camera = RenderCamera::from_scene(&scene, &CameraSelector::Index(index)).unwrap();
        let is_ortho = matches!(camera.projection, Projection::Orthographic { .. });
        assert_eq!(is_ortho, index == 1);
        let img = r.render(&scene, &camera).unwrap();
        // The drawn pixels' bounding box is the projected vertices' bounding box.
        let lit: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0[..3].iter().any(|&c| c > 0))
            .map(|(x, y, _)| (x, y))
            .collect();
        assert!(lit.len() > 100, "camera {index}: {} pixels", lit.len());
        let px: Vec<(f32, f32)> = corners
            .iter()
            .map(|&c| {
                let (x, y, _) = camera.project(c, 96, 96).unwrap();
                (x, y)
            })
            .collect();
        let (min_x, max_x) = px
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let (min_y, max_y) = px
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let got_x = (
            lit.iter().map(|p| p.0).min().unwrap(),
            lit.iter().map(|p| p.0).max().unwrap(),
        );
        let got_y = (
            lit.iter().map(|p| p.1).min().unwrap(),
            lit.iter().map(|p| p.1).max().unwrap(),
        );
        let near = |pixel: u32, edge: f32| (pixel as f32 + 0.5 - edge).abs() <= 1.0;
        assert!(
            near(got_x.0, min_x)
                && near(got_x.1, max_x)
                && near(got_y.0, min_y)
                && near(got_y.1, max_y),
            "camera {index}: drawn x {got_x:?} y {got_y:?}, projected x {min_x}..{max_x} y {min_y}..{max_y}"
        );
    }
    let err = RenderCamera::from_scene(&scene, &CameraSelector::Name("top".into())).unwrap_err();
    assert_eq!(
        err.to_string(),
        "no camera \"top\" in the scene (it has cameras 0, 1)"
    );
}
