//! [`Robot`]: a kinematic view of a scene subtree with fast forward kinematics.

use std::collections::HashMap;

use glam::{Affine3A, Mat3A, Vec3, Vec3A};

use super::KinematicsError;
use super::joint::{Joint, JointKind, Limits, motion, pivot};
use crate::mimic::{self, Relation};
use armature_scenegraph::{NodeId, Scene, Transform};

const NONE: u32 = u32::MAX;

/// How a link's local transform depends on the positions (the hot-loop tag).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Motion {
    Fixed,
    Revolute,
    Prismatic,
    Floating,
    Planar,
    Ball,
}

/// One link of the flat, parent-before-child model that forward kinematics runs over.
#[derive(Clone, Debug)]
pub(crate) struct LinkModel {
    /// The joint origin (or the node's fixed local transform).
    pub(crate) origin: Affine3A,
    /// Revolute: `origin.matrix3 · R(axis, a) = rot_const + cos a · rot_cos + sin a · rot_sin`
    /// (Rodrigues' formula with the origin folded in).
    rot_const: Mat3A,
    rot_cos: Mat3A,
    rot_sin: Mat3A,
    /// Prismatic: `origin.matrix3 · axis`.
    dir: Vec3A,
    /// The unit joint axis in the joint frame.
    pub(crate) axis: Vec3A,
    /// The anchor rotations turn about, in the joint frame (zero for URDF), and
    /// `origin.matrix3 · anchor`.
    pub(crate) anchor: Vec3A,
    anchor_in_parent: Vec3A,
    /// The parent link's index, or `NONE` for the robot's root link.
    pub(crate) parent: u32,
    pub(crate) motion: Motion,
    /// Index of the first position value (the leader's for a mimic joint).
    pub(crate) q: u32,
    /// `value = q[self.q] · mult + offset` (1 and 0 unless the joint mimics).
    pub(crate) mult: f32,
    pub(crate) offset: f32,
    /// The node's stacked joints, applied after this one (empty for URDF): the local is
    /// `own · stack[0] · stack[1] · …`.
    pub(crate) stack: Box<[LinkModel]>,
}

impl LinkModel {
    fn new(origin: Affine3A, kind: JointKind, axis: Vec3, anchor: Vec3, parent: u32) -> LinkModel {
        let motion = match kind {
            JointKind::Fixed => Motion::Fixed,
            JointKind::Revolute | JointKind::Continuous => Motion::Revolute,
            JointKind::Prismatic => Motion::Prismatic,
            JointKind::Floating => Motion::Floating,
            JointKind::Planar => Motion::Planar,
            JointKind::Ball => Motion::Ball,
        };
        let anchor = Vec3A::from(anchor);
        let k = Vec3A::from(axis);
        let o = origin.matrix3;
        // R(k, a) = cos a · I + sin a · [k]× + (1 − cos a) · k kᵀ
        let outer = Mat3A::from_cols(k * k.x, k * k.y, k * k.z);
        let cross = Mat3A::from_cols(
            Vec3A::new(0.0, k.z, -k.y),
            Vec3A::new(-k.z, 0.0, k.x),
            Vec3A::new(k.y, -k.x, 0.0),
        );
        LinkModel {
            origin,
            rot_const: o * outer,
            rot_cos: o - o * outer,
            rot_sin: o * cross,
            dir: o * k,
            axis: k,
            anchor,
            anchor_in_parent: o * anchor,
            parent,
            motion,
            q: 0,
            mult: 1.0,
            offset: 0.0,
            stack: Box::default(),
        }
    }

    /// The link's local transform for the positions `q` (its stacked joints included).
    #[inline(always)]
    pub(crate) fn local(&self, q: &[f32]) -> Affine3A {
        let own = self.own_local(q);
        if self.stack.is_empty() {
            own
        } else {
            self.stacked_local(own, q)
        }
    }

    /// `own · stack[0](q) · stack[1](q) · …`.
    #[inline(never)]
    fn stacked_local(&self, own: Affine3A, q: &[f32]) -> Affine3A {
        self.stack.iter().fold(own, |acc, s| acc * s.own_local(q))
    }

    /// The model of the link's joint `stage` (0: the first, `k`: `stack[k - 1]`).
    pub(crate) fn stage(&self, stage: usize) -> &LinkModel {
        match stage {
            0 => self,
            k => &self.stack[k - 1],
        }
    }

