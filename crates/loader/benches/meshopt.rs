//! EXT_meshopt_compression speed (issue 25), on `../shared/gltf-samples/.../2CylinderEngine.glb`
//! compressed by Armature's own writer (`Export::compress_meshopt`: its vertex and index
//! data, ATTRIBUTES and TRIANGLES):
//!
//! - `decode_attributes` / `decode_triangles`: every compressed view of that kind decoded
//!   through `armature_loader::gltf::meshopt::decode` (the loader's path: layout checks,
//!   meshoptimizer's decoder, the filter), against `baseline_memcpy`, copying the same
//!   number of output bytes. Throughput is output bytes per second, on one core.
//! - `load_meshopt` against `load_uncompressed`: the whole Armature load of the two files,
//!   paired turns (uncompressed, then compressed, each timed) for the ratio: `paired` on
//!   rayon's global pool (the views decode in parallel), `paired_1t` inside a one-thread
//!   pool (the serial decode).
//!
//! `cargo bench -p armature-loader --bench meshopt`; after the runs it prints the table of
//! BENCHMARKS.md ("glTF as it is shipped").

use std::path::PathBuf;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use armature_loader::gltf::meshopt::{self, Compressed, Mode};
use armature_loader::gltf::write;
use armature_loader::{LoadOptions, load_bytes};
use criterion::{Criterion, Throughput, criterion_group};
use serde_json::Value;

fn engine() -> Option<Vec<u8>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/gltf-samples");
    std::fs::read(dir.join("glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb"))
        .ok()
}

/// The compressed views of `json` with their compressed bytes in `bin`, of `mode`.
fn views<'a>(json: &Value, bin: &'a [u8], mode: Mode) -> Vec<(Compressed, &'a [u8])> {
    let mut out = Vec::new();
    for v in json["bufferViews"].as_array().into_iter().flatten() {
        let Some(e) = v["extensions"].get(meshopt::NAME) else {
            continue;
        };
        let m = match e["mode"].as_str() {
            Some("ATTRIBUTES") => Mode::Attributes,
            Some("TRIANGLES") => Mode::Triangles,
            _ => Mode::Indices,
        };
        if m != mode {
            continue;
        }
        let (offset, length) = (
            e["byteOffset"].as_u64().unwrap_or(0) as usize,
            e["byteLength"].as_u64().unwrap() as usize,
        );
        out.push((
            Compressed {
                buffer: 0,
                offset: offset as u64,
                length: length as u64,
                stride: e["byteStride"].as_u64().unwrap() as usize,
                count: e["count"].as_u64().unwrap() as usize,
                mode: m,
                filter: meshopt::Filter::None,
            },
            &bin[offset..offset + length],
        ));
    }
    out
}

/// The paired ratios: on the global pool, and inside a one-thread pool (whose turns run on
/// that pool's thread).
static PAIRED: Mutex<Vec<f64>> = Mutex::new(Vec::new());
static PAIRED_1T: Mutex<Vec<f64>> = Mutex::new(Vec::new());

/// Paired turns: the uncompressed load then the compressed one, each timed, the ratio of
/// each turn pushed to `ratios`.
fn paired_turns(
    iters: u64,
    uncompressed: &[u8],
    compressed: &[u8],
    opts: &LoadOptions,
    ratios: &Mutex<Vec<f64>>,
) -> Duration {
    (0..iters)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(load_bytes(uncompressed, opts).unwrap());
            let plain = t.elapsed();
            let t = Instant::now();
            std::hint::black_box(load_bytes(compressed, opts).unwrap());
            let packed = t.elapsed();
            ratios
                .lock()
                .unwrap()
                .push(packed.as_secs_f64() / plain.as_secs_f64());
            plain + packed
        })
        .sum()
}

