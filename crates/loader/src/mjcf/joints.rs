//! MJCF joints as Armature [`Joint`]s, and the one mapping between MuJoCo's qpos and the
//! Armature joint positions.
//!
//! A body's MJCF joints become the [`Joint`] component of the body's node, the first
//! joint the component itself and the others [stacked](Joint::stacked) after it in
//! document order, with exactly MuJoCo's motion: the first joint's origin is the body's
//! pose in its parent (with `ref` undone), a stacked joint's origin only its own `ref`
//! undone, each joint's [anchor](Joint::anchor) its `pos`, and its position the qpos
//! value(s) themselves:
//!
//! | MJCF | Armature kind | position from qpos |
//! |---|---|---|
//! | hinge (limited) | revolute (limits = `range`) | `[q]` radians |
//! | hinge | continuous | `[q]` |
//! | slide | prismatic (limits = `range` when limited) | `[q]` metres |
//! | ball | ball | `[qx, qy, qz, qw]` from qpos `w x y z`, normalised |
//! | free (a child of the world) | floating | `[x, y, z, qx, qy, qz, qw]` from qpos `x y z w qx qy qz`, normalised |
//!
//! For a hinge `origin · T(pos) R(axis, q) T(−pos)` with `origin = body · T(pos)
//! R(axis, −ref) T(−pos)` is MuJoCo's `body · T(pos) R(axis, q − ref) T(−pos)`; for a
//! slide `origin = body · T(−ref · axis)`.

use armature_kinematics::{Joint, JointKind};
use glam::{DQuat, DVec3, Vec3};

use super::model::{JointType, MjcfBody, MjcfJoint, Pose};
use super::orientation::normalize4;

/// The Armature position of an MJCF joint of `kind` whose qpos values are `q` (its
/// [`JointType::nq`] numbers): the values and how many there are.
pub(crate) fn position_of_qpos(kind: JointType, q: &[f64]) -> ([f32; 7], usize) {
    let mut p = [0.0f32; 7];
    match kind {
        JointType::Hinge | JointType::Slide => {
            p[0] = q[0] as f32;
            (p, 1)
        }
        JointType::Ball => {
            let r = normalize4([q[0], q[1], q[2], q[3]]);
            p[..4].copy_from_slice(&[r.x, r.y, r.z, r.w].map(|v| v as f32));
            (p, 4)
        }
        JointType::Free => {
            let r = normalize4([q[3], q[4], q[5], q[6]]);
            p = [q[0], q[1], q[2], r.x, r.y, r.z, r.w].map(|v| v as f32);
            (p, 7)
        }
    }
}

/// The qpos values (written into `out`, [`JointType::nq`] of them) of an Armature
/// position `p` of an MJCF joint of `kind`: the inverse of [`position_of_qpos`].
pub(crate) fn qpos_of_position(kind: JointType, p: &[f32], out: &mut [f64]) {
    let v = |i: usize| f64::from(p.get(i).copied().unwrap_or(0.0));
    match kind {
        JointType::Hinge | JointType::Slide => out[0] = v(0),
        JointType::Ball => {
            out[..4].copy_from_slice(&[v(3), v(0), v(1), v(2)]);
        }
        JointType::Free => {
            out[..7].copy_from_slice(&[v(0), v(1), v(2), v(6), v(3), v(4), v(5)]);
        }
    }
}

/// The name an MJCF joint has as an Armature joint: its own, else `<body>/joint<k>`
/// (`k` counting the body's joints from 0).
pub(crate) fn joint_name(j: &MjcfJoint, body: &MjcfBody, k: usize) -> String {
    j.name
        .clone()
        .unwrap_or_else(|| format!("{}/joint{k}", body.name))
}

