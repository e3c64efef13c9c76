//! What a scene gives out: its bounds, the `inspect --json` document, rendered images
//! and saved files.

use armature::scenegraph::Aabb;
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::scene::PyScene;

#[pymethods]
impl PyScene {
    /// The scene's world-space bounds in the current pose, as `inspect --json` "bounds":
    /// `(min, max)`, two numpy float32 arrays of shape (3,), or None when nothing is
    /// drawn. Tight: the box of every vertex drawn, in world space (skinned and morphed
    /// meshes as posed).
    fn bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> Option<(Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>)> {
        let s = self.state.scene();
        let b: Option<Aabb> = py.detach(|| s.bounds());
        b.map(|b| {
            (
                PyArray1::from_slice(py, &b.min.to_array()),
                PyArray1::from_slice(py, &b.max.to_array()),
            )
        })
    }
}
