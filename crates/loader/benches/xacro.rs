//! xacro expansion against plain URDF loading, on the largest sample of
//! `../shared/xacro-samples` (PR2: 60 files, 130 KiB expanded; skipped with a message
//! when the folder is missing). All measured in the same run:
//!
//! * `urdf_load` (the baseline): importing the already-expanded URDF text (ROS xacro's
//!   own expansion of the case) into a scene, `urdf::from_str`;
//! * `xacro_expand`: `xacro::expand` alone (reading the 60 files, expanding, writing
//!   the URDF text);
//! * `xacro_load`: `xacro::load_urdf`, expansion then import: what `load("pr2.urdf.xacro")`
//!   costs (target: ≤ 2× `urdf_load`);
//! * `paired`: `urdf_load` and `xacro_load` in turns, each turn timed; the ratio is
//!   printed as the median over the turns (with the quartiles), the figure to trust on a
//!   machine shared with other work.
//!
//! Run: `cargo bench -p armature-loader --bench xacro`.

use std::hint::black_box;
use std::time::Instant;

use armature_loader::LoadOptions;
use armature_loader::urdf::{self, UrdfOptions};
use armature_loader::xacro;
use criterion::{Criterion, criterion_group};

use armature_testdata::xacro_samples as samples;

fn bench(c: &mut Criterion) {
    let Some(dir) = samples() else {
        eprintln!("../shared/xacro-samples is missing: the xacro bench is skipped");
        return;
    };
    let input = dir.join("pr2/pr2_description/robots/pr2.urdf.xacro");
    let base = input.parent().unwrap().to_owned();
    let expanded = std::fs::read_to_string(dir.join("expected/pr2.urdf"))
        .unwrap()
        .replace("@XACRO_SAMPLES@", &dir.display().to_string());
    let load = LoadOptions {
        ignore_ros_package_path: true,
        ..Default::default()
    };
    let opts = UrdfOptions {
        use_ros_package_path: false,
        load: load.clone(),
        ..Default::default()
    };
    // Both paths produce the same robot.
    let a = urdf::from_str(&expanded, Some(&base), &opts).unwrap();
    let b = xacro::load_urdf(&input, &opts).unwrap();
    assert_eq!(a.links.len(), b.links.len());

    let mut g = c.benchmark_group("xacro_pr2");
    g.bench_function("urdf_load", |bch| {
        bch.iter(|| black_box(urdf::from_str(black_box(&expanded), Some(&base), &opts).unwrap()))
    });
    g.bench_function("xacro_expand", |bch| {
        bch.iter(|| black_box(xacro::expand(black_box(&input), &load).unwrap()))
    });
    g.bench_function("xacro_load", |bch| {
        bch.iter(|| black_box(xacro::load_urdf(black_box(&input), &opts).unwrap()))
    });
    g.finish();

    // Paired turns: the ratio under the same load.
    let mut ratios = Vec::new();
    for _ in 0..30 {
        let t = Instant::now();
        for _ in 0..4 {
            black_box(urdf::from_str(&expanded, Some(&base), &opts).unwrap());
        }
        let plain = t.elapsed();
        let t = Instant::now();
        for _ in 0..4 {
            black_box(xacro::load_urdf(&input, &opts).unwrap());
        }
        let x = t.elapsed();
        ratios.push(x.as_secs_f64() / plain.as_secs_f64());
    }
    ratios.sort_by(f64::total_cmp);
    let at = |p: f64| ratios[((ratios.len() - 1) as f64 * p).round() as usize];
    println!(
        "paired xacro_load / urdf_load: median {:.2}x (quartiles {:.2}x .. {:.2}x, {} turns)",
        at(0.5),
        at(0.25),
        at(0.75),
        ratios.len()
    );
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}
