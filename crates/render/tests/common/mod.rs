//! Shared helpers of the render tests: the pinned software adapter, golden images and
//! hand-built meshes.
#![allow(dead_code)]

use std::path::PathBuf;

use armature_render::{GpuOptions, HeadlessRenderer, RenderError, RendererOptions};
use armature_scenegraph::{Mesh, Primitive};
use glam::{Vec2, Vec3};
use image::RgbaImage;

/// Golden images and the silhouette tests fail instead of skipping without an adapter.
pub(crate) use armature_testdata::adapter_required;

/// A renderer on Mesa's lavapipe (Vulkan, CPU): the one backend goldens are made with.
/// `None` (after printing why) when there is none and the adapter is not required.
pub(crate) fn software(
    width: u32,
    height: u32,
    options: RendererOptions,
) -> Option<HeadlessRenderer> {
    match HeadlessRenderer::new(&GpuOptions::software_vulkan(), width, height, options) {
        Ok(r) => Some(r),
        Err(e @ RenderError::NoAdapter { .. }) => {
            if adapter_required() {
                panic!("{e}");
            }
            eprintln!("skipping: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

/// Options for exact pixel tests: no multisampling, black background.
pub(crate) fn exact() -> RendererOptions {
    RendererOptions {
        samples: 1,
        background: glam::Vec4::new(0.0, 0.0, 0.0, 1.0),
        ..Default::default()
    }
}

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.png"))
}

/// The fraction of pixels of which some channel differs by more than `tolerance`.
pub(crate) fn differing_fraction(a: &RgbaImage, b: &RgbaImage, tolerance: u8) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions(), "image sizes differ");
    let bad = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > tolerance))
        .count();
    bad as f64 / (a.width() * a.height()) as f64
}

/// Compares `img` with `tests/golden/<name>.png`: at most 0.5 % of the pixels may differ
/// by more than 8 levels in a channel. `ARMATURE_UPDATE_GOLDEN=1` rewrites the golden; a
/// missing golden is written (and fails under CI). A mismatch leaves `<name>.new.png`.
pub(crate) fn check_golden(name: &str, img: &RgbaImage) {
    let path = golden_path(name);
    let update = std::env::var("ARMATURE_UPDATE_GOLDEN").as_deref() == Ok("1");
    if update || !path.exists() {
        assert!(
            update || !adapter_required(),
            "golden image {} is missing (run the test once with ARMATURE_UPDATE_GOLDEN=1)",
            path.display()
        );
        img.save(&path).expect("write golden image");
        eprintln!("wrote golden image {}", path.display());
        return;
    }
    let golden = image::open(&path).expect("read golden image").to_rgba8();
    let fraction = differing_fraction(img, &golden, 8);
    if fraction > 0.005 {
        let new = path.with_extension("new.png");
        img.save(&new).expect("write the new image");
        panic!(
            "{name}: {:.2} % of the pixels differ from {} (limit 0.5 %); the new image is {}",
            fraction * 100.0,
            path.display(),
            new.display()
        );
    }
}
/// The unit cube [-0.5, 0.5]³ with one normal per face (24 vertices, 12 triangles, CCW).
pub(crate) fn unit_cube() -> Mesh {
    // (normal, u, v) with u × v = normal: corners in (u, v) order run counter-clockwise.
    let faces = [
        (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    ];
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut indices = Vec::new();
    for (n, u, v) in faces {
        assert_eq!(u.cross(v), n);
        let base = positions.len() as u32;
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            positions.push(0.5 * (n + u * a + v * b));
            normals.push(n);
        }
        indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    let mut p = Primitive::triangles(positions, indices);
    p.normals = normals;
    let m = Mesh::from_primitive(Some("unit cube".into()), p);
    assert_outward(&m);
    m
}

/// A UV sphere of radius `r` with `seg` segments and `rings` rings, analytic normals.
pub(crate) fn uv_sphere(r: f32, seg: u32, rings: u32) -> Mesh {
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut uvs = Vec::new();
    for i in 0..=rings {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..=seg {
            let phi = std::f32::consts::TAU * j as f32 / seg as f32;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                -theta.sin() * phi.sin(),
            );
            positions.push(n * r);
            normals.push(n);
            uvs.push(Vec2::new(j as f32 / seg as f32, i as f32 / rings as f32));
        }
    }
    let mut indices = Vec::new();
    let row = seg + 1;
    for i in 0..rings {
        for j in 0..seg {
            let (a, b, c, d) = (
                i * row + j,
                i * row + j + 1,
                (i + 1) * row + j,
                (i + 1) * row + j + 1,
            );
            indices.extend([a, c, b, b, c, d]);
        }
    }
    let mut p = Primitive::triangles(positions, indices);
    p.normals = normals;
    p.uvs = uvs;
    let m = Mesh::from_primitive(Some("sphere".into()), p);
    assert_outward(&m);
    m
}

/// Every non-degenerate triangle's geometric normal points away from the origin.
fn assert_outward(m: &Mesh) {
    let p = &m.primitives[0];
    let idx = p.indices.as_ref().unwrap();
    for t in idx.chunks(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| p.positions[i as usize]);
        let n = (b - a).cross(c - a);
        if n.length() > 1e-6 {
            assert!(n.dot(a + b + c) > 0.0, "inward triangle {t:?}");
        }
    }
}
