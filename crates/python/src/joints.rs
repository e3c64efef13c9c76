//! Robot joints from Python: `joint_names`, `joint_limits`, `joint_positions` and the
//! all-or-nothing `set_joints`, over armature-kinematics' [`Joint`] components and
//! [`set_joints`](kinematics::set_joints) (a node's stacked joints, as an MJCF body with
//! several joints has, each by its own name).
//!
//! The joints listed are the movable, non-mimic ones (the independent joints), in the
//! order of `inspect --json` "joints" (the depth-first node order); mimic joints follow
//! their leaders and are not set directly.

use armature::kinematics::{self, Joint, JointId, JointKind};
use armature::scenegraph::{NodeId, Scene};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat};

use crate::errors::value_error;
use crate::matrices::array;
use crate::scene::PyScene;

/// One movable, non-mimic joint.
#[derive(Clone, Debug)]
pub struct JointEntry {
    /// The joint's name.
    pub name: String,
    /// The node it moves.
    pub node: NodeId,
    /// Its place among the node's joints (0 unless the node carries stacked joints, as
    /// an MJCF body with several joints does).
    pub index: usize,
    /// Its kind.
    pub kind: JointKind,
}

impl JointEntry {
    /// The joint's id (node, index among the node's joints).
    pub fn id(&self) -> JointId {
        JointId::new(self.node, self.index)
    }
}

/// The scene's joints in the depth-first node order.
#[derive(Clone, Debug, Default)]
pub struct JointTable {
    /// The movable, non-mimic joints.
    pub movable: Vec<JointEntry>,
}

impl JointTable {
    /// The joints of `scene`, its nodes listed in `order`.
    pub fn new(scene: &Scene, order: &[NodeId]) -> JointTable {
        let mut joints: Vec<(usize, JointId, &Joint)> = kinematics::joint_ids(scene)
            .map(|(jid, j)| {
                let id = jid.node;
                let at = scene
                    .frame()
                    .index_of(id)
                    .filter(|&i| order.get(i) == Some(&id))
                    .or_else(|| order.iter().position(|&n| n == id))
                    .unwrap_or(usize::MAX);
                (at, jid, j)
            })
            .collect();
        // Stable: a node's stacked joints stay in their order.
        joints.sort_by_key(|j| j.0);
        let mut table = JointTable::default();
        for (_, id, j) in joints {
            if j.kind().is_movable() && j.mimic().is_none() {
                table.movable.push(JointEntry {
                    name: j.name().to_owned(),
                    node: id.node,
                    index: id.index,
                    kind: j.kind(),
                });
            }
        }
        table
    }

    /// The movable non-mimic joint named `name`, or a `ValueError` saying why there is
    /// none in the library's words ([`kinematics::unsettable_joint`], as the CLI says
    /// it): no such joint (listing the movable ones, or saying there are none), a fixed
    /// joint, or a mimic joint (naming the leader to set instead).
    fn settable(&self, scene: &Scene, name: &str) -> PyResult<&JointEntry> {
        self.movable
            .iter()
            .find(|e| e.name == name)
            .ok_or_else(|| value_error(kinematics::unsettable_joint(scene, name)))
    }
}

/// The values a Python joint value holds: a number, or a sequence/array of numbers.
fn joint_values(name: &str, value: &Bound<'_, PyAny>) -> PyResult<Vec<f32>> {
    if let Ok(x) = value.extract::<f64>() {
        return Ok(vec![x as f32]);
    }
    let np = value.py().import("numpy")?;
    let arr = np
        .call_method1("asarray", (value,))
        .and_then(|a| a.call_method1("astype", ("float64",)));
    let values: Vec<f64> = arr
        .and_then(|a| a.call_method0("ravel"))
        .and_then(|a| a.call_method0("tolist"))
        .and_then(|l| l.extract())
        .map_err(|_| {
            value_error(format!(
                "joint {name:?}: expected a number or a sequence of numbers, got {}",
                value
                    .get_type()
                    .name()
                    .map_or("?".to_owned(), |n| n.to_string())
            ))
        })?;
    Ok(values.into_iter().map(|x| x as f32).collect())
}

