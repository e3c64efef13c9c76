//! Reading glTF animations into [`Animation`]s (format-neutral data types, also at the
//! crate root).

use glam::{Quat, Vec3};
use gltf::animation::{Interpolation as GInterp, Property};

pub use crate::animation::{Animation, Channel, Interpolation, Keyframes};

use crate::error::{LoadError, Result};
use crate::gltf::accessor::Reader;
use crate::loaded::SourceMap;

/// Reads an animation. `targets_of(node)` is the number of morph targets of the node's
/// mesh (for `weights` channels).
pub fn convert(
    anim: &gltf::Animation<'_>,
    reader: &Reader<'_, '_>,
    nodes: &SourceMap,
    targets_of: impl Fn(usize) -> usize,
    warnings: &mut Vec<String>,
) -> Result<Animation> {
    let mut channels = Vec::with_capacity(anim.channels().count());
    let mut duration = 0.0f32;
    for ch in anim.channels() {
        let label = format!("animations[{}].channels[{}]", anim.index(), ch.index());
        let sampler = ch.sampler();
        let input = sampler.input();
        let output = sampler.output();
        let times = reader.scalars(&input, &format!("{label} sampler input"))?;
        if times.iter().any(|t| !t.is_finite()) {
            return Err(LoadError::accessor(
                input.index(),
                &label,
                "keyframe times must be finite",
            ));
        }
        if times.windows(2).any(|w| w[1] <= w[0]) {
            warnings.push(format!(
                "{label}: keyframe times are not strictly increasing"
            ));
        }
        let interpolation = match sampler.interpolation() {
            GInterp::Step => Interpolation::Step,
            GInterp::Linear => Interpolation::Linear,
            GInterp::CubicSpline => Interpolation::CubicSpline,
        };
        let per_key = if interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        let target = ch.target().node().index();
        let out_usage = format!("{label} sampler output");
        let values = match ch.target().property() {
            Property::Translation => Keyframes::Translation(
                reader
                    .floats::<3>(&output, &out_usage)?
                    .into_iter()
                    .map(Vec3::from_array)
                    .collect(),
            ),
            Property::Scale => Keyframes::Scale(
                reader
                    .floats::<3>(&output, &out_usage)?
                    .into_iter()
                    .map(Vec3::from_array)
                    .collect(),
            ),
            Property::Rotation => Keyframes::Rotation(
                reader
                    .floats::<4>(&output, &out_usage)?
                    .into_iter()
                    .map(Quat::from_array)
                    .collect(),
            ),
            Property::MorphTargetWeights => Keyframes::Weights {
                targets: targets_of(target),
                values: reader.scalars(&output, &out_usage)?,
            },
        };
        let (len, per_value) = match &values {
            Keyframes::Translation(v) | Keyframes::Scale(v) => (v.len(), 1),
            Keyframes::Rotation(v) => (v.len(), 1),
            Keyframes::Weights { targets, values } => (values.len(), (*targets).max(1)),
        };
        let expected = times.len() * per_key * per_value;
        if len != expected {
            return Err(LoadError::accessor(
                output.index(),
                &out_usage,
                format!(
                    "{len} values for {} keyframes (expected {expected})",
                    times.len()
                ),
            ));
        }
        duration = duration.max(times.last().copied().unwrap_or(0.0));
        channels.push(Channel {
            target,
            node: nodes.node(target),
            interpolation,
            times,
            values,
        });
    }
    Ok(Animation {
        name: anim.name().map(str::to_owned),
        channels,
        duration,
    })
}
