//! Shared data that nodes refer to: meshes, materials and textures.
//!
//! A scene's [`Assets`] holds each mesh, material and texture once, in slotmaps with their
//! own generational ids. Nodes refer to them through components
//! ([`MeshRef`](crate::mesh::MeshRef), [`MaterialRef`](crate::material::MaterialRef)), so
//! a mesh used by a thousand nodes is stored once.

use slotmap::SlotMap;

use crate::material::{Material, Texture};
use crate::mesh::Mesh;

slotmap::new_key_type! {
    /// Identifies a [`Mesh`] in [`Assets::meshes`].
    pub struct MeshId;
    /// Identifies a [`Material`] in [`Assets::materials`].
    pub struct MaterialId;
    /// Identifies a [`Texture`] in [`Assets::textures`].
    pub struct TextureId;
}

/// The scene's meshes, materials and textures.
#[derive(Clone, Debug, Default)]
pub struct Assets {
    /// Meshes.
    pub meshes: SlotMap<MeshId, Mesh>,
    /// Materials.
    pub materials: SlotMap<MaterialId, Material>,
    /// Textures.
    pub textures: SlotMap<TextureId, Texture>,
}
