//! Setting joint positions through the scene: [`JointIndex`], an index of a scene's joints
//! and of the mimic joints following each independent one, and the all-or-nothing bulk
//! setter [`JointIndex::set_joint_positions`].

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use armature_scenegraph::{NodeId, Scene, Transform};

use crate::KinematicsError;
use crate::joint::{Joint, Mimic};
use crate::mimic::{self, Relation};

/// The joints of a scene, with every mimic chain folded and, per independent joint, the
/// list of joints that follow it (directly or through other mimic joints).
///
/// Setting joints then costs one pass over the scene's joint components (no lookups, no
/// chain walks) plus the joints written and their followers. Like a
/// [`Robot`](crate::Robot), the index is a snapshot of the scene's mimic structure; unlike
/// it, it checks that snapshot on every call: after a [`Joint`] component was inserted,
/// removed or re-wired (another mimic relation) the setters refuse with
/// [`KinematicsError::StaleJointIndex`] and change nothing — build a new index then.
/// Positions may change freely.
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
    slot: HashMap<NodeId, u32, BuildHasherDefault<IdHasher>>,
    /// Per joint: its own mimic relation as the scene held it (to notice re-wiring).
    direct: Vec<Option<Mimic>>,
    /// Per joint: its relation to an independent joint, chains folded.
    folded: Vec<Option<Relation>>,
    /// Followers of joint `i`: `followers[follower_start[i]..follower_start[i + 1]]`.
    follower_start: Vec<u32>,
    followers: Vec<u32>,
    /// Per joint: its node's dense propagation index in the order of `generation`
    /// (`u32::MAX`: not propagated then), for the scene's bulk pose writer.
    dense: Vec<u32>,
    generation: u64,
}

/// One checked write: the joint's slot in the index, its new position, its node's local.
type Write = (u32, [f32; 7], Transform);

impl JointIndex {
    /// Indexes the scene's [`Joint`] components (one pass), folding mimic chains in linear
    /// time.
    ///
    /// # Errors
    /// [`KinematicsError::BadMimic`] for a mimic joint whose leader has no joint component
    /// or is not a 1-DoF joint, or for mimic relations forming a cycle.
    pub fn new(scene: &Scene) -> Result<JointIndex, KinematicsError> {
        let joints: Vec<(NodeId, &Joint)> = scene.iter::<Joint>().collect();
        let nodes: Vec<NodeId> = joints.iter().map(|&(n, _)| n).collect();
        let mut slot = HashMap::with_capacity_and_hasher(nodes.len(), Default::default());
        slot.extend(nodes.iter().enumerate().map(|(i, &n)| (n, i as u32)));
        let direct: Vec<Option<Mimic>> = joints.iter().map(|(_, j)| j.mimic()).collect();
        let mut relations = Vec::with_capacity(joints.len());
        for &(_, joint) in &joints {
            relations.push(match joint.mimic() {
                None => None,
                Some(m) => Some(Relation {
                    leader: leader_slot(&joints, &slot, joint, m.leader)?,
                    multiplier: m.multiplier,
                    offset: m.offset,
                }),
            });
        }
        let folded = mimic::fold(&relations).map_err(|at| KinematicsError::BadMimic {
            joint: joints[at].1.name().to_owned(),
            reason: "the mimic relations form a cycle".to_owned(),
        })?;
        let (follower_start, followers) = follower_lists(&folded);
        let mut index = JointIndex {
            scene: scene.instance_id(),
            nodes,
            slot,
            direct,
            folded,
            follower_start,
            followers,
            dense: Vec::new(),
            generation: 0,
        };
        index.refresh_dense(scene);
        Ok(index)
    }

    /// Reads the joint nodes' dense propagation indices again (after a topology change and
    /// an update). The setters write joint locals through the scene's bulk
    /// [`PoseWriter`](armature_scenegraph::PoseWriter) while the scene's
    /// [order generation](Scene::order_generation) is the one recorded here, and through
    /// [`Scene::set_local`] (the same result, slower) otherwise.
    pub fn refresh_dense(&mut self, scene: &Scene) {
        let frame = scene.frame();
        self.dense.clear();
        self.dense.extend(self.nodes.iter().map(|&n| {
            frame
                .index_of(n)
                .and_then(|i| u32::try_from(i).ok())
                .unwrap_or(u32::MAX)
        }));
        self.generation = scene.order_generation();
    }

