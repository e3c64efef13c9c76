//! The package's exception types and the conversions of library errors into Python
//! exceptions.
//!
//! * `armature.LoadError` (a `ValueError`): a file could not be loaded; `str()` is the
//!   one-line message the CLI prints after `error: `.
//! * `armature.LoadWarning` (a `UserWarning`): a problem that did not stop a load, issued
//!   through Python's `warnings` module.
//! * Bad arguments (unknown joint, out-of-limits value, wrong array shape) are
//!   `ValueError`, unknown names `KeyError`, wrong types `TypeError`; failures of the
//!   machine (no GPU adapter, a file that cannot be written) are `RuntimeError` / `OSError`.

use std::ffi::CString;

use pyo3::exceptions::{PyRuntimeError, PyUserWarning, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    armature,
    LoadError,
    PyValueError,
    "A file could not be loaded. `str()` is the CLI's one-line message (without `error: `)."
);

pyo3::create_exception!(
    armature,
    LoadWarning,
    PyUserWarning,
    "A problem that did not stop a load (a missing image, an unknown extension, ...)."
);

pyo3::create_exception!(
    armature,
    QposError,
    PyValueError,
    "An MJCF qpos was refused (wrong length, a NaN or infinite value); the scene is unchanged."
);

/// A `ValueError` with `message`.
pub fn value_error(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// A `RuntimeError` with `message`.
pub fn runtime_error(message: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(message.to_string())
}

/// A `LoadError` with `message`.
pub fn load_error(message: impl std::fmt::Display) -> PyErr {
    LoadError::new_err(message.to_string())
}

/// Issues each of `warnings` as an `armature.LoadWarning` through `warnings.warn`
/// (attributed to the caller's line). An error here is a warning filter turned into an
/// exception (`-W error`), which is raised.
pub fn warn_all(py: Python<'_>, warnings: &[String]) -> PyResult<()> {
    let category = py.get_type::<LoadWarning>();
    for w in warnings {
        let text = CString::new(w.replace('\0', " ")).unwrap_or_default();
        PyErr::warn(py, category.as_any(), &text, 1)?;
    }
    Ok(())
}
