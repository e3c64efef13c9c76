//! Setting joint positions through the scene: [`JointIndex`], an index of a scene's joints
//! and of the mimic joints following each independent one, and the all-or-nothing bulk
//! setters [`JointIndex::set_joint_positions`] (by node) and
//! [`JointIndex::set_all_positions`] (every independent joint, in the index's order).
//!
//! A call runs in two phases. The check reads the scene only: one pass over the joint
//! components in the index's order checks that they are still the ones indexed, checks each
//! new position (length, finiteness, limits) and computes every written node's local
//! transform (mimic followers from their leaders' new values) into buffers the index keeps
//! — no allocation, no hashing (a node id finds its joint through a table indexed by the
//! id's slot). Only when everything passed does the write phase store the positions (a
//! second pass over the components) and the locals, through the scene's
//! [`PoseWriter`](armature_scenegraph::PoseWriter) in dense propagation order: on a scene
//! updated since its last change the writer propagates each local as it is written, so
//! [`Scene::update`] has little left to do. Any failure of the check hands over to a plain
//! re-check in the caller's order that builds the error (the first bad value named by
//! its joint), so the fast path never builds a message.

use std::ops::Range;
use std::sync::{Mutex, TryLockError};

use armature_scenegraph::{NodeId, NodeTable, Scene, Transform};

use crate::joint::{Joint, Mimic};
use crate::mimic::{self, Relation};
use crate::{JointId, KinematicsError};

/// The joints of a scene, with every mimic chain folded and, per independent joint, the
/// list of joints that follow it (directly or through other mimic joints).
///
/// Setting joints then costs one pass over the scene's joint components to check them (no
/// lookups, no chain walks, no allocation) plus the joints written and their followers.
/// Like a [`Robot`](crate::Robot), the index is a snapshot of the scene's mimic structure;
/// unlike it, it checks that snapshot on every call: after a [`Joint`] component was
/// inserted, removed or re-wired (another mimic relation) the setters refuse with
/// [`KinematicsError::StaleJointIndex`] and change nothing — build a new index then.
/// Positions, limits and origins may change freely, and so may the scene's hierarchy: the
/// index re-reads its joints' dense propagation indices when the
/// [order generation](armature_scenegraph::PropagatedFrame::order_generation) moved on.
///
/// The index keeps scratch buffers for the setters behind a lock that is only ever tried
/// (a call that finds them in use by another thread works on buffers of its own), so the
/// setters take `&self` and an index can be shared.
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
/// // Every independent joint at once, in the index's order (here only `a`).
/// assert_eq!(index.position_len(), 1);
/// index.set_all_positions(&mut scene, &[-0.5])?;
/// assert_eq!(scene.get::<Joint>(b)?.value(), -0.5);
/// # Ok::<(), armature_kinematics::KinematicsError>(())
/// ```
#[derive(Debug)]
pub struct JointIndex {
    scene: u32,
    /// Every joint node, in the scene's component order (the index's order), found by its
    /// slot (a hit is confirmed by the whole id: stale and foreign ids miss).
    nodes: NodeTable,
    /// Per joint, what the check reads (one array: one bounds check per joint).
    entries: Vec<Entry>,
    /// Followers of joint `i`: `followers[follower_start[i]..follower_start[i + 1]]`.
    follower_start: Vec<u32>,
    followers: Vec<u32>,
    position_len: usize,
    /// The independent joints, in order.
    independent: Vec<u32>,
    /// Whether some node carries [stacked](Joint::stacked) joints (then
    /// [`JointIndex::set_all_positions`] goes through [`JointIndex::set_joints`]).
    stacked: bool,
    buffers: Mutex<Buffers>,
}

/// "None" for the `u32` tables.
const NONE: u32 = u32::MAX;

/// One joint of the index.
#[derive(Clone, Copy, Debug)]
struct Entry {
    node: NodeId,
    /// Its own mimic relation as the scene held it (to notice re-wiring).
    direct: Option<Mimic>,
    /// Its relation to an independent joint, chains folded.
    folded: Option<Relation>,
    /// Where its values start in [`JointIndex::set_all_positions`]' vector (`NONE` for a
    /// mimic or fixed joint) and how many it takes (its kind's, when indexed).
    offset: u32,
    width: u8,
}

