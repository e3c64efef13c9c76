//! Binding clips to a scene: resolve and validate every channel's target once, and
//! capture the rest values that unanimated properties keep.
//!
//! A [`Binding`] turns the channels of a set of clips into *slots*, one per animated
//! (node, property) pair across all clips, each with a place in one flat value buffer.
//! Checks done here, once, and never again per frame: the target exists in this scene;
//! a joint-position channel targets a node with a movable, non-mimic [`Joint`] of the
//! matching width (1 revolute/prismatic/continuous, 3 planar, 7 floating); a node does
//! not have both joint and transform channels (the joint writes the node's local, so one
//! would be lost); all weights channels of a node have one width.
//!
//! Rest values are captured from the scene when binding: the node's local translation,
//! rotation and scale (a matrix local is decomposed with
//! [`Transform::to_trs`](armature_scenegraph::Transform::to_trs), so an animated node with
//! a sheared local loses its shear — glTF forbids animating matrix nodes for that reason),
//! the joint's current position, and the node's current morph weights: its
//! [`MorphWeights`] component (a loaded glTF node's own weights, else its mesh's), else
//! its mesh's default weights, else zeros, fitted to the channels' width (extra values
//! dropped, missing ones and non-finite ones zero). Set others with
//! [`Player::set_rest_weights`](crate::Player::set_rest_weights).
//!
//! The nodes to write are kept sorted by their dense propagation index (when the scene was
//! propagated) together with the scene's order generation at bind time: the frame's
//! writes then run in the order of the scene's dense arrays, and a bulk write path can use
//! the recorded indices directly while the generation is unchanged.

use std::collections::HashMap;

use armature_kinematics::{Joint, JointIndex, JointKind};
use armature_scenegraph::{MeshRef, MorphWeights, NodeId, Scene};
use glam::{Quat, Vec3};

use crate::clip::{Clip, Property};
use crate::error::{AnimationError, Result};
use crate::sampler::ValueKind;

/// One animated (node, property) pair and where its values live.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slot {
    /// The node.
    pub node: NodeId,
    /// The property.
    pub property: Property,
    /// What a value is (its width and whether it holds a rotation).
    pub kind: ValueKind,
    /// Where its numbers start in the binding's flat buffers.
    pub offset: usize,
}

/// How one animated node is written back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum NodeWrite {
    /// A local TRS: the slots of the animated parts, rest values for the others.
    Transform {
        node: NodeId,
        translation: Option<usize>,
        rotation: Option<usize>,
        scale: Option<usize>,
        rest: (Vec3, Quat, Vec3),
        /// The node's dense propagation index in the order of the binding's generation
        /// (`usize::MAX`: not propagated when binding).
        dense: usize,
    },
    /// A joint position (the joint component then writes the local), clamped into the
    /// limits the joint had when binding.
    Joint {
        node: NodeId,
        slot: usize,
        limits: Option<(f32, f32)>,
    },
}

/// One transform write of the bulk path, compact (16 bytes): the dense index and, per
/// part, where its numbers are: an offset into the pose, or with [`FIXED`] set into the
/// binding's fixed values (the rest values of unanimated parts).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct DenseWrite {
    pub(crate) dense: u32,
    pub(crate) translation: u32,
    pub(crate) rotation: u32,
    pub(crate) scale: u32,
}

/// Marks a [`DenseWrite`] offset as one into [`Binding::fixed`].
pub(crate) const FIXED: u32 = 1 << 31;

impl NodeWrite {
    pub(crate) fn node(&self) -> NodeId {
        match *self {
            NodeWrite::Transform { node, .. } | NodeWrite::Joint { node, .. } => node,
        }
    }
}

