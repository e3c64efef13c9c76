//! Articulated robots: joints, forward and inverse kinematics.
//!
//! * [`Joint`] is a component on a link node: fixed, revolute, continuous, prismatic,
//!   floating, planar or ball, with an origin, an anchor (the point rotations turn
//!   about, MuJoCo's joint `pos`; zero for URDF), a position, limits and an optional
//!   mimic relation. The node's local transform is `origin · T(anchor) · motion(q) ·
//!   T(−anchor)`;
//!   [`set_joint_position`], the all-or-nothing [`set_joint_positions`] (through a
//!   [`JointIndex`] of mimic followers) and [`apply_joints`] write it into the scene.
//! * A node may carry several joints composed in order (MuJoCo's bodies with two or three
//!   hinges): the [`Joint`] component is the first and holds the others as its
//!   [stacked](Joint::stacked) joints. A [`JointId`] (node, index among the node's joints)
//!   names any joint; [`set_joints`] and [`find_joint_id`] take and give it. One joint per
//!   node (URDF) is `JointId::from(node)` and stays on the node setters' fast path.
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
pub mod joint_control;
mod joint_id;
mod joint_index;
mod mimic;
mod robot;

pub use error::KinematicsError;
pub use ik::{Chain, IkOptions, IkResult, IkTarget, Jacobian};
pub use joint::{Joint, JointKind, Limits, Mimic, motion, pivot, plane_basis};
pub use joint_id::{JointId, find_joint_id, get_joint, joint_ids, set_joints};
pub use joint_index::{JointIndex, set_joint_positions};
pub use robot::{JointInfo, LinkInfo, Robot, RobotMimic};

use armature_scenegraph::{NodeId, Scene};

/// The node carrying the joint named `name` (the first in slot order), stacked joints
/// included: [`find_joint_id`] says which of the node's joints it is.
pub fn find_joint(scene: &Scene, name: &str) -> Option<NodeId> {
    find_joint_id(scene, name).map(|id| id.node)
}

/// The names of the joints a user can set (movable and not mimic joints, which follow
/// their leaders), sorted: what messages list when a name is not one of them.
pub fn settable_joint_names(scene: &Scene) -> Vec<&str> {
    let mut names: Vec<&str> = joint_ids(scene)
        .filter(|(_, j)| j.kind().is_movable() && j.mimic().is_none())
        .map(|(_, j)| j.name())
        .collect();
    names.sort_unstable();
    names
}

/// Why `name` cannot be set, for a message: `"the scene has no joint named …
/// (movable joints: a, b)"`, or that it has no movable joint at all, or that `name` is
/// fixed, or a mimic joint following the joint named as the one to set instead.
///
/// ```
/// use armature_kinematics::{Joint, unsettable_joint};
/// use armature_scenegraph::{Scene, Transform};
/// let mut scene = Scene::new();
/// let a = scene.spawn(None, Transform::IDENTITY)?;
/// scene.insert(a, Joint::revolute("elbow", glam::Vec3::Z, -1.0, 1.0)?)?;
/// let b = scene.spawn(Some(a), Transform::IDENTITY)?;
/// scene.insert(b, Joint::revolute("finger", glam::Vec3::Z, -1.0, 1.0)?.with_mimic(a, 1.0, 0.0)?)?;
/// assert_eq!(unsettable_joint(&scene, "wrist"), "the scene has no joint named \"wrist\" (movable joints: elbow)");
/// assert_eq!(unsettable_joint(&scene, "finger"), "joint \"finger\" mimics \"elbow\" and follows it: set \"elbow\" instead");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn unsettable_joint(scene: &Scene, name: &str) -> String {
    if let Some(id) = find_joint_id(scene, name)
        && let Ok(joint) = get_joint(scene, id)
    {
        if let Some(m) = joint.mimic() {
            return match scene.get::<Joint>(m.leader).ok().map(Joint::name) {
                Some(l) => format!("joint {name:?} mimics {l:?} and follows it: set {l:?} instead"),
                None => format!("joint {name:?} is a mimic joint: set the joint it follows"),
            };
        }
        if !joint.kind().is_movable() {
            return format!("joint {name:?} is fixed: it has no position to set");
        }
    }
    let names = settable_joint_names(scene);
    if names.is_empty() {
        return format!("the scene has no joint named {name:?} (it has no movable joints)");
    }
    format!(
        "the scene has no joint named {name:?} (movable joints: {})",
        names.join(", ")
    )
}

/// Writes every joint node's local transform from its joint (`origin · motion(q)`),
/// updating mimic joints' positions from their leaders first (chains folded in linear
/// time). Loaders call it after building a robot; returns how many nodes were written.
/// Checked before anything is written: on error the scene is unchanged.
pub fn apply_joints(scene: &mut Scene) -> Result<usize, KinematicsError> {
    JointIndex::new(scene)?.apply_all(scene)
}

/// Sets one joint's position (checked against its limits, see [`Joint::set_position`]) and
/// writes its node's local transform, and those of the joints that mimic it. Call
/// [`Scene::update`] afterwards for world matrices. On error nothing changes.
///
/// A joint that no mimic joint follows is written directly (one scan of the joint
/// components to find that out, no allocation); otherwise the call builds a
/// [`JointIndex`]. To set many joints, use [`set_joint_positions`] or keep a
/// [`JointIndex`].
///
/// # Errors
/// A scene error for a stale node or one without a [`Joint`];
/// [`KinematicsError::BadMimic`] for a mimic joint (set its leader), or for broken mimic
/// relations among the joints that follow it; the value errors of
/// [`Joint::set_position`].
pub fn set_joint_position(
    scene: &mut Scene,
    node: NodeId,
    q: &[f32],
) -> Result<(), KinematicsError> {
    let followed = scene
        .iter::<Joint>()
        .any(|(_, j)| j.mimic().is_some_and(|m| m.leader == node));
    if followed {
        return set_joint_positions(scene, &[(node, q)]);
    }
    let joint = scene.get::<Joint>(node)?;
    if let Some(m) = joint.mimic() {
        let leader = scene.get::<Joint>(m.leader).ok().map(Joint::name);
        return Err(KinematicsError::mimic_is_not_set(joint.name(), leader));
    }
    let position = joint.checked_position(q)?;
    let local = joint.local_transform_at(&position);
    if !joint_index::is_finite(&local) {
        return Err(joint_index::overflow(joint, &position));
    }
    // The position is stored only once the local is in (`set_local` checks before it
    // writes), so a refusal changes nothing.
    scene.set_local(node, local)?;
    scene.get_mut::<Joint>(node)?.store_position(position);
    Ok(())
}
