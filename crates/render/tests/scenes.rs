//! Rendering behaviour checked against independent CPU computations: the normal matrix on
//! a non-uniformly scaled sphere, mirrored twins, draw-call grouping, partial uploads,
//! points and lines, and the no-adapter error.

mod common;

use std::collections::HashSet;

use armature_render::{
    GpuOptions, HeadlessRenderer, RenderCamera, RenderError, RendererOptions, ShadingMode,
};
use armature_scenegraph::{
    Material, MaterialRef, Mesh, MeshRef, Primitive, Projection, Scene, Topology, Transform,
};
use glam::{Affine3A, Quat, Vec3, Vec4};

const SIZE: u32 = 128;

fn ortho_front(half: f32) -> RenderCamera {
    RenderCamera::look_at(
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Projection::Orthographic {
            xmag: half,
            ymag: half,
            znear: 0.1,
            zfar: 10.0,
        },
    )
}

fn srgb8(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    255.0
        * if c <= 0.0031308 {
            c * 12.92
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        }
}

/// A sphere rotated and scaled non-uniformly: an ellipsoid.
fn ellipsoid_world() -> Affine3A {
    Affine3A::from_rotation_z(0.5) * Affine3A::from_scale(Vec3::new(1.7, 0.55, 1.0))
}

fn ellipsoid_scene(world: Affine3A, radius: f32) -> Scene {
    let mut scene = Scene::new();
    let mesh = scene
        .assets
        .meshes
        .insert(common::uv_sphere(radius, 96, 48));
    let n = scene.spawn(None, Transform::Matrix(world)).unwrap();
    scene.insert(n, MeshRef(mesh)).unwrap();
    scene.update();
    scene
}

#[test]
fn non_uniform_scale_is_shaded_with_the_inverse_transpose() {
    let world = ellipsoid_world();
    let radius = 0.5;
    let scene = ellipsoid_scene(world, radius);
    let Some(mut r) = common::software(
        SIZE,
        SIZE,
        RendererOptions {
            shading: ShadingMode::Normals,
            ..common::exact()
        },
    ) else {
        return;
    };
    let camera = ortho_front(1.0);
    let img = r.render(&scene, &camera).unwrap();
    let inv = world.inverse();
    let normal_matrix = world.matrix3.inverse().transpose();
    let (mut n, mut err_right, mut err_wrong, mut max_right) = (0usize, 0.0f64, 0.0f64, 0.0f32);
    for (x, y, px) in img.enumerate_pixels() {
        // The pixel's ray (orthographic, along −z) in object space, intersected with the sphere.
        let wx = (x as f32 + 0.5) / SIZE as f32 * 2.0 - 1.0;
        let wy = 1.0 - (y as f32 + 0.5) / SIZE as f32 * 2.0;
        let o = inv.transform_point3(Vec3::new(wx, wy, 5.0));
        let d = inv.transform_vector3(Vec3::NEG_Z);
        let (a, b, c) = (d.dot(d), 2.0 * o.dot(d), o.dot(o) - radius * radius);
        let disc = b * b - 4.0 * a * c;
        // Skip the rim, where a tessellated silhouette and the true one differ.
        if disc < 0.25 * a {
            continue;
        }
        let t = (-b - disc.sqrt()) / (2.0 * a);
        let q = o + d * t; // object-space point; its normal is q / |q|
        let right = Vec3::from(normal_matrix * glam::Vec3A::from(q)).normalize();
        let wrong = world.transform_vector3(q).normalize();
        let got = Vec3::new(px.0[0] as f32, px.0[1] as f32, px.0[2] as f32);
        let colour = |nrm: Vec3| {
            let c = nrm * 0.5 + Vec3::splat(0.5);
            Vec3::new(srgb8(c.x), srgb8(c.y), srgb8(c.z))
        };
        let e_right = (got - colour(right)).abs().max_element();
        err_right += e_right as f64;
        err_wrong += (got - colour(wrong)).abs().max_element() as f64;
        max_right = max_right.max(e_right);
        n += 1;
    }
    assert!(n > 2000, "only {n} pixels checked");
    let (mean_right, mean_wrong) = (err_right / n as f64, err_wrong / n as f64);
    eprintln!(
        "{n} pixels: mean error {mean_right:.2} (max {max_right}) with the normal matrix, {mean_wrong:.2} with M"
    );
    assert!(
        mean_right < 2.0,
        "mean error {mean_right:.2} levels against the inverse transpose"
    );
    assert!(
        max_right < 10.0,
        "max error {max_right:.1} levels against the inverse transpose"
    );
    assert!(
        mean_wrong > 10.0 * mean_right,
        "the world matrix itself would give {mean_wrong:.2}, right {mean_right:.2}"
    );
}

