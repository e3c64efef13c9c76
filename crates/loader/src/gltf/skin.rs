//! Skins: the joints a skinned mesh is bound to and their inverse bind matrices. Parsed
//! here; skinning itself (joint matrices, vertex blending) is the animation system's job.

use armature_scenegraph::NodeId;
use glam::Mat4;

use crate::error::{LoadError, Result};
use crate::gltf::accessor::Reader;
use crate::loaded::SourceMap;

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

/// Reads a skin.
pub fn convert(skin: &gltf::Skin<'_>, reader: &Reader<'_, '_>, nodes: &SourceMap) -> Result<Skin> {
    let joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
    let inverse_bind_matrices = match skin.inverse_bind_matrices() {
        Some(a) => {
            let usage = format!("skins[{}].inverseBindMatrices", skin.index());
            let m = reader.mat4s(&a, &usage)?;
            if m.len() < joints.len() {
                return Err(LoadError::accessor(
                    a.index(),
                    &usage,
                    format!("{} matrices for {} joints", m.len(), joints.len()),
                ));
            }
            m
        }
        None => vec![Mat4::IDENTITY; joints.len()],
    };
    Ok(Skin {
        name: skin.name().map(str::to_owned),
        joint_nodes: joints.iter().map(|&j| nodes.node(j)).collect(),
        joints,
        inverse_bind_matrices,
        skeleton: skin.skeleton().map(|n| n.index()),
    })
}
