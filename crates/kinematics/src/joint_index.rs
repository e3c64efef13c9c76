//! Setting joint positions through the scene: [`JointIndex`], an index of a scene's joints
//! and of the mimic joints following each independent one, and the all-or-nothing bulk
//! setter [`JointIndex::set_joint_positions`].

use std::collections::HashMap;

use armature_scenegraph::{NodeId, Scene, Transform};

use crate::KinematicsError;
use crate::joint::Joint;
use crate::mimic::{self, Relation};

/// The joints of a scene, with every mimic chain folded and, per independent joint, the
/// list of joints that follow it (directly or through other mimic joints).
///
/// Setting a joint then costs that joint and its followers: no scan of the scene's
/// joints. Like a [`Robot`](crate::Robot), the index is a snapshot of the scene's mimic
/// structure: build a new one after inserting, removing or re-wiring [`Joint`] components
/// (positions may change freely). A setter that notices a mismatch (a listed joint gone or
/// re-wired, a joint the index does not know) refuses with
/// [`KinematicsError::StaleJointIndex`] and changes nothing.
///
/// ```
/// use armature_kinematics::{Joint, JointIndex};
/// use armature_scenegraph::{Scene, Transform};
/// use glam::Vec3;
///
/// let mut scene = Scene::new();
/// let a = scene.spawn(None, Transform::IDENTITY)?;
/// let b = scene.spawn(Some(a), Transform::IDENTITY)?;
/// scene.insert(a, Joint::revolute("a", Vec3::Z, -1.0, 1.0)?)?;
/// scene.insert(b, Joint::continuous("b", Vec3::Z)?.with_mimic(a, 2.0, 0.5)?)?;
/// let index = JointIndex::new(&scene)?;
/// assert_eq!(index.followers(a).collect::<Vec<_>>(), [b]);
/// index.set_joint_positions(&mut scene, &[(a, &[0.25])])?;
/// assert_eq!(scene.get::<Joint>(b)?.value(), 1.0);
/// // All or nothing: the second value is out of limits, so the first is not written.
/// assert!(index.set_joint_positions(&mut scene, &[(a, &[0.5]), (a, &[3.0])]).is_err());
/// assert_eq!(scene.get::<Joint>(a)?.value(), 0.25);
/// # Ok::<(), armature_kinematics::KinematicsError>(())
/// ```
#[derive(Clone, Debug)]
pub struct JointIndex {
    scene: u32,
    /// Every joint node, in the scene's component order.
    nodes: Vec<NodeId>,
    slot: HashMap<NodeId, usize>,
    /// Per joint: the leader node named by its own mimic relation (to notice re-wiring).
    direct_leader: Vec<Option<NodeId>>,
    /// Per joint: its relation to an independent joint, chains folded.
    folded: Vec<Option<Relation>>,
    /// Followers of joint `i`: `followers[follower_start[i]..follower_start[i + 1]]`.
    follower_start: Vec<u32>,
    followers: Vec<u32>,
}

/// One checked write: the node, the joint position to store, the local transform.
type Write = (NodeId, [f32; 7], Transform);

impl JointIndex {
    /// Indexes the scene's [`Joint`] components, folding mimic chains in linear time.
    ///
    /// # Errors
    /// [`KinematicsError::BadMimic`] for a mimic joint whose leader has no joint component
    /// or is not a 1-DoF joint, or for mimic relations forming a cycle.
    pub fn new(scene: &Scene) -> Result<JointIndex, KinematicsError> {
        let nodes: Vec<NodeId> = scene.iter::<Joint>().map(|(id, _)| id).collect();
        let slot: HashMap<NodeId, usize> = nodes.iter().enumerate().map(|(i, &n)| (n, i)).collect();
        let mut direct = Vec::with_capacity(nodes.len());
        let mut direct_leader = Vec::with_capacity(nodes.len());
        for &node in &nodes {
            let joint = scene.get::<Joint>(node)?;
            let relation = match joint.mimic() {
                None => None,
                Some(m) => Some(Relation {
                    leader: leader_slot(scene, &slot, joint, m.leader)?,
                    multiplier: m.multiplier,
                    offset: m.offset,
                }),
            };
            direct.push(relation);
            direct_leader.push(joint.mimic().map(|m| m.leader));
        }
        let folded = mimic::fold(&direct).map_err(|at| KinematicsError::BadMimic {
            joint: joint_name(scene, nodes[at]),
            reason: "the mimic relations form a cycle".to_owned(),
        })?;
        let (follower_start, followers) = follower_lists(&folded);
        Ok(JointIndex {
            scene: scene.instance_id(),
            nodes,
            slot,
            direct_leader,
            folded,
            follower_start,
            followers,
        })
    }

