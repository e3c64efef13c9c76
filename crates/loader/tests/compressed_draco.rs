//! KHR_draco_mesh_compression: Draco-compressed samples (made by gltf-transform 4.5.1 with
//! draco3dgltf 1.5.7: `tests/compressed/make_fixtures.mjs`) load with the same nodes,
//! world matrices and triangle counts as the uncompressed originals in `../shared`, and
//! bounds within the quantisation error; hostile Draco data is a one-line typed error.
#![cfg(feature = "draco")]

use armature_testdata::glb;
use std::path::{Path, PathBuf};

use armature_loader::gltf::load_from_slice;
use armature_loader::{LoadError, LoadOptions, Loaded, load};
use glam::Vec3;
use serde_json::Value;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/compressed")
        .join(name)
}

fn original(rel: &str) -> Option<Loaded> {
    let dir = armature_testdata::shared_dir("gltf-samples")?;
    Some(
        load(
            dir.join("glTF-Sample-Models").join(rel),
            &LoadOptions::default(),
        )
        .unwrap(),
    )
}

/// Triangles of every primitive, by file mesh index.
fn triangles(l: &Loaded) -> Vec<Vec<usize>> {
    l.meshes
        .iter()
        .map(|&id| {
            l.scene.assets.meshes[id]
                .primitives
                .iter()
                .map(|p| p.indices.as_ref().map_or(p.positions.len(), Vec::len) / 3)
                .collect()
        })
        .collect()
}

/// Every loaded node's world matrix, by file node index.
fn worlds(l: &Loaded) -> Vec<Option<[f32; 12]>> {
    (0..l.nodes.source_len())
        .map(|i| {
            let id = l.nodes.node(i)?;
            let w = l.scene.world(id).ok()?;
            let m = w.matrix3.to_cols_array();
            let t = w.translation.to_array();
            Some([
                m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], t[0], t[1], t[2],
            ])
        })
        .collect()
}

/// Compares a Draco load with its original: node matrices exactly (Draco changes no node),
/// triangles per primitive, and the scene's box within `tolerance` of the box's size per
/// axis (the quantisation step the encoder used, over the box).
fn compare(draco: &Loaded, original: &Loaded, bits: u32) {
    // gltf-transform writes every node as translation/rotation/scale (a `matrix` is
    // decomposed), so the worlds agree to f32 rounding.
    let (wa, wb) = (worlds(draco), worlds(original));
    assert_eq!(wa.len(), wb.len());
    for (i, (a, b)) in wa.iter().zip(&wb).enumerate() {
        let (a, b) = (a.expect("loaded"), b.expect("loaded"));
        let scale = b.iter().fold(1.0f32, |m, v| m.max(v.abs()));
        for k in 0..12 {
            assert!(
                (a[k] - b[k]).abs() <= 1e-5 * scale,
                "node {i}: world {a:?} against {b:?}"
            );
        }
    }
    // Draco drops degenerate triangles: at most the original's zero-area ones go.
    let (td, to, dz) = (triangles(draco), triangles(original), degenerate(original));
    for (m, ((d, o), z)) in td.iter().zip(&to).zip(&dz).enumerate() {
        for (k, ((d, o), z)) in d.iter().zip(o).zip(z).enumerate() {
            assert!(
                d <= o && o - d <= *z,
                "mesh {m} primitive {k}: {d} triangles of {o}, {z} of them degenerate"
            );
        }
    }
    let (a, b) = (
        draco.scene.bounds().unwrap(),
        original.scene.bounds().unwrap(),
    );
    let size = b.max - b.min;
    // Each mesh is quantised over its own box, which is no larger than the scene's; one
    // step of `bits` bits over it, with a rounding margin.
    let step = size.max_element() / ((1u32 << bits) - 1) as f32;
    for (what, d, o) in [("min", a.min, b.min), ("max", a.max, b.max)] {
        let err: Vec3 = (d - o).abs();
        assert!(
            err.max_element() <= step,
            "bounds {what}: {d} against {o}, more than one {bits}-bit step ({step})"
        );
    }
}

