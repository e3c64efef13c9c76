//! The `armature.Scene` class: a loaded file, its nodes in the order of
//! `armature inspect --json` "nodes" (depth-first pre-order: roots in order, children in
//! order), and the hierarchy and matrix accessors. Joints, forward kinematics, animation
//! and output are further `#[pymethods]` blocks in their own modules.
//!
//! Every index the class takes or returns is a position in that order (`names`), never a
//! file index. Arrays are new numpy arrays (copies), never views of the scene.

use armature::loader::Loaded;
use armature::scenegraph::{NodeId, Scene};
use numpy::PyArray1;
use pyo3::exceptions::{PyIndexError, PyKeyError, PyTypeError};
use pyo3::prelude::*;

use crate::animation::Posed;
use crate::joints::JointTable;
use crate::matrices::{affine_rows, array, mat3_rows, mat4_rows};

/// What a `Scene` holds: the loaded file and the node order of `inspect --json`.
pub struct State {
    /// The loaded file (its scene propagated after every change this class makes).
    pub loaded: Loaded,
    /// The path as given to `load` (`inspect()["file"]`).
    pub file: String,
    /// The nodes in depth-first pre-order, the order of `inspect --json` "nodes" and of
    /// the scene's dense propagation arrays.
    pub order: Vec<NodeId>,
    /// The scene's dense order generation when `order` was taken: while it is the same,
    /// `Scene::frame().world_matrices()` lists the nodes in `order` and `index_of` is a
    /// position in it.
    pub generation: u64,
    /// The joints in `order`.
    pub joints: JointTable,
    /// The clip and time of the last `pose()`, for `inspect()["animation"]`.
    pub posed: Option<Posed>,
}

impl State {
    /// The state of a freshly loaded file (propagates it if it is not).
    pub fn new(mut loaded: Loaded, file: String) -> State {
        loaded.scene.update();
        let order: Vec<NodeId> = loaded.scene.frame().ids().collect();
        let generation = loaded.scene.frame().order_generation();
        let joints = JointTable::new(&loaded.scene, &order);
        State {
            loaded,
            file,
            order,
            generation,
            joints,
            posed: None,
        }
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.loaded.scene
    }

    /// Propagates what changed and checks that the node order still holds (nothing here
    /// adds or removes nodes, so it always does).
    pub fn update(&mut self) {
        self.loaded.scene.update();
        debug_assert_eq!(
            self.loaded.scene.frame().order_generation(),
            self.generation
        );
    }

    /// `true` while the scene's dense arrays are in `order`.
    fn dense(&self) -> bool {
        let s = self.scene();
        s.frame().order_generation() == self.generation
            && s.frame().world_matrices().len() == self.order.len()
    }

    /// The position of `id` in `order`.
    pub fn position(&self, id: NodeId) -> Option<usize> {
        if self.dense() {
            return self.scene().frame().index_of(id);
        }
        self.order.iter().position(|&n| n == id)
    }

    /// The node a Python node argument names: an index into `names` (negative counts
    /// from the end) or a node name (the first node so named).
    pub fn node_arg(&self, node: &Bound<'_, PyAny>) -> PyResult<NodeId> {
        if let Ok(i) = node.extract::<i64>() {
            let n = self.order.len() as i64;
            let at = if i < 0 { i + n } else { i };
            return usize::try_from(at)
                .ok()
                .and_then(|at| self.order.get(at).copied())
                .ok_or_else(|| {
                    PyIndexError::new_err(format!(
                        "node index {i} is out of range: the scene has {n} node(s)"
                    ))
                });
        }
        if let Ok(name) = node.extract::<String>() {
            return self.find(&name).map(|i| self.order[i]).ok_or_else(|| {
                PyKeyError::new_err(format!("the scene has no node named {name:?}"))
            });
        }
        Err(PyTypeError::new_err(
            "a node is given by its index in Scene.names (int) or its name (str)",
        ))
    }

    /// The position of the first node named `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        let s = self.scene();
        self.order
            .iter()
            .position(|&id| s.name(id).ok().flatten().unwrap_or("") == name)
    }

    /// The world matrix of every node, row-major, in `order`.
    pub fn world_rows(&self) -> Vec<f32> {
        let mut out = vec![0.0f32; self.order.len() * 16];
        if self.dense() {
            for (m, o) in self
                .scene()
                .frame()
                .world_matrices()
                .iter()
                .zip(out.chunks_exact_mut(16))
            {
                affine_rows(m, o);
            }
        } else {
            let s = self.scene();
            for (&id, o) in self.order.iter().zip(out.chunks_exact_mut(16)) {
                affine_rows(&s.world(id).unwrap_or_default(), o);
            }
        }
        out
    }
}

