//! Draco decoding speed (issue 25): `draco-core` decoding every Draco buffer view of the
//! Draco-compressed 2CylinderEngine fixture (`tests/compressed`, made by gltf-transform),
//! against the baseline of the plain ideal loop, writing the decoded output once (a copy
//! of as many bytes as the decoded meshes' attributes and indices hold); and Armature's
//! whole load of that file against its whole load of the uncompressed original
//! (`../shared`, skipped when missing). After the runs it prints the median ratios.
//!
//! The anchor, Draco's own decoder (draco3dgltf, its WebAssembly build under node), is
//! timed on the same buffer views by `benches/draco_anchor.mjs`; BENCHMARKS.md has both.
//!
//! `cargo bench -p armature-loader --bench draco`

use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use armature_loader::{LoadOptions, load_bytes};
use criterion::{Criterion, criterion_group};
use draco_core::decoder_buffer::DecoderBuffer;
use draco_core::mesh::Mesh;
use draco_core::mesh_decoder::MeshDecoder;
use serde_json::Value;

fn fixture() -> Vec<u8> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/compressed/engine_draco_edgebreaker.glb");
    std::fs::read(p).unwrap()
}

fn original() -> Option<Vec<u8>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/gltf-samples");
    std::fs::read(dir.join("glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb"))
        .ok()
}

/// The Draco buffer views of a `.glb`, as byte ranges of its BIN chunk.
fn draco_views(glb: &[u8]) -> (Vec<u8>, Vec<std::ops::Range<usize>>) {
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let json: Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let at = 20 + json_len;
    let bin_len = u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    let bin = glb[at + 8..at + 8 + bin_len].to_vec();
    let mut ranges = Vec::new();
    for m in json["meshes"].as_array().unwrap() {
        for p in m["primitives"].as_array().unwrap() {
            let Some(v) = p["extensions"]["KHR_draco_mesh_compression"]["bufferView"].as_u64()
            else {
                continue;
            };
            let view = &json["bufferViews"][v as usize];
            let start = view["byteOffset"].as_u64().unwrap_or(0) as usize;
            ranges.push(start..start + view["byteLength"].as_u64().unwrap() as usize);
        }
    }
    (bin, ranges)
}

/// Decodes every view; returns the decoded points and faces (to keep the work alive).
fn decode_all(bin: &[u8], ranges: &[std::ops::Range<usize>], mesh: &mut Mesh) -> usize {
    let mut n = 0;
    for r in ranges {
        let mut buffer = DecoderBuffer::new(&bin[r.clone()]);
        MeshDecoder::new().decode(&mut buffer, mesh).unwrap();
        n += mesh.num_points() + mesh.num_faces();
    }
    n
}

/// The bytes the decoded meshes hold: every attribute's values per point, and the faces.
fn decoded_bytes(bin: &[u8], ranges: &[std::ops::Range<usize>]) -> usize {
    let mut mesh = Mesh::new();
    let mut total = 0;
    for r in ranges {
        let mut buffer = DecoderBuffer::new(&bin[r.clone()]);
        MeshDecoder::new().decode(&mut buffer, &mut mesh).unwrap();
        for a in 0..mesh.num_attributes() {
            let att = mesh.attribute(a);
            total += mesh.num_points() * att.byte_stride() as usize;
        }
        total += mesh.num_faces() * 12;
    }
    total
}

fn bench(c: &mut Criterion) {
    let glb = fixture();
    let (bin, ranges) = draco_views(&glb);
    let bytes = decoded_bytes(&bin, &ranges);
    let src = vec![1u8; bytes];
    let mut dst = vec![0u8; bytes];
    let mut g = c.benchmark_group("draco_engine");
    g.sample_size(20)
        .measurement_time(Duration::from_secs(6))
        .warm_up_time(Duration::from_secs(2));
    g.bench_function("baseline_write_decoded_bytes", |b| {
        b.iter(|| {
            dst.copy_from_slice(std::hint::black_box(&src));
            std::hint::black_box(&mut dst);
        })
    });
    let mut mesh = Mesh::new();
    g.bench_function("draco_core_decode", |b| {
        b.iter(|| decode_all(std::hint::black_box(&bin), &ranges, &mut mesh))
    });
    g.bench_function("armature_load_draco", |b| {
        b.iter(|| load_bytes(std::hint::black_box(&glb), &LoadOptions::default()).unwrap())
    });
    if let Some(plain) = original() {
        g.bench_function("armature_load_uncompressed", |b| {
            b.iter(|| load_bytes(std::hint::black_box(&plain), &LoadOptions::default()).unwrap())
        });
        // Paired turns: the uncompressed load, the decode alone (serial), the Draco load,
        // each timed; the ratios Draco load / uncompressed load and (Draco load − decode) /
        // uncompressed load (what the load adds beyond the decoder) per turn. `paired` on
        // rayon's global pool (the primitives decode in parallel: the second ratio is then
        // what the load adds beyond a serial decode, below 1 when the parallel decode wins),
        // `paired_1t` inside a one-thread pool (everything serial).
        g.bench_function("paired", |b| {
            b.iter_custom(|iters| {
                paired_turns(iters, &plain, &glb, &bin, &ranges, &mut mesh, &PAIRED)
            })
        });
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        g.bench_function("paired_1t", |b| {
            b.iter_custom(|iters| {
                one.install(|| {
                    paired_turns(iters, &plain, &glb, &bin, &ranges, &mut mesh, &PAIRED_1T)
                })
            })
        });
    } else {
        eprintln!("skipping the uncompressed load: ../shared/gltf-samples not found");
    }
    g.finish();
    println!(
        "{} Draco views, {bytes} decoded bytes (attributes at the decoder's stride, faces as u32)",
        ranges.len()
    );
}