    /// The local transform of this joint alone (without the stacked ones).
    #[inline(always)]
    pub(crate) fn own_local(&self, q: &[f32]) -> Affine3A {
        match self.motion {
            Motion::Fixed => self.origin,
            Motion::Revolute => {
                let a = q[self.q as usize] * self.mult + self.offset;
                let (s, c) = a.sin_cos();
                let m = self.rot_const + self.rot_cos * c + self.rot_sin * s;
                // origin · T(a) R T(−a): the anchor stays where the origin puts it.
                let translation = if self.anchor == Vec3A::ZERO {
                    self.origin.translation
                } else {
                    self.origin.translation + self.anchor_in_parent - m * self.anchor
                };
                Affine3A {
                    matrix3: m,
                    translation,
                }
            }
            Motion::Prismatic => {
                let d = q[self.q as usize] * self.mult + self.offset;
                let mut m = self.origin;
                m.translation += self.dir * d;
                m
            }
            Motion::Floating => {
                let i = self.q as usize;
                let m = motion(JointKind::Floating, Vec3::X, &q[i..i + 7]);
                self.origin * pivot(m, self.anchor.into())
            }
            Motion::Planar => {
                let i = self.q as usize;
                let m = motion(JointKind::Planar, self.axis.into(), &q[i..i + 3]);
                self.origin * pivot(m, self.anchor.into())
            }
            Motion::Ball => {
                let i = self.q as usize;
                let m = motion(JointKind::Ball, Vec3::X, &q[i..i + 4]);
                self.origin * pivot(m, self.anchor.into())
            }
        }
    }
}

/// A link of a [`Robot`]: one node of the subtree.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkInfo {
    /// The node's name.
    pub name: Option<String>,
    /// The node.
    pub node: NodeId,
    /// The parent link, `None` for the robot's root.
    pub parent: Option<usize>,
    /// The movable joint moving this link ([`Robot::joints`] index), if any; the first
    /// of them when the node carries stacked joints (the others follow it).
    pub joint: Option<usize>,
}

/// A mimic relation resolved inside a robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotMimic {
    /// The leader's index in [`Robot::joints`] (never itself a mimic joint: chains of
    /// mimic joints are folded into one relation).
    pub leader: usize,
    /// `q = multiplier · q_leader + offset`.
    pub multiplier: f32,
    /// See `multiplier`.
    pub offset: f32,
}

/// A movable joint of a [`Robot`].
#[derive(Clone, Debug, PartialEq)]
pub struct JointInfo {
    /// The joint's name.
    pub name: String,
    /// Its kind (never [`JointKind::Fixed`]).
    pub kind: JointKind,
    /// The unit axis in the joint frame.
    pub axis: Vec3,
    /// The link it moves ([`Robot::links`] index).
    pub link: usize,
    /// Its place among the joints of the link's node ([`JointId::index`](crate::JointId):
    /// 0 unless the node carries [stacked](Joint::stacked) joints). The joints of one link
    /// are consecutive in [`Robot::joints`].
    pub index: usize,
    /// Where its values start in [`Robot::positions`]; `None` for a mimic joint, which
    /// takes no values of its own.
    pub q_index: Option<usize>,
    /// Position limits.
    pub limits: Option<Limits>,
    /// The mimic relation, if it follows another joint.
    pub mimic: Option<RobotMimic>,
}