/// One joint's part of a call.
#[derive(Clone, Copy, Debug)]
struct Slot {
    /// [`JointIndex::set_joint_positions`]: the (last) value naming the joint, or `NONE`.
    value: u32,
    /// Written by this call, with this position and local.
    written: bool,
    position: [f32; 7],
    local: Transform,
}

/// The setters' working memory, sized once (per joint) and reused by every call.
#[derive(Clone, Debug, Default)]
struct Buffers {
    /// The order generation `dense` and `by_dense` were read in (`None`: never).
    generation: Option<u64>,
    /// Per joint: its node's dense propagation index then (`NONE`: not propagated).
    dense: Vec<u32>,
    /// The propagated joints, by increasing dense index.
    by_dense: Vec<u32>,
    /// Per joint: this call's value, position and local.
    slots: Vec<Slot>,
    /// Followers placed before their leader in the index: computed after the pass.
    deferred: Vec<u32>,
}

impl Buffers {
    fn for_joints(n: usize) -> Buffers {
        Buffers {
            generation: None,
            dense: vec![NONE; n],
            by_dense: Vec::with_capacity(n),
            slots: vec![
                Slot {
                    value: NONE,
                    written: false,
                    position: [0.0; 7],
                    local: Transform::IDENTITY,
                };
                n
            ],
            deferred: Vec::new(),
        }
    }

    /// Reads the joint nodes' dense indices in the scene's current order.
    fn read_dense(&mut self, scene: &Scene, nodes: &[NodeId]) {
        self.generation = None;
        let frame = scene.frame();
        self.dense.clear();
        self.dense.extend(nodes.iter().map(|&n| {
            frame
                .index_of(n)
                .and_then(|i| u32::try_from(i).ok())
                .unwrap_or(NONE)
        }));
        self.by_dense.clear();
        self.by_dense
            .extend((0..nodes.len() as u32).filter(|&i| self.dense[i as usize] != NONE));
        let dense = &self.dense;
        self.by_dense.sort_unstable_by_key(|&i| dense[i as usize]);
        self.generation = Some(scene.frame().order_generation());
    }
}

impl Clone for JointIndex {
    fn clone(&self) -> JointIndex {
        let buffers = match self.buffers.try_lock() {
            Ok(b) => b.clone(),
            Err(TryLockError::Poisoned(p)) => p.into_inner().clone(),
            Err(TryLockError::WouldBlock) => Buffers::for_joints(self.nodes.len()),
        };
        JointIndex {
            scene: self.scene,
            nodes: self.nodes.clone(),
            entries: self.entries.clone(),
            follower_start: self.follower_start.clone(),
            followers: self.followers.clone(),
            position_len: self.position_len,
            independent: self.independent.clone(),
            stacked: self.stacked,
            buffers: Mutex::new(buffers),
        }
    }
}

/// What a setter writes: values by node, or every independent joint's in index order.
#[derive(Clone, Copy)]
enum Input<'v> {
    ByNode(&'v [(NodeId, &'v [f32])]),
    InOrder(&'v [f32]),
}

/// The fast check found something wrong; the plain re-check says what.
struct Refused;

