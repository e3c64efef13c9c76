//! Writing a blended pose into the scene.
//!
//! Today this goes through the public scene API, one call per animated node:
//! [`Scene::set_local`] for transform nodes, and for joint nodes one all-or-nothing
//! [`JointIndex::set_joint_positions`](armature_kinematics::JointIndex::set_joint_positions)
//! (built once when binding), which also moves mimic followers with their leaders.
//! Joint positions are clamped into the limits the joints had when binding (a cubic
//! trajectory may overshoot them between samples); that call takes a list of the joints'
//! values, so a frame that writes joints allocates two small vectors (one entry per
//! animated joint). The transform writes run in the
//! binding's order, the scene's dense propagation order (see [`bind`](crate::bind)).
//!
//! `set_local` revalidates every value and looks the id up in the slotmap, although the
//! player knows its values are valid and its targets fixed. The planned bulk path slots in
//! here: the binding already records the scene's order generation and sorts its writes
//! by dense index, so a dense bulk write of the scene graph can take the pose directly
//! (and the player rebinds when the generation changes).

use armature_kinematics::{Joint, KinematicsError};
use armature_scenegraph::{NodeId, Scene, Transform};
use glam::{Quat, Vec3};

use crate::bind::{Binding, NodeWrite};
use crate::error::{AnimationError, Result};

/// Writes `pose` (laid out as `binding.rest()`) into `scene`. Checked first: a node or
/// joint removed since binding, or a non-finite value, changes nothing.
pub(crate) fn write_pose(scene: &mut Scene, binding: &Binding, pose: &[f32]) -> Result<()> {
    check(scene, binding, pose)?;
    write_joints(scene, binding, pose)?;
    for w in binding.writes() {
        if let NodeWrite::Transform {
            node,
            translation,
            rotation,
            scale,
            rest,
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

fn check(scene: &Scene, binding: &Binding, pose: &[f32]) -> Result<()> {
    for w in binding.writes() {
        let node = w.node();
        let gone = |source| AnimationError::TargetGone { node, source };
        match w {
            NodeWrite::Transform { .. } => scene.local(node).map(drop).map_err(gone)?,
            NodeWrite::Joint { .. } => scene.get::<Joint>(node).map(drop).map_err(gone)?,
        }
    }
    if let Some(&value) = pose.iter().find(|v| !v.is_finite()) {
        // Blends of finite keys are finite unless they overflow f32.
        return Err(AnimationError::BadParameter {
            what: "a blended pose value",
            requirement: "finite (keyframe values this large overflow when blended)",
            value,
        });
    }
    Ok(())
}