    /// The joints following `leader` (directly or through other mimic joints); none for a
    /// node the index does not know or a mimic joint.
    pub fn followers(&self, leader: NodeId) -> impl Iterator<Item = NodeId> + '_ {
        let list = match self.slot.get(&leader) {
            Some(&i) => self.followers_of(i as usize),
            None => &[],
        };
        list.iter().map(|&f| self.nodes[f as usize])
    }

    fn followers_of(&self, i: usize) -> &[u32] {
        &self.followers[self.follower_start[i] as usize..self.follower_start[i + 1] as usize]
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
    /// [`KinematicsError::StaleJointIndex`] when the scene's joints no longer match the
    /// index.
    pub fn set_joint_positions(
        &self,
        scene: &mut Scene,
        values: &[(NodeId, &[f32])],
    ) -> Result<(), KinematicsError> {
        let joints = self.joints(scene)?;
        let mut writes = Vec::with_capacity(values.len() + self.followers.len());
        for &(node, q) in values {
            let Some(&i) = self.slot.get(&node) else {
                // Not a joint node: let the scene say why (stale id, no joint component).
                scene.get::<Joint>(node)?;
                return Err(KinematicsError::StaleJointIndex(format!(
                    "node {node} has a joint the index does not know"
                )));
            };
            let joint = joints[i as usize];
            if joint.mimic().is_some() {
                return Err(KinematicsError::BadMimic {
                    joint: joint.name().to_owned(),
                    reason: "a mimic joint follows its leader; set the leader instead".to_owned(),
                });
            }
            let position = joint.checked_position(q)?;
            push_local(&mut writes, joint, i, position)?;
            for &f in self.followers_of(i as usize) {
                self.push_follower(&mut writes, &joints, f, position[0])?;
            }
        }
        drop(joints);
        self.write(scene, &writes)
    }

    /// Writes every joint node's local transform from its joint (`origin · motion(q)`), a
    /// mimic joint's position from its independent leader first; returns how many nodes
    /// were written. Checked before anything is written.
    ///
    /// # Errors
    /// [`KinematicsError::StaleJointIndex`] as [`JointIndex::set_joint_positions`]; a NaN
    /// position.
    pub fn apply_all(&self, scene: &mut Scene) -> Result<usize, KinematicsError> {
        let joints = self.joints(scene)?;
        let mut writes = Vec::with_capacity(joints.len());
        for (i, joint) in joints.iter().enumerate() {
            match self.folded[i] {
                Some(r) => {
                    let leader = joints[r.leader].value();
                    self.push_follower(&mut writes, &joints, i as u32, leader)?;
                }
                None => {
                    let mut position = [0.0; 7];
                    position[..joint.position().len()].copy_from_slice(joint.position());
                    push_local(&mut writes, joint, i as u32, position)?;
                }
            }
        }
        drop(joints);
        self.write(scene, &writes)?;
        Ok(writes.len())
    }

    /// The scene's joints in index order, after checking that they are the ones indexed
    /// (same nodes, same mimic relations): one pass over the component map.
    fn joints<'s>(&self, scene: &'s Scene) -> Result<Vec<&'s Joint>, KinematicsError> {
        if scene.instance_id() != self.scene {
            return Err(KinematicsError::StaleJointIndex(
                "it was built for another scene".to_owned(),
            ));
        }
        let mut it = scene.iter::<Joint>();
        let mut out = Vec::with_capacity(self.nodes.len());
        for (i, &node) in self.nodes.iter().enumerate() {
            match it.next() {
                Some((id, j)) if id == node && j.mimic() == self.direct[i] => out.push(j),
                Some((id, j)) if id == node => {
                    return Err(KinematicsError::StaleJointIndex(format!(
                        "the mimic relation of joint {:?} changed",
                        j.name()
                    )));
                }
                _ => {
                    return Err(KinematicsError::StaleJointIndex(
                        "joints were removed from the scene".to_owned(),
                    ));
                }
            }
        }
        if it.next().is_some() {
            return Err(KinematicsError::StaleJointIndex(
                "joints were added to the scene".to_owned(),
            ));
        }
        Ok(out)
    }

    /// Pushes the write for follower `f` when its independent leader is set to
    /// `leader_value`.
    fn push_follower(
        &self,
        writes: &mut Vec<Write>,
        joints: &[&Joint],
        f: u32,
        leader_value: f32,
    ) -> Result<(), KinematicsError> {
        let joint = joints[f as usize];
        let mut position = [0.0; 7];
        if let Some(r) = self.folded[f as usize] {
            position[0] = r.multiplier * leader_value + r.offset;
        }
        push_local(writes, joint, f, position)
    }

    /// Stores checked writes: joint positions in one pass over the component map, then
    /// the nodes' local transforms. Cannot fail for writes made by this index on an
    /// unchanged scene (the nodes are live, the transforms validated).
    fn write(&self, scene: &mut Scene, writes: &[Write]) -> Result<(), KinematicsError> {
        let mut pending: Vec<Option<[f32; 7]>> = vec![None; self.nodes.len()];
        for &(i, position, _) in writes {
            pending[i as usize] = Some(position);
        }
        for ((_, joint), p) in scene.iter_mut::<Joint>().zip(&pending) {
            if let Some(p) = p {
                joint.store_position(*p);
            }
        }
        let bulk = scene.frame().is_complete() && scene.order_generation() == self.generation;
        let mut rest = writes;
        if bulk && let Some(mut writer) = scene.pose_writer(self.generation) {
            // TRS locals by dense index, in order, up to the first one the writer cannot
            // take (a matrix local, an unpropagated node); the rest through set_local, so
            // a node written twice still gets its last value.
            let mut done = 0;
            for &(i, _, local) in writes {
                let dense = self.dense[i as usize];
                match local {
                    Transform::Trs {
                        translation,
                        rotation,
                        scale,
                    } if dense != u32::MAX => {
                        writer.set(dense as usize, translation, rotation, scale)?
                    }
                    _ => break,
                }
                done += 1;
            }
            rest = &writes[done..];
        }
        for &(i, _, local) in rest {
            scene.set_local(self.nodes[i as usize], local)?;
        }
        Ok(())
    }
}