/// A kinematic model of a scene subtree: its links in depth-first order, the movable
/// joints among them and one position vector, with forward kinematics that runs over a
/// flat parent-before-child array (no hashing, no slotmap lookups, no scene update).
///
/// The robot is built from the [`Joint`] components under a root node; nodes without a
/// joint are fixed links with their current local transform. Its movable joints are in
/// depth-first pre-order (children in scene order), which is stable for a given scene.
/// Mimic joints take no position values: [`Robot::positions`] holds the independent
/// values only (a floating joint 7, a planar one 3, the others 1).
///
/// Poses are in world space: the root's parent world matrix at construction is the
/// robot's base ([`Robot::set_base`] moves it). [`Robot::apply`] writes the positions
/// back into the scene. The model is a snapshot of the subtree's structure, joint
/// origins and fixed transforms: build a new one after editing those in the scene.
///
/// ```
/// use armature_kinematics::{Joint, Robot};
/// use armature_scenegraph::{Scene, Transform};
/// use glam::Vec3;
///
/// let mut scene = Scene::new();
/// let base = scene.spawn_named("base", None, Transform::IDENTITY)?;
/// let arm = scene.spawn_named("arm", Some(base), Transform::IDENTITY)?;
/// let joint = Joint::revolute("shoulder", Vec3::Z, -3.0, 3.0)?
///     .with_origin(Transform::from_translation(Vec3::new(0.0, 0.0, 1.0)))?;
/// scene.insert(arm, joint)?;
/// let tip = scene.spawn_named("tip", Some(arm), Transform::from_translation(Vec3::X))?;
///
/// let mut robot = Robot::from_scene(&scene, base)?;
/// robot.set_positions(&[std::f32::consts::FRAC_PI_2])?;
/// let t = robot.link("tip").unwrap();
/// assert!(robot.link_pose(t).translation.abs_diff_eq(glam::Vec3A::new(0.0, 1.0, 1.0), 1e-6));
/// robot.apply(&mut scene)?;
/// scene.update();
/// assert!(scene.world(tip)?.abs_diff_eq(robot.link_pose(t), 1e-6));
/// # Ok::<(), armature_kinematics::KinematicsError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Robot {
    pub(crate) root: NodeId,
    pub(crate) base: Affine3A,
    pub(crate) model: Vec<LinkModel>,
    pub(crate) links: Vec<LinkInfo>,
    pub(crate) joints: Vec<JointInfo>,
    pub(crate) q: Vec<f32>,
    pub(crate) poses: Vec<Affine3A>,
}

impl Robot {
    /// Builds the model of the subtree under `root` (included) from its nodes' [`Joint`]
    /// components. Fails for a mimic joint whose leader is outside the subtree, not a
    /// 1-DoF joint, or part of a mimic cycle.
    pub fn from_scene(scene: &Scene, root: NodeId) -> Result<Robot, KinematicsError> {
        let order: Vec<NodeId> = scene.pre_order(root)?.collect();
        let index: HashMap<NodeId, usize> =
            order.iter().enumerate().map(|(i, &n)| (n, i)).collect();
        let base = match scene.parent(root)? {
            Some(p) => scene.compute_world(p)?,
            None => Affine3A::IDENTITY,
        };
        let mut parts = Parts::default();
        for (i, &node) in order.iter().enumerate() {
            let parent = if i == 0 {
                None
            } else {
                scene.parent(node)?.map(|p| index[&p])
            };
            parts.add_link(scene, node, i, parent)?;
        }
        parts.resolve_mimics(&index)?;
        let n = parts.model.len();
        let mut robot = Robot {
            root,
            base,
            model: parts.model,
            links: parts.links,
            joints: parts.joints,
            q: parts.q,
            poses: vec![Affine3A::IDENTITY; n],
        };
        robot.forward_kinematics();
        Ok(robot)
    }

    /// The root node.
    pub fn root(&self) -> NodeId {
        self.root
    }

    /// The world matrix of the root's parent: every pose is relative to it.
    pub fn base(&self) -> Affine3A {
        self.base
    }

    /// Moves the robot's base (the root's parent frame).
    ///
    /// # Errors
    /// [`KinematicsError::BadBase`] for a frame with NaN or infinite entries.
    pub fn set_base(&mut self, base: Affine3A) -> Result<(), KinematicsError> {
        if !base.is_finite() {
            return Err(KinematicsError::BadBase);
        }
        self.base = base;
        Ok(())
    }

    /// The links, in depth-first pre-order (index 0 is the root).
    pub fn links(&self) -> &[LinkInfo] {
        &self.links
    }

    /// The movable joints, mimic joints included, in depth-first order.
    pub fn joints(&self) -> &[JointInfo] {
        &self.joints
    }

    /// The index of the first link named `name`.
    pub fn link(&self, name: &str) -> Option<usize> {
        self.links
            .iter()
            .position(|l| l.name.as_deref() == Some(name))
    }

    /// The index of the link of `node`.
    pub fn link_of_node(&self, node: NodeId) -> Option<usize> {
        self.links.iter().position(|l| l.node == node)
    }