/// Compares a Draco load with what Draco's own decoder (draco3dgltf 1.5.7, through
/// gltf-transform) read of the same file (`compressed/draco_reference.json`): per primitive
/// the vertex and triangle counts exactly, and the decoded positions' sum and box to f32
/// rounding (both dequantise the same integers).
fn matches_reference(draco: &Loaded, name: &str) {
    let text = std::fs::read_to_string(fixture("draco_reference.json")).unwrap();
    let all: Value = serde_json::from_str(&text).unwrap();
    let meshes = all[name].as_array().unwrap();
    assert_eq!(meshes.len(), draco.meshes.len());
    for (m, (want, &id)) in meshes.iter().zip(&draco.meshes).enumerate() {
        let prims = &draco.scene.assets.meshes[id].primitives;
        assert_eq!(want.as_array().unwrap().len(), prims.len(), "mesh {m}");
        for (k, (w, p)) in want.as_array().unwrap().iter().zip(prims).enumerate() {
            let at = format!("{name} mesh {m} primitive {k}");
            // A primitive without NORMAL is unwelded at load for flat normals (one vertex
            // a corner, no indices): then only the triangles and the box compare.
            let welded = p.indices.is_some();
            if welded {
                assert_eq!(w["vertices"], p.positions.len(), "{at}: vertices");
            }
            let tris = p.indices.as_ref().map_or(p.positions.len(), Vec::len) / 3;
            assert_eq!(w["triangles"], tris, "{at}: triangles");
            let f = |v: &Value, i: usize| v[i].as_f64().unwrap();
            let mut sum = [0f64; 3];
            let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
            for v in &p.positions {
                for i in 0..3 {
                    let x = f64::from(v[i]);
                    sum[i] += x;
                    lo[i] = lo[i].min(x);
                    hi[i] = hi[i].max(x);
                }
            }
            let scale = (0..3).fold(1f64, |s, i| s.max(f(&w["position_max"], i).abs()));
            for i in 0..3 {
                let n = p.positions.len() as f64;
                if welded {
                    let want = f(&w["position_sum"], i);
                    assert!((sum[i] - want).abs() <= 1e-6 * scale * n, "{at}: sum");
                }
                assert!(
                    (lo[i] - f(&w["position_min"], i)).abs() <= 1e-6 * scale,
                    "{at}: min"
                );
                assert!(
                    (hi[i] - f(&w["position_max"], i)).abs() <= 1e-6 * scale,
                    "{at}: max"
                );
            }
        }
    }
}

/// Triangles of zero area (two corners at the same position, or three in a line), by
/// file mesh index and primitive: the triangles Draco's encoder may drop.
fn degenerate(l: &Loaded) -> Vec<Vec<usize>> {
    l.meshes
        .iter()
        .map(|&id| {
            l.scene.assets.meshes[id]
                .primitives
                .iter()
                .map(|p| {
                    let idx = p.indices.clone().unwrap_or_default();
                    idx.chunks_exact(3)
                        .filter(|t| {
                            let [a, b, c] = [0, 1, 2].map(|k| p.positions[t[k] as usize]);
                            let e = (b - a).length().max((c - a).length());
                            (b - a).cross(c - a).length() <= 1e-6 * e * e
                        })
                        .count()
                })
                .collect()
        })
        .collect()
}

#[test]
fn edgebreaker_engine_matches_the_original() {
    let Some(orig) = original("2CylinderEngine/glTF-Binary/2CylinderEngine.glb") else {
        return;
    };
    let draco = load(
        fixture("engine_draco_edgebreaker.glb"),
        &LoadOptions::default(),
    )
    .unwrap();
    matches_reference(&draco, "engine_draco_edgebreaker.glb");
    compare(&draco, &orig, 14);
}

#[test]
fn sequential_box_keeps_its_vertices_in_order() {
    let Some(orig) = original("BoxTextured/glTF-Binary/BoxTextured.glb") else {
        return;
    };
    let draco = load(fixture("box_draco_sequential.glb"), &LoadOptions::default()).unwrap();
    matches_reference(&draco, "box_draco_sequential.glb");
    compare(&draco, &orig, 14);
    // The UVs (12-bit) and normals (10-bit octahedral) came through Draco with the
    // accessors' float type: every corner's position, normal and UV is close to the
    // original's corner (gltf-transform welds first, so compare triangle by triangle).
    let corners = |l: &Loaded| -> Vec<[f32; 8]> {
        let p = &l.scene.assets.meshes[l.meshes[0]].primitives[0];
        let idx = p.indices.clone().unwrap();
        idx.iter()
            .map(|&i| {
                let (v, n, t) = (
                    p.positions[i as usize],
                    p.normals[i as usize],
                    p.uvs[i as usize],
                );
                [v.x, v.y, v.z, n.x, n.y, n.z, t.x, t.y]
            })
            .collect()
    };
    let (a, b) = (corners(&draco), corners(&orig));
    assert_eq!(a.len(), b.len());
    let mut sorted_a: Vec<_> = a.chunks(3).map(sorted).collect();
    let mut sorted_b: Vec<_> = b.chunks(3).map(sorted).collect();
    sorted_a.sort_by(|x, y| x.partial_cmp(y).unwrap());
    sorted_b.sort_by(|x, y| x.partial_cmp(y).unwrap());
    for (x, y) in sorted_a.iter().zip(&sorted_b) {
        for (c, d) in x.iter().zip(y) {
            for k in 0..8 {
                // Positions: 14 bits over a unit box; normals: 10-bit octahedral; UVs:
                // 12 bits over [0, 1].
                let tol = [1e-3, 1e-3, 1e-3, 5e-3, 5e-3, 5e-3, 1e-3, 1e-3][k];
                assert!((c[k] - d[k]).abs() <= tol, "{c:?} against {d:?}");
            }
        }
    }
}