impl JointIndex {
    /// Indexes the scene's [`Joint`] components (one pass), folding mimic chains in linear
    /// time.
    ///
    /// # Errors
    /// [`KinematicsError::BadMimic`] for a mimic joint whose leader has no joint component
    /// or is not a 1-DoF joint, or for mimic relations forming a cycle.
    pub fn new(scene: &Scene) -> Result<JointIndex, KinematicsError> {
        let joints: Vec<(NodeId, &Joint)> = scene.iter::<Joint>().collect();
        let table: NodeTable = joints.iter().map(|&(n, _)| n).collect();
        let nodes = table.ids();
        let direct: Vec<Option<Mimic>> = joints.iter().map(|(_, j)| j.mimic()).collect();
        let mut relations = Vec::with_capacity(joints.len());
        for &(_, joint) in &joints {
            relations.push(match joint.mimic() {
                None => None,
                Some(m) => Some(Relation {
                    leader: leader_slot(&joints, &table, joint, m.leader)?,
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
        let width: Vec<u8> = joints
            .iter()
            .map(|(_, j)| j.joints().map(|j| j.kind().position_len() as u8).sum())
            .collect();
        let stacked = joints.iter().any(|(_, j)| j.joint_count() > 1);
        let mut entries = Vec::with_capacity(joints.len());
        let mut independent = Vec::new();
        let mut position_len = 0;
        for (i, r) in folded.iter().enumerate() {
            let mut offset = NONE;
            if r.is_none() && width[i] > 0 {
                offset = position_len as u32;
                position_len += width[i] as usize;
                independent.push(i as u32);
            }
            entries.push(Entry {
                node: nodes[i],
                direct: direct[i],
                folded: *r,
                offset,
                width: width[i],
            });
        }
        let mut buffers = Buffers::for_joints(nodes.len());
        buffers.read_dense(scene, nodes);
        Ok(JointIndex {
            scene: scene.instance_id(),
            nodes: table,
            entries,
            follower_start,
            followers,
            position_len,
            independent,
            stacked,
            buffers: Mutex::new(buffers),
        })
    }

    /// Reads the joint nodes' dense propagation indices again. The setters do it
    /// themselves when the scene's [order generation](armature_scenegraph::PropagatedFrame::order_generation) is no
    /// longer the one last read; this only moves that work out of the next call. They
    /// write joint locals through the scene's bulk
    /// [`PoseWriter`](armature_scenegraph::PoseWriter) while the scene's order is current
    /// (no spawn, despawn or re-link since the last [`Scene::update`]), and through
    /// [`Scene::set_local`] (the same result, slower) otherwise.
    pub fn refresh_dense(&mut self, scene: &Scene) {
        let buffers = self
            .buffers
            .get_mut()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        buffers.read_dense(scene, self.nodes.ids());
    }

    /// Every joint node, in the index's order (the scene's component order when indexed).
    pub fn joints(&self) -> &[NodeId] {
        self.nodes.ids()
    }

    /// The joints [`JointIndex::set_all_positions`] sets — the independent ones that have a
    /// position (neither mimic nor fixed) — in the index's order, each with the range of
    /// its values in the vector that method takes (a node carrying
    /// [stacked](Joint::stacked) joints: all of its joints' values, in order).
    pub fn independent_joints(&self) -> impl ExactSizeIterator<Item = (NodeId, Range<usize>)> + '_ {
        self.independent.iter().map(|&i| {
            let e = &self.entries[i as usize];
            let range = e.offset as usize..e.offset as usize + e.width as usize;
            (self.nodes.ids()[i as usize], range)
        })
    }

    /// How many values [`JointIndex::set_all_positions`] takes: the position lengths of
    /// the independent joints, added up.
    pub fn position_len(&self) -> usize {
        self.position_len
    }

    /// The joints following `leader` (directly or through other mimic joints); none for a
    /// node the index does not know or a mimic joint.
    pub fn followers(&self, leader: NodeId) -> impl Iterator<Item = NodeId> + '_ {
        let list = match self.joint_of(leader) {
            Some(i) => self.followers_of(i),
            None => &[],
        };
        list.iter().map(|&f| self.nodes.ids()[f as usize])
    }

    /// The joint of `node` in the index, if it has one.
    #[inline]
    fn joint_of(&self, node: NodeId) -> Option<usize> {
        self.nodes.position(node)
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
    /// last value (both are checked).
    ///
    /// # Errors
    /// For the first bad entry of `values`: a scene error for a stale node or one without
    /// a [`Joint`]; [`KinematicsError::BadMimic`] for a mimic joint (set its leader);
    /// [`KinematicsError::PositionLength`], [`KinematicsError::BadPosition`],
    /// [`KinematicsError::OutOfLimits`] for bad values. Before those,
    /// [`KinematicsError::StaleJointIndex`] when the scene's joints no longer match the
    /// index.
    pub fn set_joint_positions(
        &self,
        scene: &mut Scene,
        values: &[(NodeId, &[f32])],
    ) -> Result<(), KinematicsError> {
        self.with_buffers(|b| {
            for slot in &mut b.slots {
                slot.value = NONE;
            }
            let mut repeated = false;
            for (k, &(node, _)) in values.iter().enumerate() {
                match self.joint_of(node) {
                    Some(i) if self.entries[i].direct.is_none() => {
                        let slot = &mut b.slots[i];
                        repeated |= slot.value != NONE;
                        slot.value = k as u32;
                    }
                    _ => return Err(self.first_error(scene, values)),
                }
            }
            if repeated {
                // The fast check sees only the last value of a joint: check them all.
                self.check_plainly(scene, values)?;
            }
            self.set(scene, b, Input::ByNode(values))
        })
    }

    /// Sets every independent joint at once: `positions` holds their values one after the
    /// other in the index's order ([`JointIndex::independent_joints`] says which joint
    /// takes which range; [`JointIndex::position_len`] values in all), each checked as
    /// [`Joint::set_position`] does. Writes the nodes' local transforms and those of every
    /// mimic joint (fixed joints, which have no position, are left as they are); call
    /// [`Scene::update`] afterwards for world matrices. The same result as
    /// [`JointIndex::set_joint_positions`] with every joint of
    /// [`JointIndex::independent_joints`] listed, without a node id to look up per joint.
    ///
    /// All or nothing, as [`JointIndex::set_joint_positions`].
    ///
    /// # Errors
    /// [`KinematicsError::PositionsLength`] when `positions` does not hold
    /// [`JointIndex::position_len`] values; [`KinematicsError::StaleJointIndex`] when the
    /// scene's joints no longer match the index (also when a joint was replaced by one of
    /// another position length); for the first bad value in order
    /// [`KinematicsError::BadPosition`] or [`KinematicsError::OutOfLimits`].
    pub fn set_all_positions(
        &self,
        scene: &mut Scene,
        positions: &[f32],
    ) -> Result<(), KinematicsError> {
        if positions.len() != self.position_len {
            return Err(KinematicsError::PositionsLength {
                expected: self.position_len,
                got: positions.len(),
            });
        }
        if self.stacked {
            return self.set_all_stacked(scene, positions);
        }
        self.with_buffers(|b| self.set(scene, b, Input::InOrder(positions)))
    }

    /// [`JointIndex::set_all_positions`] for a scene with stacked joints: every joint of
    /// every independent node through [`JointIndex::set_joints`].
    fn set_all_stacked(&self, scene: &mut Scene, positions: &[f32]) -> Result<(), KinematicsError> {
        let mut values: Vec<(JointId, &[f32])> = Vec::new();
        for (node, range) in self.independent_joints() {
            let joint = scene.get::<Joint>(node)?;
            let mut at = range.start;
            for (index, j) in joint.joints().enumerate() {
                let n = j.kind().position_len();
                let end = (at + n).min(range.end);
                values.push((JointId::new(node, index), &positions[at..end]));
                at = end;
            }
            if at != range.end {
                return Err(KinematicsError::StaleJointIndex(format!(
                    "joint {:?} takes other position values now",
                    joint.name()
                )));
            }
        }
        self.set_joints(scene, &values)
    }

    /// Writes every joint node's local transform from its joint (`origin · motion(q)`), a
    /// mimic joint's position from its independent leader first; returns how many nodes
    /// were written. Checked before anything is written.
    ///
    /// # Errors
    /// [`KinematicsError::StaleJointIndex`] as [`JointIndex::set_joint_positions`]; a NaN
    /// position.
    pub fn apply_all(&self, scene: &mut Scene) -> Result<usize, KinematicsError> {
        self.with_buffers(|b| {
            let joints = self.current_joints(scene)?;
            for (i, joint) in joints.iter().enumerate() {
                let position = match self.entries[i].folded {
                    Some(r) => follower_position(r, joints[r.leader].value()),
                    None => {
                        let mut position = [0.0; 7];
                        position[..joint.position().len()].copy_from_slice(joint.position());
                        position
                    }
                };
                let local = joint.local_transform_at(&position);
                if !is_finite(&local) {
                    return Err(overflow(joint, &position));
                }
                b.slots[i] = Slot {
                    value: NONE,
                    written: true,
                    position,
                    local,
                };
            }
            drop(joints);
            self.write(scene, b)?;
            Ok(self.nodes.len())
        })
    }

    /// Runs `f` on the index's buffers, or on fresh ones while another thread holds them.
    fn with_buffers<T>(&self, f: impl FnOnce(&mut Buffers) -> T) -> T {
        match self.buffers.try_lock() {
            Ok(mut b) => f(&mut b),
            // A panic elsewhere cannot leave them inconsistent: every call resets them.
            Err(TryLockError::Poisoned(p)) => f(&mut p.into_inner()),
            Err(TryLockError::WouldBlock) => f(&mut Buffers::for_joints(self.nodes.len())),
        }
    }

    /// The check, then (when it passed) the write.
    fn set(&self, scene: &mut Scene, b: &mut Buffers, input: Input) -> Result<(), KinematicsError> {
        if self.check(scene, b, input).is_err() {
            return Err(match input {
                Input::ByNode(values) => self.first_error(scene, values),
                Input::InOrder(positions) => self.first_error_in_order(scene, positions),
            });
        }
        self.write(scene, b)
    }

    /// The fast check: one pass over the joint components in index order, verifying they
    /// are the indexed ones and computing every written joint's position and local into
    /// `b.slots` (`written` marks them). Reads the scene only.
    fn check(&self, scene: &Scene, b: &mut Buffers, input: Input) -> Result<(), Refused> {
        if scene.instance_id() != self.scene {
            return Err(Refused);
        }
        b.deferred.clear();
        let slots = &mut b.slots[..];
        let mut joints = scene.iter::<Joint>();
        for (i, e) in self.entries.iter().enumerate() {
            let (id, joint) = joints.next().ok_or(Refused)?;
            if id != e.node || joint.mimic() != e.direct {
                return Err(Refused);
            }
            let position = match e.folded {
                None => {
                    let q = match input {
                        Input::ByNode(values) => match slots[i].value {
                            NONE => {
                                slots[i].written = false;
                                continue;
                            }
                            k => values[k as usize].1,
                        },
                        Input::InOrder(positions) => {
                            let width = e.width as usize;
                            if joint.kind().position_len() != width {
                                return Err(Refused);
                            }
                            if width == 0 {
                                // A fixed joint: nothing to set.
                                slots[i].written = false;
                                continue;
                            }
                            let start = e.offset as usize;
                            &positions[start..start + width]
                        }
                    };
                    joint.try_position(q).ok_or(Refused)?
                }
                Some(r) if r.leader < i && slots[r.leader].written => {
                    follower_position(r, slots[r.leader].position[0])
                }
                Some(r) => {
                    // Before its leader in the index: computed once the leader is.
                    let later = r.leader > i
                        && match input {
                            Input::ByNode(_) => slots[r.leader].value != NONE,
                            Input::InOrder(_) => true,
                        };
                    if later {
                        b.deferred.push(i as u32);
                    }
                    slots[i].written = false;
                    continue;
                }
            };
            put(&mut slots[i], joint, position)?;
        }
        if joints.next().is_some() {
            return Err(Refused);
        }
        for d in 0..b.deferred.len() {
            let f = b.deferred[d] as usize;
            let r = self.entries[f].folded.ok_or(Refused)?;
            if b.slots[r.leader].written {
                let joint = scene
                    .get::<Joint>(self.nodes.ids()[f])
                    .map_err(|_| Refused)?;
                let position = follower_position(r, b.slots[r.leader].position[0]);
                put(&mut b.slots[f], joint, position)?;
            }
        }
        Ok(())
    }

    /// Stores what a passed check computed: joint positions in one pass over the
    /// component map, then the nodes' locals — through the pose writer in dense order
    /// (propagated as they are written when the scene was clean), the rest (matrix locals,
    /// nodes not propagated, a stale order) through `set_local`. Cannot fail for a check
    /// made on this scene unchanged since (the nodes are live, the transforms finite).
    fn write(&self, scene: &mut Scene, b: &mut Buffers) -> Result<(), KinematicsError> {
        for ((_, joint), slot) in scene.iter_mut::<Joint>().zip(&b.slots) {
            if slot.written {
                joint.store_position(slot.position);
            }
        }
        let generation = scene.frame().order_generation();
        let current = scene.frame().is_complete();
        if current && b.generation != Some(generation) {
            b.read_dense(scene, self.nodes.ids());
        }
        // TRS locals of propagated nodes through the writer, in dense order; the rest
        // (matrix locals, nodes not propagated, everything while the order is stale)
        // through set_local.
        let mut by_writer = false;
        let mut rest = false;
        if current && let Some(mut writer) = scene.pose_writer(generation) {
            by_writer = true;
            rest = b.by_dense.len() < self.nodes.len();
            for &i in &b.by_dense {
                let slot = &b.slots[i as usize];
                if !slot.written {
                    continue;
                }
                match slot.local {
                    Transform::Trs {
                        translation,
                        rotation,
                        scale,
                    } => writer.set(b.dense[i as usize] as usize, translation, rotation, scale)?,
                    Transform::Matrix(_) => rest = true,
                }
            }
        }
        if !by_writer || rest {
            for (i, &node) in self.nodes.ids().iter().enumerate() {
                let slot = &b.slots[i];
                let by_set_local =
                    !by_writer || b.dense[i] == NONE || matches!(slot.local, Transform::Matrix(_));
                if slot.written && by_set_local {
                    scene.set_local(node, slot.local)?;
                }
            }
        }
        Ok(())
    }

    /// The scene's joints in index order, after checking that they are the ones indexed
    /// (same nodes, same mimic relations): one pass over the component map.
    fn current_joints<'s>(&self, scene: &'s Scene) -> Result<Vec<&'s Joint>, KinematicsError> {
        if scene.instance_id() != self.scene {
            return Err(KinematicsError::StaleJointIndex(
                "it was built for another scene".to_owned(),
            ));
        }
        let mut it = scene.iter::<Joint>();
        let mut out = Vec::with_capacity(self.nodes.len());
        for (i, &node) in self.nodes.ids().iter().enumerate() {
            match it.next() {
                Some((id, j)) if id == node && j.mimic() == self.entries[i].direct => out.push(j),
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

    /// The error of a refused [`JointIndex::set_joint_positions`] call.
    #[cold]
    #[inline(never)]
    fn first_error(&self, scene: &Scene, values: &[(NodeId, &[f32])]) -> KinematicsError {
        match self.check_plainly(scene, values) {
            Err(e) => e,
            // The fast check refuses exactly what this one does; should they ever
            // disagree, refusing (with nothing written) is the safe answer.
            Ok(()) => KinematicsError::StaleJointIndex(
                "the joints could not be checked against the index".to_owned(),
            ),
        }
    }

    /// The error of a refused [`JointIndex::set_all_positions`] call (of the right length).
    #[cold]
    #[inline(never)]
    fn first_error_in_order(&self, scene: &Scene, positions: &[f32]) -> KinematicsError {
        let joints = match self.current_joints(scene) {
            Ok(joints) => joints,
            Err(e) => return e,
        };
        for (joint, e) in joints.iter().zip(&self.entries) {
            let width = e.width as usize;
            if e.folded.is_none() && joint.kind().position_len() != width {
                return KinematicsError::StaleJointIndex(format!(
                    "joint {:?} takes {} position value(s) now, not {width}",
                    joint.name(),
                    joint.kind().position_len(),
                ));
            }
        }
        let values: Vec<(NodeId, &[f32])> = self
            .independent_joints()
            .map(|(node, range)| (node, &positions[range]))
            .collect();
        self.first_error(scene, &values)
    }

    /// Checks `values` one by one in their order, as the setters' contract describes, and
    /// returns the first error: the reference the fast check must agree with.
    fn check_plainly(
        &self,
        scene: &Scene,
        values: &[(NodeId, &[f32])],
    ) -> Result<(), KinematicsError> {
        let joints = self.current_joints(scene)?;
        for &(node, q) in values {
            let Some(i) = self.joint_of(node) else {
                // Not a joint node: let the scene say why (stale id, no joint component).
                scene.get::<Joint>(node)?;
                return Err(KinematicsError::StaleJointIndex(format!(
                    "node {node} has a joint the index does not know"
                )));
            };
            let joint = joints[i];
            if let Some(m) = joint.mimic() {
                let leader = self.joint_of(m.leader).map(|l| joints[l].name());
                return Err(KinematicsError::mimic_is_not_set(joint.name(), leader));
            }
            let position = joint.checked_position(q)?;
            check_local(joint, &position)?;
            for &f in self.followers_of(i) {
                let follower = joints[f as usize];
                if let Some(r) = self.entries[f as usize].folded {
                    check_local(follower, &follower_position(r, position[0]))?;
                }
            }
        }
        Ok(())
    }
}

/// A mimic joint's position when its independent leader is at `leader_value`.
#[inline]
fn follower_position(r: Relation, leader_value: f32) -> [f32; 7] {
    let mut position = [0.0; 7];
    position[0] = r.multiplier * leader_value + r.offset;
    position
}

/// Records joint `i`'s write: `position` and the joint's local transform there, which the
/// scene will accept: the joint's origin was validated when it was set and the motion of
/// finite values is a unit rotation, so only finiteness (an overflow of a huge value) is
/// left to check — cheaper than a second [`Transform::validated`] before the scene's own.
#[inline]
fn put(slot: &mut Slot, joint: &Joint, position: [f32; 7]) -> Result<(), Refused> {
    let local = joint.local_transform_at(&position);
    if !is_finite(&local) {
        return Err(Refused);
    }
    slot.written = true;
    slot.position = position;
    slot.local = local;
    Ok(())
}

/// The overflow error when the joint's local at `position` is not finite.
fn check_local(joint: &Joint, position: &[f32; 7]) -> Result<(), KinematicsError> {
    if is_finite(&joint.local_transform_at(position)) {
        Ok(())
    } else {
        Err(overflow(joint, position))
    }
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
    nodes: &NodeTable,
    joint: &Joint,
    leader: NodeId,
) -> Result<usize, KinematicsError> {
    let bad = |reason: String| KinematicsError::BadMimic {
        joint: joint.name().to_owned(),
        reason,
    };
    let Some(i) = nodes.position(leader) else {
        return Err(bad(format!(
            "its leader (node {leader}) has no joint component"
        )));
    };
    let l = joints[i].1;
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

    /// Ids the index does not hold — a despawned joint's, its slot's new tenant's, another
    /// scene's node sharing a slot — are never taken for an indexed joint (the slot table
    /// confirms the whole id): the setters refuse with the scene's own error and write
    /// nothing, and such a node has no followers.
    #[test]
    fn stale_and_foreign_ids_are_refused_by_the_slot_table() {
        let (mut s, ids) = robot();
        let index = JointIndex::new(&s).unwrap();
        let extra = s.spawn(None, Transform::IDENTITY).unwrap();
        s.despawn(extra).unwrap();
        let tenant = s.spawn(None, Transform::IDENTITY).unwrap();
        assert_eq!(
            tenant.index_and_generation().0,
            extra.index_and_generation().0
        );
        let mut other = Scene::new();
        let foreign = other.spawn(None, Transform::IDENTITY).unwrap();
        assert_eq!(
            foreign.index_and_generation().0,
            ids[0].index_and_generation().0
        );
        let before: Vec<f32> = ids
            .iter()
            .map(|&n| s.get::<Joint>(n).unwrap().value())
            .collect();
        let refused = |r: Result<(), KinematicsError>| match r {
            Err(e) => e.to_string(),
            Ok(()) => panic!("accepted"),
        };
        assert_eq!(
            refused(index.set_joint_positions(&mut s, &[(ids[0], &[0.1]), (extra, &[0.2])])),
            format!(
                "node {extra} no longer exists (it was despawned); ids of despawned nodes stay invalid"
            ),
        );
        let missing = refused(index.set_joint_positions(&mut s, &[(tenant, &[0.2])]));
        assert!(
            missing.starts_with(&format!("node {tenant} has no "))
                && missing.ends_with("Joint component"),
            "{missing}"
        );
        assert_eq!(
            refused(index.set_joint_positions(&mut s, &[(foreign, &[0.2])])),
            format!(
                "node {foreign} belongs to a different scene; use ids only with the scene that created them"
            ),
        );
        let after: Vec<f32> = ids
            .iter()
            .map(|&n| s.get::<Joint>(n).unwrap().value())
            .collect();
        assert_eq!(after, before);
        for id in [extra, tenant, foreign] {
            assert_eq!(index.followers(id).count(), 0);
        }
        assert_eq!(index.followers(ids[1]).collect::<Vec<_>>(), [ids[2]]);
        // A mimic whose leader is a despawned node: the leader is not found by its slot.
        let mut m = Scene::new();
        let gone = m.spawn(None, Transform::IDENTITY).unwrap();
        m.insert(gone, Joint::continuous("gone", Vec3::Z).unwrap())
            .unwrap();
        let follower = m.spawn(None, Transform::IDENTITY).unwrap();
        m.insert(
            follower,
            Joint::continuous("f", Vec3::Z)
                .unwrap()
                .with_mimic(gone, 1.0, 0.0)
                .unwrap(),
        )
        .unwrap();
        m.despawn(gone).unwrap();
        let reborn = m.spawn(None, Transform::IDENTITY).unwrap();
        m.insert(reborn, Joint::continuous("reborn", Vec3::Z).unwrap())
            .unwrap();
        assert_eq!(
            reborn.index_and_generation().0,
            gone.index_and_generation().0
        );
        assert_eq!(
            JointIndex::new(&m).unwrap_err().to_string(),
            format!(
                "joint \"f\": bad mimic relation: its leader (node {gone}) has no joint component"
            )
        );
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