    /// The index in [`Robot::joints`] of the joint named `name`.
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The independent position values (mimic joints excluded).
    pub fn positions(&self) -> &[f32] {
        &self.q
    }

    /// How many independent position values the robot has.
    pub fn position_len(&self) -> usize {
        self.q.len()
    }

    /// The robot's neutral positions: zeros, identity quaternions for floating and ball
    /// joints.
    pub fn neutral_positions(&self) -> Vec<f32> {
        let mut q = vec![0.0; self.q.len()];
        for j in &self.joints {
            if let (Some(i), Some(s)) = (j.q_index, j.kind.quaternion_start()) {
                q[i + s + 3] = 1.0;
            }
        }
        q
    }

    /// The current value(s) of one joint; a mimic joint's follow its leader.
    pub fn joint_position(&self, joint: usize) -> Result<Vec<f32>, KinematicsError> {
        let j = self.joint_info(joint)?;
        Ok(match (j.q_index, j.mimic) {
            (Some(i), _) => self.q[i..i + j.kind.position_len()].to_vec(),
            (None, Some(m)) => {
                let li = self.joints[m.leader].q_index.unwrap_or(0);
                vec![m.multiplier * self.q[li] + m.offset]
            }
            (None, None) => Vec::new(),
        })
    }

    fn joint_info(&self, joint: usize) -> Result<&JointInfo, KinematicsError> {
        self.joints
            .get(joint)
            .ok_or_else(|| KinematicsError::UnknownJoint(format!("#{joint}")))
    }

    /// Validates the values of one independent joint: length, finiteness, and limits
    /// (`Check`) or clamping (`Clamp`).
    fn check_joint(
        &self,
        joint: usize,
        values: &mut [f32],
        mode: Mode,
    ) -> Result<(), KinematicsError> {
        let j = &self.joints[joint];
        let mut probe = Joint::new(j.name.clone(), j.kind, j.axis)?;
        probe.set_limits(j.limits)?;
        match mode {
            Mode::Check => probe.set_position(values)?,
            Mode::Clamp => {
                probe.set_position_clamped(values)?;
            }
        }
        values.copy_from_slice(probe.position());
        Ok(())
    }

    fn set_all(&mut self, q: &[f32], mode: Mode) -> Result<(), KinematicsError> {
        if q.len() != self.q.len() {
            return Err(KinematicsError::PositionsLength {
                expected: self.q.len(),
                got: q.len(),
            });
        }
        let mut new = q.to_vec();
        for ji in 0..self.joints.len() {
            if let Some(i) = self.joints[ji].q_index {
                let n = self.joints[ji].kind.position_len();
                self.check_joint(ji, &mut new[i..i + n], mode)?;
            }
        }
        self.q = new;
        Ok(())
    }

    /// Sets every independent position (the layout of [`Robot::positions`]), rejecting a
    /// wrong length, NaN, zero quaternions and values outside the limits. On error
    /// nothing changes.
    pub fn set_positions(&mut self, q: &[f32]) -> Result<(), KinematicsError> {
        self.set_all(q, Mode::Check)
    }

    /// Like [`Robot::set_positions`], clamping values into the limits instead of failing.
    pub fn set_positions_clamped(&mut self, q: &[f32]) -> Result<(), KinematicsError> {
        self.set_all(q, Mode::Clamp)
    }

    /// Sets every independent position, checking only the length (for hot loops that
    /// keep their values valid themselves).
    pub fn set_positions_unchecked(&mut self, q: &[f32]) -> Result<(), KinematicsError> {
        if q.len() != self.q.len() {
            return Err(KinematicsError::PositionsLength {
                expected: self.q.len(),
                got: q.len(),
            });
        }
        self.q.copy_from_slice(q);
        Ok(())
    }

