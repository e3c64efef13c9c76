//! Clips: named sets of channels played together, one channel per animated property.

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
    pub fn new(name: impl Into<String>, channels: Vec<Channel>) -> Result<Clip> {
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
}
