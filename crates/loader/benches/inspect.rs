//! Inspect speed (issue 19): the library's inspect statistics, the call `armature inspect
//! --json` makes after loading (`armature_loader::inspect::Inspection::new` then
//! `write_json`: the node rows with exact world bounds, the mesh, material, texture and
//! animation statistics, the JSON text), against the baseline of loading the same file
//! (`load`, which every command pays first), on a few samples:
//!
//! * `engine`: `../shared/gltf-samples/.../2CylinderEngine.glb` (82 nodes, 29 meshes);
//! * `box_textured`: `.../BoxTextured.glb` (one textured box, a PNG decoded at load);
//! * `panda`: `../shared/urdf-samples/panda/...` (URDF with COLLADA meshes);
//! * `generated_10k`: a generated 10 000-node glTF (the load bench's tree), where inspect
//!   is per-node rows and text.
//!
//! Cases per file: `baseline_load` (the load alone), `inspect_json` (the statistics and
//! the JSON of an already loaded file, written into a reused buffer), and `paired` (load,
//! then inspect, each timed in the same turn; the median of the per-turn ratios inspect /
//! load). The CLI's own document also has the renderer's GPU upload sizes (the facade's
//! `armature::inspect::inspection`); this crate cannot call the renderer, so `gpu_bytes`
//! is null here: a linear pass over the primitives.
//!
//! `cargo bench -p armature-loader --bench inspect`

use std::cell::RefCell;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use armature_loader::inspect::Inspection;
use armature_loader::{LoadOptions, Loaded, load, load_bytes};
use criterion::{Criterion, criterion_group};

mod common;

thread_local! {
    /// Per file: the ratio inspect / load of every paired turn.
    static PAIRED: RefCell<Vec<(&'static str, Vec<f64>)>> = const { RefCell::new(Vec::new()) };
}

/// What a case loads: a file by path (URDF meshes resolve beside it) or bytes.
enum Input {
    File(PathBuf),
    Bytes(Vec<u8>),
}

impl Input {
    fn load(&self) -> Loaded {
        match self {
            Input::File(p) => load(p, &LoadOptions::default()).unwrap(),
            Input::Bytes(b) => load_bytes(b, &LoadOptions::default()).unwrap(),
        }
    }
}

fn inputs() -> Vec<(&'static str, Input)> {
    let shared = common::shared();
    let mut out = Vec::new();
    for (name, path) in [
        (
            "engine",
            "gltf-samples/glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb",
        ),
        (
            "box_textured",
            "gltf-samples/glTF-Sample-Models/BoxTextured/glTF-Binary/BoxTextured.glb",
        ),
        (
            "panda",
            "urdf-samples/panda/robots/panda_description/urdf/panda.urdf",
        ),
    ] {
        let p = shared.join(path);
        if Path::new(&p).exists() {
            out.push((name, Input::File(p)));
        } else {
            eprintln!("skipping {name}: {} not found", p.display());
        }
    }
    out.push(("generated_10k", Input::Bytes(common::generated(10_000))));
    out
}

/// The inspect document of `loaded`, written into `out` (cleared first).
fn inspect_json(loaded: &Loaded, out: &mut Vec<u8>) {
    out.clear();
    Inspection::new("bench", loaded).write_json(out).unwrap();
}

fn bench(c: &mut Criterion) {
    for (name, input) in inputs() {
        let loaded = input.load();
        let mut out = Vec::new();
        inspect_json(&loaded, &mut out);
        // The document must parse, or the timing means nothing.
        serde_json::from_slice::<serde_json::Value>(&out).unwrap();
        let mut g = c.benchmark_group(name);
        g.sample_size(10)
            .measurement_time(Duration::from_secs(3))
            .warm_up_time(Duration::from_secs(1));
        g.bench_function("baseline_load", |b| b.iter(|| black_box(input.load())));
        g.bench_function("inspect_json", |b| {
            b.iter(|| {
                inspect_json(black_box(&loaded), &mut out);
                black_box(out.len())
            })
        });
        g.bench_function("paired", |b| {
            b.iter_custom(|iters| {
                (0..iters)
                    .map(|_| {
                        let t = Instant::now();
                        let l = black_box(input.load());
                        let load = t.elapsed();
                        let t = Instant::now();
                        inspect_json(&l, &mut out);
                        black_box(out.len());
                        let inspect = t.elapsed();
                        drop(l);
                        let ratio = inspect.as_secs_f64() / load.as_secs_f64();
                        PAIRED.with(|p| {
                            let mut p = p.borrow_mut();
                            match p.iter_mut().find(|e| e.0 == name) {
                                Some(e) => e.1.push(ratio),
                                None => p.push((name, vec![ratio])),
                            }
                        });
                        load + inspect
                    })
                    .sum()
            })
        });
        g.finish();
    }
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    println!(
        "\n| file | load (baseline) | inspect --json statistics | ratio of medians |\n| --- | ---: | ---: | ---: |"
    );
    for group in ["engine", "box_textured", "panda", "generated_10k"] {
        let load = common::median_ns(group, "baseline_load");
        let inspect = common::median_ns(group, "inspect_json");
        if let (Some(load), Some(inspect)) = (load, inspect) {
            println!(
                "| {group} | {:.3} ms | {:.3} ms | {:.3}× |",
                load / 1e6,
                inspect / 1e6,
                inspect / load
            );
        }
    }
    PAIRED.with(|p| {
        let mut p = p.borrow_mut();
        if !p.is_empty() {
            println!(
                "\npaired turns (warm-up included), inspect / load: median [quartiles] (turns)"
            );
        }
        for (name, ratios) in p.iter_mut() {
            let (lo, median, hi) = common::quartiles(ratios);
            println!(
                "{name}: {median:.3}× [{lo:.3}, {hi:.3}] ({} turns)",
                ratios.len()
            );
        }
    });
}
