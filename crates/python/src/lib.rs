//! # armature (Python)
//!
//! The native module `armature._armature` of the Python package `armature-engine`
//! (imported as `armature`): [`load`](load::load) reads any file the `armature` CLI reads
//! into a [`Scene`](scene::PyScene), whose hierarchy, matrices, joints, forward
//! kinematics, animations, skins, renders and saves are numpy arrays and plain Python
//! values. Built with maturin from the `pyproject.toml` at the repository root; the Python
//! side (`armature/__init__.py`, the stubs `armature/__init__.pyi`, `py.typed`) and the
//! pytest suite live beside this crate in `python/` and `tests/`.
//!
//! Every function that does real work (loading, forward kinematics, rendering, saving)
//! releases the GIL while it runs. Library errors become Python exceptions
//! ([`errors`]); nothing panics across the boundary (and a panic that would is caught by
//! pyo3 and raised as `pyo3_runtime.PanicException`, never an abort).
//!
//! Module layout: [`load`] (the `load` function and its options), [`scene`] (the `Scene`
//! class: hierarchy and matrices), [`joints`] (joints, limits, `set_joints`), [`fk`]
//! (batched forward kinematics on rayon), [`animation`] (clips, pose, morph weights, skin
//! matrices), [`output`] (inspect, render, save), [`matrices`] (glam → row-major numpy),
//! [`errors`] (exception types and conversions).

use pyo3::prelude::*;

pub mod animation;
pub mod bench;
pub mod errors;
pub mod fk;
pub mod joints;
pub mod load;
pub mod matrices;
pub mod mjcf;
pub mod output;
pub mod scene;

/// The native module, re-exported by `armature/__init__.py`.
#[pymodule]
fn _armature(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("LoadError", py.get_type::<errors::LoadError>())?;
    m.add("LoadWarning", py.get_type::<errors::LoadWarning>())?;
    m.add("QposError", py.get_type::<errors::QposError>())?;
    m.add_class::<scene::PyScene>()?;
    m.add_function(wrap_pyfunction!(load::load, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench_fk_all_links, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench_robot_joint_order, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench_load, m)?)?;
    Ok(())
}
