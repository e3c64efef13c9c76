//! Reading glTF skins into [`Skin`]s (format-neutral data types, also at the crate root).

use glam::Mat4;

pub use crate::skin::{Skin, SkinRef};

use crate::error::{LoadError, Result};
use crate::gltf::accessor::Reader;
use crate::loaded::SourceMap;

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
