//! Clips: named sets of channels played together, one channel per animated property.

use std::sync::Arc;

use armature_scenegraph::NodeId;

use crate::error::{AnimationError, Result};
use crate::sampler::{Sampler, ValueKind};

pub use crate::property::Property;

impl Property {
    fn accepts(self, kind: ValueKind) -> std::result::Result<(), &'static str> {
        let ok = match self {
            Property::Translation | Property::Scale => kind == ValueKind::Vec3,
            Property::Rotation => kind == ValueKind::Quat,
            Property::Weights => matches!(kind, ValueKind::Scalars(_)),
            Property::JointPosition => matches!(
                kind,
                ValueKind::Scalars(1) | ValueKind::Scalars(3) | ValueKind::Floating
            ),
        };
        if ok {
            return Ok(());
        }
        Err(match self {
            Property::Translation | Property::Scale => "3-vectors",
            Property::Rotation => "quaternions",
            Property::Weights => "plain numbers (one per morph target)",
            Property::JointPosition => {
                "1 number (revolute, prismatic, continuous), 3 (planar) or a floating-joint position (7)"
            }
        })
    }
}

impl std::fmt::Display for Property {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One animated property of one node.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    target: NodeId,
    property: Property,
    sampler: Sampler,
}

impl Channel {
    /// A channel; the sampler's value kind must fit the property (see [`Property`]).
    ///
    /// # Errors
    /// [`AnimationError::WrongValueKind`].
    pub fn new(target: NodeId, property: Property, sampler: Sampler) -> Result<Channel> {
        property
            .accepts(sampler.kind())
            .map_err(|needs| AnimationError::WrongValueKind {
                property,
                needs,
                got: sampler.kind().to_string(),
            })?;
        Ok(Channel {
            target,
            property,
            sampler,
        })
    }

    /// The animated node.
    pub fn target(&self) -> NodeId {
        self.target
    }

    /// The animated property.
    pub fn property(&self) -> Property {
        self.property
    }

    /// The keyframes.
    pub fn sampler(&self) -> &Sampler {
        &self.sampler
    }
}

/// An animation: channels played together, with a name and a duration.
///
/// The duration is the largest keyframe time over all channels (glTF's definition; a
/// clip whose keys start after 0 still starts at 0 and holds its first values until
/// then). A clip without channels has duration 0.
///
/// ```
/// use armature_animation::{Channel, Clip, Interpolation, Property, Sampler};
/// use armature_scenegraph::{Scene, Transform};
/// use glam::Vec3;
/// let mut scene = Scene::new();
/// let node = scene.spawn(None, Transform::IDENTITY)?;
/// let move_x = Sampler::vec3(Interpolation::Linear, vec![0.5, 2.0], &[Vec3::ZERO, Vec3::X])?;
/// let clip = Clip::new("slide", vec![Channel::new(node, Property::Translation, move_x)?])?;
/// assert_eq!(clip.duration(), 2.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    name: String,
    duration: f32,
    channels: Vec<Channel>,
}

impl Clip {
    /// A clip of `channels`.
    ///
    /// # Errors
    /// [`AnimationError::DuplicateChannel`] when two channels animate the same property
    /// of the same node (glTF forbids it too: which one would win?).
    ///
    /// The channels' keyframes are copied into one block of numbers for the whole clip,
    /// channel after channel (each sampler's times, then its values), which the samplers
    /// then share: sampling the clip reads one contiguous run of memory (see
    /// [`Sampler`]'s storage).
    pub fn new(name: impl Into<String>, mut channels: Vec<Channel>) -> Result<Clip> {
        let name = name.into();
        let mut seen: Vec<(NodeId, Property, usize)> = channels
            .iter()
            .enumerate()
            .map(|(i, c)| (c.target, c.property, i))
            .collect();
        seen.sort_unstable_by_key(|&(n, p, i)| (n.index_and_generation(), p, i));
        if let Some(w) = seen
            .windows(2)
            .find(|w| w[0].0 == w[1].0 && w[0].1 == w[1].1)
        {
            return Err(AnimationError::DuplicateChannel {
                clip: name,
                node: w[0].0,
                property: w[0].1,
                first: w[0].2,
                second: w[1].2,
            });
        }
        let duration = channels
            .iter()
            .map(|c| c.sampler.end_time())
            .fold(0.0f32, f32::max);
        pack(&mut channels);
        Ok(Clip {
            name,
            duration,
            channels,
        })
    }

    /// The same clip with a longer duration: for a file format whose clip length counts
    /// keys this clip does not hold (glTF's duration covers every sampler of an
    /// animation, also those whose target node was not loaded). Channels hold their last
    /// values until then.
    ///
    /// # Errors
    /// [`AnimationError::BadParameter`] when `duration` is not finite or shorter than the
    /// channels' last key.
    pub fn with_duration(mut self, duration: f32) -> Result<Clip> {
        if !duration.is_finite() || duration < self.duration {
            return Err(AnimationError::BadParameter {
                what: "a clip duration",
                requirement: "finite and at least the channels' last key time",
                value: duration,
            });
        }
        self.duration = duration;
        Ok(self)
    }

    /// The clip's name (may be empty).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The largest keyframe time over all channels (0 without channels).
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// The channels.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }
}