type Ratios = Mutex<Vec<(f64, f64)>>;

/// Per paired turn: Draco load / uncompressed load, and (Draco load − decode) /
/// uncompressed load (on the global pool, and inside a one-thread pool, whose turns run on
/// that pool's thread).
static PAIRED: Ratios = Mutex::new(Vec::new());
static PAIRED_1T: Ratios = Mutex::new(Vec::new());

/// `iters` paired turns (see `bench`), their ratios pushed to `ratios`.
fn paired_turns(
    iters: u64,
    plain: &[u8],
    glb: &[u8],
    bin: &[u8],
    ranges: &[std::ops::Range<usize>],
    mesh: &mut Mesh,
    ratios: &Ratios,
) -> Duration {
    (0..iters)
        .map(|_| {
            let t = Instant::now();
            black_box(load_bytes(black_box(plain), &LoadOptions::default()).unwrap());
            let plain_t = t.elapsed();
            let t = Instant::now();
            black_box(decode_all(black_box(bin), ranges, mesh));
            let decode_t = t.elapsed();
            let t = Instant::now();
            black_box(load_bytes(black_box(glb), &LoadOptions::default()).unwrap());
            let draco_t = t.elapsed();
            let p = plain_t.as_secs_f64();
            let d = draco_t.as_secs_f64();
            ratios
                .lock()
                .unwrap()
                .push((d / p, (d - decode_t.as_secs_f64()) / p));
            plain_t + decode_t + draco_t
        })
        .sum()
}

/// The lower quartile, median and upper quartile of `v` (sorted in place; not empty).
fn quartiles(v: &mut [f64]) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let at = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    (at(0.25), at(0.5), at(0.75))
}

criterion_group!(benches, bench);

/// The median of a finished benchmark, from criterion's estimates file.
fn median_ns(group: &str, id: &str) -> Option<f64> {
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target"));
    let path = target
        .join("criterion")
        .join(group)
        .join(id)
        .join("new/estimates.json");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    v["median"]["point_estimate"].as_f64()
}

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    let g = "draco_engine";
    let base = median_ns(g, "baseline_write_decoded_bytes");
    let decode = median_ns(g, "draco_core_decode");
    let draco = median_ns(g, "armature_load_draco");
    let plain = median_ns(g, "armature_load_uncompressed");
    if let (Some(base), Some(decode)) = (base, decode) {
        println!(
            "\ndraco-core decode {:.3} ms = {:.1}× writing its output ({:.3} ms)",
            decode / 1e6,
            decode / base,
            base / 1e6
        );
    }
    if let (Some(draco), Some(plain)) = (draco, plain) {
        println!(
            "load of the Draco file {:.3} ms = {:.2}× the uncompressed load ({:.3} ms)",
            draco / 1e6,
            draco / plain,
            plain / 1e6
        );
    }
    for (ratios, pool) in [
        (
            &PAIRED,
            format!("rayon's pool, {} threads", rayon::current_num_threads()),
        ),
        (&PAIRED_1T, "one thread".to_owned()),
    ] {
        {
            let r = ratios.lock().unwrap();
            if r.is_empty() {
                continue;
            }
            let (mut whole, mut beyond): (Vec<f64>, Vec<f64>) = r.iter().copied().unzip();
            let (a, m, b) = quartiles(&mut whole);
            let (c, n, d) = quartiles(&mut beyond);
            println!(
                "paired turns ({pool}; warm-up included, {} turns): Draco load / uncompressed load {m:.2}× [{a:.2}, {b:.2}]; (Draco load − serial decode) / uncompressed load {n:.2}× [{c:.2}, {d:.2}]",
                r.len()
            );
        }
    }
}