    /// Sets one joint's value(s), checked against its limits. Mimic joints cannot be set
    /// (set their leader).
    pub fn set_joint_position(
        &mut self,
        joint: usize,
        values: &[f32],
    ) -> Result<(), KinematicsError> {
        let j = self.joint_info(joint)?;
        let Some(i) = j.q_index else {
            let leader = j.mimic.and_then(|m| self.joints().get(m.leader));
            return Err(KinematicsError::mimic_is_not_set(
                &j.name,
                leader.map(|l| l.name.as_str()),
            ));
        };
        let n = j.kind.position_len();
        let mut v = values.to_vec();
        if v.len() != n {
            return Err(KinematicsError::PositionLength {
                joint: j.name.clone(),
                kind: j.kind.name(),
                expected: n,
                got: v.len(),
            });
        }
        self.check_joint(joint, &mut v, Mode::Check)?;
        self.q[i..i + n].copy_from_slice(&v);
        Ok(())
    }

    /// Sets one joint by name (see [`Robot::set_joint_position`]).
    pub fn set_joint_position_by_name(
        &mut self,
        name: &str,
        values: &[f32],
    ) -> Result<(), KinematicsError> {
        let j = self
            .joint(name)
            .ok_or_else(|| KinematicsError::UnknownJoint(name.to_owned()))?;
        self.set_joint_position(j, values)
    }

    /// Computes every link's world pose into `out` (length [`Robot::links`]) for the
    /// positions `q` (length [`Robot::position_len`]): one pass over the flat model,
    /// `out[i] = out[parent[i]] · origin[i] · motion[i](q)`.
    pub fn forward_kinematics_into(
        &self,
        q: &[f32],
        out: &mut [Affine3A],
    ) -> Result<(), KinematicsError> {
        if q.len() != self.q.len() {
            return Err(KinematicsError::PositionsLength {
                expected: self.q.len(),
                got: q.len(),
            });
        }
        if out.len() != self.model.len() {
            return Err(KinematicsError::UnknownLink(format!(
                "count: the output has {} slots for {} links",
                out.len(),
                self.model.len()
            )));
        }
        fk(&self.model, self.base, q, out);
        Ok(())
    }

    /// Computes every link's world pose for the current positions, keeps it and returns
    /// it ([`Robot::links`] order).
    pub fn forward_kinematics(&mut self) -> &[Affine3A] {
        fk(&self.model, self.base, &self.q, &mut self.poses);
        &self.poses
    }

    /// The poses computed by the last [`Robot::forward_kinematics`] (not refreshed by
    /// setting positions).
    pub fn poses(&self) -> &[Affine3A] {
        &self.poses
    }

    /// A fresh world pose of one link, multiplying only its ancestors' locals. An index
    /// out of range gives the base.
    pub fn link_pose(&self, link: usize) -> Affine3A {
        let Some(m) = self.model.get(link) else {
            return self.base;
        };
        let mut pose = m.local(&self.q);
        let mut p = m.parent;
        while p != NONE {
            let pm = &self.model[p as usize];
            pose = pm.local(&self.q) * pose;
            p = pm.parent;
        }
        self.base * pose
    }

    /// A fresh pose of link `link` in the frame of link `frame`:
    /// `pose(frame)⁻¹ · pose(link)`.
    pub fn link_pose_in(&self, link: usize, frame: usize) -> Result<Affine3A, KinematicsError> {
        for l in [link, frame] {
            if l >= self.links.len() {
                return Err(KinematicsError::UnknownLink(format!("#{l}")));
            }
        }
        let f = self.link_pose(frame);
        if f.matrix3.determinant().abs() < 1e-12 {
            return Err(KinematicsError::Singular(
                self.links[frame].name.clone().unwrap_or_default(),
            ));
        }
        Ok(f.inverse() * self.link_pose(link))
    }

    /// Writes the positions into the scene: each movable joint's component position and
    /// its node's local transform (`origin · motion(q)`), mimic joints included. Call
    /// [`Scene::update`] afterwards for the world matrices. The scene is checked first: a
    /// missing node or joint, or a NaN written by an unchecked setter, changes nothing.
    pub fn apply(&self, scene: &mut Scene) -> Result<(), KinematicsError> {
        let mut writes: Vec<(NodeId, Joint)> = Vec::with_capacity(self.joints.len());
        for (ji, j) in self.joints.iter().enumerate() {
            let node = self.links[j.link].node;
            let values = self.joint_position(ji)?;
            if j.index == 0 {
                writes.push((node, scene.get::<Joint>(node)?.clone()));
            }
            let joint = match writes.last_mut() {
                Some((n, joint)) if *n == node => joint,
                _ => {
                    return Err(KinematicsError::JointKindChanged {
                        node,
                        expected: j.kind.name(),
                        found: "another joint",
                    });
                }
            };
            check_kind(node, j.kind, joint.joint(j.index))?;
            if values.iter().any(|v| !v.is_finite()) {
                return Err(KinematicsError::BadPosition {
                    joint: j.name.clone(),
                    values,
                    reason: "NaN or infinite value",
                });
            }
            joint.set_position_of_unchecked(j.index, &values)?;
        }
        let mut checked = Vec::with_capacity(writes.len());
        for (node, joint) in writes {
            let local = joint.local_transform().validated()?;
            checked.push((node, joint, local));
        }
        for (node, joint, local) in checked {
            *scene.get_mut::<Joint>(node)? = joint;
            scene.set_local(node, local)?;
        }
        Ok(())
    }