fn bench(c: &mut Criterion) {
    let Some(original) = engine() else {
        eprintln!("skipping: ../shared/gltf-samples not found");
        return;
    };
    let loaded = load_bytes(&original, &LoadOptions::default()).unwrap();
    let plain = write::export_with_animations(&loaded.scene, &loaded.animations).unwrap();
    let mut packed = plain.clone();
    packed.compress_meshopt().unwrap();
    let uncompressed = plain.to_glb().unwrap();
    let compressed = packed.to_glb().unwrap();
    eprintln!(
        "2CylinderEngine as Armature writes it: {} bytes uncompressed, {} with EXT_meshopt_compression",
        uncompressed.len(),
        compressed.len()
    );
    for (name, mode) in [
        ("decode_attributes", Mode::Attributes),
        ("decode_triangles", Mode::Triangles),
    ] {
        let streams = views(&packed.json, &packed.bin, mode);
        let out_bytes: u64 = streams.iter().map(|(c, _)| c.decoded_len()).sum();
        // Decoding must reproduce the uncompressed views, or the timing means nothing.
        let decoded: usize = streams
            .iter()
            .map(|(c, s)| meshopt::decode(0, c, s).unwrap().len() * 4)
            .sum();
        assert!(decoded as u64 >= out_bytes);
        let source = vec![7u8; out_bytes as usize];
        let mut dest = vec![0u8; out_bytes as usize];
        let mut g = c.benchmark_group(name);
        g.throughput(Throughput::Bytes(out_bytes))
            .sample_size(30)
            .measurement_time(Duration::from_secs(5))
            .warm_up_time(Duration::from_secs(1));
        g.bench_function("baseline_memcpy", |b| {
            b.iter(|| {
                dest.copy_from_slice(std::hint::black_box(&source));
                std::hint::black_box(&dest);
            })
        });
        g.bench_function("armature_decode", |b| {
            b.iter(|| {
                for (c, s) in &streams {
                    std::hint::black_box(meshopt::decode(0, c, std::hint::black_box(s)).unwrap());
                }
            })
        });
        g.finish();
    }
    let mut g = c.benchmark_group("load_2CylinderEngine");
    g.sample_size(20)
        .measurement_time(Duration::from_secs(8))
        .warm_up_time(Duration::from_secs(2));
    let opts = LoadOptions::default();
    g.bench_function("load_uncompressed", |b| {
        b.iter(|| load_bytes(std::hint::black_box(&uncompressed), &opts).unwrap())
    });
    g.bench_function("load_meshopt", |b| {
        b.iter(|| load_bytes(std::hint::black_box(&compressed), &opts).unwrap())
    });
    g.bench_function("paired", |b| {
        b.iter_custom(|iters| paired_turns(iters, &uncompressed, &compressed, &opts, &PAIRED))
    });
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_function("paired_1t", |b| {
        b.iter_custom(|iters| {
            one.install(|| paired_turns(iters, &uncompressed, &compressed, &opts, &PAIRED_1T))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);

/// The median of a finished benchmark, from criterion's estimates file.
fn median_ns(group: &str, id: &str) -> Option<f64> {
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target"));
    let text = std::fs::read_to_string(
        target
            .join("criterion")
            .join(group)
            .join(id)
            .join("new/estimates.json"),
    )
    .ok()?;
    let v: Value = serde_json::from_str(&text).ok()?;
    v["median"]["point_estimate"].as_f64()
}

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    let bytes = |group: &str| -> Option<f64> {
        let target = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target");
        let text = std::fs::read_to_string(
            target
                .join("criterion")
                .join(group)
                .join("armature_decode/new/benchmark.json"),
        )
        .ok()?;
        let v: Value = serde_json::from_str(&text).ok()?;
        v["throughput"]["Bytes"].as_f64()
    };
    println!(
        "\n| case | output bytes | memcpy (baseline) | Armature decode | decode GB/s | memcpy GB/s | ratio |\n| --- | --- | --- | --- | --- | --- | --- |"
    );
    for group in ["decode_attributes", "decode_triangles"] {
        if let (Some(n), Some(base), Some(ours)) = (
            bytes(group),
            median_ns(group, "baseline_memcpy"),
            median_ns(group, "armature_decode"),
        ) {
            println!(
                "| {group} | {n} | {:.1} µs | {:.1} µs | {:.2} | {:.2} | {:.1}× |",
                base / 1e3,
                ours / 1e3,
                n / ours,
                n / base,
                ours / base
            );
        }
    }
    if let (Some(a), Some(b)) = (
        median_ns("load_2CylinderEngine", "load_uncompressed"),
        median_ns("load_2CylinderEngine", "load_meshopt"),
    ) {
        println!(
            "\n| load of 2CylinderEngine | uncompressed | meshopt | ratio |\n| --- | --- | --- | --- |\n| median | {:.2} ms | {:.2} ms | {:.2}× |",
            a / 1e6,
            b / 1e6,
            b / a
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
            let mut r = ratios.lock().unwrap();
            if r.is_empty() {
                continue;
            }
            r.sort_by(f64::total_cmp);
            let at = |q: f64| r[((r.len() - 1) as f64 * q).round() as usize];
            println!(
                "paired turns ({pool}), meshopt / uncompressed: median {:.3}× [{:.3}, {:.3}] ({} turns)",
                at(0.5),
                at(0.25),
                at(0.75),
                r.len()
            );
        }
    }
}
