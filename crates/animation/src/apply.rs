//! Writing a blended pose into the scene.
//!
//! Today this goes through the public scene API, one call per animated node:
//! [`Scene::set_local`] for transform nodes and the [`Joint`] component plus
//! `set_local` for joint nodes (then [`apply_joints`] once when the scene has mimic
//! joints, so followers move with their leaders). The writes run in the binding's order,
//! which is the scene's dense propagation order (see [`bind`](crate::bind)).
//!
//! `set_local` revalidates every value and looks the id up in the slotmap, although the
//! player knows its values are valid and its targets fixed. The planned bulk path slots in
//! here: the binding already records each write's dense index and the scene's order
//! generation, so a dense bulk write of the scene graph can take the pose directly (and
//! the player rebinds when the generation changes).

use armature_kinematics::{Joint, apply_joints};
use armature_scenegraph::{Scene, Transform};
use glam::{Quat, Vec3};

use crate::bind::{Binding, NodeWrite};
use crate::error::{AnimationError, Result};

/// Writes `pose` (laid out as `binding.rest()`) into `scene`. Checked first: a node or
/// joint removed since binding, or a non-finite value, changes nothing.
pub(crate) fn write_pose(scene: &mut Scene, binding: &Binding, pose: &[f32]) -> Result<()> {
    check(scene, binding, pose)?;
    for w in binding.writes() {
        match *w {
            NodeWrite::Transform {
                node,
                translation,
                rotation,
                scale,
                rest,
            } => {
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
            NodeWrite::Joint { node, slot } => {
                let s = binding.slots()[slot];
                let q = &pose[s.offset..s.offset + s.kind.width()];
                let joint = scene.get_mut::<Joint>(node)?;
                joint.set_position_clamped(q)?;
                let local = joint.local_transform();
                scene.set_local(node, local)?;
            }
        }
    }
    if binding.has_mimic() {
        apply_joints(scene)?;
    }
    Ok(())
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
