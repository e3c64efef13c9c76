//! The unit cube: exact silhouette against a CPU projection of its corners, mirroring,
//! and a golden image. Runs on Mesa's lavapipe (see `common::software`).

mod common;

use armature_render::{RenderCamera, RendererOptions};
use armature_scenegraph::{Material, MaterialRef, MeshRef, Projection, Scene, Transform};
use glam::{Vec2, Vec3};

const SIZE: u32 = 128;

fn cube_scene(scale: Vec3) -> Scene {
    let mut scene = Scene::new();
    let mesh = scene.assets.meshes.insert(common::unit_cube());
    let mat = scene
        .assets
        .materials
        .insert(Material::from_color(Vec3::new(0.8, 0.6, 0.3)));
    let n = scene.spawn(None, Transform::from_scale(scale)).unwrap();
    scene.insert(n, MeshRef(mesh)).unwrap();
    scene.insert(n, MaterialRef(mat)).unwrap();
    scene.update();
    scene
}

fn cameras() -> Vec<RenderCamera> {
    vec![
        RenderCamera::look_at(
            Vec3::new(1.6, 1.2, 2.4),
            Vec3::ZERO,
            Projection::Perspective {
                yfov: 0.9,
                aspect_ratio: None,
                znear: 0.1,
                zfar: Some(20.0),
            },
        ),
        RenderCamera::look_at(
            Vec3::new(-2.0, -1.0, 1.5),
            Vec3::new(0.1, 0.05, 0.0),
            Projection::Orthographic {
                xmag: 1.1,
                ymag: 1.1,
                znear: 0.1,
                zfar: 10.0,
            },
        ),
    ]
}

/// The convex hull of `pts`, counter-clockwise in a y-up frame (Andrew's monotone chain).
fn hull(mut pts: Vec<Vec2>) -> Vec<Vec2> {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp_dot(b - o);
    let mut lower: Vec<Vec2> = Vec::new();
    for &p in &pts {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0.0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<Vec2> = Vec::new();
    for &p in pts.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0.0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// Signed distance from `p` to the boundary of the convex polygon `h` (positive inside).
fn signed_distance(h: &[Vec2], p: Vec2) -> f32 {
    (0..h.len())
        .map(|i| {
            let (a, b) = (h[i], h[(i + 1) % h.len()]);
            (b - a).perp_dot(p - a) / (b - a).length()
        })
        .fold(f32::INFINITY, f32::min)
}

#[test]
fn silhouette_matches_the_cpu_projection_of_the_corners() {
    let Some(mut r) = common::software(SIZE, SIZE, common::exact()) else {
        return;
    };
    let scene = cube_scene(Vec3::ONE);
    let corners = common::unit_cube().bounds().unwrap().corners();
    for camera in cameras() {
        let img = r.render(&scene, &camera).unwrap();
        // Pixel coordinates with y flipped to y-up, so the hull is counter-clockwise.
        let pts: Vec<Vec2> = corners
            .iter()
            .map(|&c| {
                let (x, y, _) = camera.project(c, SIZE, SIZE).unwrap();
                Vec2::new(x, -y)
            })
            .collect();
        let h = hull(pts);
        let (mut inside, mut wrong, mut near_edge) = (0, 0, 0);
        for (x, y, px) in img.enumerate_pixels() {
            let covered = px.0[..3].iter().any(|&c| c > 0);
            let d = signed_distance(&h, Vec2::new(x as f32 + 0.5, -(y as f32 + 0.5)));
            inside += covered as usize;
            if covered != (d > 0.0) {
                // Only pixel centres within rasterizer precision of an edge may go either way.
                if d.abs() < 0.02 {
                    near_edge += 1;
                } else {
                    wrong += 1;
                }
            }
        }
        assert_eq!(
            wrong, 0,
            "{wrong} pixels disagree with the projected silhouette ({near_edge} on edges)"
        );
        assert!(
            inside > (SIZE * SIZE / 8) as usize,
            "the cube covers only {inside} pixels"
        );
    }
}

#[test]
fn mirrored_cube_looks_the_same_as_the_plain_one() {
    // The cube is symmetric under x ↦ −x, so a correct renderer draws the same image: the
    // front faces stay front (flipped winding) and the normals stay outward.
    let Some(mut r) = common::software(SIZE, SIZE, common::exact()) else {
        return;
    };
    for camera in cameras() {
        let plain = r.render(&cube_scene(Vec3::ONE), &camera).unwrap();
        let mirrored = r
            .render(&cube_scene(Vec3::new(-1.0, 1.0, 1.0)), &camera)
            .unwrap();
        let f = common::differing_fraction(&plain, &mirrored, 2);
        assert!(f < 0.001, "{:.2} % of the pixels differ", f * 100.0);
    }
}

#[test]
fn cube_golden() {
    let Some(mut r) = common::software(SIZE, SIZE, RendererOptions::default()) else {
        return;
    };
    let scene = cube_scene(Vec3::ONE);
    let img = r.render(&scene, &cameras()[0]).unwrap();
    common::check_golden("cube", &img);
}