#[pymethods]
impl PyScene {
    /// The movable, non-mimic joints (list[str]), in the order of `inspect --json`
    /// "joints": the columns of `forward_kinematics`'s `q`.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.state
            .joints
            .movable
            .iter()
            .map(|e| e.name.clone())
            .collect()
    }

    /// The position limits of `joint_names` (numpy float64, shape (n, 2): lower, upper);
    /// -inf/inf where a joint is unbounded (continuous, planar, floating).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = self.state.scene();
        let mut out = Vec::with_capacity(self.state.joints.movable.len() * 2);
        for e in &self.state.joints.movable {
            let limits = kinematics::get_joint(s, e.id())
                .ok()
                .and_then(Joint::limits);
            match limits {
                Some(l) => out.extend([f64::from(l.lower), f64::from(l.upper)]),
                None => out.extend([f64::NEG_INFINITY, f64::INFINITY]),
            }
        }
        array(py, out, &[self.state.joints.movable.len(), 2])
    }

    /// The positions of `joint_names` (dict name -> float; a numpy float32 array for a
    /// planar joint `[x, y, θ]` or a floating one `[x, y, z, qx, qy, qz, qw]`).
    #[getter]
    fn joint_positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.state.scene();
        let d = PyDict::new(py);
        for e in &self.state.joints.movable {
            let p = kinematics::get_joint(s, e.id())
                .map(|j| j.position().to_vec())
                .unwrap_or_default();
            match e.kind {
                JointKind::Planar | JointKind::Floating | JointKind::Ball => {
                    d.set_item(&e.name, PyArray1::from_vec(py, p))?
                }
                _ => d.set_item(
                    &e.name,
                    PyFloat::new(py, f64::from(p.first().copied().unwrap_or(0.0))),
                )?,
            }
        }
        Ok(d)
    }

    /// Sets joint positions: `mapping` is a dict joint name -> value (a number; a
    /// sequence of 3 for a planar joint, 7 for a floating one). Limits are inclusive and
    /// checked in float32. Mimic joints follow their leaders; world matrices are updated.
    /// All or nothing: a ValueError naming the joint for an unknown, fixed, mimic or
    /// out-of-limits joint or a bad value, and then the scene is unchanged.
    fn set_joints(&mut self, py: Python<'_>, mapping: &Bound<'_, PyDict>) -> PyResult<()> {
        let mut writes: Vec<(JointId, Vec<f32>)> = Vec::with_capacity(mapping.len());
        for (k, v) in mapping.iter() {
            let name: String = k
                .extract()
                .map_err(|_| value_error("set_joints: joint names must be strings"))?;
            let entry = self
                .state
                .joints
                .settable(&self.state.loaded.scene, &name)?;
            writes.push((entry.id(), joint_values(&name, &v)?));
        }
        let state = &mut self.state;
        py.detach(|| {
            let values: Vec<(JointId, &[f32])> =
                writes.iter().map(|(n, v)| (*n, v.as_slice())).collect();
            kinematics::set_joints(&mut state.loaded.scene, &values)?;
            state.update();
            Ok::<(), kinematics::KinematicsError>(())
        })
        .map_err(value_error)
    }
}

/// The positions of `q`'s joints must be 1-DoF for `forward_kinematics`.
pub fn check_one_dof(table: &JointTable) -> PyResult<()> {
    match table.movable.iter().find(|e| {
        !matches!(
            e.kind,
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic
        )
    }) {
        Some(e) => Err(value_error(format!(
            "forward_kinematics takes 1-DoF joints only; joint {:?} is {}",
            e.name, e.kind
        ))),
        None => Ok(()),
    }
}

/// Reads a whole numpy array of reals as f64 values (any real dtype, any layout).
pub fn real_array<'py>(value: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyAny>> {
    let np = value.py().import("numpy")?;
    let arr = np.call_method1("asarray", (value,))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(value_error(format!(
            "{what} must hold real numbers, not dtype {}",
            arr.getattr("dtype")?.str()?
        )));
    }
    let c = np.call_method1("ascontiguousarray", (arr, "float64"))?;
    let _ = c.cast::<numpy::PyArrayDyn<f64>>()?.readonly();
    Ok(c)
}