/// Clips bound to one scene. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct Binding {
    slots: Vec<Slot>,
    rest: Vec<f32>,
    lookup: HashMap<(NodeId, Property), usize>,
    /// Per clip, per channel: the slot.
    channel_slots: Vec<Vec<usize>>,
    /// Per clip, per channel: its slot's offset in the value buffers (what sampling reads,
    /// 4 bytes a channel instead of the whole slot).
    channel_offsets: Vec<Vec<u32>>,
    writes: Vec<NodeWrite>,
    /// The scene's joints and mimic followers, when some clip animates a joint.
    joints: Option<JointIndex>,
    generation: u64,
    /// Every transform write has a dense index (see [`Binding::bind_dense`]).
    dense_complete: bool,
    /// The transform writes as the bulk path runs them, in dense order.
    dense_writes: Vec<DenseWrite>,
    /// Runs of consecutive dense indices in `dense_writes`: `start..end` of its entries
    /// (the bulk path writes each with one range write).
    dense_runs: Vec<(u32, u32)>,
    /// Rest values of unanimated parts that the bulk path reads (see [`FIXED`]).
    fixed: Vec<f32>,
    /// The slots of morph-weights properties.
    weight_slots: Vec<usize>,
    /// Some write is a joint.
    has_joints: bool,
}

impl Binding {
    /// Binds `clips` to `scene`.
    ///
    /// # Errors
    /// [`AnimationError::BadTarget`], [`AnimationError::BadJointChannel`],
    /// [`AnimationError::ConflictingChannels`], [`AnimationError::WeightsWidth`];
    /// [`AnimationError::Kinematics`] when a clip animates joints and the scene's mimic
    /// relations are broken (a leader without a joint, a cycle).
    pub fn new(scene: &Scene, clips: &[Clip]) -> Result<Binding> {
        let mut b = Binding {
            slots: Vec::new(),
            rest: Vec::new(),
            lookup: HashMap::new(),
            channel_slots: Vec::with_capacity(clips.len()),
            channel_offsets: Vec::with_capacity(clips.len()),
            writes: Vec::new(),
            joints: None,
            generation: scene.frame().order_generation(),
            dense_complete: false,
            dense_writes: Vec::new(),
            dense_runs: Vec::new(),
            fixed: Vec::new(),
            weight_slots: Vec::new(),
            has_joints: false,
        };
        for clip in clips {
            let mut per_channel = Vec::with_capacity(clip.channels().len());
            for (ci, ch) in clip.channels().iter().enumerate() {
                per_channel.push(b.slot_for(
                    scene,
                    clip,
                    ci,
                    ch.property(),
                    ch.sampler().kind(),
                )?);
            }
            let offsets = per_channel
                .iter()
                .map(|&s| u32::try_from(b.slots[s].offset).unwrap_or(u32::MAX))
                .collect();
            b.channel_slots.push(per_channel);
            b.channel_offsets.push(offsets);
        }
        b.build_writes(scene)?;
        Ok(b)
    }

    fn slot_for(
        &mut self,
        scene: &Scene,
        clip: &Clip,
        channel: usize,
        property: Property,
        kind: ValueKind,
    ) -> Result<usize> {
        let node = clip.channels()[channel].target();
        let local = scene
            .local(node)
            .map_err(|source| AnimationError::BadTarget {
                clip: clip.name().to_owned(),
                channel,
                source,
            })?;
        if let Some(&slot) = self.lookup.get(&(node, property)) {
            let have = self.slots[slot].kind;
            if have != kind {
                return Err(match property {
                    Property::Weights => AnimationError::WeightsWidth {
                        node,
                        first: have.width(),
                        second: kind.width(),
                    },
                    // Joint widths are fixed by the joint, so this is a width error too.
                    _ => joint_error(clip, channel, node, format!("takes {have}, not {kind}")),
                });
            }
            return Ok(slot);
        }
        let (t, r, s) = local.to_trs();
        let rest: Vec<f32> = match property {
            Property::Translation => t.to_array().to_vec(),
            Property::Rotation => r.to_array().to_vec(),
            Property::Scale => s.to_array().to_vec(),
            Property::Weights => rest_weights(scene, node, kind.width()),
            Property::JointPosition => joint_rest(scene, clip, channel, node, kind)?,
        };
        let slot = self.slots.len();
        self.slots.push(Slot {
            node,
            property,
            kind,
            offset: self.rest.len(),
        });
        self.rest.extend(rest);
        self.lookup.insert((node, property), slot);
        Ok(slot)
    }

