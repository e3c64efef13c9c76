//! glam's column-major matrices as the package's row-major numpy layout: `M[row, col]`,
//! the column-vector convention (`M @ [x, y, z, 1]`), translation in `M[:3, 3]`.

use glam::{Affine3A, Mat3A, Mat4};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

/// Writes `m` row-major into `out` (16 values).
#[inline]
pub fn affine_rows(m: &Affine3A, out: &mut [f32]) {
    let c = [
        m.matrix3.x_axis,
        m.matrix3.y_axis,
        m.matrix3.z_axis,
        m.translation,
    ];
    for r in 0..3 {
        for (k, col) in c.iter().enumerate() {
            out[r * 4 + k] = col[r];
        }
    }
    out[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
}

/// Writes `m` row-major into `out` (16 values).
#[inline]
pub fn mat4_rows(m: &Mat4, out: &mut [f32]) {
    out[..16].copy_from_slice(&m.transpose().to_cols_array());
}

/// Writes `m` row-major into `out` (9 values).
#[inline]
pub fn mat3_rows(m: &Mat3A, out: &mut [f32]) {
    let c = [m.x_axis, m.y_axis, m.z_axis];
    for r in 0..3 {
        for (k, col) in c.iter().enumerate() {
            out[r * 3 + k] = col[r];
        }
    }
}

/// A new numpy array of shape `dims` holding `data` (row-major, its length the product
/// of `dims`).
pub fn array<'py, T: numpy::Element>(
    py: Python<'py>,
    data: Vec<T>,
    dims: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let flat = PyArray1::from_vec(py, data);
    Ok(flat.reshape(dims.to_vec())?.into_any())
}
