//! MuJoCo MJCF models from Python: MuJoCo's qpos vector (`nq`, `qpos0`, `qpos`,
//! `qpos_names`, `mjcf_joint_names`, the all-or-nothing `set_qpos`) and keyframes
//! (`keyframe_names`, `set_keyframe`), over the loader's [`armature::loader::mjcf`]
//! (`set_qpos`, `set_keyframe`, `MjcfModel::qpos`: the one mapping between qpos and the
//! Armature joint positions that `set_joints` moves).
//!
//! On a scene that is not MJCF every one of them raises `ValueError`.

use armature::loader::mjcf::{self, MjcfModel};
use numpy::PyArray1;
use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;

use crate::errors::{QposError, value_error};
use crate::joints::real_array;
use crate::scene::PyScene;

impl PyScene {
    /// The MJCF model, or a `ValueError` naming the format the scene has.
    fn mjcf_model(&self) -> PyResult<&MjcfModel> {
        mjcf::model(self.state.scene()).ok_or_else(|| {
            value_error(format!(
                "the scene is a {} file, not an MJCF model (<mujoco>): it has no qpos",
                self.state.loaded.format
            ))
        })
    }
}

#[pymethods]
impl PyScene {
    /// MJCF: the length of MuJoCo's qpos (int).
    #[getter]
    fn nq(&self) -> PyResult<usize> {
        Ok(self.mjcf_model()?.nq())
    }

    /// MJCF: MuJoCo's qpos0 (numpy float64, shape (nq,)): every body at its XML pose.
    #[getter]
    fn qpos0<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, self.mjcf_model()?.qpos0()))
    }

    /// MJCF: the current qpos (numpy float64, shape (nq,)): the last `set_qpos` or
    /// `set_keyframe` (qpos0 after loading), with the joints `set_joints` moved since
    /// read back (quaternions as unit `w x y z`).
    #[getter]
    fn qpos<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.mjcf_model()?.qpos(self.state.scene());
        Ok(PyArray1::from_vec(py, q))
    }

    /// MJCF: a name per qpos entry (list[str]): the joint's name for a hinge or slide,
    /// `NAME[w]`, `NAME[x]`, ... for a ball (`w x y z`) and `NAME[x]` ... `NAME[qz]` for
    /// a free joint (`x y z qw qx qy qz`).
    #[getter]
    fn qpos_names(&self) -> PyResult<Vec<String>> {
        Ok(self.mjcf_model()?.qpos_names())
    }

    /// MJCF: every joint's name in qpos order (list[str]; `BODY/joint<k>` for an unnamed
    /// one), as `set_joints` and `joint_names` name the ones that are Armature joints.
    #[getter]
    fn mjcf_joint_names(&self) -> PyResult<Vec<String>> {
        Ok(self.mjcf_model()?.joint_names())
    }

    /// MJCF: the keyframes' names in file order (list[Optional[str]]).
    #[getter]
    fn keyframe_names(&self) -> PyResult<Vec<Option<String>>> {
        Ok(self
            .mjcf_model()?
            .keyframes()
            .iter()
            .map(|k| k.name.clone())
            .collect())
    }

    /// MJCF: poses the model at MuJoCo's `qpos` (nq real numbers in qpos order: hinge
    /// radians, slide metres, ball `w x y z`, free `x y z w x y z`; quaternions need not
    /// be unit) and updates the world matrices. All or nothing: `QposError` (a
    /// `ValueError`) for a wrong length or a NaN/infinite value, and then the scene is
    /// unchanged.
    fn set_qpos(&mut self, py: Python<'_>, qpos: &Bound<'_, PyAny>) -> PyResult<()> {
        self.mjcf_model()?;
        if qpos.extract::<String>().is_ok() {
            return Err(PyTypeError::new_err(
                "set_qpos takes a sequence of numbers, not a string",
            ));
        }
        let arr = real_array(qpos, "qpos")?;
        let ndim: usize = arr.getattr("ndim")?.extract()?;
        if ndim != 1 {
            return Err(QposError::new_err(format!(
                "qpos must be one-dimensional (nq numbers), not of shape {}",
                arr.getattr("shape")?.str()?
            )));
        }
        let values: Vec<f64> = arr.call_method0("tolist")?.extract()?;
        let state = &mut self.state;
        py.detach(|| {
            mjcf::set_qpos(&mut state.loaded.scene, &values)?;
            state.update();
            Ok::<(), mjcf::MjcfError>(())
        })
        .map_err(|e| QposError::new_err(e.to_string()))
    }

    /// MJCF: poses the model at a `<keyframe>` key, by name (str) or index (int; negative
    /// counts from the end), and updates the world matrices. `KeyError` naming the
    /// keyframes there are for an unknown one; the scene is then unchanged.
    fn set_keyframe(&mut self, py: Python<'_>, key: &Bound<'_, PyAny>) -> PyResult<()> {
        let model = self.mjcf_model()?;
        let keys = model.keyframes();
        let available = || model.keyframes_available();
        let wrong_type =
            || PyTypeError::new_err("a keyframe is given by its name (str) or index (int)");
        if key.extract::<bool>().is_ok() {
            return Err(wrong_type());
        }
        let index = if let Ok(i) = key.extract::<i64>() {
            let n = keys.len() as i64;
            let at = if i < 0 { i + n } else { i };
            usize::try_from(at)
                .ok()
                .filter(|&a| a < keys.len())
                .ok_or_else(|| PyKeyError::new_err(format!("keyframe {i}: {}", available())))?
        } else if let Ok(name) = key.extract::<String>() {
            keys.iter()
                .position(|k| k.name.as_deref() == Some(name.as_str()))
                .ok_or_else(|| PyKeyError::new_err(format!("keyframe {name:?}: {}", available())))?
        } else {
            return Err(wrong_type());
        };
        let qpos = keys[index].qpos.clone();
        let state = &mut self.state;
        py.detach(|| {
            mjcf::set_qpos(&mut state.loaded.scene, &qpos)?;
            state.update();
            Ok::<(), mjcf::MjcfError>(())
        })
        .map_err(value_error)
    }
}
