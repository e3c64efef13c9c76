//! Animation from Python: the clip names, `pose(animation, time)` (the pose of
//! `armature inspect --animation A --time T`), morph weights and skin joint matrices.

use armature::animation::{LoopMode, Player, Property};
use armature::scenegraph::{MeshRef, MorphWeights, NodeId, Scene};
use numpy::PyArray1;
use pyo3::exceptions::{PyIndexError, PyKeyError, PyTypeError};
use pyo3::prelude::*;

use crate::errors::value_error;
use crate::matrices::{array, mat4_rows};
use crate::scene::{PyScene, State};

/// The clip a scene was posed with, for `inspect()["animation"]`.
#[derive(Clone, Debug)]
pub struct Posed {
    /// The clip's index among the file's animations.
    pub index: usize,
    /// Its name (`None` when unnamed).
    pub name: Option<String>,
    /// The time asked for, in seconds.
    pub time: f64,
    /// The clip's duration (its largest key time).
    pub duration: f32,
}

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

/// Poses `state`'s scene with clip `index` at `time`, as `inspect --animation --time`:
/// the clip's player (one layer, weight 1, played once, sought to `time`: before the
/// first keys each channel holds its first value, after the last its last), animated
/// morph weights stored on their nodes, then propagation, then the skin joints outside
/// the loaded scene posed by their own parent chain.
fn apply_clip(state: &mut State, index: usize, time: f32) -> Result<(), String> {
    let clip = state.loaded.animations[index].clone();
    let weight_nodes: Vec<NodeId> = clip
        .channels()
        .iter()
        .filter(|c| c.property() == Property::Weights)
        .map(|c| c.target())
        .collect();
    let scene = &mut state.loaded.scene;
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let mut player = Player::new(scene, vec![clip]).map_err(|e| err(&e))?;
    let layer = player.add_layer(0).map_err(|e| err(&e))?;
    player
        .set_loop_mode(layer, LoopMode::Once)
        .map_err(|e| err(&e))?;
    player.seek(layer, time).map_err(|e| err(&e))?;
    player.evaluate();
    player.apply(scene).map_err(|e| err(&e))?;
    for node in weight_nodes {
        if let Some(w) = player.weights(node) {
            scene
                .insert(node, MorphWeights(w.to_vec()))
                .map_err(|e| err(&e))?;
        }
    }
    state.update();
    state.loaded.pose_unloaded_joints(Some(index), time);
    Ok(())
}

/// The morph weights `id` draws with (its animated weights, else its mesh's default
/// weights, else zeros); empty without morph targets.
fn node_weights(scene: &Scene, id: NodeId) -> Vec<f32> {
    let Ok(MeshRef(mesh_id)) = scene.get::<MeshRef>(id) else {
        return Vec::new();
    };
    let Some(mesh) = scene.assets.meshes.get(*mesh_id) else {
        return Vec::new();
    };
    let Some(targets) = mesh
        .primitives
        .iter()
        .map(|p| p.morph_targets.len())
        .find(|&n| n > 0)
    else {
        return Vec::new();
    };
    if let Ok(MorphWeights(w)) = scene.get::<MorphWeights>(id) {
        return w.clone();
    }
    if mesh.weights.is_empty() {
        vec![0.0; targets]
    } else {
        mesh.weights.clone()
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
        py.detach(|| apply_clip(state, index, time as f32))
            .map_err(value_error)?;
        let clip = &self.state.loaded.animations[index];
        self.state.posed = Some(Posed {
            index,
            name: (!clip.name().is_empty()).then(|| clip.name().to_owned()),
            time,
            duration: clip.duration(),
        });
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

    /// The number of skins in the file.
    #[getter]
    fn skin_count(&self) -> usize {
        self.state.loaded.skins.len()
    }
}