#[test]
fn non_uniform_sphere_lit_golden() {
    let world = ellipsoid_world();
    let mut scene = ellipsoid_scene(world, 0.5);
    let mat = scene.assets.materials.insert(Material {
        roughness: 0.35,
        ..Material::from_color(Vec3::new(0.2, 0.45, 0.8))
    });
    let node = scene.frame().ids().next().unwrap();
    scene.insert(node, MaterialRef(mat)).unwrap();
    let Some(mut r) = common::software(SIZE, SIZE, RendererOptions::default()) else {
        return;
    };
    let img = r.render(&scene, &ortho_front(1.0)).unwrap();
    common::check_golden("ellipsoid", &img);
}

/// An asymmetric arrangement on the right and its mirror image (scale x by −1) on the left,
/// lit by a directional light in the mirror plane (the default rig is not symmetric about
/// it: its key light comes from the upper left).
fn mirrored_twins() -> Scene {
    let mut scene = Scene::new();
    let sun = scene
        .spawn(
            None,
            Transform::IDENTITY.with_rotation(Quat::from_rotation_arc(
                Vec3::NEG_Z,
                Vec3::new(0.0, -0.4, -1.0).normalize(),
            )),
        )
        .unwrap();
    scene
        .insert(
            sun,
            armature_scenegraph::Light {
                name: None,
                color: Vec3::ONE,
                intensity: 0.9,
                range: None,
                kind: armature_scenegraph::LightKind::Directional,
            },
        )
        .unwrap();
    let cube = scene.assets.meshes.insert(common::unit_cube());
    let mat = scene.assets.materials.insert(Material {
        roughness: 0.4,
        ..Material::from_color(Vec3::new(0.9, 0.5, 0.2))
    });
    let model = Transform::from_translation(Vec3::new(0.9, 0.1, 0.0))
        .with_rotation(Quat::from_euler(glam::EulerRot::YXZ, 0.6, 0.4, 0.2))
        .with_scale(Vec3::new(0.9, 0.5, 0.7));
    let right = scene.spawn(None, Transform::IDENTITY).unwrap();
    let left = scene
        .spawn(None, Transform::from_scale(Vec3::new(-1.0, 1.0, 1.0)))
        .unwrap();
    for parent in [right, left] {
        let n = scene.spawn(Some(parent), model).unwrap();
        scene.insert(n, MeshRef(cube)).unwrap();
        scene.insert(n, MaterialRef(mat)).unwrap();
    }
    scene.update();
    scene
}

#[test]
fn mirrored_twin_is_lit_as_the_mirror_image() {
    let scene = mirrored_twins();
    let Some(mut r) = common::software(SIZE, SIZE, common::exact()) else {
        return;
    };
    let camera = RenderCamera::look_at(
        Vec3::new(0.0, 0.6, 4.0),
        Vec3::ZERO,
        Projection::Perspective {
            yfov: 0.8,
            aspect_ratio: None,
            znear: 0.1,
            zfar: Some(20.0),
        },
    );
    let (img, stats) = r.render_with_stats(&scene, &camera).unwrap();
    assert_eq!(
        stats.draw_calls, 2,
        "plain and mirrored nodes are separate draws"
    );
    let flipped = image::imageops::flip_horizontal(&img);
    let covered = img
        .pixels()
        .filter(|p| p.0[..3].iter().any(|&c| c > 0))
        .count();
    assert!(covered > 1500, "{covered}");
    let f = common::differing_fraction(&img, &flipped, 3);
    // Only edge pixels may differ (the rasterizer's top-left rule is not mirror-symmetric).
    assert!(
        f < 0.01,
        "{:.2} % of the pixels are not mirror-symmetric",
        f * 100.0
    );
    common::check_golden("mirrored_twins", &img);
}