/// Copies the keyframes of `channels` into one block, in channel order, and points each
/// sampler at its part of it.
fn pack(channels: &mut [Channel]) {
    let total = channels.iter().map(|c| c.sampler.block_len()).sum();
    let mut keys = Vec::with_capacity(total);
    for c in channels.iter() {
        keys.extend_from_slice(c.sampler.block());
    }
    let keys: Arc<[f32]> = keys.into();
    let mut at = 0;
    for c in channels.iter_mut() {
        let len = c.sampler.block_len();
        c.sampler = c.sampler.repacked(&keys, at);
        at += len;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Interpolation;
    use armature_scenegraph::{Scene, Transform};
    use glam::{Quat, Vec3};

    #[test]
    fn duration_is_the_largest_key_time_and_kinds_are_checked() {
        let mut scene = Scene::new();
        let a = scene.spawn(None, Transform::IDENTITY).unwrap();
        let t = Sampler::vec3(
            Interpolation::Linear,
            vec![0.5, 1.5],
            &[Vec3::ZERO, Vec3::X],
        )
        .unwrap();
        let r = Sampler::quat(Interpolation::Step, vec![2.0, 3.25], &[Quat::IDENTITY; 2]).unwrap();
        assert!(matches!(
            Channel::new(a, Property::Rotation, t.clone()),
            Err(AnimationError::WrongValueKind {
                property: Property::Rotation,
                ..
            })
        ));
        let clip = Clip::new(
            "c",
            vec![
                Channel::new(a, Property::Translation, t.clone()).unwrap(),
                Channel::new(a, Property::Rotation, r).unwrap(),
            ],
        )
        .unwrap();
        assert_eq!(clip.duration(), 3.25);
        assert_eq!(Clip::new("empty", vec![]).unwrap().duration(), 0.0);
        let dup = Clip::new(
            "dup",
            vec![
                Channel::new(a, Property::Translation, t.clone()).unwrap(),
                Channel::new(a, Property::Scale, t.clone()).unwrap(),
                Channel::new(a, Property::Translation, t).unwrap(),
            ],
        );
        assert!(matches!(
            dup,
            Err(AnimationError::DuplicateChannel {
                first: 0,
                second: 2,
                property: Property::Translation,
                ..
            })
        ));
        let longer = clip.clone().with_duration(5.0).unwrap();
        assert_eq!(longer.duration(), 5.0);
        assert_eq!(longer.channels(), clip.channels());
        assert!(clip.clone().with_duration(3.0).is_err());
        assert!(clip.clone().with_duration(f32::INFINITY).is_err());
        let joint = Sampler::scalars(Interpolation::Linear, 2, vec![0.0], vec![0.0, 0.0]).unwrap();
        assert!(Channel::new(a, Property::JointPosition, joint).is_err());
    }

    /// A clip's samplers read their keys from one block, channel after channel, and
    /// sample exactly as the samplers they were built from.
    #[test]
    fn a_clips_keys_are_one_block() {
        use crate::Cursor;
        let mut scene = Scene::new();
        let a = scene.spawn(None, Transform::IDENTITY).unwrap();
        let b = scene.spawn(None, Transform::IDENTITY).unwrap();
        let t = Sampler::vec3(
            Interpolation::CubicSpline,
            vec![0.0, 2.0],
            &[Vec3::X, Vec3::ZERO, Vec3::Y, Vec3::Z, Vec3::ONE, -Vec3::X],
        )
        .unwrap();
        let r = Sampler::quat(
            Interpolation::Linear,
            vec![0.5, 1.0, 3.0],
            &[
                Quat::IDENTITY,
                Quat::from_rotation_y(1.0),
                Quat::from_rotation_x(2.0),
            ],
        )
        .unwrap();
        let w = Sampler::scalars(Interpolation::Step, 2, vec![0.25], vec![0.5, 0.75]).unwrap();
        let alone = [t.clone(), r.clone(), w.clone()];
        let clip = Clip::new(
            "packed",
            vec![
                Channel::new(a, Property::Translation, t).unwrap(),
                Channel::new(a, Property::Rotation, r).unwrap(),
                Channel::new(b, Property::Weights, w).unwrap(),
            ],
        )
        .unwrap();
        let blocks: Vec<&[f32]> = clip
            .channels()
            .iter()
            .map(|c| c.sampler().block())
            .collect();
        // One allocation: each block starts where the previous one ends.
        for pair in blocks.windows(2) {
            let end = pair[0].as_ptr_range().end;
            assert_eq!(end, pair[1].as_ptr());
        }
        assert_eq!(
            blocks.iter().map(|b| b.len()).sum::<usize>(),
            2 + 18 + 3 + 12 + 1 + 2
        );
        for (c, s) in clip.channels().iter().zip(&alone) {
            assert_eq!(c.sampler(), s);
            assert_eq!(c.sampler().times(), s.times());
            assert_eq!(c.sampler().values(), s.values());
            let (mut c1, mut c2) = (Cursor::new(), Cursor::new());
            for k in 0..40 {
                let time = k as f32 * 0.1 - 0.5;
                let (mut x, mut y) = (vec![0.0; s.width()], vec![0.0; s.width()]);
                c.sampler().sample(time, &mut c1, &mut x).unwrap();
                s.sample(time, &mut c2, &mut y).unwrap();
                assert_eq!(x, y, "at {time}");
                c.sampler().sample_bound(time, &mut c1, &mut x);
                assert_eq!(x, y, "bound, at {time}");
            }
        }
    }
}
