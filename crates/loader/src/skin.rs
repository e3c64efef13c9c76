//! Skins: the joints a skinned mesh is bound to and their inverse bind matrices, as any
//! loader produces them, and the joint matrices of a pose ([`Skin::joint_matrices`]).
//! Vertex blending is the renderer's job; the glTF reader is `gltf::skin`.

use armature_scenegraph::{NodeId, Scene, SceneError};
use glam::Mat4;

/// Component: the node's mesh is skinned by `Loaded::skins[self.0]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SkinRef(pub usize);

/// A skin.
#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    /// The skin's name.
    pub name: Option<String>,
    /// The joints, as file node indices, in the order JOINTS_0 refers to them.
    pub joints: Vec<usize>,
    /// The scene nodes of the joints (`None` for a joint the loaded scene does not
    /// contain).
    pub joint_nodes: Vec<Option<NodeId>>,
    /// For a joint the loaded scene does not contain (`joint_nodes[j]` is `None`): its
    /// world matrix in the file's rest pose, through its own parent chain (which is not
    /// loaded either). `None` for loaded joints, whose world matrix is the scene's.
    pub unloaded_joint_worlds: Vec<Option<Mat4>>,
    /// One inverse bind matrix per joint (identity when the file gives none).
    pub inverse_bind_matrices: Vec<Mat4>,
    /// The skeleton root (file node index), if given.
    pub skeleton: Option<usize>,
}

impl Skin {
    /// The joint matrices of the scene's current (propagated) pose:
    /// `world(joints[j]) · inverse_bind_matrices[j]`, where a joint outside the scene uses
    /// its rest world matrix ([`Skin::unloaded_joint_worlds`]).
    ///
    /// # Errors
    /// A joint node that is stale or not propagated yet (call [`Scene::update`] first).
    pub fn joint_matrices(&self, scene: &Scene) -> Result<Vec<Mat4>, SceneError> {
        self.joint_nodes
            .iter()
            .enumerate()
            .map(|(j, node)| {
                let world = match (node, self.unloaded_joint_worlds.get(j).copied().flatten()) {
                    (Some(id), _) => Mat4::from(scene.world(*id)?),
                    (None, Some(rest)) => rest,
                    (None, None) => Mat4::IDENTITY,
                };
                let ibm = self
                    .inverse_bind_matrices
                    .get(j)
                    .copied()
                    .unwrap_or(Mat4::IDENTITY);
                Ok(world * ibm)
            })
            .collect()
    }
}
