//! The ids of shared assets. They live apart from [`Assets`](crate::Assets) so that the
//! asset types ([`Mesh`](crate::Mesh), [`Material`](crate::Material)), which refer to
//! each other by id, do not depend on the store that holds them.

slotmap::new_key_type! {
    /// Identifies a [`Mesh`](crate::Mesh) in [`Assets::meshes`](crate::Assets::meshes).
    pub struct MeshId;
    /// Identifies a [`Material`](crate::Material) in
    /// [`Assets::materials`](crate::Assets::materials).
    pub struct MaterialId;
    /// Identifies a [`Texture`](crate::Texture) in
    /// [`Assets::textures`](crate::Assets::textures).
    pub struct TextureId;
    /// Identifies a [`Skin`](crate::skin::Skin) in [`Assets::skins`](crate::Assets::skins).
    pub struct SkinId;
}
