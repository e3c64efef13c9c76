//! Writing a blended pose into the scene.
//!
//! Transform nodes are written through the scene's bulk path,
//! [`PoseWriter`](armature_scenegraph::PoseWriter): the binding keeps every animated
//! node's dense propagation index together with the scene's order generation, and while
//! that generation is the scene's, the pose goes straight into the dense arrays by index
//! (no id lookups; the writer's cheap finite/unit checks only). The player re-reads the
//! indices when the generation moves on (`Binding::bind_dense`); while the topology has
//! changed and no update has rebuilt the order yet, the writes fall back to
//! [`Scene::set_local`], one call per node. Joint nodes go through one all-or-nothing
//! [`JointIndex::set_joint_positions`](armature_kinematics::JointIndex::set_joint_positions)
//! (built once when binding), which also moves mimic followers with their leaders.
//! Joint positions are clamped into the limits the joints had when binding (a cubic
//! trajectory may overshoot them between samples); that call takes a list of the joints'
//! values, so a frame that writes joints allocates two small vectors (one entry per
//! animated joint). The transform writes run in the
//! binding's order, the scene's dense propagation order (see [`bind`](crate::bind)).
//!
//! Checked first, so that an error writes nothing: a non-finite pose value; the
//! transform targets in the fallback (in the bulk path none can have gone: a despawn
//! changes the order generation); every animated joint and weights node.

use armature_kinematics::{Joint, KinematicsError};
use armature_scenegraph::{MorphWeights, NodeId, PoseWriter, Scene, Transform};
use glam::{Quat, Vec3};

use crate::bind::{Binding, FIXED, NodeWrite};
use crate::error::{AnimationError, Result};

/// Writes `pose` (laid out as `binding.rest()`) into `scene`. Checked first: a node or
/// joint removed since binding, or a non-finite value, changes nothing.
pub(crate) fn write_pose(scene: &mut Scene, binding: &Binding, pose: &[f32]) -> Result<()> {
    let generation = binding.order_generation();
    let bulk = binding.dense_complete()
        && scene.frame().is_complete()
        && scene.frame().order_generation() == generation;
    check(scene, binding, pose, !bulk)?;
    write_joints(scene, binding, pose)?;
    if bulk && let Some(mut writer) = scene.pose_writer(generation) {
        write_bulk(&mut writer, binding, pose)?;
    } else {
        write_each(scene, binding, pose)?;
    }
    write_weights(scene, binding, pose);
    Ok(())
}

/// The transform writes by dense index (the binding's indices are of the writer's order).
fn write_bulk(writer: &mut PoseWriter<'_>, binding: &Binding, pose: &[f32]) -> Result<()> {
    let fixed = binding.fixed();
    let numbers = |at: u32| -> &[f32] {
        if at & FIXED == 0 {
            &pose[at as usize..]
        } else {
            &fixed[(at & !FIXED) as usize..]
        }
    };
    for w in binding.dense_writes() {
        let t = Vec3::from_slice(numbers(w.translation));
        let r = Quat::from_slice(numbers(w.rotation));
        let s = Vec3::from_slice(numbers(w.scale));
        writer.set(w.dense as usize, t, r, s)?;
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
/// exists; every pose value is finite.
fn check(scene: &Scene, binding: &Binding, pose: &[f32], transforms: bool) -> Result<()> {
    for w in binding
        .writes()
        .iter()
        .filter(|_| transforms || binding.has_joints())
    {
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
