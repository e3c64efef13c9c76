//! Articulated robots: joints, forward and inverse kinematics.
//!
//! * [`Joint`] is a component on a link node: fixed, revolute, continuous, prismatic,
//!   floating or planar, with an origin, a position, limits and an optional mimic
//!   relation. The node's local transform is `origin · motion(q)`;
//!   [`set_joint_position`] and [`apply_joints`] write it into the scene.
//! * [`Robot`] is a kinematic view of a subtree: its movable joints in a stable order, one
//!   position vector, and forward kinematics over a flat parent-before-child array, fast
//!   enough for control loops (no scene update, no hashing).
//! * [`Chain`], [`Robot::solve_ik`] and [`Robot::jacobian`] solve inverse kinematics by
//!   damped least squares; [`Robot::solve_ccd`] is the cyclic-coordinate-descent
//!   alternative.
//!
//! ```
//! use armature_kinematics::{IkOptions, IkTarget, Joint, Robot};
//! use armature_scenegraph::{Scene, Transform};
//! use glam::Vec3;
//!
//! // A planar two-link arm: two revolute joints about z, links of length 1.
//! let mut scene = Scene::new();
//! let base = scene.spawn_named("base", None, Transform::IDENTITY)?;
//! let l1 = scene.spawn_named("link1", Some(base), Transform::IDENTITY)?;
//! scene.insert(l1, Joint::revolute("j1", Vec3::Z, -3.0, 3.0)?)?;
//! let l2 = scene.spawn_named("link2", Some(l1), Transform::IDENTITY)?;
//! scene.insert(l2, Joint::revolute("j2", Vec3::Z, -3.0, 3.0)?
//!     .with_origin(Transform::from_translation(Vec3::X))?)?;
//! let tip = scene.spawn_named("tip", Some(l2), Transform::from_translation(Vec3::X))?;
//!
//! let mut robot = Robot::from_scene(&scene, base)?;
//! let chain = robot.chain_by_name("base", "tip")?;
//! let result = robot.solve_ik(&chain, IkTarget::Position(Vec3::new(1.0, 1.0, 0.0)), &IkOptions::default())?;
//! assert!(result.converged);
//! robot.apply(&mut scene)?;
//! scene.update();
//! assert!(scene.world(tip)?.translation.abs_diff_eq(glam::Vec3A::new(1.0, 1.0, 0.0), 1e-4));
//! # Ok::<(), armature_kinematics::KinematicsError>(())
//! ```

mod error;
mod ik;
mod joint;
mod robot;

pub use error::KinematicsError;
pub use ik::{Chain, IkOptions, IkResult, IkTarget, Jacobian};
pub use joint::{Joint, JointKind, Limits, Mimic, motion, plane_basis};
pub use robot::{JointInfo, LinkInfo, Robot, RobotMimic};

use armature_scenegraph::{NodeId, Scene};

/// The node carrying the joint named `name` (the first in slot order).
pub fn find_joint(scene: &Scene, name: &str) -> Option<NodeId> {
    scene
        .iter::<Joint>()
        .find(|(_, j)| j.name() == name)
        .map(|(id, _)| id)
}

/// The position of a mimic joint from its leader's component (following chains of
/// mimic joints), or the joint's own position.
fn resolved_position(scene: &Scene, node: NodeId) -> Result<Vec<f32>, KinematicsError> {
    let joint = scene.get::<Joint>(node)?;
    let Some(mut m) = joint.mimic() else {
        return Ok(joint.position().to_vec());
    };
    let (mut mult, mut off) = (m.multiplier, m.offset);
    for _ in 0..=scene.node_count() {
        let leader = scene
            .get::<Joint>(m.leader)
            .map_err(|_| KinematicsError::BadMimic {
                joint: joint.name().to_owned(),
                reason: format!("its leader (node {}) has no joint component", m.leader),
            })?;
        if leader.kind().position_len() != 1 {
            return Err(KinematicsError::BadMimic {
                joint: joint.name().to_owned(),
                reason: format!(
                    "its leader {:?} is a {} joint, not a 1-DoF one",
                    leader.name(),
                    leader.kind()
                ),
            });
        }
        match leader.mimic() {
            None => return Ok(vec![mult * leader.value() + off]),
            Some(next) => {
                off += mult * next.offset;
                mult *= next.multiplier;
                m = next;
            }
        }
    }
    Err(KinematicsError::BadMimic {
        joint: joint.name().to_owned(),
        reason: "the mimic relations form a cycle".to_owned(),
    })
}

