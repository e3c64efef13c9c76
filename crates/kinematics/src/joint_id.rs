//! [`JointId`]: one joint of a scene, its node and its place among the node's joints, and
//! the setters that take it ([`set_joints`], [`JointIndex::set_joints`]).
//!
//! A node usually carries one joint (URDF: always), and then its id is `(node, 0)` —
//! `JointId::from(node)` — and the node-based setters ([`set_joint_positions`] and
//! [`JointIndex::set_joint_positions`]) are the same thing, on the same fast path. A node
//! may also carry [stacked](Joint::stacked) joints (MuJoCo's bodies with several joints):
//! its joint `k` is `(node, k)`, the component's k-th stacked joint.

use armature_scenegraph::{NodeId, Scene};

use crate::{Joint, JointIndex, KinematicsError, set_joint_positions};

/// One joint of a scene: the node carrying it and its index among the node's joints (0
/// for the node's [`Joint`] component itself, `k` for its k-th
/// [stacked](Joint::stacked) joint).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct JointId {
    /// The node carrying the joint.
    pub node: NodeId,
    /// Its place among the node's joints ([`Joint::joint`]).
    pub index: usize,
}

impl JointId {
    /// The `index`-th joint of `node`.
    pub fn new(node: NodeId, index: usize) -> JointId {
        JointId { node, index }
    }
}

impl From<NodeId> for JointId {
    /// The node's first (for URDF: only) joint.
    fn from(node: NodeId) -> JointId {
        JointId { node, index: 0 }
    }
}

impl std::fmt::Display for JointId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "joint #{} of node {}", self.index, self.node)
    }
}

/// Every joint of the scene with its id: the joint components in slot order, each
/// followed by its stacked joints.
pub fn joint_ids(scene: &Scene) -> impl Iterator<Item = (JointId, &Joint)> + '_ {
    scene.iter::<Joint>().flat_map(|(node, j)| {
        j.joints()
            .enumerate()
            .map(move |(index, j)| (JointId { node, index }, j))
    })
}

/// The joint named `name` (the first in [`joint_ids`] order), stacked joints included.
pub fn find_joint_id(scene: &Scene, name: &str) -> Option<JointId> {
    joint_ids(scene)
        .find(|(_, j)| j.name() == name)
        .map(|(id, _)| id)
}

/// The joint `id` names, or why there is none (a stale node, no joint component, an
/// index past the node's joints).
///
/// # Errors
/// A scene error, or [`KinematicsError::NoStackedJoint`].
pub fn get_joint(scene: &Scene, id: JointId) -> Result<&Joint, KinematicsError> {
    let first = scene.get::<Joint>(id.node)?;
    first.stacked_err(id.index)?;
    first
        .joint(id.index)
        .ok_or_else(|| KinematicsError::UnknownJoint(id.to_string()))
}

/// Sets several joints by id at once, each checked against its limits, and writes their
/// nodes' local transforms (and those of the mimic joints following a node's first
/// joint); call [`Scene::update`] afterwards. All or nothing, as
/// [`set_joint_positions`], which it is when every id is a node's first joint.
///
/// ```
/// use armature_kinematics::{Joint, JointId, set_joints};
/// use armature_scenegraph::{Scene, Transform};
/// use glam::Vec3;
///
/// let mut scene = Scene::new();
/// let hip = scene.spawn(None, Transform::IDENTITY)?;
/// scene.insert(hip, Joint::revolute("hip_x", Vec3::X, -1.0, 1.0)?
///     .with_stacked(Joint::revolute("hip_z", Vec3::Z, -1.0, 1.0)?)?)?;
/// set_joints(&mut scene, &[(JointId::new(hip, 1), &[0.5])])?;
/// assert_eq!(scene.get::<Joint>(hip)?.joint(1).unwrap().value(), 0.5);
/// // Out of limits: refused, nothing changes.
/// assert!(set_joints(&mut scene, &[(JointId::new(hip, 0), &[0.2]), (JointId::new(hip, 1), &[2.0])]).is_err());
/// assert_eq!(scene.get::<Joint>(hip)?.value(), 0.0);
/// # Ok::<(), armature_kinematics::KinematicsError>(())
/// ```
///
/// # Errors
/// As [`set_joint_positions`], and [`KinematicsError::NoStackedJoint`] for an index past
/// a node's joints.
pub fn set_joints(scene: &mut Scene, values: &[(JointId, &[f32])]) -> Result<(), KinematicsError> {
    if values.iter().all(|(id, _)| id.index == 0) {
        let by_node: Vec<(NodeId, &[f32])> = values.iter().map(|&(id, q)| (id.node, q)).collect();
        return set_joint_positions(scene, &by_node);
    }
    JointIndex::new(scene)?.set_joints(scene, values)
}

impl JointIndex {
    /// Sets several joints by id at once (see [`set_joints`]): the nodes' first joints
    /// through [`JointIndex::set_joint_positions`], the stacked joints on copies of their
    /// nodes' components, everything checked in the order of `values` before anything
    /// is written.
    ///
    /// # Errors
    /// As [`set_joints`].
    pub fn set_joints(
        &self,
        scene: &mut Scene,
        values: &[(JointId, &[f32])],
    ) -> Result<(), KinematicsError> {
        // The nodes with stacked joints written, each as it will be stored.
        let mut stacked: Vec<(NodeId, Joint)> = Vec::new();
        let mut first: Vec<(NodeId, &[f32])> = Vec::new();
        for &(id, q) in values {
            let joint = scene.get::<Joint>(id.node)?;
            joint.stacked_err(id.index)?;
            let at = stacked.iter().position(|(n, _)| *n == id.node);
            if id.index == 0 {
                first.push((id.node, q));
                match at {
                    Some(k) => stacked[k].1.set_position_of(0, q)?,
                    // Checked as the node setter will (its error, in this order).
                    None if joint.joint_count() == 1 => {
                        if let Some(m) = joint.mimic() {
                            let leader = scene.get::<Joint>(m.leader).ok().map(Joint::name);
                            return Err(KinematicsError::mimic_is_not_set(joint.name(), leader));
                        }
                        joint.checked_position(q)?;
                    }
                    None => {
                        let mut copy = joint.clone();
                        copy.set_position_of(0, q)?;
                        stacked.push((id.node, copy));
                    }
                }
                continue;
            }
            match at {
                Some(k) => stacked[k].1.set_position_of(id.index, q)?,
                None => {
                    let mut copy = joint.clone();
                    copy.set_position_of(id.index, q)?;
                    stacked.push((id.node, copy));
                }
            }
        }
        let mut locals = Vec::with_capacity(stacked.len());
        for (_, joint) in &stacked {
            locals.push(joint.local_transform().validated()?);
        }
        if !first.is_empty() {
            self.set_joint_positions(scene, &first)?;
        }
        for ((node, joint), local) in stacked.into_iter().zip(locals) {
            scene.set_local(node, local)?;
            *scene.get_mut::<Joint>(node)? = joint;
        }
        Ok(())
    }
}
