//! Writing clips as the `animations` section: every channel with its keys as they are
//! (times, values, tangents), its node by name, path or position ([`Targets`]).
//!
//! Left out, each with a warning naming it: a channel whose node is not in the scene or
//! cannot be named (an unnamed node of an included glTF file), and a `Weights` channel
//! whose node's mesh is written without its morph targets (the RON format keeps them only
//! in meshes of glTF files, `Gltf(path:, mesh:)`), so that every written file loads back.
//! A clip longer than its written channels' last key gets a `duration`.

use armature_animation::{Channel, Clip, Property};
use armature_scenegraph::{MeshRef, NodeId, Scene};

use crate::ron::GltfMesh;
use crate::ron::format::{AnimationDef, ChannelDef, InterpolationDef, KeyValue, PropertyDef};
use crate::ron::targets::Targets;

/// The clips as written; `order` is the written file's node order.
pub(super) fn animation_defs(
    scene: &Scene,
    clips: &[Clip],
    order: &[NodeId],
    warnings: &mut Vec<String>,
) -> Vec<AnimationDef> {
    if clips.is_empty() {
        return Vec::new();
    }
    let targets = Targets::new(scene, order);
    clips
        .iter()
        .enumerate()
        .map(|(ci, clip)| {
            let label = match clip.name() {
                "" => format!("animation {ci}"),
                n => format!("animation {ci} {n:?}"),
            };
            let mut channels = Vec::with_capacity(clip.channels().len());
            let mut end = 0.0f32;
            for (chi, ch) in clip.channels().iter().enumerate() {
                match channel_def(scene, ch, &targets) {
                    Ok(def) => {
                        end = end.max(ch.sampler().end_time());
                        channels.push(def);
                    }
                    Err(reason) => warnings.push(format!(
                        "{label} channel {chi} ({}) is not written: {reason}",
                        ch.property()
                    )),
                }
            }
            AnimationDef {
                name: clip.name().to_owned(),
                duration: (clip.duration() != end).then_some(clip.duration()),
                channels,
            }
        })
        .collect()
}

/// One channel as written, or why it cannot be.
fn channel_def(scene: &Scene, ch: &Channel, targets: &Targets) -> Result<ChannelDef, String> {
    let node = ch.target();
    if !scene.contains(node) {
        return Err("its target node is not in the scene".to_owned());
    }
    let reference = targets.reference(node).ok_or(
        "its node has no unique name or path and is not written (a node of an included glTF file)",
    )?;
    let s = ch.sampler();
    if ch.property() == Property::Weights && !keeps_morph_targets(scene, node, targets, s.width()) {
        return Err(format!(
            "the node's mesh is not written with {} morph targets (the RON format keeps morph targets only in meshes of glTF files)",
            s.width()
        ));
    }
    Ok(ChannelDef {
        node: reference,
        property: PropertyDef::of(ch.property()),
        interpolation: InterpolationDef::of(s.interpolation()),
        times: s.times().to_vec(),
        values: s
            .values()
            .chunks_exact(s.width())
            .map(|v| KeyValue(v.to_vec()))
            .collect(),
    })
}

/// Whether the node's mesh loads back with `width` morph targets: a mesh of a glTF file
/// (referenced with `Gltf(path:, mesh:)` or included), not one written inline.
fn keeps_morph_targets(scene: &Scene, node: NodeId, targets: &Targets, width: usize) -> bool {
    let from_gltf = scene.get::<GltfMesh>(node).is_ok() || !targets.is_defined(node);
    let count = scene
        .get::<MeshRef>(node)
        .ok()
        .and_then(|m| scene.assets.meshes.get(m.0))
        .and_then(|m| m.primitives.first())
        .map_or(0, |p| p.morph_targets.len());
    from_gltf && count == width
}
