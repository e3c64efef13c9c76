//! [`Property`]: what a channel animates, a leaf that clips, bindings and errors share.

/// What a channel animates on its target node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Property {
    /// The local translation (a [`ValueKind::Vec3`](crate::ValueKind::Vec3) sampler).
    Translation,
    /// The local rotation (a [`ValueKind::Quat`](crate::ValueKind::Quat) sampler).
    Rotation,
    /// The local scale (a [`ValueKind::Vec3`](crate::ValueKind::Vec3) sampler).
    Scale,
    /// Morph target weights ([`ValueKind::Scalars`](crate::ValueKind::Scalars), one per target).
    Weights,
    /// The position of the node's [`Joint`](armature_kinematics::Joint):
    /// [`ValueKind::Scalars`](crate::ValueKind::Scalars) of 1 (revolute, prismatic,
    /// continuous) or 3 (planar), or [`ValueKind::Floating`](crate::ValueKind::Floating).
    JointPosition,
}

impl Property {
    /// The lower-case name (`"translation"`, `"rotation"`, `"scale"`, `"weights"`,
    /// `"joint position"`).
    pub const fn name(self) -> &'static str {
        match self {
            Property::Translation => "translation",
            Property::Rotation => "rotation",
            Property::Scale => "scale",
            Property::Weights => "weights",
            Property::JointPosition => "joint position",
        }
    }

    /// `true` for translation, rotation and scale (the parts of a local transform).
    pub const fn is_transform(self) -> bool {
        matches!(
            self,
            Property::Translation | Property::Rotation | Property::Scale
        )
    }
}
