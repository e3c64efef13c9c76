//! Compressed data decoded in parallel (issue 25, Speed): the Draco primitives and the
//! EXT_meshopt_compression views of 2CylinderEngine decode on rayon's current pool, and a
//! load on pools of 1, 2 and 4 threads gives bit-identical meshes and, for broken files,
//! the same error: the first failing primitive or view in document order, a decoding
//! error of an earlier one before a check error of a later one.
#![cfg(any(feature = "draco", feature = "meshopt"))]

use armature_loader::{LoadError, LoadOptions, Loaded, load_bytes};
use armature_scenegraph::Mesh;
use serde_json::Value;

/// `f` on a pool of `threads` threads.
fn on_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// The loaded meshes in file order.
fn meshes(l: &Loaded) -> Vec<Mesh> {
    l.meshes
        .iter()
        .map(|&id| l.scene.assets.meshes[id].clone())
        .collect()
}

/// Every float of every primitive as bits, so that `-0.0` and `0.0` differ.
fn bits(meshes: &[Mesh]) -> Vec<u32> {
    let mut out = Vec::new();
    for p in meshes.iter().flat_map(|m| &m.primitives) {
        out.extend(
            p.positions
                .iter()
                .flat_map(|v| v.to_array())
                .map(f32::to_bits),
        );
        out.extend(
            p.normals
                .iter()
                .flat_map(|v| v.to_array())
                .map(f32::to_bits),
        );
        out.extend(p.uvs.iter().flat_map(|v| v.to_array()).map(f32::to_bits));
        out.extend(p.indices.iter().flatten().copied());
    }
    out
}

/// Loads `bytes` on pools of 1, 2 and 4 threads: the same meshes (bit for bit) or the same
/// error on each; the one-thread result.
fn same_on_every_pool(bytes: &[u8]) -> Result<Vec<Mesh>, String> {
    let load = |threads| {
        on_pool(threads, || {
            load_bytes(bytes, &LoadOptions::default())
                .map(|l| meshes(&l))
                .map_err(|e: LoadError| e.to_string())
        })
    };
    let serial = load(1);
    for threads in [2, 4] {
        let other = load(threads);
        match (&serial, &other) {
            (Ok(a), Ok(b)) => {
                assert!(a == b, "{threads} threads: other meshes");
                assert_eq!(bits(a), bits(b), "{threads} threads: other bits");
            }
            (a, b) => assert_eq!(a, b, "{threads} threads"),
        }
    }
    serial
}

/// A `.glb`'s JSON and BIN chunk.
fn split_glb(glb: &[u8]) -> (Value, Vec<u8>) {
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let at = 20 + json_len;
    let bin_len = u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    (json, glb[at + 8..at + 8 + bin_len].to_vec())
}

fn join_glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    armature_loader::gltf::build_glb(&serde_json::to_vec(json).unwrap(), Some(bin)).unwrap()
}

#[cfg(feature = "draco")]
mod draco {
    use super::*;

    const EXT: &str = "KHR_draco_mesh_compression";

    fn engine() -> Vec<u8> {
        std::fs::read(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests/compressed/engine_draco_edgebreaker.glb"),
        )
        .unwrap()
    }

    /// The Draco primitives in document order, as (mesh, primitive).
    fn draco_primitives(json: &Value) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for (m, mesh) in json["meshes"].as_array().unwrap().iter().enumerate() {
            for (p, prim) in mesh["primitives"].as_array().unwrap().iter().enumerate() {
                if prim["extensions"].get(EXT).is_some() {
                    out.push((m, p));
                }
            }
        }
        out
    }

    /// Cuts the Draco data of primitive (m, p) to 40 bytes: a decoding error.
    fn cut(json: &mut Value, (m, p): (usize, usize)) {
        let view = json["meshes"][m]["primitives"][p]["extensions"][EXT]["bufferView"]
            .as_u64()
            .unwrap() as usize;
        json["bufferViews"][view]["byteLength"] = 40.into();
    }

    /// Names an attribute primitive (m, p) does not have: a check error (before decoding).
    fn misname(json: &mut Value, (m, p): (usize, usize)) {
        json["meshes"][m]["primitives"][p]["extensions"][EXT]["attributes"]["TEXCOORD_7"] =
            0.into();
    }

    fn path((m, p): (usize, usize)) -> String {
        format!("meshes[{m}].primitives[{p}].extensions.{EXT}")
    }

    #[test]
    fn the_engine_decodes_the_same_on_every_pool() {
        let glb = engine();
        let (json, _) = split_glb(&glb);
        assert!(draco_primitives(&json).len() >= 30, "the 34 primitives");
        let meshes = same_on_every_pool(&glb).unwrap();
        let triangles: usize = meshes
            .iter()
            .flat_map(|m| &m.primitives)
            .map(|p| p.indices.as_ref().map_or(0, Vec::len) / 3)
            .sum();
        assert!(triangles > 60_000, "{triangles} triangles");
    }

    #[test]
    fn errors_are_the_first_failing_primitive_in_document_order() {
        let (json, bin) = split_glb(&engine());
        let prims = draco_primitives(&json);
        let (a, b, c) = (prims[5], prims[11], prims[20]);
        // Two decoding errors: the earlier one.
        let mut j = json.clone();
        cut(&mut j, b);
        cut(&mut j, a);
        let e = same_on_every_pool(&join_glb(&j, &bin)).unwrap_err();
        assert!(e.contains(&path(a)) && e.contains("does not decode"), "{e}");
        // A decoding error before a check error: the decoding error.
        let mut j = json.clone();
        cut(&mut j, a);
        misname(&mut j, c);
        let e = same_on_every_pool(&join_glb(&j, &bin)).unwrap_err();
        assert!(e.contains(&path(a)) && e.contains("does not decode"), "{e}");
        // A check error before a decoding error: the check error.
        let mut j = json.clone();
        misname(&mut j, a);
        cut(&mut j, c);
        let e = same_on_every_pool(&join_glb(&j, &bin)).unwrap_err();
        assert!(
            e.contains(&format!("{}.attributes.TEXCOORD_7", path(a)))
                && e.contains("does not have"),
            "{e}"
        );
    }
}

