//! Loading speed: Armature's full load (parse, validate, resolve buffers, decode meshes,
//! build and propagate the scene) against the baseline of parsing and validating the same
//! bytes with the `gltf` crate alone, on a generated 100 000-node file and on
//! `../shared/gltf-samples/.../2CylinderEngine.glb`. After the runs it prints the ratio
//! of each pair's median times (see BENCHMARKS.md).
//!
//! `paired` (per input): the parse and the load in alternating turns, each timed; it
//! prints the median of the per-turn ratios load / parse with its quartiles. On a shared machine, where the separate criterion cases
//! run seconds apart under different load, the paired ratio is the one to trust.
//!
//! `cargo bench -p armature-loader --bench load`

use std::path::PathBuf;
use std::time::Duration;

use armature_loader::{LoadOptions, load_bytes};
use criterion::{Criterion, criterion_group};
mod common;
use common::{generated, median_ns};

fn engine() -> Option<Vec<u8>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/gltf-samples");
    std::fs::read(dir.join("glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb"))
        .ok()
}

fn bench(c: &mut Criterion) {
    let mut cases = vec![("generated_100k", generated(100_000))];
    match engine() {
        Some(b) => cases.push(("2CylinderEngine", b)),
        None => eprintln!("skipping 2CylinderEngine: ../shared/gltf-samples not found"),
    }
    for (name, bytes) in &cases {
        // Both paths must succeed on the input, or the comparison means nothing.
        gltf::Gltf::from_slice(bytes).unwrap();
        let l = load_bytes(bytes, &LoadOptions::default()).unwrap();
        assert!(l.scene.node_count() > 0);
        let mut g = c.benchmark_group(*name);
        g.sample_size(15)
            .measurement_time(Duration::from_secs(8))
            .warm_up_time(Duration::from_secs(2));
        g.bench_function("baseline_gltf_crate_parse", |b| {
            b.iter(|| gltf::Gltf::from_slice(std::hint::black_box(bytes)).unwrap())
        });
        g.bench_function("baseline_gltf_crate_parse_and_read_vertices", |b| {
            b.iter(|| parse_and_read(std::hint::black_box(bytes)))
        });
        g.bench_function("armature_load", |b| {
            b.iter(|| load_bytes(std::hint::black_box(bytes), &LoadOptions::default()).unwrap())
        });
        g.bench_function("paired", |b| {
            b.iter_custom(|iters| (0..iters).map(|_| paired_turn(name, bytes)).sum())
        });
        g.finish();
    }
}

thread_local! {
    /// Per input: the ratio load / parse of every paired turn.
    static PAIRED: std::cell::RefCell<Vec<(String, Vec<f64>)>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// One turn of the `paired` case: the parse, then the load, each timed; records the
/// ratio and returns the turn's time.
fn paired_turn(name: &str, bytes: &[u8]) -> Duration {
    use std::hint::black_box;
    use std::time::Instant;
    let t = Instant::now();
    black_box(gltf::Gltf::from_slice(black_box(bytes)).unwrap());
    let parse = t.elapsed();
    let t = Instant::now();
    black_box(load_bytes(black_box(bytes), &LoadOptions::default()).unwrap());
    let load = t.elapsed();
    let ratio = load.as_secs_f64() / parse.as_secs_f64();
    PAIRED.with(|r| {
        let mut r = r.borrow_mut();
        match r.iter_mut().find(|e| e.0 == name) {
            Some(e) => e.1.push(ratio),
            None => r.push((name.to_owned(), vec![ratio])),
        }
    });
    parse + load
}

/// The second baseline: the gltf crate parses, then its readers decode every
/// primitive's positions, normals, texture coordinates and indices into vectors (what
/// `gltf::import` does minus images), using the .glb BIN chunk or data URIs.
fn parse_and_read(bytes: &[u8]) -> usize {
    let g = gltf::Gltf::from_slice(bytes).unwrap();
    let buffers = gltf::import_buffers(&g.document, None, g.blob.clone()).unwrap();
    let mut n = 0;
    for m in g.document.meshes() {
        for p in m.primitives() {
            let r = p.reader(|b| Some(&buffers[b.index()].0));
            let pos: Vec<[f32; 3]> = r.read_positions().map(|i| i.collect()).unwrap_or_default();
            let nor: Vec<[f32; 3]> = r.read_normals().map(|i| i.collect()).unwrap_or_default();
            let uv: Vec<[f32; 2]> = r
                .read_tex_coords(0)
                .map(|i| i.into_f32().collect())
                .unwrap_or_default();
            let idx: Vec<u32> = r
                .read_indices()
                .map(|i| i.into_u32().collect())
                .unwrap_or_default();
            n += pos.len() + nor.len() + uv.len() + idx.len();
        }
    }
    n
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    println!(
        "\n| input | gltf crate: parse (baseline) | gltf crate: parse + read vertices | Armature load | ratio to parse | ratio to parse + read |\n| --- | --- | --- | --- | --- | --- |"
    );
    for group in ["generated_100k", "2CylinderEngine"] {
        let base = median_ns(group, "baseline_gltf_crate_parse");
        let read = median_ns(group, "baseline_gltf_crate_parse_and_read_vertices");
        let ours = median_ns(group, "armature_load");
        if let (Some(base), Some(read), Some(ours)) = (base, read, ours) {
            println!(
                "| {group} | {:.2} ms | {:.2} ms | {:.2} ms | {:.2}× | {:.2}× |",
                base / 1e6,
                read / 1e6,
                ours / 1e6,
                ours / base,
                ours / read
            );
        }
    }
    PAIRED.with(|r| {
        let mut r = r.borrow_mut();
        if !r.is_empty() {
            println!("\npaired turns (warm-up included), load / parse: median [quartiles] (turns)");
        }
        for (name, ratios) in r.iter_mut() {
            ratios.sort_by(f64::total_cmp);
            let at = |p: f64| ratios[((ratios.len() - 1) as f64 * p).round() as usize];
            let (lo, median, hi) = (at(0.25), at(0.5), at(0.75));
            println!(
                "{name}: {median:.3}× [{lo:.3}, {hi:.3}] ({} turns)",
                ratios.len()
            );
        }
    });
}
