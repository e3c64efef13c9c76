//! Animation from Python: the clip names, `pose(animation, time)` (the pose of
//! `armature inspect --animation A --time T`: the loader's [`Loaded::pose`]), morph
//! weights and skin joint matrices.
//!
//! [`Loaded::pose`]: armature::loader::Loaded::pose

use armature::scenegraph::{MeshRef, NodeId, Scene, deform};
use numpy::PyArray1;
use pyo3::exceptions::{PyIndexError, PyKeyError, PyTypeError};
use pyo3::prelude::*;

use crate::errors::value_error;
use crate::matrices::{array, mat4_rows};
use crate::scene::{PyScene, State};

/// The clip and time a scene was posed with (`inspect()["animation"]`).
pub type Posed = armature::loader::PoseInfo;

/// The clip `animation` names: an index (negative counts from the end) or the name of
/// the first clip so named.
fn choose(state: &State, animation: &Bound<'_, PyAny>) -> PyResult<usize> {
    let clips = &state.loaded.animations;
    let available = || {
        let names: Vec<String> = clips
            .iter()
            .enumerate()
            .map(|(i, c)| match c.name() {
                "" => i.to_string(),
                n => format!("{i} {n:?}"),
            })
            .collect();
        if names.is_empty() {
            "no animations".to_owned()
        } else {
            format!("{} animation(s): {}", clips.len(), names.join(", "))
        }
    };
    if animation.extract::<bool>().is_ok() {
        return Err(PyTypeError::new_err(
            "animation is an index (int) or a name (str)",
        ));
    }
    if let Ok(i) = animation.extract::<i64>() {
        let n = clips.len() as i64;
        let at = if i < 0 { i + n } else { i };
        return usize::try_from(at)
            .ok()
            .filter(|&a| a < clips.len())
            .ok_or_else(|| {
                PyIndexError::new_err(format!(
                    "animation {i} is out of range: the file has {}",
                    available()
                ))
            });
    }
    if let Ok(name) = animation.extract::<String>() {
        return clips
            .iter()
            .position(|c| !c.name().is_empty() && c.name() == name)
            .ok_or_else(|| {
                PyKeyError::new_err(format!(
                    "no animation is named {name:?}; the file has {}",
                    available()
                ))
            });
    }
    Err(PyTypeError::new_err(
        "animation is an index (int) or a name (str)",
    ))
}

/// The morph weights `id` draws with (the scene graph's [`deform::node_weights`]: its
/// animated weights, else its mesh's default weights, else zeros); empty without a mesh
/// with morph targets.
fn node_weights(scene: &Scene, id: NodeId) -> Vec<f32> {
    let Ok(MeshRef(mesh_id)) = scene.get::<MeshRef>(id) else {
        return Vec::new();
    };
    match scene.assets.meshes.get(*mesh_id) {
        Some(mesh) if mesh.morph_target_count() > 0 => deform::node_weights(scene, id, mesh),
        _ => Vec::new(),
    }
}

#[pymethods]
impl PyScene {
    /// The animation names (list[str]) in file order; `""` for an unnamed one.
    #[getter]
    fn animations(&self) -> Vec<String> {
        self.state
            .loaded
            .animations
            .iter()
            .map(|c| c.name().to_owned())
            .collect()
    }

    /// Poses the scene as `armature inspect --animation A --time T` does: `animation` is
    /// an index (int) or a name (str; the first clip so named), `time` in seconds
    /// (before the first keys the first values hold, after the last keys the last).
    /// Locals, morph weights and skin joints follow; world matrices are updated and
    /// `inspect()` gains its "animation" block. IndexError/KeyError for an unknown clip,
    /// ValueError for a time that is not finite.
    #[pyo3(signature = (animation, time = 0.0))]
    fn pose(&mut self, py: Python<'_>, animation: &Bound<'_, PyAny>, time: f64) -> PyResult<()> {
        let index = choose(&self.state, animation)?;
        if !time.is_finite() || !(time as f32).is_finite() {
            return Err(value_error(format!(
                "time {time}: expected a finite number of seconds"
            )));
        }
        let state = &mut self.state;
        let info = py
            .detach(|| {
                let info = state.loaded.pose(index, time)?;
                state.update();
                Ok::<_, armature::loader::PoseError>(info)
            })
            .map_err(value_error)?;
        self.state.posed = Some(info);
        // The clip may have moved fixed transforms: rebuild the kinematic model.
        self.fk = crate::fk::FkCache::new();
        Ok(())
    }

    /// The morph weights node `node` (an index into `names`, or a name) draws its mesh
    /// with, in the current pose (numpy float32, shape (k,)): its animated weights, else
    /// the mesh's default weights, else zeros. Empty for a node without morph targets.
    fn morph_weights<'py>(
        &self,
        py: Python<'py>,
        node: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let id = self.state.node_arg(node)?;
        Ok(PyArray1::from_vec(py, node_weights(self.state.scene(), id)))
    }

    /// The joint matrices of skin `skin` (its index in the file's skins, as in
    /// `inspect()["skins"]`) in the current pose: numpy float32, shape (J, 4, 4),
    /// `world(joint) @ inverse_bind`, row-major.
    fn skin_joint_matrices<'py>(
        &self,
        py: Python<'py>,
        skin: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        let skins = &self.state.loaded.skins;
        let s = skins.get(skin).ok_or_else(|| {
            PyIndexError::new_err(format!(
                "skin {skin} is out of range: the file has {} skin(s)",
                skins.len()
            ))
        })?;
        let m = s.joint_matrices(self.state.scene()).map_err(value_error)?;
        let mut out = vec![0.0f32; m.len() * 16];
        for (m, o) in m.iter().zip(out.chunks_exact_mut(16)) {
            mat4_rows(m, o);
        }
        array(py, out, &[m.len(), 4, 4])
    }

    /// The joints of skin `skin` as indices into `names` (numpy int32, shape (J,), in the
    /// skin's joint order, the rows of `skin_joint_matrices`); -1 for a joint outside the
    /// loaded scene (posed through its own parent chain in the file).
    fn skin_joints<'py>(
        &self,
        py: Python<'py>,
        skin: usize,
    ) -> PyResult<Bound<'py, PyArray1<i32>>> {
        let skins = &self.state.loaded.skins;
        let s = skins.get(skin).ok_or_else(|| {
            PyIndexError::new_err(format!(
                "skin {skin} is out of range: the file has {} skin(s)",
                skins.len()
            ))
        })?;
        let joints: Vec<i32> = s
            .joint_nodes
            .iter()
            .map(|n| {
                n.and_then(|id| self.state.position(id))
                    .map_or(-1, |i| i as i32)
            })
            .collect();
        Ok(PyArray1::from_vec(py, joints))
    }

    /// The number of skins in the file.
    #[getter]
    fn skin_count(&self) -> usize {
        self.state.loaded.skins.len()
    }
}