    /// The joints following `leader` (directly or through other mimic joints); none for a
    /// node the index does not know or a mimic joint.
    pub fn followers(&self, leader: NodeId) -> impl Iterator<Item = NodeId> + '_ {
        let list = match self.slot.get(&leader) {
            Some(&i) => {
                &self.followers
                    [self.follower_start[i] as usize..self.follower_start[i + 1] as usize]
            }
            None => &[],
        };
        list.iter().map(|&f| self.nodes[f as usize])
    }

    /// Sets the positions of several independent joints at once, each checked against its
    /// limits (see [`Joint::set_position`]), and writes their nodes' local transforms and
    /// those of their mimic followers. Call [`Scene::update`] afterwards for world
    /// matrices.
    ///
    /// All or nothing: every node, joint and value is checked before anything is written,
    /// so a rejected call leaves the scene exactly as it was. A node listed twice gets its
    /// last value.
    ///
    /// # Errors
    /// A scene error for a stale node or one without a [`Joint`];
    /// [`KinematicsError::BadMimic`] for a mimic joint (set its leader);
    /// [`KinematicsError::PositionLength`], [`KinematicsError::BadPosition`],
    /// [`KinematicsError::OutOfLimits`] for bad values;
    /// [`KinematicsError::StaleJointIndex`] when the scene no longer matches the index.
    pub fn set_joint_positions(
        &self,
        scene: &mut Scene,
        values: &[(NodeId, &[f32])],
    ) -> Result<(), KinematicsError> {
        let writes = self.check(scene, values)?;
        for (node, position, local) in writes {
            scene.get_mut::<Joint>(node)?.store_position(position);
            scene.set_local(node, local)?;
        }
        Ok(())
    }

    /// Writes every joint node's local transform from its joint (`origin · motion(q)`), a
    /// mimic joint's position from its independent leader first; returns how many nodes
    /// were written. Checked before anything is written.
    ///
    /// # Errors
    /// Scene errors and [`KinematicsError::StaleJointIndex`] as
    /// [`JointIndex::set_joint_positions`]; a NaN position.
    pub fn apply_all(&self, scene: &mut Scene) -> Result<usize, KinematicsError> {
        if scene.instance_id() != self.scene {
            return Err(KinematicsError::StaleJointIndex(
                "it was built for another scene".to_owned(),
            ));
        }
        let mut writes = Vec::with_capacity(self.nodes.len());
        for (i, &node) in self.nodes.iter().enumerate() {
            match self.folded[i] {
                Some(r) => {
                    let leader = scene.get::<Joint>(self.nodes[r.leader])?.value();
                    writes.push(self.follower_write(scene, i, leader)?);
                }
                None => {
                    let joint = scene.get::<Joint>(node)?;
                    if joint.mimic().is_some() {
                        return Err(stale(joint));
                    }
                    let mut position = [0.0; 7];
                    position[..joint.position().len()].copy_from_slice(joint.position());
                    let local = joint.local_transform_at(&position).validated()?;
                    writes.push((node, position, local));
                }
            }
        }
        let n = writes.len();
        for (node, position, local) in writes {
            scene.get_mut::<Joint>(node)?.store_position(position);
            scene.set_local(node, local)?;
        }
        Ok(n)
    }

    /// Every write of a [`JointIndex::set_joint_positions`] call, checked, or the first
    /// error.
    fn check(
        &self,
        scene: &Scene,
        values: &[(NodeId, &[f32])],
    ) -> Result<Vec<Write>, KinematicsError> {
        if scene.instance_id() != self.scene {
            return Err(KinematicsError::StaleJointIndex(
                "it was built for another scene".to_owned(),
            ));
        }
        let mut writes = Vec::with_capacity(values.len());
        for &(node, q) in values {
            let joint = scene.get::<Joint>(node)?;
            let Some(&i) = self.slot.get(&node) else {
                return Err(KinematicsError::StaleJointIndex(format!(
                    "joint {:?} was added after the index was built",
                    joint.name()
                )));
            };
            if joint.mimic().is_some() {
                return Err(KinematicsError::BadMimic {
                    joint: joint.name().to_owned(),
                    reason: "a mimic joint follows its leader; set the leader instead".to_owned(),
                });
            }
            if self.direct_leader[i].is_some() {
                return Err(stale(joint));
            }
            let position = joint.checked_position(q)?;
            let local = joint.local_transform_at(&position).validated()?;
            writes.push((node, position, local));
            let start = self.follower_start[i] as usize;
            let end = self.follower_start[i + 1] as usize;
            for &f in &self.followers[start..end] {
                writes.push(self.follower_write(scene, f as usize, position[0])?);
            }
        }
        Ok(writes)
    }

    /// The write for follower `f` when its independent leader is set to `leader_value`.
    fn follower_write(
        &self,
        scene: &Scene,
        f: usize,
        leader_value: f32,
    ) -> Result<Write, KinematicsError> {
        let node = self.nodes[f];
        let joint = scene.get::<Joint>(node).map_err(|_| {
            KinematicsError::StaleJointIndex(format!("the follower node {node} lost its joint"))
        })?;
        if joint.mimic().map(|m| m.leader) != self.direct_leader[f] {
            return Err(stale(joint));
        }
        let Some(r) = self.folded[f] else {
            return Err(stale(joint));
        };
        let mut position = [0.0; 7];
        position[0] = r.multiplier * leader_value + r.offset;
        let local = joint.local_transform_at(&position).validated()?;
        Ok((node, position, local))
    }
}

