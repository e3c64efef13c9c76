//! The serde types of the `animations` section (format version 2): clips of keyframed
//! channels, each animating one property of one node. See [the format reference](crate::ron::format_reference).
//!
//! A channel's keyframes are checked while it is parsed — times finite and strictly
//! increasing, every value with the same number of components and the number the
//! property takes, one value per key (three for `CubicSpline`), finite numbers, no zero
//! rotation — so such errors carry the line and column. What needs the scene (the target
//! node, its joint or morph targets) is checked when the clip is bound to it.

use armature_animation::{Interpolation, Property, Sampler, ValueKind};
use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// One clip: a name, channels, and optionally a duration longer than its last key.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnimationDef {
    /// The clip's name (default `""`); `--animation NAME` finds it.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    /// The clip's length in seconds when it is longer than its channels' last key
    /// (the channels hold their last values until then). Default: the last key time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f32>,
    /// The animated properties.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub channels: Vec<ChannelDef>,
}

/// Which node a channel animates.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(untagged)]
pub enum NodeRefDef {
    /// The node's position in the file's node order: every node definition counted in
    /// reading order, a node before its children, from 0 (nodes of included glTF files
    /// are not counted).
    Index(usize),
    /// A node name that only one node has, or else a `/`-separated path of names from
    /// a root (`"robot/base/upper_arm"`).
    Name(String),
}

impl std::fmt::Display for NodeRefDef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NodeRefDef::Index(i) => write!(f, "#{i}"),
            NodeRefDef::Name(n) => write!(f, "{n:?}"),
        }
    }
}

/// What a channel animates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PropertyDef {
    /// The local translation: values `(x, y, z)`.
    Translation,
    /// The local rotation: unit quaternions `(x, y, z, w)` (normalised when read).
    Rotation,
    /// The local scale: values `(x, y, z)`.
    Scale,
    /// Morph target weights: one number per morph target of the node's mesh.
    Weights,
    /// The position of the node's joint: a number (revolute, continuous, prismatic),
    /// `(x, y, θ)` (planar) or `(x, y, z, qx, qy, qz, qw)` (floating).
    Joint,
}

impl PropertyDef {
    /// The animation crate's property.
    pub fn property(self) -> Property {
        match self {
            PropertyDef::Translation => Property::Translation,
            PropertyDef::Rotation => Property::Rotation,
            PropertyDef::Scale => Property::Scale,
            PropertyDef::Weights => Property::Weights,
            PropertyDef::Joint => Property::JointPosition,
        }
    }

    /// The format's name of an animation crate property.
    pub fn of(property: Property) -> PropertyDef {
        match property {
            Property::Translation => PropertyDef::Translation,
            Property::Rotation => PropertyDef::Rotation,
            Property::Scale => PropertyDef::Scale,
            Property::Weights => PropertyDef::Weights,
            Property::JointPosition => PropertyDef::Joint,
        }
    }

    /// The kind of value of `width` numbers this property takes, or what it needs.
    pub fn kind(self, width: usize) -> Result<ValueKind, String> {
        let kind = match (self, width) {
            (PropertyDef::Translation | PropertyDef::Scale, 3) => ValueKind::Vec3,
            (PropertyDef::Rotation, 4) => ValueKind::Quat,
            (PropertyDef::Weights, n) if n > 0 => ValueKind::Scalars(n),
            (PropertyDef::Joint, 1 | 3) => ValueKind::Scalars(width),
            (PropertyDef::Joint, 7) => ValueKind::Floating,
            _ => {
                let needs = match self {
                    PropertyDef::Translation | PropertyDef::Scale => "3 numbers (x, y, z)",
                    PropertyDef::Rotation => "4 numbers (x, y, z, w)",
                    PropertyDef::Weights => "at least 1 number",
                    PropertyDef::Joint => {
                        "1 number (revolute, continuous, prismatic), 3 (planar) or 7 (floating)"
                    }
                };
                return Err(format!(
                    "a {self:?} channel's values have {needs} each, not {width}"
                ));
            }
        };
        Ok(kind)
    }
}

/// How values between keys are found (glTF's interpolation modes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum InterpolationDef {
    /// The value of the last key at or before the time.
    Step,
    /// Straight lines; rotations by slerp on the shorter arc.
    #[default]
    Linear,
    /// Cubic Hermite: every key has three values, in-tangent, value, out-tangent
    /// (tangents per second).
    CubicSpline,
}

