//! Writing a blended pose into the scene.
//!
//! Transform nodes are written through the scene's bulk path,
//! [`PoseWriter`](armature_scenegraph::PoseWriter): the binding keeps every animated
//! node's dense propagation index together with the scene's order generation, and while
//! that generation is the scene's, the pose goes straight into the dense arrays by index
//! (no id lookups; the writer's cheap finite/unit checks only). Before every write,
//! [`Player::apply`](crate::Player::apply) compares the binding's generation with the
//! scene's and, when the scene's dense order was rebuilt since (the player was built
//! before the scene's first [`Scene::update`], or a spawn, despawn, re-link or reorder was
//! propagated since), looks the indices up again (`Binding::bind_dense`: one lookup per
//! animated node and a sort, only on such frames), so the bulk path is kept for the
//! player's whole life. Only while the topology has changed and no update has rebuilt the
//! order yet (the frame between a spawn and the next update) do the writes fall back to
//! [`Scene::set_local`], one call per node; [`Player::last_write`](crate::Player::last_write)
//! tells which path the last frame took. Joint nodes go through one all-or-nothing
//! [`JointIndex::set_joint_positions`](armature_kinematics::JointIndex::set_joint_positions)
//! (built once when binding), which also moves mimic followers with their leaders.
//! Joint positions are clamped into the limits the joints had when binding (a cubic
//! trajectory may overshoot them between samples); that call takes a list of the joints'
//! values, so a frame that writes joints allocates two small vectors (one entry per
//! animated joint). The transform writes run in the
//! binding's order, the scene's dense propagation order (see [`bind`](crate::bind)).
//!
//! Checked first, so that an error writes nothing: a non-finite pose value (for a
//! single layer, checked while sampling, see [`player`](crate::player)); the transform
//! targets in the fallback (in the bulk path none can have gone: a despawn changes the
//! order generation); every animated joint and weights node.

use armature_kinematics::{Joint, KinematicsError};
use armature_scenegraph::{MorphWeights, NodeId, PoseWriter, Scene, Transform};
use glam::{Quat, Vec3};

use crate::bind::{Binding, DenseWrite, FIXED, NodeWrite};

/// Runs of at least this many dense indices go through [`PoseWriter::set_range_par`] on a
/// pool of more than one thread (the scene's own threshold for writing in parallel).
const PARALLEL_WRITE_MIN: usize = 16 * 1024;
use crate::error::{AnimationError, Result};

/// How [`Player::apply`](crate::Player::apply) wrote the transforms of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum WritePath {
    /// By dense index through the scene's [`PoseWriter`] (the fast path).
    Dense,
    /// Through [`Scene::set_local`], one id lookup per node: the scene's dense order was
    /// out of date (a topology change that no [`Scene::update`] has propagated yet).
    PerNode,
}

/// Re-reads the binding's dense indices when the scene's dense order is built and is not
/// the one the binding recorded; returns whether it did.
pub(crate) fn refresh_dense(scene: &Scene, binding: &mut Binding) -> bool {
    if scene.frame().order_generation() != binding.order_generation() && scene.frame().is_complete()
    {
        binding.bind_dense(scene);
        return true;
    }
    false
}

/// Writes `pose` (laid out as `binding.rest()`) into `scene`. Checked first: a node or
/// joint removed since binding, or a non-finite value, changes nothing (`finite`: the
/// caller already knows every value to be finite, as sampling checks it).
pub(crate) fn write_pose(
    scene: &mut Scene,
    binding: &Binding,
    pose: &[f32],
    finite: bool,
) -> Result<WritePath> {
    let bulk = check_pose(scene, binding, pose, finite)?;
    write_checked(scene, binding, pose, bulk)
}

/// The checks of [`write_pose`], without writing; returns whether the bulk path applies.
pub(crate) fn check_pose(
    scene: &Scene,
    binding: &Binding,
    pose: &[f32],
    finite: bool,
) -> Result<bool> {
    let bulk = binding.dense_complete()
        && scene.frame().is_complete()
        && scene.frame().order_generation() == binding.order_generation();
    check(scene, binding, pose, !bulk, finite)?;
    Ok(bulk)
}

/// The writes of [`write_pose`], after [`check_pose`] passed on the same scene state.
pub(crate) fn write_checked(
    scene: &mut Scene,
    binding: &Binding,
    pose: &[f32],
    bulk: bool,
) -> Result<WritePath> {
    write_joints(scene, binding, pose)?;
    let path = if bulk && let Some(mut writer) = scene.pose_writer(binding.order_generation()) {
        write_bulk(&mut writer, binding, pose)?;
        WritePath::Dense
    } else {
        write_each(scene, binding, pose)?;
        WritePath::PerNode
    };
    write_weights(scene, binding, pose);
    Ok(path)
}

