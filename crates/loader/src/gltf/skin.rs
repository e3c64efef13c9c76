//! Reading glTF skins into [`Skin`]s (format-neutral data types, also at the crate root).

use std::collections::{HashMap, HashSet};

use armature_animation::{Property, ValueKind};
use armature_scenegraph::{Scene, SkinJoint};
use glam::Mat4;
use gltf::animation::Property as GProperty;

pub use crate::skin::{RigNode, Skin, SkinRef, UnboundChannel, UnloadedRig};

use crate::error::{LoadError, Result};
use crate::gltf::accessor::Reader;
use crate::gltf::animation::read_sampler;
use crate::gltf::nodes::{self, Hierarchy};
use crate::loaded::SourceMap;

/// Reads a skin and stores it in the scene's assets. Joints outside the loaded scene get
/// their rest world matrix from their own parent chain in the file (`hierarchy`); the
/// load's [`UnloadedRig`] ([`Loaded::unloaded_rig`](crate::Loaded::unloaded_rig)) animates them.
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
            // Kept twice: by the scene's skin and by the loaded one.
            reader.charge_copy(&usage, 2 * (m.len() * size_of::<Mat4>()) as u64)?;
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
    let mut worlds = HashMap::new();
    let unloaded_joint_worlds = joints
        .iter()
        .zip(&joint_nodes)
        .map(|(&j, node)| match node {
            Some(_) => Ok(None),
            None => rest_world(doc, hierarchy, j, &mut worlds).map(Some),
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

/// The rig of every skin's joints outside the loaded scene: those joints and their
/// ancestors (none of which is loaded: the scene holds whole trees), with every
/// animation's translation, rotation and scale channels that target them; `None` when
/// every joint is loaded. A channel whose keyframes break a rule or cannot be read is left
/// out (the load does not fail for a channel it does not play); the animations' reader
/// warns about every channel outside the scene.
pub(crate) fn unloaded_rig(
    doc: &gltf::Document,
    reader: &Reader<'_, '_>,
    nodes: &SourceMap,
    hierarchy: &Hierarchy,
) -> Result<Option<UnloadedRig>> {
    let mut member = vec![false; doc.nodes().len()];
    let mut rig_nodes = Vec::new();
    for skin in doc.skins() {
        for joint in skin.joints() {
            let mut at = Some(joint.index());
            // Each node is walked once: a chain stops at a node already taken.
            while let Some(i) = at {
                if nodes.node(i).is_some() || member.get(i).is_none_or(|&m| m) {
                    break;
                }
                member[i] = true;
                let Some(node) = doc.nodes().nth(i) else {
                    break;
                };
                let (rest, _) = nodes::transform(&node)?;
                let parent = hierarchy.parent.get(i).copied().flatten();
                rig_nodes.push(RigNode {
                    index: i,
                    parent,
                    rest,
                });
                at = parent;
            }
        }
    }
    if rig_nodes.is_empty() {
        return Ok(None);
    }
    let animations = doc
        .animations()
        .map(|anim| {
            let mut seen = HashSet::new();
            anim.channels()
                .filter_map(|ch| {
                    let node = ch.target().node().index();
                    if !member.get(node).copied().unwrap_or(false) {
                        return None;
                    }
                    let (property, kind) = match ch.target().property() {
                        GProperty::Translation => (Property::Translation, ValueKind::Vec3),
                        GProperty::Rotation => (Property::Rotation, ValueKind::Quat),
                        GProperty::Scale => (Property::Scale, ValueKind::Vec3),
                        GProperty::MorphTargetWeights => return None,
                    };
                    if !seen.insert((node, property)) {
                        return None;
                    }
                    let label = format!(
                        "animations[{}].samplers[{}] (node {node}, outside the loaded scene)",
                        anim.index(),
                        ch.sampler().index()
                    );
                    let sampler = read_sampler(&ch.sampler(), reader, kind, &label)
                        .ok()?
                        .ok()?;
                    Some(UnboundChannel {
                        node,
                        property,
                        sampler,
                    })
                })
                .collect()
        })
        .collect();
    Ok(Some(UnloadedRig::new(rig_nodes, animations)))
}

/// The world matrix of file node `index` in the file's rest pose: the product of the
/// locals along its parent chain. `worlds` keeps every node's world matrix computed so far,
/// so that the joints of a skin together walk each node once (10 000 joints in a chain: a
/// linear walk, not a quadratic one).
fn rest_world(
    doc: &gltf::Document,
    hierarchy: &Hierarchy,
    index: usize,
    worlds: &mut HashMap<usize, Mat4>,
) -> Result<Mat4> {
    // Up to the first node known (or past the root), then down, composing.
    let mut chain = Vec::new();
    let mut world = Mat4::IDENTITY;
    let mut at = Some(index);
    // The hierarchy is a checked forest, so this walk ends at a root.
    while let Some(i) = at {
        if let Some(w) = worlds.get(&i) {
            world = *w;
            break;
        }
        chain.push(i);
        at = hierarchy.parent.get(i).copied().flatten();
    }
    for &i in chain.iter().rev() {
        if let Some(node) = doc.nodes().nth(i) {
            let (local, _) = nodes::transform(&node)?;
            world *= local.to_mat4();
        }
        worlds.insert(i, world);
    }
    Ok(world)
}