#[cfg(feature = "meshopt")]
mod meshopt {
    use super::*;

    const EXT: &str = "EXT_meshopt_compression";

    /// 2CylinderEngine as Armature writes it, uncompressed and with
    /// EXT_meshopt_compression (JSON and BIN), or `None` without `../shared`.
    fn engine() -> Option<(Vec<u8>, Value, Vec<u8>)> {
        let dir = armature_testdata::shared_dir("gltf-samples")?;
        let original = std::fs::read(
            dir.join("glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb"),
        )
        .unwrap();
        let loaded = load_bytes(&original, &LoadOptions::default()).unwrap();
        let plain = armature_loader::gltf::write::export(&loaded.scene).unwrap();
        let mut packed = plain.clone();
        packed.compress_meshopt().unwrap();
        Some((plain.to_glb().unwrap(), packed.json, packed.bin))
    }

    /// The compressed views, by view index.
    fn compressed_views(json: &Value) -> Vec<usize> {
        let views = json["bufferViews"].as_array().unwrap();
        (0..views.len())
            .filter(|&i| views[i]["extensions"].get(EXT).is_some())
            .collect()
    }

    #[test]
    fn the_engine_decodes_the_same_on_every_pool_and_as_the_uncompressed_file() {
        let Some((plain, json, bin)) = engine() else {
            eprintln!("skipping: ../shared/gltf-samples not found");
            return;
        };
        assert!(compressed_views(&json).len() >= 20);
        let decoded = same_on_every_pool(&join_glb(&json, &bin)).unwrap();
        let original = same_on_every_pool(&plain).unwrap();
        // The vertex codec is lossless; the index codec may rotate a triangle's corners
        // (keeping its winding): compare each triangle from its smallest index.
        let without_indices = |m: &[Mesh]| -> Vec<Mesh> {
            let mut m = m.to_vec();
            for p in m.iter_mut().flat_map(|m| &mut m.primitives) {
                p.indices = p.indices.as_ref().map(|i| canonical(i));
            }
            m
        };
        let (d, o) = (without_indices(&decoded), without_indices(&original));
        assert!(d == o);
        assert_eq!(bits(&d), bits(&o));
    }

    fn canonical(t: &[u32]) -> Vec<u32> {
        t.chunks_exact(3)
            .flat_map(|c| {
                let k = (0..3).min_by_key(|&k| c[k]).unwrap_or(0);
                [c[k], c[(k + 1) % 3], c[(k + 2) % 3]]
            })
            .collect()
    }

    #[test]
    fn errors_are_the_first_failing_view_in_document_order() {
        let Some((_, json, bin)) = engine() else {
            eprintln!("skipping: ../shared/gltf-samples not found");
            return;
        };
        let views = compressed_views(&json);
        let (a, b) = (views[3], views[12]);
        // A stream cut short (a decoding error).
        let cut = |j: &mut Value, v: usize| {
            let len = &mut j["bufferViews"][v]["extensions"][EXT]["byteLength"];
            *len = (len.as_u64().unwrap() / 2).into();
        };
        // A count that disagrees with the view's byteLength (a check error).
        let miscount = |j: &mut Value, v: usize| {
            let count = &mut j["bufferViews"][v]["extensions"][EXT]["count"];
            *count = (count.as_u64().unwrap() + 1).into();
        };
        let starts = |e: &str, v: usize| {
            assert!(
                e.contains(&format!("buffer view {v}")) || e.contains(&format!("bufferViews[{v}]")),
                "view {v}: {e}"
            )
        };
        for (first, second, first_is_decode) in [
            (
                cut as fn(&mut Value, usize),
                cut as fn(&mut Value, usize),
                true,
            ),
            (cut, miscount, true),
            (miscount, cut, false),
        ] {
            let mut j = json.clone();
            second(&mut j, b);
            first(&mut j, a);
            let e = same_on_every_pool(&join_glb(&j, &bin)).unwrap_err();
            starts(&e, a);
            assert_eq!(e.contains("meshopt error"), first_is_decode, "{e}");
        }
    }
}