/// `count` nodes in a row per (mesh, material) entry.
fn grid(entries: &[(usize, usize, bool, usize)], meshes: usize, materials: usize) -> Scene {
    let mut scene = Scene::new();
    let mesh_ids: Vec<_> = (0..meshes)
        .map(|_| scene.assets.meshes.insert(common::unit_cube()))
        .collect();
    let mat_ids: Vec<_> = (0..materials)
        .map(|i| {
            scene
                .assets
                .materials
                .insert(Material::from_color(Vec3::new(i as f32 / 4.0, 0.5, 0.5)))
        })
        .collect();
    let mut x = 0.0;
    for &(mesh, material, mirrored, count) in entries {
        for _ in 0..count {
            let s = if mirrored {
                Vec3::new(1.0, -1.0, 1.0)
            } else {
                Vec3::ONE
            };
            let n = scene
                .spawn(
                    None,
                    Transform::from_translation(Vec3::new(x, 0.0, 0.0)).with_scale(s * 0.1),
                )
                .unwrap();
            x += 0.15;
            scene.insert(n, MeshRef(mesh_ids[mesh])).unwrap();
            if material > 0 {
                scene.insert(n, MaterialRef(mat_ids[material - 1])).unwrap();
            }
        }
    }
    scene.update();
    scene
}

#[test]
fn draw_calls_equal_distinct_mesh_material_pairs() {
    let Some(mut r) = common::software(64, 64, common::exact()) else {
        return;
    };
    // (mesh, material (0 = default), mirrored, nodes)
    let scene = grid(
        &[
            (0, 0, false, 30),
            (0, 1, false, 20),
            (1, 1, false, 5),
            (1, 2, false, 7),
            (1, 2, true, 3),
        ],
        2,
        2,
    );
    let camera = RenderCamera::default_for(&scene, 1.0);
    let (_, stats) = r.render_with_stats(&scene, &camera).unwrap();
    let distinct: HashSet<_> = scene
        .query::<(&MeshRef, Option<&MaterialRef>)>()
        .map(|(id, (m, mat))| (m.0, mat.map(|x| x.0), scene.is_mirrored(id).unwrap()))
        .collect();
    assert_eq!(distinct.len(), 5);
    assert_eq!(stats.draw_calls, distinct.len());
    assert_eq!(stats.instances, 65);
    assert_eq!(stats.triangles, 65 * 12);

    // Thousands of nodes of one mesh and material: still one draw call.
    let scene = grid(&[(0, 1, false, 2000)], 1, 1);
    let (_, stats) = r
        .render_with_stats(&scene, &RenderCamera::default_for(&scene, 1.0))
        .unwrap();
    r.renderer().clear_cache();
    assert_eq!(
        (stats.draw_calls, stats.instances, stats.triangles),
        (1, 2000, 24000)
    );
}

#[test]
fn only_changed_matrices_are_uploaded() {
    let Some(mut r) = common::software(32, 32, common::exact()) else {
        return;
    };
    let mut scene = grid(&[(0, 0, false, 10)], 1, 1);
    let ids: Vec<_> = scene.frame().ids().collect();
    let child = scene
        .spawn(Some(ids[3]), Transform::from_translation(Vec3::Y))
        .unwrap();
    scene.update();
    let camera = RenderCamera::default_for(&scene, 1.0);
    let stride = 96;
    let first = r.render_only(&scene, &camera).unwrap();
    assert_eq!(first.uploaded_bytes, 11 * stride);
    assert!(first.regrouped);
    // Nothing moved: nothing uploaded, groups kept.
    scene.update();
    let idle = r.render_only(&scene, &camera).unwrap();
    assert_eq!((idle.uploaded_bytes, idle.regrouped), (0, false));
    // One node with one child moved: its subtree of two.
    scene
        .set_local(
            ids[3],
            Transform::from_translation(Vec3::new(0.0, 2.0, 0.0)),
        )
        .unwrap();
    scene.update();
    let moved = r.render_only(&scene, &camera).unwrap();
    assert_eq!(moved.uploaded_bytes, 2 * stride);
    let d = scene.frame().index_of(child).unwrap();
    let expected = scene.world(child).unwrap();
    assert_eq!(
        r.renderer().instance_data()[d].world_rows[1][3],
        expected.translation.y
    );
    // Two updates between frames: the renderer cannot trust the last ranges, so all of it.
    scene
        .set_local(ids[0], Transform::from_translation(Vec3::X))
        .unwrap();
    scene.update();
    scene
        .set_local(ids[1], Transform::from_translation(Vec3::X))
        .unwrap();
    scene.update();
    let missed = r.render_only(&scene, &camera).unwrap();
    assert_eq!(missed.uploaded_bytes, 11 * stride);
    // A node turning mirrored regroups into a mirrored draw.
    scene
        .set_local(ids[5], Transform::from_scale(Vec3::new(-0.1, 0.1, 0.1)))
        .unwrap();
    scene.update();
    let flipped = r.render_only(&scene, &camera).unwrap();
    assert!(flipped.regrouped);
    assert_eq!(flipped.draw_calls, 2);
    // Spawning without an update is refused with advice.
    scene.spawn(None, Transform::IDENTITY).unwrap();
    let err = r.render_only(&scene, &camera).unwrap_err();
    assert!(matches!(err, RenderError::NotPropagated { .. }), "{err}");
    assert!(err.to_string().contains("scene.update()"));
}

