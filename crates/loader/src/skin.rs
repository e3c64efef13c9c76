//! Skins as the file has them: the file's joint indices beside the scene's skin.
//!
//! The skin a renderer and the CPU deformation use is the scene's
//! [`armature_scenegraph::Skin`] in [`Assets::skins`](armature_scenegraph::Assets::skins),
//! referenced from mesh nodes by [`SkinRef`]; [`Skin`] here is the loader's record of
//! where it came from (file node indices for `inspect` and the writer) and names that
//! scene skin ([`Skin::id`]). The glTF reader is `gltf::skin`.

use armature_animation::{Cursor, Property, Sampler};
use armature_scenegraph::{NodeId, Scene, SceneError, SkinId, SkinJoint, Transform};
use glam::Mat4;

pub use armature_scenegraph::SkinRef;

/// A skin as loaded from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    /// The scene's skin ([`Assets::skins`](armature_scenegraph::Assets::skins)) built from
    /// this one: the same joints and inverse bind matrices, joints outside the scene as
    /// [`SkinJoint::Fixed`] world matrices (those of [`Skin::unloaded_joint_worlds`]).
    pub id: SkinId,
    /// The skin's name.
    pub name: Option<String>,
    /// The joints, as file node indices, in the order JOINTS_0 refers to them.
    pub joints: Vec<usize>,
    /// The scene nodes of the joints (`None` for a joint the loaded scene does not
    /// contain).
    pub joint_nodes: Vec<Option<NodeId>>,
    /// For a joint the loaded scene does not contain (`joint_nodes[j]` is `None`): its
    /// world matrix through its own parent chain (which is not loaded either), in the
    /// file's rest pose after the load and in the pose of the last
    /// [`Skin::pose_unloaded_joints`]. `None` for loaded joints, whose world matrix is the
    /// scene's.
    pub unloaded_joint_worlds: Vec<Option<Mat4>>,
    /// One inverse bind matrix per joint (identity when the file gives none).
    pub inverse_bind_matrices: Vec<Mat4>,
    /// The skeleton root (file node index), if given.
    pub skeleton: Option<usize>,
}

/// An animation channel the load could not bind because its target node is outside the
/// loaded scene, kept for [`UnloadedRig`].
#[derive(Clone, Debug, PartialEq)]
pub struct UnboundChannel {
    /// The target node's index in the file.
    pub node: usize,
    /// The animated property: translation, rotation or scale.
    pub property: Property,
    /// The keyframes, converted and checked as for a loaded channel.
    pub sampler: Sampler,
}

/// A node of an [`UnloadedRig`].
#[derive(Clone, Debug, PartialEq)]
pub struct RigNode {
    /// Its index in the file.
    pub index: usize,
    /// Its parent's index in the file (`None` for a root).
    pub parent: Option<usize>,
    /// Its local transform in the file.
    pub rest: Transform,
}

/// The file's nodes outside the loaded scene that skin joints need — every joint outside
/// the scene and its ancestors, which are all outside the scene too — with the animation
/// channels that target them, so that such a joint's world matrix can be evaluated at a
/// time of a clip ([`UnloadedRig::world`]) the way the clip moves the loaded nodes.
///
/// Channels are kept per file animation (the index of [`Loaded::animations`](crate::Loaded::animations)):
/// the translation, rotation and scale channels whose target is a node of the rig, the
/// first one per node property, those whose keyframes break a rule or cannot be read left
/// out (a channel outside the loaded scene already has its warning at load).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UnloadedRig {
    /// The nodes, by increasing file index.
    nodes: Vec<RigNode>,
    /// Per animation, its kept channels, ordered by target node then property.
    animations: Vec<Vec<UnboundChannel>>,
}

impl UnloadedRig {
    /// A rig of `nodes` (any order; one entry per file index, the first kept) and, per
    /// animation, the channels that target them (those targeting other nodes or animating
    /// other properties than translation, rotation and scale are dropped, and so is a
    /// second channel for a node property).
    pub fn new(mut nodes: Vec<RigNode>, animations: Vec<Vec<UnboundChannel>>) -> Self {
        nodes.sort_by_key(|n| n.index);
        nodes.dedup_by_key(|n| n.index);
        let mut rig = UnloadedRig {
            nodes,
            animations: Vec::new(),
        };
        rig.animations = animations
            .into_iter()
            .map(|mut channels| {
                channels.retain(|c| c.property.is_transform() && rig.node(c.node).is_some());
                // A stable sort keeps the first of two channels for a node property.
                channels.sort_by_key(|c| (c.node, c.property));
                channels.dedup_by_key(|c| (c.node, c.property));
                channels
            })
            .collect();
        rig
    }

