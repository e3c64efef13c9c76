//! The transform API: local and world poses, conversions between frames, look-at and
//! incremental moves.
//!
//! Two kinds of world matrix are available. [`Scene::world`] returns what the last
//! [`Scene::update`] computed (cheap, a lookup). [`Scene::compute_world`] always walks the
//! ancestors and multiplies their locals (fresh, O(depth)). Everything that *writes* a pose
//! from a world-space request (set_world, look_at, the world-space moves,
//! transform_between) uses fresh values, so it is correct between updates too.

use glam::{Affine3A, Mat3A, Quat, Vec3};

use crate::id::NodeKey;
use crate::math::normal_matrix;
use crate::{NodeId, Result, Scene, SceneError, Transform};

/// `true` when the 3×3 part of `m` can be inverted in `f32` (relative test).
pub(crate) fn invertible(m: &Affine3A) -> bool {
    m.is_finite() && !normal_matrix(m.matrix3).singular
}

/// A node's local coordinate axes expressed in world space (unit length), and its origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axes {
    /// The world position of the node's origin.
    pub origin: Vec3,
    /// Local +X in world space, normalised.
    pub x: Vec3,
    /// Local +Y in world space, normalised.
    pub y: Vec3,
    /// Local +Z in world space, normalised. The node "looks" along −Z (glTF's camera
    /// convention), see [`Scene::look_at`].
    pub z: Vec3,
}

impl Scene {
    /// The node's local transform.
    pub fn local(&self, id: NodeId) -> Result<Transform> {
        let k = self.key(id)?;
        Ok(self.local_of_key(k))
    }

    /// Sets the node's local transform (validated: no NaN, unit quaternion). Marks the
    /// node's subtree for the next [`Scene::update`].
    pub fn set_local(&mut self, id: NodeId, local: impl Into<Transform>) -> Result<()> {
        let local = local.into().validated_for(id)?;
        if id.scene != self.tag {
            return Err(SceneError::ForeignNode(id));
        }
        let node = self
            .nodes
            .get_mut(id.key)
            .ok_or(SceneError::StaleNode(id))?;
        node.local = local;
        self.prop.local_changed(node.dense, &local);
        Ok(())
    }

    /// Stores a validated local and tells the propagation cache.
    pub(crate) fn write_local(&mut self, k: NodeKey, local: Transform) {
        let node = &mut self.nodes[k];
        node.local = local;
        self.prop.local_changed(node.dense, &local);
    }

    /// The world matrix computed by the last [`Scene::update`]. A node spawned since then
    /// has none ([`SceneError::NotPropagated`]); a node whose local (or an ancestor's)
    /// changed since then still returns the old value. See [`Scene::compute_world`].
    ///
    /// Finite locals whose product overflows `f32` (a scale of 3e38 under a scale of 10)
    /// give no matrix: [`SceneError::InvalidTransform`] naming the highest node on the
    /// path whose world matrix overflows, as [`Scene::compute_world`] does.
    pub fn world(&self, id: NodeId) -> Result<Affine3A> {
        let node = self.node(id)?;
        let world = self
            .prop
            .world(node.dense)
            .ok_or(SceneError::NotPropagated(id))?;
        if !world.is_finite() {
            return Err(self.overflow(id));
        }
        Ok(world)
    }

    /// The error for a node whose world matrix is not finite although every local is:
    /// names the highest node of its path whose fresh world matrix overflows.
    fn overflow(&self, id: NodeId) -> SceneError {
        let mut path = Vec::new();
        let mut at = self.key(id).ok();
        while let Some(k) = at {
            path.push(k);
            at = self.nodes[k].parent;
        }
        let mut world = Affine3A::IDENTITY;
        let mut culprit = id;
        for &k in path.iter().rev() {
            world *= self.local_of_key(k).to_affine();
            if !world.is_finite() {
                culprit = self.id(k);
                break;
            }
        }
        SceneError::InvalidTransform {
            node: Some(culprit),
            reason: format!(
                "the world matrix overflows: the local transforms on the path to node {culprit} are finite but their product is not (world of node {id} asked)"
            ),
        }
    }