#[test]
fn points_and_lines_are_drawn_as_such() {
    let Some(mut r) = common::software(SIZE, SIZE, common::exact()) else {
        return;
    };
    let mut scene = Scene::new();
    let lines = scene.assets.meshes.insert(Mesh::from_primitive(
        None,
        Primitive {
            topology: Topology::Lines,
            positions: vec![Vec3::new(-0.8, 0.0, 0.0), Vec3::new(0.8, 0.0, 0.0)],
            ..Default::default()
        },
    ));
    let points = scene.assets.meshes.insert(Mesh::from_primitive(
        None,
        Primitive {
            topology: Topology::Points,
            positions: vec![
                Vec3::new(-0.5, 0.5, 0.0),
                Vec3::new(0.5, 0.5, 0.0),
                Vec3::new(0.0, -0.5, 0.0),
            ],
            colors: vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 3],
            ..Default::default()
        },
    ));
    for m in [lines, points] {
        let n = scene.spawn(None, Transform::IDENTITY).unwrap();
        scene.insert(n, MeshRef(m)).unwrap();
    }
    scene.update();
    let (img, stats) = r.render_with_stats(&scene, &ortho_front(1.0)).unwrap();
    assert_eq!(
        (stats.lines, stats.points, stats.triangles, stats.draw_calls),
        (1, 3, 0, 2)
    );
    // The line covers row 63 or 64 from x ≈ 13 to 115; nothing else but three points is lit.
    let lit = |x: u32, y: u32| img.get_pixel(x, y).0[..3].iter().any(|&c| c > 0);
    for x in 16..112 {
        assert!(lit(x, 63) || lit(x, 64), "line missing at x = {x}");
    }
    let red = img.pixels().filter(|p| p.0[0] > 0 && p.0[1] == 0).count();
    assert_eq!(red, 3, "three red points");
    let all = img
        .pixels()
        .filter(|p| p.0[..3].iter().any(|&c| c > 0))
        .count();
    assert!(all <= 3 + 2 * 104, "{all} lit pixels");
}

#[test]
fn no_adapter_is_a_typed_error_with_advice() {
    // No native build has the browser's WebGPU backend: there is never an adapter.
    let opts = GpuOptions {
        backends: armature_render::wgpu::Backends::BROWSER_WEBGPU,
        software: false,
    };
    let err = HeadlessRenderer::new(&opts, 16, 16, RendererOptions::default())
        .err()
        .expect("no adapter");
    assert!(matches!(err, RenderError::NoAdapter { .. }), "{err}");
    assert!(
        err.to_string()
            .contains("apt-get install mesa-vulkan-drivers"),
        "{err}"
    );
}