    /// Reads the independent positions back from the scene's joint components.
    pub fn read_positions(&mut self, scene: &Scene) -> Result<(), KinematicsError> {
        let mut q = self.q.clone();
        for j in &self.joints {
            if let Some(i) = j.q_index {
                let node = self.links[j.link].node;
                let joint = scene.get::<Joint>(node)?;
                let joint = joint.joint(j.index);
                check_kind(node, j.kind, joint)?;
                let Some(joint) = joint else { continue };
                let p = joint.position();
                q[i..i + p.len()].copy_from_slice(p);
            }
        }
        self.q = q;
        Ok(())
    }

    /// The local transform of every link for the current positions (as the scene would
    /// store them after [`Robot::apply`]).
    pub fn local_transforms(&self) -> Vec<Transform> {
        self.model
            .iter()
            .map(|m| Transform::Matrix(m.local(&self.q)))
            .collect()
    }
}

impl Robot {
    /// The world frames around joint `stage` of link `link` at the current positions,
    /// from the forward-kinematics `poses`: before the joint (the parent's pose and the
    /// link's earlier joints) and after its motion. For a link with one joint, the
    /// parent's pose and `poses[link]`.
    pub(crate) fn stage_frames(
        &self,
        link: usize,
        stage: usize,
        poses: &[Affine3A],
    ) -> (Affine3A, Affine3A) {
        let m = &self.model[link];
        let parent = if m.parent == NONE {
            self.base
        } else {
            poses[m.parent as usize]
        };
        if m.stack.is_empty() {
            return (parent, poses[link]);
        }
        let mut before = parent;
        let mut after = parent * m.own_local(&self.q);
        for s in &m.stack[..stage.min(m.stack.len())] {
            before = after;
            after *= s.own_local(&self.q);
        }
        (before, after)
    }
}

/// The scene's joint on `node` must still be of the kind the robot was built with.
fn check_kind(
    node: NodeId,
    expected: JointKind,
    joint: Option<&Joint>,
) -> Result<(), KinematicsError> {
    match joint {
        Some(j) if j.kind() == expected => Ok(()),
        _ => Err(KinematicsError::JointKindChanged {
            node,
            expected: expected.name(),
            found: joint.map_or("no joint", |j| j.kind().name()),
        }),
    }
}

/// A robot under construction (see [`Robot::from_scene`]).
#[derive(Default)]
struct Parts {
    model: Vec<LinkModel>,
    links: Vec<LinkInfo>,
    joints: Vec<JointInfo>,
    q: Vec<f32>,
    /// Mimic joints: (joint index, leader node, multiplier, offset).
    mimics: Vec<(usize, NodeId, f32, f32)>,
}

impl Parts {
    /// Adds link `i` (node `node`, under link `parent`): a movable joint, a fixed joint's
    /// origin, or the node's own fixed local transform.
    fn add_link(
        &mut self,
        scene: &Scene,
        node: NodeId,
        i: usize,
        parent: Option<usize>,
    ) -> Result<(), KinematicsError> {
        let parent_u32 = parent.map_or(NONE, |p| p as u32);
        let joint = if scene.has::<Joint>(node)? {
            Some(scene.get::<Joint>(node)?)
        } else {
            None
        };
        let mut info = LinkInfo {
            name: scene.name(node)?.map(str::to_owned),
            node,
            parent,
            joint: None,
        };
        let fixed = |origin: Transform| {
            LinkModel::new(
                origin.to_affine(),
                JointKind::Fixed,
                Vec3::X,
                Vec3::ZERO,
                parent_u32,
            )
        };
        match joint {
            Some(j) if j.kind().is_movable() => {
                info.joint = Some(self.joints.len());
                let mut model = self.add_joint(j, i, 0, parent_u32);
                model.stack = (1..)
                    .zip(j.stacked())
                    .map(|(k, s)| self.add_joint(s, i, k, NONE))
                    .collect();
                self.model.push(model);
            }
            Some(j) => self.model.push(fixed(j.origin())),
            None => self.model.push(fixed(scene.local(node)?)),
        }
        self.links.push(info);
        Ok(())
    }