    fn build_writes(&mut self, scene: &Scene) -> Result<()> {
        let mut nodes: Vec<NodeId> = self.slots.iter().map(|s| s.node).collect();
        nodes.sort_unstable();
        nodes.dedup();
        for node in nodes {
            let get = |p| self.lookup.get(&(node, p)).copied();
            let (t, r, s) = (
                get(Property::Translation),
                get(Property::Rotation),
                get(Property::Scale),
            );
            let transform = t.is_some() || r.is_some() || s.is_some();
            match get(Property::JointPosition) {
                Some(_) if transform => return Err(AnimationError::ConflictingChannels { node }),
                Some(slot) => {
                    let limits = scene
                        .get::<Joint>(node)?
                        .limits()
                        .map(|l| (l.lower, l.upper));
                    self.writes.push(NodeWrite::Joint { node, slot, limits });
                }
                None if transform => self.writes.push(NodeWrite::Transform {
                    node,
                    translation: t,
                    rotation: r,
                    scale: s,
                    rest: scene.local(node)?.to_trs(),
                    dense: usize::MAX,
                }),
                None => {} // weights only: nothing to write into the scene
            }
        }
        if self
            .writes
            .iter()
            .any(|w| matches!(w, NodeWrite::Joint { .. }))
        {
            self.joints = Some(JointIndex::new(scene)?);
        }
        self.bind_dense(scene);
        Ok(())
    }

    /// Looks up every written node's dense propagation index in the scene's current
    /// order, sorts the writes by it (unpropagated nodes last, in id order) and records
    /// the order generation. Cheap next to binding (one lookup per animated node); the
    /// player calls it when the scene's order generation moved on.
    pub(crate) fn bind_dense(&mut self, scene: &Scene) {
        let frame = scene.frame();
        for w in &mut self.writes {
            if let NodeWrite::Transform { node, dense, .. } = w {
                *dense = frame.index_of(*node).unwrap_or(usize::MAX);
            }
        }
        self.writes
            .sort_by_key(|w| frame.index_of(w.node()).unwrap_or(usize::MAX));
        self.dense_complete = self.writes.iter().all(|w| match w {
            NodeWrite::Transform { dense, .. } => *dense != usize::MAX,
            NodeWrite::Joint { .. } => true,
        });
        self.generation = scene.frame().order_generation();
        if let Some(joints) = &mut self.joints {
            joints.refresh_dense(scene);
        }
        self.plan_dense();
    }

    /// Builds [`Self::dense_writes`], [`Self::weight_slots`] and the flags from the
    /// writes and slots (after binding, rebinding and recapturing rest values).
    fn plan_dense(&mut self) {
        self.dense_writes.clear();
        self.fixed.clear();
        let mut fixed = std::mem::take(&mut self.fixed);
        let mut part = |slot: Option<usize>, rest: &[f32], slots: &[Slot]| -> u32 {
            match slot {
                Some(s) => slots[s].offset as u32,
                None => {
                    let at = fixed.len() as u32 | FIXED;
                    fixed.extend_from_slice(rest);
                    at
                }
            }
        };
        for w in &self.writes {
            if let NodeWrite::Transform {
                translation,
                rotation,
                scale,
                rest,
                dense,
                ..
            } = *w
                && dense != usize::MAX
            {
                let dw = DenseWrite {
                    dense: dense as u32,
                    translation: part(translation, &rest.0.to_array(), &self.slots),
                    rotation: part(rotation, &rest.1.to_array(), &self.slots),
                    scale: part(scale, &rest.2.to_array(), &self.slots),
                };
                self.dense_writes.push(dw);
            }
        }
        self.fixed = fixed;
        self.dense_runs.clear();
        for (k, w) in self.dense_writes.iter().enumerate() {
            let k = k as u32;
            match self.dense_runs.last_mut() {
                Some((start, end))
                    if self.dense_writes[*start as usize].dense + (*end - *start) == w.dense =>
                {
                    *end = k + 1;
                }
                _ => self.dense_runs.push((k, k + 1)),
            }
        }
        // Offsets past 2³¹ numbers (8 GiB of keys) do not fit the plan: use set_local.
        if self.rest.len() >= FIXED as usize || self.fixed.len() >= FIXED as usize {
            self.dense_complete = false;
        }
        self.weight_slots = (0..self.slots.len())
            .filter(|&s| self.slots[s].property == Property::Weights)
            .collect();
        self.has_joints = self
            .writes
            .iter()
            .any(|w| matches!(w, NodeWrite::Joint { .. }));
    }