    /// The normal matrix `(M⁻¹)ᵀ` of the world matrix from the last update (see
    /// [`crate::math::normal`]; for a singular world matrix, the cofactor matrix).
    pub fn normal_matrix(&self, id: NodeId) -> Result<Mat3A> {
        let node = self.node(id)?;
        self.prop
            .normal(node.dense)
            .ok_or(SceneError::NotPropagated(id))
    }

    /// `true` when the 3×3 part of the node's last propagated world matrix is singular (a
    /// zero scale somewhere on its path): [`Scene::normal_matrix`] is then the cofactor
    /// matrix instead of `(M⁻¹)ᵀ` (finite, never NaN; renormalise normals), and the node
    /// cannot be the frame of world-space requests.
    pub fn is_singular(&self, id: NodeId) -> Result<bool> {
        let node = self.node(id)?;
        self.prop
            .singular(node.dense)
            .ok_or(SceneError::NotPropagated(id))
    }

    /// `true` when the node's last propagated world matrix mirrors (negative determinant):
    /// its triangles must be drawn with the opposite winding.
    pub fn is_mirrored(&self, id: NodeId) -> Result<bool> {
        let node = self.node(id)?;
        self.prop
            .mirrored(node.dense)
            .ok_or(SceneError::NotPropagated(id))
    }

    /// A fresh world matrix: the product of the locals from the root down to the node.
    ///
    /// A product that overflows `f32` is [`SceneError::InvalidTransform`] naming the
    /// node where it overflows (as [`Scene::world`] reports it).
    pub fn compute_world(&self, id: NodeId) -> Result<Affine3A> {
        let k = self.key(id)?;
        let world = self.world_of_key(k);
        if !world.is_finite() {
            return Err(self.overflow(id));
        }
        Ok(world)
    }

    /// Fresh world matrix of a valid key.
    pub(crate) fn world_of_key(&self, k: NodeKey) -> Affine3A {
        let mut m = self.local_of_key(k).to_affine();
        let mut up = self.nodes[k].parent;
        while let Some(p) = up {
            m = self.local_of_key(p).to_affine() * m;
            up = self.nodes[p].parent;
        }
        m
    }

    /// Fresh world matrix of the node's parent (identity for a root).
    fn parent_world_of_key(&self, k: NodeKey) -> Affine3A {
        self.nodes[k]
            .parent
            .map_or(Affine3A::IDENTITY, |p| self.world_of_key(p))
    }

    /// Sets the node's local transform so that its world matrix becomes `world`:
    /// `local = parent_world⁻¹ · world`. A TRS local stays TRS when the result is TRS (see
    /// [`Scene::set_parent_in_place`] for the rule); a singular parent is
    /// [`SceneError::Singular`].
    pub fn set_world(&mut self, id: NodeId, world: Affine3A) -> Result<()> {
        let k = self.key(id)?;
        if !world.is_finite() {
            return Err(SceneError::InvalidTransform {
                node: Some(id),
                reason: "the world matrix has NaN or infinite entries".into(),
            });
        }
        let local = match self.nodes[k].parent {
            None => world,
            Some(p) => {
                let pw = self.world_of_key(p);
                if !invertible(&pw) {
                    return Err(SceneError::Singular {
                        node: id,
                        operation: "set the world transform",
                        what: "the parent's world matrix",
                    });
                }
                pw.inverse() * world
            }
        };
        let local = self.solved_local(k, local).validated_for(id)?;
        self.write_local(k, local);
        Ok(())
    }

