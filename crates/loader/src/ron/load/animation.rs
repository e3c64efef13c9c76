//! Reading the `animations` section into [`Clip`]s bound to the loaded nodes.
//!
//! The keyframes were checked while they were parsed (see
//! [`ChannelDef::sampler`](crate::ron::format::ChannelDef::sampler)); here each channel's
//! node is found ([`Targets`]) and the clip is checked against the scene as the player
//! binds it: a `Joint` channel needs a movable joint that is not a mimic follower, with
//! values of its width; a `Weights` channel one weight per morph target of the node's
//! mesh; a node's joint and its transform are not both animated; no two channels animate
//! the same property of a node; a `duration` is at least the last key.

use armature_animation::{AnimationError, Binding, Channel, Clip, Property};
use armature_scenegraph::{MeshRef, NodeId};

use super::Builder;
use crate::error::RonError;
use crate::ron::format::{AnimationDef, ChannelDef, SceneFile};
use crate::ron::targets::Targets;

impl Builder<'_> {
    /// Every clip of the file, bound to the built scene (its nodes all made).
    pub(super) fn animations(&self, file: &SceneFile) -> Result<Vec<Clip>, RonError> {
        if file.animations.is_empty() {
            return Ok(Vec::new());
        }
        if file.version < 2 {
            return Err(self.animation_error(
                &label(0, &file.animations[0]),
                "`animations` needs `version: 2`".to_owned(),
            ));
        }
        let targets = Targets::new(&self.scene, &self.defined);
        file.animations
            .iter()
            .enumerate()
            .map(|(i, a)| self.clip(&label(i, a), a, &targets))
            .collect()
    }

    fn animation_error(&self, animation: &str, message: String) -> RonError {
        RonError::Animation {
            file: self.file.clone(),
            animation: animation.to_owned(),
            message,
        }
    }

    /// One clip, checked as the player will bind it.
    fn clip(&self, label: &str, def: &AnimationDef, targets: &Targets) -> Result<Clip, RonError> {
        let err = |m: String| self.animation_error(label, m);
        let mut channels: Vec<Channel> = Vec::with_capacity(def.channels.len());
        for (ci, c) in def.channels.iter().enumerate() {
            let at = format!("channel {ci} (node {}, {:?})", c.node, c.property);
            let node = targets
                .resolve(&c.node)
                .map_err(|m| err(format!("{at}: {m}")))?;
            let property = c.property.property();
            if let Some(first) = channels
                .iter()
                .position(|o| o.target() == node && o.property() == property)
            {
                return Err(err(format!(
                    "{at}: channel {first} already animates the {property} of that node; keep one"
                )));
            }
            let channel = self
                .channel(node, c)
                .map_err(|m| err(format!("{at}: {m}")))?;
            channels.push(channel);
        }
        let clip = Clip::new(def.name.clone(), channels).map_err(|e| err(e.to_string()))?;
        let clip = match def.duration {
            Some(d) => clip.with_duration(d).map_err(|e| err(e.to_string()))?,
            None => clip,
        };
        Binding::new(&self.scene, std::slice::from_ref(&clip))
            .map_err(|e| err(self.binding_message(e)))?;
        Ok(clip)
    }

    /// A channel of `node`, its weights checked against the node's mesh.
    fn channel(&self, node: NodeId, c: &ChannelDef) -> Result<Channel, String> {
        let sampler = c.sampler()?;
        if c.property.property() == Property::Weights {
            let targets = self.morph_targets(node);
            if targets != sampler.width() {
                return Err(format!(
                    "the channel has {} weights per key, but the node's mesh has {targets} morph targets",
                    sampler.width()
                ));
            }
        }
        Channel::new(node, c.property.property(), sampler).map_err(|e| e.to_string())
    }

    /// The morph target count of the node's mesh (its first primitive's; 0 without).
    fn morph_targets(&self, node: NodeId) -> usize {
        self.scene
            .get::<MeshRef>(node)
            .ok()
            .and_then(|m| self.scene.assets.meshes.get(m.0))
            .and_then(|m| m.primitives.first())
            .map_or(0, |p| p.morph_targets.len())
    }

    /// The player's binding error in the file's terms (node paths, not ids).
    fn binding_message(&self, e: AnimationError) -> String {
        let path = |n: NodeId| self.scene.path_of(n).unwrap_or_else(|_| n.to_string());
        match e {
            AnimationError::BadJointChannel {
                channel,
                node,
                reason,
                ..
            } => format!("channel {channel}: node {:?} {reason}", path(node)),
            AnimationError::ConflictingChannels { node } => format!(
                "node {:?} has both a Joint channel and Translation/Rotation/Scale channels; animate the joint or the transform, not both",
                path(node)
            ),
            other => other.to_string(),
        }
    }
}

/// How messages name an animation: its position and name.
fn label(i: usize, a: &AnimationDef) -> String {
    if a.name.is_empty() {
        i.to_string()
    } else {
        format!("{i} {:?}", a.name)
    }
}