    /// The bulk path's transform writes, in dense order (complete when
    /// [`Self::dense_complete`]).
    pub(crate) fn dense_writes(&self) -> &[DenseWrite] {
        &self.dense_writes
    }

    /// [`Self::dense_writes`] as runs of consecutive dense indices (`start..end` of its
    /// entries).
    pub(crate) fn dense_runs(&self) -> impl Iterator<Item = &[DenseWrite]> + '_ {
        self.dense_runs
            .iter()
            .map(|&(a, b)| &self.dense_writes[a as usize..b as usize])
    }

    /// The values that [`DenseWrite`] offsets with [`FIXED`] point into.
    pub(crate) fn fixed(&self) -> &[f32] {
        &self.fixed
    }

    /// The slots of morph-weights properties.
    pub(crate) fn weight_slots(&self) -> &[usize] {
        &self.weight_slots
    }

    /// Some animated node is a joint.
    pub(crate) fn has_joints(&self) -> bool {
        self.has_joints
    }

    /// Every transform write has a dense index of [`Self::order_generation`].
    pub(crate) fn dense_complete(&self) -> bool {
        self.dense_complete
    }

    /// Reads the rest values again from the scene's current locals and joint positions
    /// (morph weights keep theirs), for when code outside the player moved animated nodes
    /// and those values should now be the rest pose. All or nothing.
    ///
    /// # Errors
    /// [`AnimationError::TargetGone`] for a node or joint removed since binding.
    pub fn recapture_rest(&mut self, scene: &Scene) -> Result<()> {
        let mut rest = self.rest.clone();
        for slot in &self.slots {
            let node = slot.node;
            let gone = |source| AnimationError::TargetGone { node, source };
            let out = &mut rest[slot.offset..slot.offset + slot.kind.width()];
            let (t, r, s) = scene.local(node).map_err(gone)?.to_trs();
            match slot.property {
                Property::Translation => out.copy_from_slice(&t.to_array()),
                Property::Rotation => out.copy_from_slice(&r.to_array()),
                Property::Scale => out.copy_from_slice(&s.to_array()),
                Property::Weights => {}
                Property::JointPosition => {
                    let joint = scene.get::<Joint>(node).map_err(gone)?;
                    if joint.position().len() != out.len() {
                        return Err(AnimationError::JointsChanged {
                            reason: format!("joint {:?} changed kind", joint.name()),
                        });
                    }
                    out.copy_from_slice(joint.position());
                }
            }
        }
        let mut writes = self.writes.clone();
        for w in &mut writes {
            if let NodeWrite::Transform { node, rest, .. } = w {
                let node = *node;
                *rest = scene
                    .local(node)
                    .map_err(|source| AnimationError::TargetGone { node, source })?
                    .to_trs();
            }
        }
        self.rest = rest;
        self.writes = writes;
        self.plan_dense();
        Ok(())
    }

    /// Every slot, in the order they were first met (clip by clip, channel by channel).
    pub fn slots(&self) -> &[Slot] {
        &self.slots
    }

    /// The slot of a (node, property) pair, if some clip animates it.
    pub fn slot(&self, node: NodeId, property: Property) -> Option<&Slot> {
        self.lookup.get(&(node, property)).map(|&i| &self.slots[i])
    }

    /// The rest values of all slots, flat (see [`Slot::offset`]).
    pub fn rest(&self) -> &[f32] {
        &self.rest
    }

    /// Overwrites the rest values of a slot; `values` must have the slot's width.
    pub(crate) fn rest_mut(&mut self, slot: usize) -> &mut [f32] {
        let s = self.slots[slot];
        &mut self.rest[s.offset..s.offset + s.kind.width()]
    }

    pub(crate) fn slot_index(&self, node: NodeId, property: Property) -> Option<usize> {
        self.lookup.get(&(node, property)).copied()
    }

    /// The total number of floats of all slots.
    pub fn value_len(&self) -> usize {
        self.rest.len()
    }

    /// For clip `clip`, the slot of each channel.
    pub(crate) fn channel_slots(&self, clip: usize) -> &[usize] {
        &self.channel_slots[clip]
    }

    /// For clip `clip`, the value offset of each channel's slot.
    pub(crate) fn channel_offsets(&self, clip: usize) -> &[u32] {
        &self.channel_offsets[clip]
    }

    pub(crate) fn writes(&self) -> &[NodeWrite] {
        &self.writes
    }

    /// The index of the scene's joints (for writing joints with their mimic followers),
    /// when some clip animates a joint.
    pub(crate) fn joint_index(&self) -> Option<&JointIndex> {
        self.joints.as_ref()
    }

    /// The scene's order generation when the clips were bound.
    pub fn order_generation(&self) -> u64 {
        self.generation
    }
}

