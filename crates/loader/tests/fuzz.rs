//! Fuzz-style property tests: mutated, truncated and spliced versions of real files,
//! and random bytes, fed to `load_bytes`. The only requirement is that every input
//! gives `Ok` or a typed `Err`, never a panic (a panic fails the property).
//!
//! The `cargo fuzz` target in `crates/loader/fuzz/` does the same with coverage
//! guidance (see its README); this runs in every `cargo test`.

use std::path::PathBuf;

use armature_loader::{LoadOptions, load_bytes};
use proptest::prelude::*;

/// Small seed files: the corpus's embedded and binary samples, plus one written here.
fn seeds() -> Vec<(Vec<u8>, Option<PathBuf>)> {
    let mut out = Vec::new();
    if let Some(root) = armature_testdata::shared_dir("gltf-samples") {
        for rel in [
            "glTF-Sample-Models/Triangle/glTF-Embedded/Triangle.gltf",
            "glTF-Sample-Models/SimpleSparseAccessor/glTF-Embedded/SimpleSparseAccessor.gltf",
            "glTF-Sample-Models/MultipleScenes/glTF-Embedded/MultipleScenes.gltf",
            "glTF-Sample-Models/SimpleMeshes/glTF-Embedded/SimpleMeshes.gltf",
            "glTF-Sample-Models/BoxTextured/glTF-Binary/BoxTextured.glb",
            "glTF-Sample-Models/Cameras/glTF/Cameras.gltf",
            "glTF-Asset-Generator/Animation_Skin/Animation_Skin_06.gltf",
            "glTF-Asset-Generator/Buffer_Interleaved/Buffer_Interleaved_03.gltf",
            "glTF-Asset-Generator/Animation_Node/Animation_Node_05.gltf",
        ] {
            let p = root.join(rel);
            out.push((std::fs::read(&p).unwrap(), p.parent().map(PathBuf::from)));
        }
    }
    // Always at least one seed, even without ../shared.
    let json = br#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0,"children":[1]},{"matrix":[1,0,0,0,0,1,0,0,0,0,1,0,1,2,3,1]}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0},"mode":5}]}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
        "bufferViews":[{"buffer":0,"byteLength":36,"byteStride":12}],
        "buffers":[{"byteLength":36,"uri":"data:application/gltf-buffer;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]}"#;
    out.push((json.to_vec(), None));
    let lights = br#"{"asset":{"version":"2.0"},"extensionsUsed":["KHR_lights_punctual","KHR_texture_transform","KHR_materials_unlit"],
        "extensions":{"KHR_lights_punctual":{"lights":[{"type":"spot","spot":{"innerConeAngle":0.1,"outerConeAngle":0.5}},{"type":"point","range":2}]}},
        "scenes":[{"nodes":[0,1]}],"cameras":[{"type":"perspective","perspective":{"yfov":1,"znear":0.1}}],
        "nodes":[{"extensions":{"KHR_lights_punctual":{"light":0}},"camera":0},{"extensions":{"KHR_lights_punctual":{"light":1}},"rotation":[0,0,0.7071,0.7071]}],
        "materials":[{"extensions":{"KHR_materials_unlit":{}},"alphaMode":"MASK","alphaCutoff":0.3}],
        "animations":[{"channels":[{"sampler":0,"target":{"node":1,"path":"rotation"}}],"samplers":[{"input":0,"output":1,"interpolation":"STEP"}]}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":2,"type":"SCALAR"},{"bufferView":1,"componentType":5122,"normalized":true,"count":2,"type":"VEC4"}],
        "bufferViews":[{"buffer":0,"byteLength":8},{"buffer":0,"byteOffset":8,"byteLength":16}],
        "buffers":[{"byteLength":24,"uri":"data:application/octet-stream;base64,AAAAAAAAgD8AAAAAAAD/fwAAAAAAAP9/"}]}"#;
    out.push((lights.to_vec(), None));
    let glb = armature_loader::gltf::build_glb(json, Some(&[0; 36])).unwrap();
    out.push((glb, None));
    out
}

fn load(bytes: &[u8], root: &Option<PathBuf>) {
    let opts = LoadOptions {
        root: root.clone(),
        ..Default::default()
    };
    // Ok or Err are both fine; only a panic fails.
    let _ = load_bytes(bytes, &opts);
}

#[derive(Clone, Debug)]
enum Mutation {
    Truncate(usize),
    Flip(Vec<(usize, u8)>),
    Insert(usize, Vec<u8>),
    Remove(usize, usize),
    /// Overwrite 4 bytes with an extreme little-endian u32 (lengths, offsets, counts).
    Word(usize, u32),
    /// Replace the n-th number in a JSON text by an extreme one.
    Number(usize, &'static str),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let extreme = prop_oneof![
        Just(0u32),
        Just(1),
        Just(u32::MAX),
        Just(0x7fff_ffff),
        Just(0x8000_0000),
        any::<u32>()
    ];
    let number = prop_oneof![
        Just("-1"),
        Just("0"),
        Just("4294967295"),
        Just("18446744073709551615"),
        Just("1e308"),
        Just("-0.0"),
        Just("3.5"),
        Just("65535"),
        Just("5126"),
        Just("99999999999")
    ];
    prop_oneof![
        any::<usize>().prop_map(Mutation::Truncate),
        proptest::collection::vec((any::<usize>(), any::<u8>()), 1..8).prop_map(Mutation::Flip),
        (
            any::<usize>(),
            proptest::collection::vec(any::<u8>(), 1..16)
        )
            .prop_map(|(a, b)| Mutation::Insert(a, b)),
        (any::<usize>(), 1usize..64).prop_map(|(a, n)| Mutation::Remove(a, n)),
        (any::<usize>(), extreme).prop_map(|(a, w)| Mutation::Word(a, w)),
        (any::<usize>(), number).prop_map(|(a, n)| Mutation::Number(a, n)),
    ]
}

fn apply(mut b: Vec<u8>, m: &Mutation) -> Vec<u8> {
    let len = b.len().max(1);
    match m {
        Mutation::Truncate(n) => b.truncate(n % len),
        Mutation::Flip(list) => {
            for &(at, v) in list {
                if !b.is_empty() {
                    let i = at % b.len();
                    b[i] = v;
                }
            }
        }
        Mutation::Insert(at, bytes) => {
            let i = at % len;
            b.splice(i.min(b.len())..i.min(b.len()), bytes.iter().copied());
        }
        Mutation::Remove(at, n) => {
            let i = (at % len).min(b.len());
            let end = (i + n).min(b.len());
            b.drain(i..end);
        }
        Mutation::Word(at, w) => {
            if b.len() >= 4 {
                // Mostly aligned words, where .glb lengths live.
                let i = (at % (b.len() - 3)) & !3;
                b[i..i + 4].copy_from_slice(&w.to_le_bytes());
            }
        }
        Mutation::Number(n, text) => {
            let starts: Vec<usize> = (0..b.len())
                .filter(|&i| {
                    b[i].is_ascii_digit()
                        && (i == 0
                            || !(b[i - 1].is_ascii_digit() || b[i - 1] == b'.' || b[i - 1] == b'-'))
                })
                .collect();
            if !starts.is_empty() {
                let s = starts[n % starts.len()];
                let mut e = s;
                while e < b.len()
                    && (b[e].is_ascii_digit() || matches!(b[e], b'.' | b'e' | b'E' | b'-' | b'+'))
                {
                    e += 1;
                }
                b.splice(s..e, text.bytes());
            }
        }
    }
    b
}

proptest! {
    // ARMATURE_FUZZ_CASES=200000 (with --release) for a longer hunt.
    #![proptest_config(ProptestConfig { cases: fuzz_cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_real_files_never_panic(seed in any::<usize>(), muts in proptest::collection::vec(mutation(), 1..4)) {
        let seeds = seeds_cached();
        let (bytes, root) = &seeds[seed % seeds.len()];
        let mut b = bytes.clone();
        for m in &muts {
            b = apply(b, m);
        }
        load(&b, root);
    }

    #[test]
    fn random_bytes_never_panic(prefix in prop_oneof![Just(&b""[..]), Just(&b"glTF"[..]), Just(&b"glTF\x02\x00\x00\x00"[..]), Just(&b"{"[..])],
                                body in proptest::collection::vec(any::<u8>(), 0..512)) {
        let mut b = prefix.to_vec();
        b.extend(body);
        load(&b, &None);
    }
}

fn fuzz_cases() -> u32 {
    std::env::var("ARMATURE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(4000)
}

fn seeds_cached() -> &'static [(Vec<u8>, Option<PathBuf>)] {
    static SEEDS: std::sync::OnceLock<Vec<(Vec<u8>, Option<PathBuf>)>> = std::sync::OnceLock::new();
    SEEDS.get_or_init(seeds)
}

#[test]
fn every_truncation_of_a_glb_is_handled() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let bytes =
        std::fs::read(root.join("glTF-Sample-Models/BoxTextured/glTF-Binary/BoxTextured.glb"))
            .unwrap();
    // Every cut inside the header, the JSON chunk and its first bytes of BIN, then
    // coarser steps through the rest.
    let json_end = 20 + u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let cuts = (0..json_end + 64).chain((json_end + 64..bytes.len()).step_by(97));
    for n in cuts {
        assert!(
            load_bytes(&bytes[..n], &LoadOptions::default()).is_err(),
            "cut at {n} should fail"
        );
    }
}

#[test]
fn every_seed_loads_unmutated() {
    for (i, (bytes, root)) in seeds_cached().iter().enumerate() {
        let opts = LoadOptions {
            root: root.clone(),
            ..Default::default()
        };
        if let Err(e) = load_bytes(bytes, &opts) {
            panic!("seed {i}: {e}");
        }
    }
}
