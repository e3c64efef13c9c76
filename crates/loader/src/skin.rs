//! Skins: the joints a skinned mesh is bound to and their inverse bind matrices, as any
//! loader produces them. Skinning itself (joint matrices, vertex blending) is the
//! animation system's job; the glTF reader is `gltf::skin`.

use armature_scenegraph::NodeId;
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
    /// One inverse bind matrix per joint (identity when the file gives none).
    pub inverse_bind_matrices: Vec<Mat4>,
    /// The skeleton root (file node index), if given.
    pub skeleton: Option<usize>,
}
