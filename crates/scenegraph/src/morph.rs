//! Morph target weights on nodes.

/// Component: the morph target weights a node draws its mesh with, one per target of the
/// mesh's primitives. A glTF node starts with its own `weights`, else its mesh's default
/// weights, else zeros; animations of the `weights` path change them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MorphWeights(pub Vec<f32>);

impl MorphWeights {
    /// The weights.
    pub fn as_slice(&self) -> &[f32] {
        &self.0
    }
}