impl InterpolationDef {
    /// The animation crate's interpolation.
    pub fn interpolation(self) -> Interpolation {
        match self {
            InterpolationDef::Step => Interpolation::Step,
            InterpolationDef::Linear => Interpolation::Linear,
            InterpolationDef::CubicSpline => Interpolation::CubicSpline,
        }
    }

    /// The format's name of an animation crate interpolation.
    pub fn of(interpolation: Interpolation) -> InterpolationDef {
        match interpolation {
            Interpolation::Step => InterpolationDef::Step,
            Interpolation::Linear => InterpolationDef::Linear,
            Interpolation::CubicSpline => InterpolationDef::CubicSpline,
        }
    }
}

/// One keyframe value: a plain number, or a tuple of numbers `(x, y, z)`.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyValue(pub Vec<f32>);

impl Serialize for KeyValue {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        if let [v] = self.0[..] {
            return s.serialize_f32(v);
        }
        let mut t = s.serialize_tuple(self.0.len())?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

impl<'de> Deserialize<'de> for KeyValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = KeyValue;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number or a tuple of numbers such as (0, 1, 0)")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<KeyValue, E> {
                Ok(KeyValue(vec![v as f32]))
            }
            fn visit_f32<E: de::Error>(self, v: f32) -> Result<KeyValue, E> {
                Ok(KeyValue(vec![v]))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<KeyValue, E> {
                Ok(KeyValue(vec![v as f32]))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<KeyValue, E> {
                Ok(KeyValue(vec![v as f32]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<KeyValue, A::Error> {
                let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(4).min(16));
                while let Some(v) = seq.next_element::<f32>()? {
                    out.push(v);
                }
                Ok(KeyValue(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// One animated property of one node: its keyframes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawChannel")]
pub struct ChannelDef {
    /// The animated node.
    pub node: NodeRefDef,
    /// The animated property.
    pub property: PropertyDef,
    /// How values between keys are found; default `Linear`.
    #[serde(default, skip_serializing_if = "is_linear")]
    pub interpolation: InterpolationDef,
    /// Key times in seconds: finite, strictly increasing, at least one.
    pub times: Vec<f32>,
    /// One value per key (three for `CubicSpline`: in-tangent, value, out-tangent).
    pub values: Vec<KeyValue>,
}

fn is_linear(i: &InterpolationDef) -> bool {
    *i == InterpolationDef::Linear
}

/// The channel as parsed, before its keyframes are checked.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename = "ChannelDef")]
struct RawChannel {
    node: NodeRefDef,
    property: PropertyDef,
    #[serde(default)]
    interpolation: InterpolationDef,
    times: Vec<f32>,
    values: Vec<KeyValue>,
}

impl TryFrom<RawChannel> for ChannelDef {
    type Error = String;
    fn try_from(r: RawChannel) -> Result<Self, String> {
        let def = ChannelDef {
            node: r.node,
            property: r.property,
            interpolation: r.interpolation,
            times: r.times,
            values: r.values,
        };
        def.sampler()?;
        Ok(def)
    }
}

impl ChannelDef {
    /// The channel's keyframes as a checked sampler (what the loader plays), or what is
    /// wrong with them.
    pub fn sampler(&self) -> Result<Sampler, String> {
        if self.times.is_empty() {
            return Err("a channel needs at least one key: `times` is empty".to_owned());
        }
        let cubic = self.interpolation == InterpolationDef::CubicSpline;
        let per_key = if cubic { 3 } else { 1 };
        if self.values.len() != self.times.len() * per_key {
            return Err(format!(
                "{} times need {} values{}, not {}",
                self.times.len(),
                self.times.len() * per_key,
                if cubic {
                    " (in-tangent, value, out-tangent per key)"
                } else {
                    ""
                },
                self.values.len()
            ));
        }
        let width = self.values.first().map_or(0, |v| v.0.len());
        if let Some(k) = self.values.iter().position(|v| v.0.len() != width) {
            return Err(format!(
                "every value of a channel must have the same number of components: value 0 has {width}, value {k} has {}",
                self.values[k].0.len()
            ));
        }
        let kind = self.property.kind(width)?;
        let flat: Vec<f32> = self
            .values
            .iter()
            .flat_map(|v| v.0.iter().copied())
            .collect();
        Sampler::new(
            self.interpolation.interpolation(),
            kind,
            self.times.clone(),
            flat,
        )
        .map_err(|e| e.to_string())
    }
}