#[test]
fn bad_sizes_and_meshes_are_typed_errors() {
    let Some(mut r) = common::software(16, 16, common::exact()) else {
        return;
    };
    assert!(matches!(
        r.resize(0, 10),
        Err(RenderError::InvalidSize { .. })
    ));
    let mut scene = Scene::new();
    let bad = scene.assets.meshes.insert(Mesh::from_primitive(
        Some("broken".into()),
        Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 7]),
    ));
    let n = scene.spawn(None, Transform::IDENTITY).unwrap();
    scene.insert(n, MeshRef(bad)).unwrap();
    scene.update();
    let err = r.render(&scene, &ortho_front(1.0)).unwrap_err();
    assert!(matches!(err, RenderError::InvalidMesh { .. }), "{err}");
    assert!(err.to_string().contains("\"broken\""), "{err}");
}

#[test]
fn wireframe_draws_edges_only_where_supported() {
    let Some(mut r) = common::software(SIZE, SIZE, common::exact()) else {
        return;
    };
    let mut scene = Scene::new();
    let cube = scene.assets.meshes.insert(common::unit_cube());
    let n = scene.spawn(None, Transform::IDENTITY).unwrap();
    scene.insert(n, MeshRef(cube)).unwrap();
    scene.update();
    let camera = RenderCamera::look_at(
        Vec3::new(1.5, 1.2, 2.0),
        Vec3::ZERO,
        Projection::Perspective {
            yfov: 0.9,
            aspect_ratio: None,
            znear: 0.1,
            zfar: Some(10.0),
        },
    );
    let lit = |img: &image::RgbaImage| {
        img.pixels()
            .filter(|p| p.0[..3].iter().any(|&c| c > 0))
            .count()
    };
    let filled = lit(&r.render(&scene, &camera).unwrap());
    r.renderer().set_shading(ShadingMode::Wireframe);
    let edges = lit(&r.render(&scene, &camera).unwrap());
    eprintln!(
        "wireframe supported: {}; {edges} edge pixels, {filled} filled",
        r.renderer().supports_wireframe()
    );
    if r.renderer().supports_wireframe() {
        // 18 edges are visible or hidden behind nothing (no culling in wireframe): a thin
        // network of lines, far fewer pixels than the filled cube.
        assert!(
            edges > 200 && edges * 3 < filled,
            "{edges} edge pixels, {filled} filled"
        );
    } else {
        assert_eq!(
            edges, filled,
            "without POLYGON_MODE_LINE wireframe falls back to lit"
        );
    }
}

#[test]
fn alpha_mask_discards_and_blend_mixes_with_the_background() {
    use armature_scenegraph::AlphaMode;
    let Some(mut r) = common::software(32, 32, common::exact()) else {
        return;
    };
    let render = |r: &mut HeadlessRenderer, alpha_mode: AlphaMode| {
        let mut scene = Scene::new();
        let quad = scene.assets.meshes.insert(Mesh::from_primitive(
            None,
            Primitive::triangles(
                vec![
                    Vec3::new(-1.0, -1.0, 0.0),
                    Vec3::new(1.0, -1.0, 0.0),
                    Vec3::new(1.0, 1.0, 0.0),
                    Vec3::new(-1.0, 1.0, 0.0),
                ],
                vec![0, 1, 2, 0, 2, 3],
            ),
        ));
        let mat = scene.assets.materials.insert(Material {
            base_color: Vec4::new(1.0, 1.0, 1.0, 0.3),
            unlit: true,
            alpha_mode,
            ..Material::default()
        });
        let n = scene.spawn(None, Transform::IDENTITY).unwrap();
        scene.insert(n, MeshRef(quad)).unwrap();
        scene.insert(n, MaterialRef(mat)).unwrap();
        scene.update();
        r.render(&scene, &ortho_front(2.0))
            .unwrap()
            .get_pixel(16, 16)
            .0
    };
    assert_eq!(
        render(&mut r, AlphaMode::Mask { cutoff: 0.5 }),
        [0, 0, 0, 255],
        "masked out"
    );
    assert_eq!(
        render(&mut r, AlphaMode::Mask { cutoff: 0.2 }),
        [255, 255, 255, 255],
        "kept"
    );
    assert_eq!(
        render(&mut r, AlphaMode::Opaque),
        [255, 255, 255, 255],
        "alpha ignored"
    );
    // 30 % white over black, blended in linear light and stored as sRGB: 0.3 → 149.
    let blended = render(&mut r, AlphaMode::Blend);
    assert!((147..=151).contains(&blended[0]), "{blended:?}");
}