fn stale(joint: &Joint) -> KinematicsError {
    KinematicsError::StaleJointIndex(format!(
        "the mimic relation of joint {:?} changed after the index was built",
        joint.name()
    ))
}

fn joint_name(scene: &Scene, node: NodeId) -> String {
    scene
        .get::<Joint>(node)
        .map(|j| j.name().to_owned())
        .unwrap_or_default()
}

/// The index of a mimic joint's leader, which must be a 1-DoF joint.
fn leader_slot(
    scene: &Scene,
    slot: &HashMap<NodeId, usize>,
    joint: &Joint,
    leader: NodeId,
) -> Result<usize, KinematicsError> {
    let bad = |reason: String| KinematicsError::BadMimic {
        joint: joint.name().to_owned(),
        reason,
    };
    let (Some(&i), Ok(l)) = (slot.get(&leader), scene.get::<Joint>(leader)) else {
        return Err(bad(format!(
            "its leader (node {leader}) has no joint component"
        )));
    };
    if l.kind().position_len() != 1 {
        return Err(bad(format!(
            "its leader {:?} is a {} joint, not a 1-DoF one",
            l.name(),
            l.kind()
        )));
    }
    Ok(i)
}

/// Per independent joint, the joints that follow it (a compressed adjacency list).
fn follower_lists(folded: &[Option<Relation>]) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; folded.len() + 1];
    for r in folded.iter().flatten() {
        start[r.leader + 1] += 1;
    }
    for i in 0..folded.len() {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut list = vec![0u32; start[folded.len()] as usize];
    for (f, r) in folded.iter().enumerate() {
        if let Some(r) = r {
            list[fill[r.leader] as usize] = f as u32;
            fill[r.leader] += 1;
        }
    }
    (start, list)
}

/// Sets several joints through a fresh [`JointIndex`] (one pass over the scene's joints):
/// see [`JointIndex::set_joint_positions`]. Build the index once and keep it when setting
/// joints every frame.
///
/// # Errors
/// As [`JointIndex::new`] and [`JointIndex::set_joint_positions`]; on error the scene is
/// unchanged.
pub fn set_joint_positions(
    scene: &mut Scene,
    values: &[(NodeId, &[f32])],
) -> Result<(), KinematicsError> {
    JointIndex::new(scene)?.set_joint_positions(scene, values)
}
