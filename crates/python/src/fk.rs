//! Batched forward kinematics: `Scene.forward_kinematics(q)` for a (B, n) array of joint
//! configurations, every row through armature-kinematics' [`Robot::forward_kinematics_into`]
//! (one [`Robot`] per root of the scene), rows spread over rayon's thread pool with the
//! GIL released. The scene itself is not changed.

use std::sync::OnceLock;

use armature::kinematics::Robot;
use armature::scenegraph::Scene;
use glam::Affine3A;
use numpy::{PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::errors::value_error;
use crate::joints::{JointTable, check_one_dof, real_array};
use crate::matrices::{affine_rows, array};
use crate::scene::{PyScene, State};

/// The fewest link poses (rows × nodes) worth spreading over rayon's pool (about 0.15 ms
/// of work).
const PARALLEL_MIN_POSES: usize = 16_384;

/// One tree of the scene as a [`Robot`], and where its links and positions go.
struct Part {
    robot: Robot,
    /// By link, its position in the scene's node order.
    rows: Vec<usize>,
    /// `(robot position index, column of q)` for every independent joint of the tree.
    columns: Vec<(usize, usize)>,
}

/// The scene's kinematic model: one [`Part`] per root.
pub struct FkModel {
    parts: Vec<Part>,
    nodes: usize,
}

/// The cache of a scene's [`FkModel`] (built on the first `forward_kinematics`, dropped
/// when `pose()` changes the scene's fixed transforms).
pub type FkCache = OnceLock<Result<FkModel, String>>;

impl FkModel {
    /// The model of `scene`, its nodes in `state.order`, its columns `table.movable`.
    fn new(state: &State, table: &JointTable) -> Result<FkModel, String> {
        let scene: &Scene = state.scene();
        let mut parts = Vec::new();
        for root in scene.roots() {
            let robot = Robot::from_scene(scene, root).map_err(|e| e.to_string())?;
            let rows = robot
                .links()
                .iter()
                .map(|l| {
                    state
                        .position(l.node)
                        .ok_or_else(|| format!("link {:?} is not in the scene", l.name))
                })
                .collect::<Result<Vec<_>, _>>()?;
            let mut columns = Vec::new();
            for j in robot.joints() {
                let Some(qi) = j.q_index else { continue };
                let node = robot.links()[j.link].node;
                let col = table
                    .movable
                    .iter()
                    .position(|e| e.node == node)
                    .ok_or_else(|| format!("joint {:?} is not an independent joint", j.name))?;
                columns.push((qi, col));
            }
            parts.push(Part {
                robot,
                rows,
                columns,
            });
        }
        Ok(FkModel {
            parts,
            nodes: state.order.len(),
        })
    }

    /// World matrices (row-major, 16 per node) of every node for each row of `q`
    /// (`columns` values per row), on rayon's pool.
    fn run(&self, q: &[f32], columns: usize) -> Vec<f32> {
        let rows = q.len().checked_div(columns).unwrap_or(0);
        let per = self.nodes * 16;
        let mut out = vec![0.0f32; rows * per];
        if per == 0 {
            return out;
        }
        let work = |scratch: &mut (Vec<Vec<f32>>, Vec<Vec<Affine3A>>),
                    (o, row): (&mut [f32], &[f32])| {
            for (k, part) in self.parts.iter().enumerate() {
                let (qs, poses) = (&mut scratch.0[k], &mut scratch.1[k]);
                for &(qi, col) in &part.columns {
                    qs[qi] = row[col];
                }
                // The lengths match the robot by construction, so this cannot fail.
                if part.robot.forward_kinematics_into(qs, poses).is_err() {
                    continue;
                }
                for (pose, &r) in poses.iter().zip(&part.rows) {
                    affine_rows(pose, &mut o[r * 16..r * 16 + 16]);
                }
            }
        };
        let init = || {
            (
                self.parts
                    .iter()
                    .map(|p| p.robot.positions().to_vec())
                    .collect::<Vec<_>>(),
                self.parts
                    .iter()
                    .map(|p| vec![Affine3A::IDENTITY; p.robot.links().len()])
                    .collect::<Vec<_>>(),
            )
        };
        if columns == 0 {
            return out;
        }
        // Handing rows to the pool costs a wake-up of its threads (tens of µs on a quiet
        // machine, milliseconds on a loaded one): small batches, and a pool of one
        // thread, run here on the calling thread.
        if rayon::current_num_threads() == 1 || rows * self.nodes < PARALLEL_MIN_POSES {
            let mut scratch = init();
            for pair in out.chunks_exact_mut(per).zip(q.chunks_exact(columns)) {
                work(&mut scratch, pair);
            }
            return out;
        }
        out.par_chunks_mut(per)
            .zip(q.par_chunks(columns))
            .with_min_len(16)
            .for_each_init(init, work);
        out
    }
}

#[pymethods]
impl PyScene {
    /// World matrices for a batch of joint configurations.
    ///
    /// `q` is a (B, n) array of positions of `joint_names` (any real dtype and layout;
    /// 1-DoF joints only, else ValueError). Returns a new numpy float32 array of shape
    /// (B, N, 4, 4): row b holds every node's world matrix (row-major, translation in
    /// [:3, 3], nodes in `names` order) with the joints at `q[b]` and mimic joints
    /// following. Limits are not checked (as a solver's trial configurations need), NaN
    /// or infinite positions are a ValueError. The scene is not changed. Runs in parallel
    /// over the rows with the GIL released.
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let table = &self.state.joints;
        check_one_dof(table)?;
        let n = table.movable.len();
        let arr = real_array(q, "q")?;
        let arr = arr
            .cast::<PyArray2<f64>>()
            .map_err(|_| {
                value_error(format!(
                    "q must be a 2-D array of shape (B, {n}) (one row per configuration, one column per joint_names entry)"
                ))
            })?
            .readonly();
        let shape = arr.shape();
        if shape[1] != n {
            return Err(value_error(format!(
                "q has {} column(s); the scene has {n} joint(s) (joint_names)",
                shape[1]
            )));
        }
        let b = shape[0];
        let values = arr.as_slice().map_err(value_error)?;
        if let Some(at) = values.iter().position(|v| !v.is_finite()) {
            let (row, col) = (at / n.max(1), at % n.max(1));
            return Err(value_error(format!(
                "q[{row}, {col}] (joint {:?}) is {}: positions must be finite",
                table.movable[col].name, values[at]
            )));
        }
        let q32: Vec<f32> = values.iter().map(|&v| v as f32).collect();
        let state = &self.state;
        let cache = &self.fk;
        let out = py.detach(|| {
            let model = cache
                .get_or_init(|| FkModel::new(state, table))
                .as_ref()
                .map_err(Clone::clone)?;
            if n == 0 {
                // No joints: every row is the current pose.
                let world = state.world_rows();
                let mut out = Vec::with_capacity(b * world.len());
                for _ in 0..b {
                    out.extend_from_slice(&world);
                }
                return Ok(out);
            }
            Ok::<Vec<f32>, String>(model.run(&q32, n))
        });
        let out = out.map_err(value_error)?;
        array(py, out, &[b, state.order.len(), 4, 4])
    }
}