/// Pushes joint slot `i`'s write: `position` and the joint's local transform there, which
/// [`Scene::set_local`] will accept: the joint's origin was validated when it was set and
/// the motion of finite values is a unit rotation, so only finiteness (an overflow of a
/// huge value) is left to check — cheaper than a second [`Transform::validated`] before
/// the scene's own. Built in place: moving the 112-byte write through `Result`s cost more
/// than computing it.
#[inline]
fn push_local(
    writes: &mut Vec<Write>,
    joint: &Joint,
    i: u32,
    position: [f32; 7],
) -> Result<(), KinematicsError> {
    let local = joint.local_transform_at(&position);
    if !is_finite(&local) {
        return Err(overflow(joint, &position));
    }
    writes.push((i, position, local));
    Ok(())
}

/// Every number of `local` is finite (a joint position can overflow its transform).
pub(crate) fn is_finite(local: &Transform) -> bool {
    match local {
        Transform::Trs {
            translation,
            rotation,
            scale,
        } => translation.is_finite() & rotation.is_finite() & scale.is_finite(),
        Transform::Matrix(m) => m.is_finite(),
    }
}

#[cold]
#[inline(never)]
pub(crate) fn overflow(joint: &Joint, position: &[f32; 7]) -> KinematicsError {
    KinematicsError::BadPosition {
        joint: joint.name().to_owned(),
        values: position[..joint.kind().position_len()].to_vec(),
        reason: "the position overflows the joint's transform to infinity",
    }
}

