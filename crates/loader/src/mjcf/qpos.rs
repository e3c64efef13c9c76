//! MuJoCo's `mj_kinematics` for body poses, in double precision: from a qpos vector to
//! each body's pose relative to its parent body (what its scene node's local transform
//! becomes) and in the world.
//!
//! Within a body, joints apply in order, each in the body frame as the previous ones
//! moved it: a slide adds `(q − qpos0)·axis`; a hinge turns by `q − qpos0` about its
//! axis through its anchor; a ball turns by the normalised quaternion `q` about its
//! anchor; a free joint sets the body's world pose (its quaternion normalised). A body
//! without joints keeps its pose relative to its parent.

use glam::DVec3;

use super::MjcfError;
use super::model::{JointType, MjcfBody, MjcfJoint, Pose};
use super::orientation::normalize4;

/// Checks a qpos vector: nq finite numbers.
pub(crate) fn check(qpos: &[f64], nq: usize) -> Result<(), MjcfError> {
    if qpos.len() != nq {
        return Err(MjcfError::Pose(format!(
            "qpos has {} numbers but the model's nq is {nq} (hinge radians, slide metres, ball w x y z, free x y z w x y z, in qpos order)",
            qpos.len()
        )));
    }
    if let Some(i) = qpos.iter().position(|v| !v.is_finite()) {
        return Err(MjcfError::Pose(format!(
            "qpos[{i}] is {}, not a finite number",
            qpos[i]
        )));
    }
    Ok(())
}

/// Each body's pose relative to its parent (`local`) and in the world (`world`) at
/// `qpos` (already [`check`]ed), body 0 the world.
pub(crate) fn poses(
    bodies: &[MjcfBody],
    joints: &[MjcfJoint],
    qpos0: &[f64],
    qpos: &[f64],
    local: &mut Vec<Pose>,
    world: &mut Vec<Pose>,
) {
    local.clear();
    world.clear();
    local.push(Pose::IDENTITY);
    world.push(Pose::IDENTITY);
    for b in &bodies[1..] {
        let parent = b.parent.unwrap_or(0);
        let js = &joints[b.joints.clone()];
        let (l, w) = match js {
            [j] if j.kind == JointType::Free => {
                let a = j.qpos_adr;
                let w = Pose {
                    pos: DVec3::new(qpos[a], qpos[a + 1], qpos[a + 2]),
                    quat: normalize4([qpos[a + 3], qpos[a + 4], qpos[a + 5], qpos[a + 6]]),
                };
                (world[parent].inverse().then(&w), w)
            }
            _ => {
                let mut p = b.pose.pos;
                let mut q = b.pose.quat;
                for j in js {
                    let a = j.qpos_adr;
                    let axis = DVec3::from(j.axis);
                    let anchor = DVec3::from(j.pos);
                    match j.kind {
                        JointType::Slide => p += (q * axis) * (qpos[a] - qpos0[a]),
                        JointType::Hinge | JointType::Ball => {
                            let xanchor = p + q * anchor;
                            let qloc = if j.kind == JointType::Ball {
                                normalize4([qpos[a], qpos[a + 1], qpos[a + 2], qpos[a + 3]])
                            } else {
                                glam::DQuat::from_axis_angle(axis, qpos[a] - qpos0[a])
                            };
                            q *= qloc;
                            p = xanchor - q * anchor;
                        }
                        // A free joint with other joints is refused when compiling.
                        JointType::Free => {}
                    }
                }
                let l = Pose { pos: p, quat: q };
                (l, world[parent].then(&l))
            }
        };
        local.push(l);
        world.push(w);
    }
}