/// The Armature joint of body `body` (its pose in its parent `body.pose`): its first
/// MJCF joint, with the body's other joints [stacked](Joint::stacked) after it in
/// document order; `None` for a body without joints (welded) or a free joint below
/// another body (MuJoCo refuses those).
pub(crate) fn armature_joint(body: &MjcfBody, joints: &[MjcfJoint]) -> Option<Joint> {
    let (first, rest) = joints.split_first()?;
    let mut joint = one_joint(body, first, 0, body.pose)?;
    for (k, j) in (1..).zip(rest) {
        // A stacked joint's origin is the identity with its own `ref` undone.
        joint = joint
            .with_stacked(one_joint(body, j, k, Pose::IDENTITY)?)
            .ok()?;
    }
    Some(joint)
}

/// Body `body`'s joint `k`, `j`, as an Armature joint whose origin is `origin` with
/// the joint's `ref` undone.
fn one_joint(body: &MjcfBody, j: &MjcfJoint, k: usize, origin: Pose) -> Option<Joint> {
    let name = joint_name(j, body, k);
    let axis = DVec3::from(j.axis);
    let anchor = DVec3::from(j.pos);
    let (kind, origin) = match j.kind {
        JointType::Free => {
            if body.parent != Some(0) || k > 0 {
                return None;
            }
            (JointKind::Floating, Pose::IDENTITY)
        }
        JointType::Ball => (JointKind::Ball, origin),
        JointType::Hinge => {
            let kind = if j.range.is_some() {
                JointKind::Revolute
            } else {
                JointKind::Continuous
            };
            // T(a) R(−ref) T(−a)
            let quat = DQuat::from_axis_angle(axis, -j.qpos0[0]);
            let undo = Pose {
                pos: anchor - quat * anchor,
                quat,
            };
            (kind, origin.then(&undo))
        }
        JointType::Slide => {
            let undo = Pose {
                pos: -axis * j.qpos0[0],
                quat: DQuat::IDENTITY,
            };
            (JointKind::Prismatic, origin.then(&undo))
        }
    };
    let axis32 = if kind.uses_axis() {
        axis.as_vec3()
    } else {
        Vec3::X
    };
    let mut joint = Joint::new(name, kind, axis32)
        .ok()?
        .with_origin(super::scene::transform(&origin))
        .ok()?;
    if kind != JointKind::Floating {
        joint = joint.with_anchor(anchor.as_vec3()).ok()?;
    }
    if let (Some([lo, hi]), true) = (j.range, kind.can_have_limits()) {
        joint = joint.with_limits(lo as f32, hi as f32).ok()?;
    }
    let (p, n) = position_of_qpos(j.kind, &j.qpos0);
    joint.set_position_unchecked(&p[..n]).ok()?;
    Some(joint)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qpos_and_positions_map_both_ways() {
        let cases: [(JointType, &[f64]); 4] = [
            (JointType::Hinge, &[0.25]),
            (JointType::Slide, &[-1.5]),
            (JointType::Ball, &[0.5, 0.5, -0.5, 0.5]),
            (JointType::Free, &[1.0, 2.0, 3.0, 0.0, 0.0, 0.6, 0.8]),
        ];
        for (kind, q) in cases {
            let (p, n) = position_of_qpos(kind, q);
            assert_eq!(n, kind.nq());
            let mut back = vec![0.0; n];
            qpos_of_position(kind, &p[..n], &mut back);
            for (a, b) in back.iter().zip(q) {
                assert!((a - b).abs() < 1e-7, "{kind:?}: {back:?} vs {q:?}");
            }
        }
        // Ball w x y z → x y z w; a free joint's quaternion is normalised.
        let (p, _) = position_of_qpos(JointType::Ball, &[0.0, 1.0, 0.0, 0.0]);
        assert_eq!(&p[..4], &[1.0, 0.0, 0.0, 0.0]);
        let (p, _) = position_of_qpos(JointType::Free, &[0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0]);
        assert_eq!(&p[3..7], &[0.0, 0.0, 0.0, 1.0]);
    }
}