/// The index of a mimic joint's leader, which must be a 1-DoF joint.
fn leader_slot(
    joints: &[(NodeId, &Joint)],
    slot: &HashMap<NodeId, u32, BuildHasherDefault<IdHasher>>,
    joint: &Joint,
    leader: NodeId,
) -> Result<usize, KinematicsError> {
    let bad = |reason: String| KinematicsError::BadMimic {
        joint: joint.name().to_owned(),
        reason,
    };
    let Some(&i) = slot.get(&leader) else {
        return Err(bad(format!(
            "its leader (node {leader}) has no joint component"
        )));
    };
    let l = joints[i as usize].1;
    if l.kind().position_len() != 1 {
        return Err(bad(format!(
            "its leader {:?} is a {} joint, not a 1-DoF one",
            l.name(),
            l.kind()
        )));
    }
    Ok(i as usize)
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

/// A fast hasher for node ids (small integers that are not attacker-chosen): the
/// multiply-rotate step of rustc's FxHash.
#[derive(Default, Clone, Copy)]
struct IdHasher(u64);

impl Hasher for IdHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }

    fn write_u32(&mut self, n: u32) {
        self.write_u64(n as u64);
    }

    fn write_u64(&mut self, n: u64) {
        self.0 = (self.0.rotate_left(5) ^ n).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn finish(&self) -> u64 {
        self.0
    }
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

#[cfg(test)]
mod tests {
    use armature_scenegraph::glam::{Quat, Vec3};

    use super::*;

    /// A chain of revolute joints with offsets, every third one a mimic of the previous.
    fn robot() -> (Scene, Vec<NodeId>) {
        let mut s = Scene::new();
        let mut ids: Vec<NodeId> = Vec::new();
        for k in 0..9 {
            let n = s.spawn(ids.last().copied(), Transform::IDENTITY).unwrap();
            let origin = Transform::from_trs(
                Vec3::new(0.1 * k as f32, 0.3, 0.0),
                Quat::from_rotation_x(0.2 * k as f32),
                Vec3::ONE,
            );
            let mut joint = Joint::revolute(format!("j{k}"), Vec3::Z, -2.0, 2.0)
                .unwrap()
                .with_origin(origin)
                .unwrap();
            if k % 3 == 2 {
                joint = joint.with_mimic(ids[k - 1], -0.5, 0.1).unwrap();
            }
            s.insert(n, joint).unwrap();
            ids.push(n);
        }
        s.update();
        (s, ids)
    }

    /// The bulk path (order current) and the set_local fallback (a spawn since the last
    /// update) write the same locals, and after the update the same worlds, bit for bit.
    #[test]
    fn bulk_and_fallback_joint_writes_agree() {
        let (mut bulk, a) = robot();
        let (mut each, b) = robot();
        let mut ia = JointIndex::new(&bulk).unwrap();
        let ib = JointIndex::new(&each).unwrap();
        for step in 0..4 {
            let q: Vec<[f32; 1]> = (0..9).map(|k| [0.1 * (k + step) as f32 - 0.4]).collect();
            let values = |ids: &[NodeId]| -> Vec<(NodeId, &[f32])> {
                (0..9)
                    .filter(|k| k % 3 != 2)
                    .map(|k| (ids[k], &q[k][..]))
                    .collect()
            };
            each.spawn(None, Transform::IDENTITY).unwrap(); // stale order: fallback
            ia.set_joint_positions(&mut bulk, &values(&a)).unwrap();
            ib.set_joint_positions(&mut each, &values(&b)).unwrap();
            bulk.spawn(None, Transform::IDENTITY).unwrap();
            for (&x, &y) in a.iter().zip(&b) {
                assert_eq!(bulk.local(x).unwrap(), each.local(y).unwrap());
                assert_eq!(
                    bulk.get::<Joint>(x).unwrap().position(),
                    each.get::<Joint>(y).unwrap().position()
                );
            }
            bulk.update();
            each.update();
            for (&x, &y) in a.iter().zip(&b) {
                assert_eq!(bulk.world(x).unwrap(), each.world(y).unwrap());
            }
            // The spawn rebuilt the order: read the dense indices again for the bulk path.
            ia.refresh_dense(&bulk);
        }
        // The mimic follows: j2 = −0.5 · j1 + 0.1 with j1 = 0.1 · (1 + 3) − 0.4 = 0.
        let j2 = bulk.get::<Joint>(a[2]).unwrap().value();
        assert!((j2 - 0.1).abs() < 1e-6, "{j2}");
    }
}
