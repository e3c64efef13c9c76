//! Skins as the file has them: the file's joint indices beside the scene's skin.
//!
//! The skin a renderer and the CPU deformation use is the scene's
//! [`armature_scenegraph::Skin`] in [`Assets::skins`](armature_scenegraph::Assets::skins),
//! referenced from mesh nodes by [`SkinRef`]; [`Skin`] here is the loader's record of
//! where it came from (file node indices for `inspect` and the writer) and names that
//! scene skin ([`Skin::id`]). The glTF reader is `gltf::skin`.

use armature_scenegraph::{NodeId, Scene, SceneError, SkinId};
use glam::Mat4;

pub use armature_scenegraph::SkinRef;

/// A skin as loaded from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    /// The scene's skin ([`Assets::skins`](armature_scenegraph::Assets::skins)) built from
    /// this one: the same joints and inverse bind matrices, joints outside the scene as
    /// [`SkinJoint::Fixed`](armature_scenegraph::SkinJoint::Fixed) rest worlds.
    pub id: SkinId,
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
    /// its rest world matrix ([`Skin::unloaded_joint_worlds`]). Computed by the scene's
    /// skin ([`Skin::id`]) when `scene` holds it, so both always agree.
    ///
    /// # Errors
    /// A joint node that is stale or not propagated yet (call [`Scene::update`] first).
    pub fn joint_matrices(&self, scene: &Scene) -> Result<Vec<Mat4>, SceneError> {
        if let Some(skin) = scene.assets.skins.get(self.id) {
            return skin.joint_matrices(scene);
        }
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
