//! The Rust baselines of the Python benchmark (`crates/python/bench/bench.py`), measured
//! in the same process and run as the Python calls they are compared with. Private
//! (`armature._armature._bench_*`): not part of the package's interface.

use std::path::PathBuf;
use std::time::Instant;

use armature::kinematics::Robot;
use armature::loader::{self, LoadOptions};
use glam::Affine3A;
use numpy::{PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::{load_error, value_error};
use crate::scene::PyScene;

/// Nanoseconds per configuration of `Robot::forward_kinematics_into` (the `fk_all_links`
/// case of the Rust benchmarks: every link's world pose, one thread) over the rows of `q`
/// (float32, (B, n) in the robot's own position order), best of `rounds` passes. The
/// scene must have one root.
#[pyfunction]
#[pyo3(name = "_bench_fk_all_links")]
pub fn bench_fk_all_links(
    py: Python<'_>,
    scene: &PyScene,
    q: &Bound<'_, PyArray2<f32>>,
    rounds: usize,
) -> PyResult<f64> {
    let s = scene.state.scene();
    let root = s
        .roots()
        .next()
        .ok_or_else(|| value_error("the scene is empty"))?;
    let robot = Robot::from_scene(s, root).map_err(value_error)?;
    let q = q.readonly();
    let (b, n) = (q.shape()[0], q.shape()[1]);
    if n != robot.position_len() || b == 0 {
        return Err(value_error(format!(
            "q must be (B > 0, {}), got ({b}, {n})",
            robot.position_len()
        )));
    }
    let q = q.as_slice().map_err(value_error)?.to_vec();
    Ok(py.detach(|| {
        let mut out = vec![Affine3A::IDENTITY; robot.links().len()];
        let mut best = f64::INFINITY;
        for _ in 0..rounds.max(1) {
            let t = Instant::now();
            for row in q.chunks_exact(n) {
                let _ = robot.forward_kinematics_into(std::hint::black_box(row), &mut out);
                std::hint::black_box(&out);
            }
            best = best.min(t.elapsed().as_nanos() as f64 / b as f64);
        }
        best
    }))
}

/// The independent joints' names in the `Robot`'s position order (for the benchmark's
/// column mapping).
#[pyfunction]
#[pyo3(name = "_bench_robot_joint_order")]
pub fn bench_robot_joint_order(scene: &PyScene) -> PyResult<Vec<String>> {
    let s = scene.state.scene();
    let root = s
        .roots()
        .next()
        .ok_or_else(|| value_error("the scene is empty"))?;
    let robot = Robot::from_scene(s, root).map_err(value_error)?;
    let mut joints: Vec<(usize, String)> = robot
        .joints()
        .iter()
        .filter_map(|j| j.q_index.map(|i| (i, j.name.clone())))
        .collect();
    joints.sort();
    Ok(joints.into_iter().map(|(_, n)| n).collect())
}

/// Nanoseconds of one Rust `armature::loader::load` of `path` (default options), best of
/// `rounds`.
#[pyfunction]
#[pyo3(name = "_bench_load")]
pub fn bench_load(py: Python<'_>, path: PathBuf, rounds: usize) -> PyResult<f64> {
    py.detach(|| {
        let mut best = f64::INFINITY;
        for _ in 0..rounds.max(1) {
            let t = Instant::now();
            let loaded = loader::load(&path, &LoadOptions::default()).map_err(|e| e.to_string())?;
            best = best.min(t.elapsed().as_nanos() as f64);
            drop(std::hint::black_box(loaded));
        }
        Ok::<f64, String>(best)
    })
    .map_err(load_error)
}
