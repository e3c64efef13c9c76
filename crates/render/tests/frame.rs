//! The renderer follows the scene by itself: through the propagated frame (a despawn
//! followed by a spawn, mirror flags) and through asset revisions (a mesh changed in place
//! is uploaded again, with no call to tell it).

mod common;

use armature_render::RenderCamera;
use armature_render::instances::InstanceData;
use armature_scenegraph::{Mesh, MeshRef, Primitive, Projection, Scene, Transform};
use glam::{Affine3A, Vec3, Vec3A};

const SIZE: u32 = 64;

fn ortho_front() -> RenderCamera {
    RenderCamera::look_at(
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Projection::Orthographic {
            xmag: 1.0,
            ymag: 1.0,
            znear: 0.1,
            zfar: 10.0,
        },
    )
}

/// A counter-clockwise triangle facing +z, centred at x = `cx`.
fn triangle(cx: f32) -> Mesh {
    Mesh::from_primitive(
        None,
        Primitive::triangles(
            vec![
                Vec3::new(cx - 0.4, -0.5, 0.0),
                Vec3::new(cx + 0.4, -0.5, 0.0),
                Vec3::new(cx, 0.5, 0.0),
            ],
            vec![0, 1, 2],
        ),
    )
}

fn lit(img: &image::RgbaImage, x: u32, y: u32) -> bool {
    img.get_pixel(x, y).0[..3].iter().any(|&c| c > 0)
}

/// The renderer's CPU copy of the node matrices equals the frame, slot by slot.
fn assert_instances_match(r: &mut armature_render::HeadlessRenderer, scene: &Scene) {
    let frame = scene.frame();
    let data = r.renderer().instance_data();
    assert_eq!(data.len(), frame.len());
    for (i, d) in data.iter().enumerate() {
        let want = InstanceData::new(&frame.world(i).unwrap(), &frame.normal_matrix(i).unwrap());
        assert_eq!(*d, want, "slot {i}");
    }
}

#[test]
fn a_despawn_followed_by_a_spawn_is_noticed() {
    let Some(mut r) = common::software(SIZE, SIZE, common::exact()) else {
        return;
    };
    let mut scene = Scene::new();
    let tri = scene.assets.meshes.insert(triangle(0.0));
    let mut nodes = Vec::new();
    for x in [-0.5, 0.5] {
        let n = scene
            .spawn(None, Transform::from_translation(Vec3::X * x))
            .unwrap();
        scene.insert(n, MeshRef(tri)).unwrap();
        nodes.push(n);
    }
    scene.update();
    let camera = ortho_front();
    r.render_only(&scene, &camera).unwrap();
    let before = scene.frame().stamp();

    // Same node count afterwards, but a different node in slot 0 and new matrices.
    scene.despawn(nodes[0]).unwrap();
    let moved = scene
        .spawn(None, Transform::from_translation(Vec3::new(0.0, 0.4, 0.0)))
        .unwrap();
    scene.insert(moved, MeshRef(tri)).unwrap();
    scene.update();
    assert_eq!(scene.frame().len(), 2);
    assert_ne!(scene.frame().order_generation(), before.order_generation());
    let stats = r.render_only(&scene, &camera).unwrap();
    assert_eq!(stats.uploaded_bytes, 2 * 96, "every slot is rewritten");
    assert!(stats.regrouped);
    assert_eq!(stats.instances, 2);
    assert_instances_match(&mut r, &scene);
    let slot = scene.frame().index_of(moved).unwrap();
    let d = r.renderer().instance_data()[slot];
    assert_eq!((d.world_rows[0][3], d.world_rows[1][3]), (0.0, 0.4));
}

#[test]
fn a_mesh_changed_in_place_is_uploaded_again() {
    let Some(mut r) = common::software(SIZE, SIZE, common::exact()) else {
        return;
    };
    let mut scene = Scene::new();
    let tri = scene.assets.meshes.insert(triangle(-0.5));
    let n = scene.spawn(None, Transform::IDENTITY).unwrap();
    scene.insert(n, MeshRef(tri)).unwrap();
    scene.update();
    let camera = ortho_front();
    // Pixel (16, 32) is x = −0.5, (48, 32) is x = +0.5, both mid-height.
    let img = r.render(&scene, &camera).unwrap();
    assert!(lit(&img, 16, 32) && !lit(&img, 48, 32));

    for p in &mut scene.assets.meshes[tri].primitives[0].positions {
        p.x += 1.0;
    }
    // No scene update, no call to the renderer: the mesh's revision moved on.
    let (img, stats) = r.render_with_stats(&scene, &camera).unwrap();
    assert!(stats.regrouped);
    assert_eq!(stats.uploaded_bytes, 0, "no node moved");
    assert!(!lit(&img, 16, 32) && lit(&img, 48, 32));

    // Reading the mesh is not a change: nothing is regrouped or uploaded.
    let _ = &scene.assets.meshes[tri];
    let (_, stats) = r.render_with_stats(&scene, &camera).unwrap();
    assert!(!stats.regrouped);
}

#[test]
fn mirror_flags_are_propagations() {
    let Some(mut r) = common::software(SIZE, SIZE, common::exact()) else {
        return;
    };
    let mut scene = Scene::new();
    let tri = scene.assets.meshes.insert(triangle(0.0));
    // Plain, mirrored, and nearly flat with a negative determinant: −1e-8 is below
    // propagation's singular threshold (1e-7 · |a||b||c| = 1.4e-7), so the node is flagged
    // singular and not mirrored although det < 0 — a renderer computing `det < 0` itself
    // would call it mirrored.
    let flat = Affine3A::from_cols(Vec3A::X, Vec3A::new(1.0, -1e-8, 0.0), Vec3A::Z, Vec3A::ZERO);
    let transforms = [
        Transform::IDENTITY,
        Transform::from_scale(Vec3::new(-1.0, 1.0, 1.0)),
        Transform::Matrix(flat),
    ];
    for t in transforms {
        let n = scene.spawn(None, t).unwrap();
        scene.insert(n, MeshRef(tri)).unwrap();
    }
    scene.update();
    let frame = scene.frame();
    assert!(flat.matrix3.determinant() < 0.0);
    assert_eq!(
        (0..3).map(|i| frame.is_mirrored(i)).collect::<Vec<_>>(),
        [false, true, false]
    );
    assert!(frame.is_singular(2));
    r.render_only(&scene, &ortho_front()).unwrap();
    let list = r.renderer().draw_list();
    let mut seen = 0;
    for g in &list.groups {
        for &d in &list.nodes[g.first as usize..(g.first + g.count) as usize] {
            assert_eq!(g.key.mirrored, frame.is_mirrored(d as usize), "node {d}");
            seen += 1;
        }
    }
    assert_eq!(seen, 3);
    assert_eq!(list.groups.len(), 2, "one plain and one mirrored draw");
    assert_instances_match(&mut r, &scene);
}
