//! Writing clips as glTF animations: one sampler per channel, key times as a `SCALAR`
//! accessor with `min`/`max`, values as `VEC3` (translation, scale), `VEC4` (rotation) or
//! `SCALAR` (morph weights, `targets` per key), three per key for CUBICSPLINE
//! (in-tangent, value, out-tangent), all floats.
//!
//! Not written, each with a warning naming it: a channel whose target node is not in the
//! scene, a joint-position channel (glTF has no joints), a weights channel whose node's
//! written mesh has a different number of morph targets, and a clip left without
//! channels (glTF requires at least one). A clip that lasts longer than its written
//! channels' last key is written shorter (glTF's duration is its last key), with a
//! warning.

use std::collections::HashMap;

use armature_animation::{Channel, Clip, Interpolation, Property};
use armature_scenegraph::{MeshRef, NodeId, Scene};
use serde_json::{Value, json};

use super::{Builder, FLOAT};

impl Builder {
    /// Every clip as an animation, its data appended to the buffer.
    pub(super) fn write_animations(
        &mut self,
        scene: &Scene,
        clips: &[Clip],
        index: &HashMap<NodeId, usize>,
    ) {
        for (ci, clip) in clips.iter().enumerate() {
            let label = match clip.name() {
                "" => format!("animation {ci}"),
                n => format!("animation {ci} {n:?}"),
            };
            let mut samplers = Vec::new();
            let mut channels = Vec::new();
            let mut written_end = 0.0f32;
            for (chi, ch) in clip.channels().iter().enumerate() {
                let what = format!("{label} channel {chi} ({})", ch.property());
                match self.channel_target(scene, ch, index) {
                    Ok((node, path)) => {
                        channels.push(json!({
                            "sampler": samplers.len(),
                            "target": {"node": node, "path": path},
                        }));
                        samplers.push(self.sampler(ch));
                        written_end = written_end.max(ch.sampler().end_time());
                    }
                    Err(reason) => self
                        .warnings
                        .push(format!("{what} is not written: {reason}")),
                }
            }
            if channels.is_empty() {
                self.warnings.push(format!(
                    "{label} is not written: it has no channel glTF can hold (an animation needs at least one)"
                ));
                continue;
            }
            if clip.duration() > written_end {
                self.warnings.push(format!(
                    "{label}: its duration {} s is longer than its written channels' last key ({written_end} s); glTF has no separate duration, so it is written shorter",
                    clip.duration()
                ));
            }
            let mut a = json!({"channels": channels, "samplers": samplers});
            if !clip.name().is_empty() {
                a["name"] = json!(clip.name());
            }
            self.animations.push(a);
        }
    }

    /// The written node index and glTF path of a channel, or why it cannot be written.
    fn channel_target(
        &self,
        scene: &Scene,
        ch: &Channel,
        index: &HashMap<NodeId, usize>,
    ) -> Result<(usize, &'static str), String> {
        let node = *index
            .get(&ch.target())
            .ok_or("its target node is not in the scene")?;
        let path = match ch.property() {
            Property::Translation => "translation",
            Property::Rotation => "rotation",
            Property::Scale => "scale",
            Property::Weights => {
                let targets = self.written_targets(scene, ch.target());
                if targets != ch.sampler().width() {
                    return Err(format!(
                        "it animates {} morph weights but node {node}'s written mesh has {targets} morph targets",
                        ch.sampler().width()
                    ));
                }
                "weights"
            }
            Property::JointPosition => {
                return Err(
                    "glTF has no joints (the node keeps the joint's current pose)".to_owned(),
                );
            }
        };
        Ok((node, path))
    }

    /// The morph target count of a node's written mesh (0 without one).
    pub(super) fn written_targets(&self, scene: &Scene, id: NodeId) -> usize {
        let Ok(MeshRef(mesh_id)) = scene.get::<MeshRef>(id) else {
            return 0;
        };
        if !self.mesh_index.contains_key(mesh_id) {
            return 0;
        }
        scene
            .assets
            .meshes
            .get(*mesh_id)
            .and_then(|m| m.primitives.first())
            .map_or(0, |p| p.morph_targets.len())
    }

    /// A channel's sampler JSON, its times and values appended to the buffer.
    fn sampler(&mut self, ch: &Channel) -> Value {
        let s = ch.sampler();
        let times = s.times();
        let min = times[0];
        let max = times[times.len() - 1];
        let input = self.animation_floats(times, "SCALAR", times.len());
        self.accessors[input]["min"] = json!([min]);
        self.accessors[input]["max"] = json!([max]);
        let (ty, count) = match ch.property() {
            Property::Translation | Property::Scale => ("VEC3", s.values().len() / 3),
            Property::Rotation => ("VEC4", s.values().len() / 4),
            _ => ("SCALAR", s.values().len()),
        };
        let output = self.animation_floats(s.values(), ty, count);
        let interpolation = match s.interpolation() {
            Interpolation::Step => "STEP",
            Interpolation::Linear => "LINEAR",
            Interpolation::CubicSpline => "CUBICSPLINE",
        };
        json!({"input": input, "output": output, "interpolation": interpolation})
    }

    /// Floats as an accessor in a buffer view without a target (animation data is not
    /// vertex data).
    fn animation_floats(&mut self, data: &[f32], ty: &str, count: usize) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes, None);
        self.accessors
            .push(json!({"bufferView": view, "componentType": FLOAT, "count": count, "type": ty}));
        self.accessors.len() - 1
    }
}