fn sorted(t: &[[f32; 8]]) -> Vec<[f32; 8]> {
    let mut v = t.to_vec();
    v.sort_by(|x, y| x.partial_cmp(y).unwrap());
    v
}

#[test]
fn morph_targets_stay_plain_accessors_in_vertex_order() {
    let Some(orig) = original("AnimatedMorphCube/glTF/AnimatedMorphCube.gltf") else {
        return;
    };
    let draco = load(fixture("morph_cube_draco.glb"), &LoadOptions::default()).unwrap();
    matches_reference(&draco, "morph_cube_draco.glb");
    compare(&draco, &orig, 14);
    let p = &draco.scene.assets.meshes[draco.meshes[0]].primitives[0];
    let q = &orig.scene.assets.meshes[orig.meshes[0]].primitives[0];
    // Sequential without deduplication: every vertex survives (gltf-transform reorders
    // them, and the uncompressed target accessors with them), so each decoded vertex is
    // one original vertex, and its target deltas are that vertex's.
    assert_eq!(p.positions.len(), q.positions.len());
    assert_eq!(p.morph_targets.len(), 2);
    // 14 bits over the cube's 0.02 side; 10-bit octahedral normals.
    let step = 0.02 / ((1 << 14) - 1) as f32;
    let mut used = vec![false; q.positions.len()];
    for (i, (pos, n)) in p.positions.iter().zip(&p.normals).enumerate() {
        let j = (0..q.positions.len())
            .find(|&j| {
                !used[j]
                    && (*pos - q.positions[j]).abs().max_element() <= step
                    && (*n - q.normals[j]).abs().max_element() <= 5e-3
            })
            .unwrap_or_else(|| panic!("decoded vertex {i} ({pos}, {n}) is no original vertex"));
        used[j] = true;
        for (t, (a, b)) in p.morph_targets.iter().zip(&q.morph_targets).enumerate() {
            assert_eq!(a.positions[i], b.positions[j], "target {t} vertex {i}");
            assert_eq!(a.normals[i], b.normals[j], "target {t} vertex {i}");
        }
    }
}

/// Each triangle as its three corner positions, rotated to start at the least, sorted.
fn corner_triangles(l: &Loaded) -> Vec<[[f32; 3]; 3]> {
    let mut out = Vec::new();
    for &id in &l.meshes {
        for p in &l.scene.assets.meshes[id].primitives {
            let idx: Vec<u32> = p
                .indices
                .clone()
                .unwrap_or_else(|| (0..p.positions.len() as u32).collect());
            for t in idx.chunks_exact(3) {
                let c: [[f32; 3]; 3] =
                    std::array::from_fn(|k| p.positions[t[k] as usize].to_array());
                // The rotation that starts at the smallest corner keeps the winding.
                let first = (0..3)
                    .min_by(|&a, &b| c[a].partial_cmp(&c[b]).unwrap())
                    .unwrap();
                out.push([c[first], c[(first + 1) % 3], c[(first + 2) % 3]]);
            }
        }
    }
    out.sort_by(|a, b| a.partial_cmp(b).unwrap());
    out
}

#[test]
fn a_sparse_attribute_stays_outside_the_draco_data() {
    let Some(orig) = original("SimpleSparseAccessor/glTF-Embedded/SimpleSparseAccessor.gltf")
    else {
        return;
    };
    let draco = load(fixture("sparse_draco.glb"), &LoadOptions::default()).unwrap();
    matches_reference(&draco, "sparse_draco.glb");
    let p = &draco.scene.assets.meshes[draco.meshes[0]].primitives[0];
    let q = &orig.scene.assets.meshes[orig.meshes[0]].primitives[0];
    // POSITION is read from its sparse accessor (gltf-transform reorders its vertices),
    // exactly; only the faces are Draco's: the same triangles, with the same winding.
    assert_eq!(p.positions.len(), q.positions.len());
    assert_eq!(corner_triangles(&draco), corner_triangles(&orig));
    compare(&draco, &orig, 14);
}