    /// The nodes, by increasing file index.
    pub fn nodes(&self) -> &[RigNode] {
        &self.nodes
    }

    /// The node with file index `index`, if it is in the rig.
    pub fn node(&self, index: usize) -> Option<&RigNode> {
        self.nodes
            .binary_search_by_key(&index, |n| n.index)
            .ok()
            .map(|at| &self.nodes[at])
    }

    /// The kept channels of file animation `animation` (empty past the last).
    pub fn channels(&self, animation: usize) -> &[UnboundChannel] {
        self.animations.get(animation).map_or(&[], Vec::as_slice)
    }

    /// The world matrix of file node `index` at time `time` (seconds) of file animation
    /// `animation` (`None`: the rest pose): the product of the locals along its own parent
    /// chain in the file, each node's local its rest transform with the translation,
    /// rotation or scale replaced by the sampled value where a kept channel of that
    /// animation targets it (before a channel's first key its first value, after its last
    /// its last, as for the loaded nodes). `None` when the node is not in the rig.
    pub fn world(&self, index: usize, animation: Option<usize>, time: f32) -> Option<Mat4> {
        let channels = animation.map_or(&[][..], |a| self.channels(a));
        let mut node = self.node(index)?;
        let mut world = Mat4::IDENTITY;
        // Parents are rig nodes too, and the file's hierarchy is a checked forest, so the
        // walk ends at a root; the bound makes sure of it whatever the rig was built from.
        for _ in 0..self.nodes.len() {
            world = local_at(node, channels, time) * world;
            match node.parent.and_then(|p| self.node(p)) {
                Some(parent) => node = parent,
                None => break,
            }
        }
        Some(world)
    }
}

/// A rig node's local matrix at `time` under `channels` (sorted by node).
fn local_at(node: &RigNode, channels: &[UnboundChannel], time: f32) -> Mat4 {
    let start = channels.partition_point(|c| c.node < node.index);
    let mine = channels[start..]
        .iter()
        .take_while(|c| c.node == node.index);
    let mut animated = mine.peekable();
    if animated.peek().is_none() {
        return node.rest.to_mat4();
    }
    let (mut t, mut r, mut s) = node.rest.to_trs();
    for c in animated {
        let mut cursor = Cursor::new();
        match c.property {
            Property::Translation => t = c.sampler.sample_vec3(time, &mut cursor).unwrap_or(t),
            Property::Rotation => r = c.sampler.sample_quat(time, &mut cursor).unwrap_or(r),
            Property::Scale => s = c.sampler.sample_vec3(time, &mut cursor).unwrap_or(s),
            _ => {}
        }
    }
    Mat4::from_scale_rotation_translation(s, r, t)
}

impl Skin {
    /// The joint matrices of the scene's current (propagated) pose:
    /// `world(joints[j]) · inverse_bind_matrices[j]`, where a joint outside the scene uses
    /// its matrix in [`Skin::unloaded_joint_worlds`] (the rest pose unless
    /// [`Skin::pose_unloaded_joints`] posed it). Computed by the scene's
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

    /// Poses the joints outside the loaded scene at `time` (seconds) of file animation
    /// `animation` (`None`: the rest pose), through `rig` ([`UnloadedRig::world`]): sets
    /// their [`Skin::unloaded_joint_worlds`] and, when `scene` holds this skin's scene
    /// skin, its [`SkinJoint::Fixed`] matrices, so that [`Skin::joint_matrices`] gives the
    /// joint matrices of that pose. A joint the rig lacks keeps its matrix. Joints in the
    /// scene are left to the scene (pose them with the clip's player).
    pub fn pose_unloaded_joints(
        &mut self,
        scene: &mut Scene,
        rig: &UnloadedRig,
        animation: Option<usize>,
        time: f32,
    ) {
        let mut scene_skin = scene.assets.skins.get_mut(self.id);
        for (j, node) in self.joint_nodes.iter().enumerate() {
            if node.is_some() {
                continue;
            }
            let Some(&index) = self.joints.get(j) else {
                continue;
            };
            let Some(world) = rig.world(index, animation, time) else {
                continue;
            };
            if let Some(slot) = self.unloaded_joint_worlds.get_mut(j) {
                *slot = Some(world);
            }
            if let Some(joint) = scene_skin.as_mut().and_then(|s| s.joints.get_mut(j))
                && matches!(joint, SkinJoint::Fixed(_))
            {
                *joint = SkinJoint::Fixed(world);
            }
        }
    }
}