/// Writes every joint node's local transform from its joint (`origin · motion(q)`),
/// updating mimic joints' positions from their leaders first. Loaders call it after
/// building a robot; returns how many nodes were written. Checked before anything is
/// written: on error the scene is unchanged.
pub fn apply_joints(scene: &mut Scene) -> Result<usize, KinematicsError> {
    let nodes: Vec<NodeId> = scene.iter::<Joint>().map(|(id, _)| id).collect();
    let mut writes = Vec::with_capacity(nodes.len());
    for &node in &nodes {
        let mut joint = scene.get::<Joint>(node)?.clone();
        if joint.mimic().is_some() {
            let q = resolved_position(scene, node)?;
            joint.set_position_unchecked(&q)?;
        }
        let local = joint.local_transform().validated()?;
        writes.push((node, joint, local));
    }
    let n = writes.len();
    for (node, joint, local) in writes {
        scene.set_local(node, local)?;
        *scene.get_mut::<Joint>(node)? = joint;
    }
    Ok(n)
}

/// Sets a joint's position (checked against its limits, see [`Joint::set_position`]) and
/// writes its node's local transform, and those of the joints that mimic it. Call
/// [`Scene::update`] afterwards for world matrices. On error nothing changes.
pub fn set_joint_position(
    scene: &mut Scene,
    node: NodeId,
    q: &[f32],
) -> Result<(), KinematicsError> {
    let mut joint = scene.get::<Joint>(node)?.clone();
    if joint.mimic().is_some() {
        return Err(KinematicsError::BadMimic {
            joint: joint.name().to_owned(),
            reason: "a mimic joint follows its leader; set the leader instead".to_owned(),
        });
    }
    joint.set_position(q)?;
    let local = joint.local_transform().validated()?;
    let old = scene.get::<Joint>(node)?.clone();
    *scene.get_mut::<Joint>(node)? = joint;
    // Followers (direct or through other mimic joints).
    let followers: Vec<NodeId> = scene
        .iter::<Joint>()
        .filter(|(_, j)| j.mimic().is_some())
        .map(|(id, _)| id)
        .filter(|&id| depends_on(scene, id, node))
        .collect();
    let mut writes = vec![(node, None, local)];
    for f in followers {
        let step = resolved_position(scene, f).and_then(|p| {
            let mut fj = scene.get::<Joint>(f)?.clone();
            fj.set_position_unchecked(&p)?;
            let l = fj.local_transform().validated()?;
            Ok((fj, l))
        });
        match step {
            Ok((fj, l)) => writes.push((f, Some(fj), l)),
            Err(e) => {
                *scene.get_mut::<Joint>(node)? = old;
                return Err(e);
            }
        }
    }
    for (n, j, l) in writes {
        if let Some(j) = j {
            *scene.get_mut::<Joint>(n)? = j;
        }
        scene.set_local(n, l)?;
    }
    Ok(())
}

fn depends_on(scene: &Scene, follower: NodeId, leader: NodeId) -> bool {
    let mut cur = follower;
    for _ in 0..=scene.node_count() {
        match scene.get::<Joint>(cur).ok().and_then(Joint::mimic) {
            Some(m) if m.leader == leader => return true,
            Some(m) => cur = m.leader,
            None => return false,
        }
    }
    false
}