fn load_err(bytes: &[u8]) -> LoadError {
    match load_from_slice(bytes, None, &LoadOptions::default()) {
        Ok(_) => panic!("a hostile file loaded"),
        Err(e) => e,
    }
}

fn assert_one_line(e: &LoadError, wanted: &[&str]) {
    let text = e.to_string();
    assert!(!text.contains('\n'), "{text}");
    for w in wanted {
        assert!(text.contains(w), "{text:?} lacks {w:?}");
    }
}

/// The Draco buffer view of the first primitive of the box fixture.
fn draco_view(json: &Value) -> usize {
    json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"]
        .as_u64()
        .unwrap() as usize
}

#[test]
fn truncated_draco_data_is_a_typed_error() {
    let bytes = std::fs::read(fixture("box_draco_sequential.glb")).unwrap();
    let (mut json, bin) = glb::split(&bytes);
    let v = draco_view(&json);
    let len = json["bufferViews"][v]["byteLength"].as_u64().unwrap();
    // Every cut of the bitstream: an error, never a panic or a partial mesh.
    for cut in [0, 1, 4, 8, 11, 16, len / 3, len / 2, len - 8, len - 1] {
        json["bufferViews"][v]["byteLength"] = cut.into();
        let e = load_err(&glb::join(&json, &bin));
        assert_one_line(&e, &["KHR_draco_mesh_compression"]);
    }
}

#[test]
fn corrupted_draco_data_never_panics() {
    let bytes = std::fs::read(fixture("box_draco_sequential.glb")).unwrap();
    let (json, bin) = glb::split(&bytes);
    let v = draco_view(&json);
    let at = json["bufferViews"][v]["byteOffset"].as_u64().unwrap_or(0) as usize;
    let len = json["bufferViews"][v]["byteLength"].as_u64().unwrap() as usize;
    // Every byte of the bitstream flipped in turn, and set to 0xFF (huge varints):
    // either it still decodes (to counts the accessors then check) or it is an error.
    for i in 0..len {
        for value in [bin[at + i] ^ 0x5A, 0xFF] {
            let mut b = bin.clone();
            b[at + i] = value;
            if let Err(e) = load_from_slice(&glb::join(&json, &b), None, &LoadOptions::default()) {
                assert!(!e.to_string().contains('\n'), "{e}");
            }
        }
    }
}

#[test]
fn huge_declared_counts_are_refused_before_decoding() {
    let bytes = std::fs::read(fixture("box_draco_sequential.glb")).unwrap();
    let (mut json, bin) = glb::split(&bytes);
    let pos = json["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .unwrap() as usize;
    // Every Draco attribute claims 2^31 vertices: over the budget, refused by size.
    for (_, a) in json["meshes"][0]["primitives"][0]["attributes"]
        .clone()
        .as_object()
        .unwrap()
    {
        json["accessors"][a.as_u64().unwrap() as usize]["count"] = (1u64 << 31).into();
    }
    let e = load_err(&glb::join(&json, &bin));
    assert!(
        matches!(
            e.cause(),
            LoadError::LimitExceeded { .. } | LoadError::Budget(_)
        ),
        "{e}"
    );
    assert_one_line(&e, &[]);
    // A count that fits but is not what the data decodes to: refused after decoding.
    json["accessors"][pos]["count"] = 1000.into();
    for (_, a) in json["meshes"][0]["primitives"][0]["attributes"]
        .clone()
        .as_object()
        .unwrap()
    {
        json["accessors"][a.as_u64().unwrap() as usize]["count"] = 1000.into();
    }
    let e = load_err(&glb::join(&json, &bin));
    assert_one_line(&e, &["KHR_draco_mesh_compression", "decodes to"]);
}

#[test]
fn a_draco_attribute_id_the_data_lacks_is_a_typed_error() {
    let bytes = std::fs::read(fixture("box_draco_sequential.glb")).unwrap();
    let (mut json, bin) = glb::split(&bytes);
    json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]
        ["NORMAL"] = 77.into();
    let e = load_err(&glb::join(&json, &bin));
    assert_one_line(&e, &["attributes.NORMAL", "no attribute with id 77"]);
    // And a bufferView that does not exist.
    json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"] =
        99.into();
    let e = load_err(&glb::join(&json, &bin));
    assert!(
        matches!(e.cause(), LoadError::IndexOutOfRange { .. }),
        "{e}"
    );
}