    /// Records movable joint `j` moving link `link`; returns the link's model.
    fn add_joint(&mut self, j: &Joint, link: usize, index: usize, parent: u32) -> LinkModel {
        let mut m = LinkModel::new(
            j.origin().to_affine(),
            j.kind(),
            j.axis(),
            j.anchor(),
            parent,
        );
        let ji = self.joints.len();
        let q_index = if let Some(mim) = j.mimic() {
            self.mimics
                .push((ji, mim.leader, mim.multiplier, mim.offset));
            None
        } else {
            m.q = self.q.len() as u32;
            let k = self.q.len();
            self.q.extend_from_slice(j.position());
            Some(k)
        };
        self.joints.push(JointInfo {
            name: j.name().to_owned(),
            kind: j.kind(),
            axis: j.axis(),
            link,
            index,
            q_index,
            limits: j.limits(),
            mimic: None,
        });
        m
    }

    /// Resolves every mimic joint's leader to a joint of the robot and folds chains of
    /// mimic joints (linear time, [`crate::mimic::fold`]).
    fn resolve_mimics(&mut self, index: &HashMap<NodeId, usize>) -> Result<(), KinematicsError> {
        let joint_of_node: HashMap<NodeId, usize> = self
            .joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.index == 0)
            .map(|(ji, j)| (self.links[j.link].node, ji))
            .collect();
        let mut direct: Vec<Option<Relation>> = vec![None; self.joints.len()];
        for &(ji, leader, multiplier, offset) in &self.mimics {
            let bad = |reason: String| KinematicsError::BadMimic {
                joint: self.joints[ji].name.clone(),
                reason,
            };
            let li = *joint_of_node.get(&leader).ok_or_else(|| {
                bad(if index.contains_key(&leader) {
                    "its leader is a fixed link, not a movable joint".to_owned()
                } else {
                    "its leader is not a joint of this robot (outside the subtree or despawned)"
                        .to_owned()
                })
            })?;
            let l = &self.joints[li];
            if l.kind.position_len() != 1 {
                return Err(bad(format!(
                    "its leader {:?} is a {} joint, not a 1-DoF one",
                    l.name, l.kind
                )));
            }
            direct[ji] = Some(Relation {
                leader: li,
                multiplier,
                offset,
            });
        }
        let folded = mimic::fold(&direct).map_err(|at| KinematicsError::BadMimic {
            joint: self.joints[at].name.clone(),
            reason: "the mimic relations form a cycle".to_owned(),
        })?;
        for (ji, r) in folded.into_iter().enumerate() {
            let Some(r) = r else { continue };
            // A folded leader is independent, so it has values of its own.
            let Some(q) = self.joints[r.leader].q_index else {
                continue;
            };
            self.joints[ji].mimic = Some(RobotMimic {
                leader: r.leader,
                multiplier: r.multiplier,
                offset: r.offset,
            });
            let lm = &mut self.model[self.joints[ji].link];
            lm.q = q as u32;
            lm.mult = r.multiplier;
            lm.offset = r.offset;
        }
        Ok(())
    }
}

#[derive(Clone, Copy)]
enum Mode {
    Check,
    Clamp,
}

/// The forward-kinematics pass over the flat model.
#[inline]
pub(crate) fn fk(model: &[LinkModel], base: Affine3A, q: &[f32], out: &mut [Affine3A]) {
    let n = model.len().min(out.len());
    for i in 0..n {
        let m = &model[i];
        let local = m.local(q);
        let parent = if m.parent == NONE {
            base
        } else {
            out[m.parent as usize]
        };
        out[i] = parent * local;
    }
}