/// A loaded scene (returned by `armature.load`).
///
/// Nodes are listed in the order of `armature inspect --json` "nodes" (depth-first:
/// roots in order, children in order); every index is a position in `names`. Matrices
/// are row-major float32 numpy arrays in the column-vector convention (`M @ [x, y, z, 1]`,
/// translation in `M[:3, 3]`). Every array returned is a new array (a copy), never a view
/// of the scene. World matrices are always current: `set_joints` and `pose` propagate.
#[pyclass(name = "Scene", module = "armature")]
pub struct PyScene {
    pub(crate) state: State,
    /// The kinematic model of `forward_kinematics`, built on first use.
    pub(crate) fk: crate::fk::FkCache,
}

impl PyScene {
    /// A scene for a freshly loaded file.
    pub fn new(state: State) -> PyScene {
        PyScene {
            state,
            fk: crate::fk::FkCache::new(),
        }
    }
}

#[pymethods]
impl PyScene {
    /// The node names (list[str]), one per node in `inspect --json` order; `""` for an
    /// unnamed node.
    #[getter]
    fn names(&self) -> Vec<String> {
        let s = self.state.scene();
        self.state
            .order
            .iter()
            .map(|&id| s.name(id).ok().flatten().unwrap_or("").to_owned())
            .collect()
    }

    /// The parent of every node as an index into `names` (numpy int32, shape (N,)); -1
    /// for a root.
    #[getter]
    fn parents<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i32>> {
        let s = self.state.scene();
        let parents: Vec<i32> = self
            .state
            .order
            .iter()
            .map(|&id| {
                s.parent(id)
                    .ok()
                    .flatten()
                    .and_then(|p| self.state.position(p))
                    .map_or(-1, |p| p as i32)
            })
            .collect();
        PyArray1::from_vec(py, parents)
    }

    /// The number of nodes.
    fn __len__(&self) -> usize {
        self.state.order.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "<armature.Scene {:?}: {} {} node(s), {} joint(s), {} animation(s)>",
            self.state.file,
            self.state.loaded.format,
            self.state.order.len(),
            self.state.joints.movable.len(),
            self.state.loaded.animations.len()
        )
    }

    /// The index (into `names`) of the first node named `name`. Raises KeyError when no
    /// node has that name.
    fn index(&self, name: &str) -> PyResult<usize> {
        self.state
            .find(name)
            .ok_or_else(|| PyKeyError::new_err(format!("the scene has no node named {name:?}")))
    }

    /// The local transforms (numpy float32, shape (N, 4, 4), row-major, translation in
    /// [:3, 3]): `inspect --json` "local" of each node, transposed.
    fn local_matrices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = self.state.scene();
        let mut out = vec![0.0f32; self.state.order.len() * 16];
        for (&id, o) in self.state.order.iter().zip(out.chunks_exact_mut(16)) {
            mat4_rows(&s.local(id).unwrap_or_default().to_mat4(), o);
        }
        array(py, out, &[self.state.order.len(), 4, 4])
    }

    /// The world matrices (numpy float32, shape (N, 4, 4), row-major, translation in
    /// [:3, 3]), propagated: `inspect --json` "world" of each node, transposed.
    fn world_matrices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let out = py.detach(|| self.state.world_rows());
        array(py, out, &[self.state.order.len(), 4, 4])
    }

    /// The normal matrices (numpy float32, shape (N, 3, 3), row-major): the inverse
    /// transpose of each world matrix's 3×3 part. For a singular world matrix (a zero
    /// scale on the node's path) it is the library's fallback, the cofactor matrix of the
    /// 3×3 part (finite; renormalise transformed normals), where `inspect --json` prints
    /// `"normal": null`.
    fn normal_matrices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = self.state.scene();
        let n = self.state.order.len();
        let mut out = vec![0.0f32; n * 9];
        match s
            .frame()
            .normal_matrices()
            .filter(|m| m.len() == n && self.state.dense())
        {
            Some(dense) => {
                for (m, o) in dense.iter().zip(out.chunks_exact_mut(9)) {
                    mat3_rows(m, o);
                }
            }
            None => {
                for (&id, o) in self.state.order.iter().zip(out.chunks_exact_mut(9)) {
                    let m = s.normal_matrix(id).unwrap_or(glam::Mat3A::IDENTITY);
                    mat3_rows(&m, o);
                }
            }
        }
        array(py, out, &[n, 3, 3])
    }

    /// The format the file was read as: "gltf", "glb", "ron", "urdf", "stl", "obj" or
    /// "collada" (`inspect()["format"]`).
    #[getter]
    fn format(&self) -> String {
        format!("{:?}", self.state.loaded.format).to_lowercase()
    }

    /// The warnings of the load (list[str]), also issued as `armature.LoadWarning`
    /// unless `load(..., quiet=True)`.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.state.loaded.warnings.clone()
    }
}
