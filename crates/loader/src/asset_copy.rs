//! Copying assets between scenes: a glTF file's meshes, materials and textures into the
//! scene that includes it (RON `Gltf(…)` meshes and `include:`, URDF mesh files).

use std::collections::HashMap;

use armature_scenegraph::{MaterialId, MeshId, Scene, TextureId};

/// Copies meshes, materials and textures from one scene's assets into another's, each
/// once.
#[derive(Default)]
pub(crate) struct AssetCopier {
    meshes: HashMap<MeshId, MeshId>,
    materials: HashMap<MaterialId, MaterialId>,
    textures: HashMap<TextureId, TextureId>,
}

impl AssetCopier {
    /// The copy of mesh `id` of `src` in `dst` (with its materials and textures), made
    /// on the first call. A missing mesh copies as an empty one.
    pub(crate) fn mesh(&mut self, src: &Scene, id: MeshId, dst: &mut Scene) -> MeshId {
        if let Some(&m) = self.meshes.get(&id) {
            return m;
        }
        let mut mesh = src.assets.meshes.get(id).cloned().unwrap_or_default();
        for p in &mut mesh.primitives {
            p.material = p.material.map(|m| self.material(src, m, dst));
        }
        let m = dst.assets.meshes.insert(mesh);
        self.meshes.insert(id, m);
        m
    }

    /// The copy of material `id` of `src` in `dst` (with its textures), made on the first
    /// call. A missing material copies as the default one; a missing texture is dropped.
    pub(crate) fn material(&mut self, src: &Scene, id: MaterialId, dst: &mut Scene) -> MaterialId {
        if let Some(&m) = self.materials.get(&id) {
            return m;
        }
        let mut mat = src.assets.materials.get(id).cloned().unwrap_or_default();
        for slot in [
            &mut mat.base_color_texture,
            &mut mat.metallic_roughness_texture,
            &mut mat.normal_texture,
            &mut mat.occlusion_texture,
            &mut mat.emissive_texture,
        ] {
            if let Some(t) = slot {
                match src.assets.textures.get(t.texture) {
                    Some(tex) => {
                        let new = *self
                            .textures
                            .entry(t.texture)
                            .or_insert_with(|| dst.assets.textures.insert(tex.clone()));
                        t.texture = new;
                    }
                    None => *slot = None,
                }
            }
        }
        let m = dst.assets.materials.insert(mat);
        self.materials.insert(id, m);
        m
    }
}