/// The weights `node` draws with now, as `width` rest values: its [`MorphWeights`], else
/// its mesh's default weights, else zeros; cut or padded with zeros to `width`, a
/// non-finite value read as zero (a rest value must be a valid pose value).
fn rest_weights(scene: &Scene, node: NodeId, width: usize) -> Vec<f32> {
    let own = scene
        .get::<MorphWeights>(node)
        .ok()
        .map(MorphWeights::as_slice);
    let mesh = || {
        let MeshRef(id) = *scene.get::<MeshRef>(node).ok()?;
        Some(scene.assets.meshes.get(id)?.weights.as_slice())
    };
    let current = own.or_else(mesh).unwrap_or(&[]);
    (0..width)
        .map(|i| {
            current
                .get(i)
                .copied()
                .filter(|w| w.is_finite())
                .unwrap_or(0.0)
        })
        .collect()
}

fn joint_error(clip: &Clip, channel: usize, node: NodeId, reason: String) -> AnimationError {
    AnimationError::BadJointChannel {
        clip: clip.name().to_owned(),
        channel,
        node,
        reason,
    }
}

/// The joint's current position as the rest value, after checking the channel fits it.
fn joint_rest(
    scene: &Scene,
    clip: &Clip,
    channel: usize,
    node: NodeId,
    kind: ValueKind,
) -> Result<Vec<f32>> {
    let bad = |reason: String| joint_error(clip, channel, node, reason);
    let joint = scene
        .get::<Joint>(node)
        .map_err(|_| bad("has no Joint component to animate".to_owned()))?;
    let needs = match joint.kind() {
        JointKind::Fixed => {
            return Err(bad(format!(
                "carries the fixed joint {:?}, which cannot move",
                joint.name()
            )));
        }
        JointKind::Floating => ValueKind::Floating,
        k => ValueKind::Scalars(k.position_len()),
    };
    if joint.mimic().is_some() {
        return Err(bad(format!(
            "carries the mimic joint {:?}, which follows its leader; animate the leader",
            joint.name()
        )));
    }
    if needs != kind {
        return Err(bad(format!(
            "carries the {} joint {:?}, which takes {needs}, but the channel holds {kind}",
            joint.kind(),
            joint.name()
        )));
    }
    Ok(joint.position().to_vec())
}
