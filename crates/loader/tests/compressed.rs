//! glTF as it is shipped: files made by `gltf-transform quantize` and `gltf-transform
//! meshopt` (the fixtures in `tests/data/compressed`, made by its `make.sh` from
//! `../shared/gltf-samples`) load as their uncompressed originals do: the same vertex
//! counts, the same world-space vertices and bounds within the quantisation error.
//!
//! The quantizer moves the dequantisation (an offset and a scale) into the mesh nodes'
//! transforms, and the meshopt command reorders vertices, so the comparison is in world
//! space: every original vertex has a compressed one within the tolerance, and back.

use std::path::{Path, PathBuf};

use armature_loader::{LoadOptions, Loaded, load};
use armature_scenegraph::{MeshRef, Scene};
use glam::Vec3;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/compressed")
        .join(name)
}

fn original(rel: &str) -> Option<Loaded> {
    let dir = armature_testdata::shared_dir("gltf-samples")?;
    Some(load(dir.join(rel), &LoadOptions::default()).unwrap())
}

fn compressed(name: &str) -> Loaded {
    load(fixture(name), &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{name} does not load: {e}"))
}

/// Every drawn vertex in world space, with its world normal, over the whole scene.
fn world_vertices(scene: &Scene) -> Vec<(Vec3, Vec3)> {
    let mut out = Vec::new();
    for (id, MeshRef(mesh)) in scene.iter::<MeshRef>() {
        let world = scene.world(id).unwrap();
        let normal = glam::Mat3::from(world.matrix3).inverse().transpose();
        for p in &scene.assets.meshes[*mesh].primitives {
            for (i, v) in p.positions.iter().enumerate() {
                let n = p.normals.get(i).map_or(Vec3::ZERO, |n| (normal * *n).normalize_or_zero());
                out.push((world.transform_point3(*v), n));
            }
        }
    }
    out
}

fn vertex_count(scene: &Scene) -> usize {
    scene
        .iter::<MeshRef>()
        .map(|(_, MeshRef(m))| {
            scene.assets.meshes[*m]
                .primitives
                .iter()
                .map(|p| p.positions.len())
                .sum::<usize>()
        })
        .sum()
}

/// Each vertex of `a` has one in `b` within `pos_tol` (and its normal within `normal_tol`).
fn covered(a: &[(Vec3, Vec3)], b: &[(Vec3, Vec3)], pos_tol: f32, normal_tol: f32) -> Result<(), String> {
    for (i, (p, n)) in a.iter().enumerate() {
        let hit = b
            .iter()
            .any(|(q, m)| p.distance(*q) <= pos_tol && n.distance(*m) <= normal_tol);
        if !hit {
            let nearest = b
                .iter()
                .map(|(q, _)| p.distance(*q))
                .fold(f32::INFINITY, f32::min);
            return Err(format!(
                "vertex {i} at {p} (normal {n}) has no match (nearest position {nearest})"
            ));
        }
    }
    Ok(())
}

/// The compressed fixture against the original sample: vertex counts, bounds, and the
/// world-space vertices both ways.
fn same_geometry(original: &Loaded, compressed: &Loaded, pos_tol: f32, normal_tol: f32) {
    assert_eq!(
        vertex_count(&original.scene),
        vertex_count(&compressed.scene),
        "vertex counts"
    );
    let (a, b) = (
        original.scene.bounds().unwrap(),
        compressed.scene.bounds().unwrap(),
    );
    assert!(
        a.min.distance(b.min) <= pos_tol && a.max.distance(b.max) <= pos_tol,
        "bounds {a:?} against {b:?}"
    );
    let (va, vb) = (
        world_vertices(&original.scene),
        world_vertices(&compressed.scene),
    );
    covered(&va, &vb, pos_tol, normal_tol).unwrap();
    covered(&vb, &va, pos_tol, normal_tol).unwrap();
}

/// The scene's extent, for a tolerance relative to it.
fn extent(l: &Loaded) -> f32 {
    let b = l.scene.bounds().unwrap();
    (b.max - b.min).max_element()
}

#[test]
fn quantized_box_loads_as_the_original() {
    let Some(orig) = original("glTF-Sample-Models/BoxTextured/glTF-Binary/BoxTextured.glb") else {
        return;
    };
    let q = compressed("box_quantized.glb");
    // gltf-transform's quantize: int16 positions (14 bits over the mesh's box), int16
    // normals (10 bits); 1/1000 of the extent and 1/100 on normals bound both errors.
    let ext = extent(&orig);
    same_geometry(&orig, &q, ext * 1e-3, 1e-2);
    let g = q.gltf.as_ref().unwrap();
    assert_eq!(g.extensions_required, ["KHR_mesh_quantization"]);
    // Nothing about the extension is left to warn about.
    assert!(q.warnings.is_empty(), "{:?}", q.warnings);
}

#[test]
fn quantized_morph_cube_keeps_its_targets() {
    let Some(orig) = original("glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf")
    else {
        return;
    };
    let q = compressed("morph_cube_quantized.glb");
    let ext = extent(&orig);
    same_geometry(&orig, &q, ext * 1e-3, 1e-2);
    let targets = |l: &Loaded| {
        let (_, MeshRef(m)) = l.scene.iter::<MeshRef>().next().unwrap();
        l.scene.assets.meshes[*m].primitives[0].morph_targets.len()
    };
    assert_eq!(targets(&orig), 2);
    assert_eq!(targets(&q), 2);
}
