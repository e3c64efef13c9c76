//! Reading glTF animations into [`Clip`]s bound to the loaded nodes.
//!
//! The clip's duration is glTF's: the largest key time over all the animation's samplers
//! (also those of channels that are ignored here, but not of skipped samplers). An
//! animation keeps its index even when none of its channels is loaded: its clip then has
//! no channels and that duration.
//!
//! Per channel, two cases the clip leaves out, each with one warning naming the
//! animation (index and name) and the channel's index in the file:
//! - a channel whose `target` has no `node` (glTF allows it: an extension may define the
//!   target) is removed from the document when it is parsed
//!   (`document::parse`), since the `gltf` crate cannot
//!   read it: *"channel 2 has no target node; ignored"*;
//! - a channel whose target node is outside the loaded scene (the file has it, the
//!   chosen scene does not reach it) is not in the clip, since the clip animates the
//!   scene: *"channel 1 targets node 5, which is outside the loaded scene"*. Its
//!   translation, rotation or scale is still kept when that node is a skin joint outside
//!   the scene or one of its ancestors (`UnloadedRig`), so
//!   that such a joint's world matrix can be evaluated at a time of the clip.
//!
//! A sampler that breaks the keyframe rules — times not finite or not strictly
//! increasing, an output count that does not fit the input count (× 3 for CUBICSPLINE,
//! × the morph target count for `weights`), a zero rotation quaternion — is skipped with
//! a warning naming it, and so is a `weights` channel on a node whose mesh has no morph
//! targets, or a second channel for the same node property; the file still loads.
//! Accessors that cannot be read at all (out of bounds, wrong element type) still fail
//! the load. Normalized integer outputs are decoded by the accessor reader as the
//! specification says (for example int8 `max(c / 127, −1)`, uint16 `c / 65535`).

use std::collections::{HashMap, HashSet};

use armature_animation::{
    AnimationError, Channel, Clip, Interpolation, Property, Sampler, ValueKind,
};
use armature_scenegraph::NodeId;
use gltf::animation::{Interpolation as GInterp, Property as GProperty};

use crate::error::Result;
use crate::gltf::accessor::Reader;
use crate::gltf::document;
use crate::loaded::SourceMap;

/// Reads an animation as a clip. `targets_of(node)` is the number of morph targets of the
/// file node's mesh (the width of a `weights` channel).
pub fn convert(
    anim: &gltf::Animation<'_>,
    reader: &Reader<'_, '_>,
    nodes: &SourceMap,
    targets_of: impl Fn(usize) -> usize,
    warnings: &mut Vec<String>,
) -> Result<Clip> {
    let a = anim.index();
    let mut channels = Vec::with_capacity(anim.channels().count());
    let mut seen: HashSet<(NodeId, Property)> = HashSet::new();
    for ch in anim.channels() {
        let target = ch.target().node().index();
        // The channel's index in the file (channels without a target were removed).
        let c = document::file_channel_index(anim.extras(), ch.index());
        let Some(node) = nodes.node(target) else {
            warnings.push(format!(
                "{}: channel {c} targets node {target}, which is outside the loaded scene; it is not part of the clip",
                describe(anim)
            ));
            continue;
        };
        let sampler = ch.sampler();
        let label = format!(
            "animations[{a}].samplers[{}] (channel {c}, node {target})",
            sampler.index(),
        );
        let (property, kind) = match ch.target().property() {
            GProperty::Translation => (Property::Translation, ValueKind::Vec3),
            GProperty::Rotation => (Property::Rotation, ValueKind::Quat),
            GProperty::Scale => (Property::Scale, ValueKind::Vec3),
            GProperty::MorphTargetWeights => match targets_of(target) {
                0 => {
                    warnings.push(format!(
                        "{label} is skipped: it animates morph weights but the node's mesh has no morph targets"
                    ));
                    continue;
                }
                n => (Property::Weights, ValueKind::Scalars(n)),
            },
        };
        if !seen.insert((node, property)) {
            warnings.push(format!(
                "animations[{a}].channels[{c}] is skipped: an earlier channel already animates the {property} of node {target}",
            ));
            continue;
        }
        let built = read_sampler(&sampler, reader, kind, &label)?
            .and_then(|s| Channel::new(node, property, s));
        match built {
            Ok(channel) => channels.push(channel),
            Err(e) => warnings.push(format!("{label} is skipped: {e}")),
        }
    }
    let name = anim.name().unwrap_or("");
    let clip = match Clip::new(name, channels) {
        Ok(clip) => clip,
        // Duplicates were skipped above, so this does not happen; never panic on a file.
        Err(e) => {
            warnings.push(format!("animations[{a}] is loaded without channels: {e}"));
            Clip::new(name, Vec::new()).expect("a clip without channels has no duplicates")
        }
    };
    let duration = gltf_duration(anim, reader).max(clip.duration());
    // At least the channels' last key and finite, so this cannot fail.
    Ok(clip.clone().with_duration(duration).unwrap_or(clip))
}

/// `animation 0 ("walk")`, `animation 1 (unnamed)`: how warnings name an animation.
pub fn describe(anim: &gltf::Animation<'_>) -> String {
    match anim.name() {
        Some(n) => format!("animation {} ({n:?})", anim.index()),
        None => format!("animation {} (unnamed)", anim.index()),
    }
}

/// glTF's duration of an animation: the largest key time over all its samplers, also
/// those whose channel targets a node that was not loaded (or no channel at all). Samplers
/// whose times cannot be read or break the keyframe rules do not count.
///
/// Each input accessor is read and checked once, however many samplers share it.
fn gltf_duration(anim: &gltf::Animation<'_>, reader: &Reader<'_, '_>) -> f32 {
    let mut last_key: HashMap<usize, Option<f32>> = HashMap::new();
    let mut duration = 0.0f32;
    for s in anim.samplers() {
        let input = s.input();
        let last = *last_key.entry(input.index()).or_insert_with(|| {
            let t = reader.shared_floats(&input, "animation input", 1).ok()?;
            let keyframes = t.iter().all(|x| x.is_finite()) && t.windows(2).all(|w| w[0] < w[1]);
            keyframes.then(|| t.last().copied()).flatten()
        });
        if let Some(last) = last {
            duration = duration.max(last);
        }
    }
    duration
}

/// The keyframes of a sampler: `Ok(Err(_))` when they break a keyframe rule (the caller
/// skips the channel), `Err(_)` when an accessor cannot be read.
pub(crate) fn read_sampler(
    sampler: &gltf::animation::Sampler<'_>,
    reader: &Reader<'_, '_>,
    kind: ValueKind,
    label: &str,
) -> Result<std::result::Result<Sampler, AnimationError>> {
    let interpolation = match sampler.interpolation() {
        GInterp::Step => Interpolation::Step,
        GInterp::Linear => Interpolation::Linear,
        GInterp::CubicSpline => Interpolation::CubicSpline,
    };
    // Decoded once per accessor (samplers may share them); this sampler's own copies
    // are charged to the budget before they are made.
    let usage = format!("{label} input");
    let times = reader.shared_floats(&sampler.input(), &usage, 1)?;
    let output = sampler.output();
    let usage = format!("{label} output");
    let comps = match kind {
        ValueKind::Vec3 => 3,
        ValueKind::Quat => 4,
        _ => 1,
    };
    let values = reader.shared_floats(&output, &usage, comps)?;
    reader.charge_copy(&usage, (times.len() + values.len()) as u64 * 4)?;
    Ok(Sampler::new(
        interpolation,
        kind,
        times.to_vec(),
        values.to_vec(),
    ))
}