    /// The pose of `b` in `a`'s frame, `world(a)⁻¹ · world(b)`, computed through the
    /// lowest common ancestor (only the two branches below it are multiplied, which is
    /// both cheaper and more precise than going through world space). Nodes in different
    /// trees meet in world space. A singular `a` is [`SceneError::Singular`].
    pub fn transform_between(&self, a: NodeId, b: NodeId) -> Result<Affine3A> {
        let ka = self.key(a)?;
        let kb = self.key(b)?;
        let lca = self.lowest_common_ancestor_key(ka, kb);
        let a_in_lca = self.pose_below(ka, lca);
        let b_in_lca = self.pose_below(kb, lca);
        if !invertible(&a_in_lca) {
            return Err(SceneError::Singular {
                node: a,
                operation: "express a pose in this node's frame",
                what: "the node's matrix relative to the common ancestor",
            });
        }
        Ok(a_in_lca.inverse() * b_in_lca)
    }

    /// The lowest common ancestor of two nodes (a node counts as its own ancestor), or
    /// `None` when they are in different trees.
    pub fn lowest_common_ancestor(&self, a: NodeId, b: NodeId) -> Result<Option<NodeId>> {
        let ka = self.key(a)?;
        let kb = self.key(b)?;
        Ok(self.lowest_common_ancestor_key(ka, kb).map(|k| self.id(k)))
    }

    fn depth_of_key(&self, mut k: NodeKey) -> usize {
        let mut d = 0;
        while let Some(p) = self.nodes[k].parent {
            k = p;
            d += 1;
        }
        d
    }

    fn lowest_common_ancestor_key(&self, mut a: NodeKey, mut b: NodeKey) -> Option<NodeKey> {
        let (mut da, mut db) = (self.depth_of_key(a), self.depth_of_key(b));
        while da > db {
            a = self.nodes[a].parent?;
            da -= 1;
        }
        while db > da {
            b = self.nodes[b].parent?;
            db -= 1;
        }
        while a != b {
            a = self.nodes[a].parent?;
            b = self.nodes[b].parent?;
        }
        Some(a)
    }

    /// The product of locals from just below `top` down to `k` (`top = None`: world).
    fn pose_below(&self, k: NodeKey, top: Option<NodeKey>) -> Affine3A {
        let mut m = Affine3A::IDENTITY;
        let mut cur = Some(k);
        while cur != top {
            let c = cur.expect("top is an ancestor of k");
            m = self.local_of_key(c).to_affine() * m;
            cur = self.nodes[c].parent;
        }
        m
    }

    /// Transforms a point from the node's local frame to world space (fresh).
    pub fn local_to_world_point(&self, id: NodeId, p: Vec3) -> Result<Vec3> {
        Ok(self.compute_world(id)?.transform_point3(p))
    }

    /// Transforms a direction (no translation) from the node's frame to world space.
    pub fn local_to_world_vector(&self, id: NodeId, v: Vec3) -> Result<Vec3> {
        Ok(self.compute_world(id)?.transform_vector3(v))
    }

    /// Transforms a world-space point into the node's local frame.
    pub fn world_to_local_point(&self, id: NodeId, p: Vec3) -> Result<Vec3> {
        Ok(self
            .inverse_world(id, "map a world point into this node's frame")?
            .transform_point3(p))
    }

    /// Transforms a world-space direction into the node's local frame.
    pub fn world_to_local_vector(&self, id: NodeId, v: Vec3) -> Result<Vec3> {
        Ok(self
            .inverse_world(id, "map a world direction into this node's frame")?
            .transform_vector3(v))
    }

    fn inverse_world(&self, id: NodeId, operation: &'static str) -> Result<Affine3A> {
        let w = self.compute_world(id)?;
        if !invertible(&w) {
            return Err(SceneError::Singular {
                node: id,
                operation,
                what: "its world matrix",
            });
        }
        Ok(w.inverse())
    }

    /// The node's local axes and origin in world space (fresh).
    pub fn axes(&self, id: NodeId) -> Result<Axes> {
        let w = self.compute_world(id)?;
        Ok(Axes {
            origin: w.translation.into(),
            x: Vec3::from(w.matrix3.x_axis).normalize_or_zero(),
            y: Vec3::from(w.matrix3.y_axis).normalize_or_zero(),
            z: Vec3::from(w.matrix3.z_axis).normalize_or_zero(),
        })
    }