/// The transform writes by dense index (the binding's indices are of the writer's order),
/// one range write per run of consecutive dense indices: on rayon's pool for a long run
/// ([`PoseWriter::set_range_par_each`], bit for bit the serial writes, each value checked
/// by the task that writes it: one pass over the pose). The pose was checked finite
/// before anything is written, and a finite pose is never refused: its rotations are
/// unit (every sampler normalises what it returns, and the blend renormalises), and the
/// writer's full checks accept any finite translation and scale. So the all-or-nothing
/// promise of [`write_pose`] holds without a second pass over the values.
fn write_bulk(writer: &mut PoseWriter<'_>, binding: &Binding, pose: &[f32]) -> Result<()> {
    let fixed = binding.fixed();
    let numbers = |at: u32| -> &[f32] {
        if at & FIXED == 0 {
            &pose[at as usize..]
        } else {
            &fixed[(at & !FIXED) as usize..]
        }
    };
    let value = |w: &DenseWrite| {
        (
            Vec3::from_slice(numbers(w.translation)),
            Quat::from_slice(numbers(w.rotation)),
            Vec3::from_slice(numbers(w.scale)),
        )
    };
    let threads = rayon::current_num_threads();
    for run in binding.dense_runs() {
        if threads > 1 && run.len() >= PARALLEL_WRITE_MIN {
            writer.set_range_par_each(run[0].dense as usize, run.len(), |k| value(&run[k]))?;
        } else {
            // Short runs (a crowd's characters) and one thread: `set` by index, the
            // writer's tightest path for them.
            for w in run {
                let (t, r, s) = value(w);
                writer.set(w.dense as usize, t, r, s)?;
            }
        }
    }
    Ok(())
}

/// The transform writes through `set_local`, one id lookup each (the order is not the
/// binding's).
fn write_each(scene: &mut Scene, binding: &Binding, pose: &[f32]) -> Result<()> {
    for w in binding.writes() {
        if let NodeWrite::Transform {
            node,
            translation,
            rotation,
            scale,
            rest,
            ..
        } = *w
        {
            let v3 = |slot: Option<usize>, rest: Vec3| {
                slot.map_or(rest, |s| {
                    let o = binding.slots()[s].offset;
                    Vec3::from_slice(&pose[o..o + 3])
                })
            };
            let r = rotation.map_or(rest.1, |s| {
                let o = binding.slots()[s].offset;
                Quat::from_slice(&pose[o..o + 4])
            });
            let local = Transform::from_trs(v3(translation, rest.0), r, v3(scale, rest.2));
            scene.set_local(node, local)?;
        }
    }
    Ok(())
}

/// Morph weights into each animated node's [`MorphWeights`] component, where renderers and
/// the CPU deformation read them (in place when the length matches; `check` made sure the
/// nodes are alive).
fn write_weights(scene: &mut Scene, binding: &Binding, pose: &[f32]) {
    for &s in binding.weight_slots() {
        let slot = &binding.slots()[s];
        let values = &pose[slot.offset..slot.offset + slot.kind.width()];
        match scene.get_mut::<MorphWeights>(slot.node) {
            Ok(w) if w.0.len() == values.len() => w.0.copy_from_slice(values),
            _ => {
                scene.insert(slot.node, MorphWeights(values.to_vec())).ok();
            }
        }
    }
}

/// All joint writes in one checked call (nothing written on error).
fn write_joints(scene: &mut Scene, binding: &Binding, pose: &[f32]) -> Result<()> {
    let Some(index) = binding.joint_index() else {
        return Ok(());
    };
    let mut clamped: Vec<(NodeId, [f32; 7], usize)> = Vec::new();
    for w in binding.writes() {
        if let NodeWrite::Joint { node, slot, limits } = *w {
            let s = binding.slots()[slot];
            let width = s.kind.width();
            let mut q = [0.0; 7];
            q[..width].copy_from_slice(&pose[s.offset..s.offset + width]);
            if let Some((lower, upper)) = limits {
                q[0] = q[0].clamp(lower, upper);
            }
            clamped.push((node, q, width));
        }
    }
    let values: Vec<(NodeId, &[f32])> = clamped.iter().map(|(n, q, w)| (*n, &q[..*w])).collect();
    index
        .set_joint_positions(scene, &values)
        .map_err(|e| match e {
            KinematicsError::StaleJointIndex(reason) => AnimationError::JointsChanged { reason },
            other => other.into(),
        })
}

/// Every joint and weights target, and when `transforms` every transform target, still
/// exists; every pose value is finite (known already when `finite`).
fn check(
    scene: &Scene,
    binding: &Binding,
    pose: &[f32],
    transforms: bool,
    finite: bool,
) -> Result<()> {
    let writes = if transforms || binding.has_joints() {
        binding.writes()
    } else {
        &[]
    };
    for w in writes {
        let node = w.node();
        let gone = |source| AnimationError::TargetGone { node, source };
        match w {
            NodeWrite::Transform { .. } if !transforms => {}
            NodeWrite::Transform { .. } => scene.local(node).map(drop).map_err(gone)?,
            NodeWrite::Joint { .. } => scene.get::<Joint>(node).map(drop).map_err(gone)?,
        }
    }
    for &s in binding.weight_slots() {
        let node = binding.slots()[s].node;
        let gone = |source| AnimationError::TargetGone { node, source };
        scene.local(node).map(drop).map_err(gone)?;
    }
    if finite {
        return Ok(());
    }
    // Branch-free over the buffer (it vectorises); the search only runs on failure.
    let bad = pose.iter().fold(false, |acc, v| acc | !v.is_finite());
    if let Some(&value) = pose.iter().find(|v| bad && !v.is_finite()) {
        // Blends of finite keys are finite unless they overflow f32.
        return Err(AnimationError::BadParameter {
            what: "a blended pose value",
            requirement: "finite (keyframe values this large overflow when blended)",
            value,
        });
    }
    Ok(())
}
