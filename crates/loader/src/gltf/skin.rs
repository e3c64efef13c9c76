//! Reading glTF skins into [`Skin`]s (format-neutral data types, also at the crate root).

use armature_scenegraph::{Scene, SkinJoint};
use glam::Mat4;

pub use crate::skin::{Skin, SkinRef};

use crate::error::{LoadError, Result};
use crate::gltf::accessor::Reader;
use crate::gltf::nodes::{self, Hierarchy};
use crate::loaded::SourceMap;

/// Reads a skin and stores it in the scene's assets. Joints outside the loaded scene get
/// their rest world matrix from their own parent chain in the file (`hierarchy`).
pub fn convert(
    scene: &mut Scene,
    skin: &gltf::Skin<'_>,
    reader: &Reader<'_, '_>,
    nodes: &SourceMap,
    hierarchy: &Hierarchy,
    doc: &gltf::Document,
) -> Result<Skin> {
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
    let joint_nodes: Vec<_> = joints.iter().map(|&j| nodes.node(j)).collect();
    let unloaded_joint_worlds = joints
        .iter()
        .zip(&joint_nodes)
        .map(|(&j, node)| match node {
            Some(_) => Ok(None),
            None => rest_world(doc, hierarchy, j).map(Some),
        })
        .collect::<Result<Vec<_>>>()?;
    let scene_skin = armature_scenegraph::Skin {
        name: skin.name().map(str::to_owned),
        joints: joint_nodes
            .iter()
            .zip(&unloaded_joint_worlds)
            .map(|(node, rest)| match node {
                Some(id) => SkinJoint::Node(*id),
                None => SkinJoint::Fixed(rest.unwrap_or(Mat4::IDENTITY)),
            })
            .collect(),
        inverse_bind: inverse_bind_matrices.clone(),
        skeleton: skin.skeleton().and_then(|n| nodes.node(n.index())),
    };
    let id = scene.assets.skins.insert(scene_skin);
    Ok(Skin {
        id,
        name: skin.name().map(str::to_owned),
        joint_nodes,
        unloaded_joint_worlds,
        joints,
        inverse_bind_matrices,
        skeleton: skin.skeleton().map(|n| n.index()),
    })
}

/// The world matrix of file node `index` in the file's rest pose: the product of the
/// locals along its parent chain.
fn rest_world(doc: &gltf::Document, hierarchy: &Hierarchy, index: usize) -> Result<Mat4> {
    let mut world = Mat4::IDENTITY;
    let mut at = Some(index);
    // The hierarchy is a checked forest, so this walk ends at a root.
    while let Some(i) = at {
        let Some(node) = doc.nodes().nth(i) else {
            break;
        };
        let (local, _) = nodes::transform(&node)?;
        world = local.to_mat4() * world;
        at = hierarchy.parent.get(i).copied().flatten();
    }
    Ok(world)
}