    /// Turns the node so that its −Z axis points at the world-space `target`, with its +Y
    /// axis as close to `up` as possible, keeping its world position and scale. glTF
    /// cameras and lights look along −Z. Fails with [`SceneError::InvalidTransform`] when
    /// the target is at the node's position or `up` is parallel to the view direction.
    pub fn look_at(&mut self, id: NodeId, target: Vec3, up: Vec3) -> Result<()> {
        let w = self.compute_world(id)?;
        let eye = Vec3::from(w.translation);
        let fwd = target - eye;
        let right = fwd.cross(up);
        if !fwd.is_finite()
            || !up.is_finite()
            || fwd.length_squared() < 1e-12
            || right.length_squared() < 1e-12 * fwd.length_squared() * up.length_squared()
        {
            return Err(SceneError::InvalidTransform {
                node: Some(id),
                reason: format!(
                    "cannot look from {eye} at {target} with up {up}: the target must differ from the position and up must not be parallel to the view direction"
                ),
            });
        }
        let z = -fwd.normalize();
        let x = right.normalize();
        let y = z.cross(x);
        let rotation = Quat::from_mat3(&glam::Mat3::from_cols(x, y, z));
        let (scale, _, _) = w.to_scale_rotation_translation();
        let world = Affine3A::from_scale_rotation_translation(scale.abs(), rotation, eye);
        self.set_world(id, world)
    }

    /// Moves the node by `delta` expressed in its own (local, rotated and scaled) frame.
    pub fn translate_local(&mut self, id: NodeId, delta: Vec3) -> Result<()> {
        let local = self.local(id)?;
        let m = local.to_affine() * Affine3A::from_translation(delta);
        self.set_local(id, local.with_translation(m.translation.into()))
    }

    /// Moves the node by `delta` in world space.
    pub fn translate_world(&mut self, id: NodeId, delta: Vec3) -> Result<()> {
        let k = self.key(id)?;
        let pw = self.parent_world_of_key(k);
        if !invertible(&pw) {
            return Err(SceneError::Singular {
                node: id,
                operation: "move in world space",
                what: "the parent's world matrix",
            });
        }
        let d = pw.inverse().transform_vector3(delta);
        let local = self.local_of_key(k);
        self.set_local(id, local.with_translation(local.translation() + d))
    }

    /// Rotates the node about its own origin by `rotation` expressed in its parent's frame
    /// (i.e. `local = R · local`, translation kept).
    pub fn rotate_local(&mut self, id: NodeId, rotation: Quat) -> Result<()> {
        let local = self.local(id)?;
        let new = match local {
            Transform::Trs {
                translation,
                rotation: r,
                scale,
            } => Transform::from_trs(translation, (rotation * r).normalize(), scale),
            Transform::Matrix(m) => {
                let mut n = Affine3A::from_quat(rotation) * m;
                n.translation = m.translation;
                Transform::Matrix(n)
            }
        };
        self.set_local(id, new)
    }

    /// Rotates the node about its own world-space origin by a world-space rotation.
    pub fn rotate_world(&mut self, id: NodeId, rotation: Quat) -> Result<()> {
        let w = self.compute_world(id)?;
        let mut n = Affine3A::from_quat(rotation) * w;
        n.translation = w.translation;
        self.set_world(id, n)
    }

    /// Rotates the node about a world-space `point` by a world-space rotation (orbiting).
    pub fn rotate_around(&mut self, id: NodeId, point: Vec3, rotation: Quat) -> Result<()> {
        let w = self.compute_world(id)?;
        let n = Affine3A::from_translation(point)
            * Affine3A::from_quat(rotation)
            * Affine3A::from_translation(-point)
            * w;
        self.set_world(id, n)
    }
}
