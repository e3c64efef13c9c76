//! [`PropagatedFrame`]: one read-only view of what the last [`Scene::update`] produced.
//!
//! Consumers of propagation (a renderer, a physics step, an exporter) read everything they
//! need from this one view instead of inferring the state of the propagation cache from
//! array lengths and counters:
//!
//! * per dense index `i` (depth-first pre-order, parents first): the world matrix, the
//!   normal matrix, the mirrored and singular flags, and the node's id;
//! * whether the frame covers every node of the scene ([`PropagatedFrame::is_complete`]:
//!   false after a spawn, despawn or re-link that no update has seen yet);
//! * what changed: [`PropagatedFrame::stamp`] identifies the frame (scene, dense order,
//!   update) and [`PropagatedFrame::changes_since`] turns the stamp a consumer kept into
//!   "everything" or the ranges rewritten since. The **order generation** moves on with
//!   every rebuild of the dense order, so a despawn followed by a spawn — same node count,
//!   different nodes at the same indices — is noticed.
//!
//! ```
//! use armature_scenegraph::{FrameChanges, Scene, Transform};
//! use glam::Vec3;
//!
//! let mut scene = Scene::new();
//! let a = scene.spawn(None, Transform::from_scale(Vec3::new(-1.0, 1.0, 1.0)))?;
//! scene.update();
//! let frame = scene.frame();
//! assert!(frame.is_complete());
//! assert!(frame.is_mirrored(0) && frame.node_id(0) == Some(a));
//! let seen = frame.stamp();
//!
//! scene.despawn(a)?;
//! scene.spawn(None, Transform::IDENTITY)?;
//! assert!(!scene.frame().is_complete()); // not propagated yet
//! scene.update();
//! let frame = scene.frame();
//! assert_eq!(frame.len(), 1);
//! assert_ne!(frame.order_generation(), seen.order_generation());
//! assert!(matches!(frame.changes_since(Some(seen)), FrameChanges::Everything));
//! # Ok::<(), armature_scenegraph::SceneError>(())
//! ```

use std::ops::Range;

use glam::{Affine3A, Mat3A};

use crate::{NodeId, Scene};

/// Identifies one propagated frame: the scene, its dense order and the update that
/// produced it. Keep it to ask a later frame what changed
/// ([`PropagatedFrame::changes_since`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FrameStamp {
    scene: u32,
    order_generation: u64,
    update: u64,
}

impl FrameStamp {
    /// The scene's [`Scene::instance_id`].
    pub fn scene(&self) -> u32 {
        self.scene
    }

    /// The generation of the dense order (see [`PropagatedFrame::order_generation`]).
    pub fn order_generation(&self) -> u64 {
        self.order_generation
    }

    /// The update count (see [`PropagatedFrame::update_count`]).
    pub fn update(&self) -> u64 {
        self.update
    }
}

/// What changed between a kept [`FrameStamp`] and the current frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameChanges<'a> {
    /// Everything must be re-read: no stamp, another scene, a rebuilt order, or more than
    /// one update since the stamp.
    Everything,
    /// Only these dense ranges were rewritten (empty: nothing changed).
    Ranges(&'a [Range<usize>]),
}

/// A read-only view of the last propagation of a [`Scene`] (see the
/// [module docs](self)). Indices are dense indices, `0..len()`.
#[derive(Clone, Copy)]
pub struct PropagatedFrame<'a> {
    scene: &'a Scene,
}

impl Scene {
    /// The view of the last propagation: world and normal matrices, flags, node ids per
    /// dense index, changed ranges and the order generation.
    pub fn frame(&self) -> PropagatedFrame<'_> {
        PropagatedFrame { scene: self }
    }
}

impl<'a> PropagatedFrame<'a> {
    /// How many nodes the frame holds (0 before the first update).
    pub fn len(&self) -> usize {
        self.world_matrices().len()
    }

    /// `true` when the frame holds no node.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `true` when the frame covers the scene's current topology: it was propagated and no
    /// spawn, despawn, re-link or reorder happened since. (Local transforms set since the
    /// update are not in it yet, but every node is.)
    pub fn is_complete(&self) -> bool {
        self.scene.prop.covers_topology()
    }

    /// The world matrices, in dense order.
    pub fn world_matrices(&self) -> &'a [Affine3A] {
        self.scene.world_matrices()
    }

    /// The world matrix at dense index `i`.
    pub fn world(&self, i: usize) -> Option<Affine3A> {
        self.world_matrices().get(i).copied()
    }

    /// The stored normal matrices in dense order, or `None` when the update did not compute
    /// them ([`Scene::set_compute_normals`]); [`PropagatedFrame::normal_matrix`] answers in
    /// both cases.
    pub fn normal_matrices(&self) -> Option<&'a [Mat3A]> {
        self.scene.normal_matrices()
    }

    /// The normal matrix at dense index `i` (stored, or computed from the world matrix when
    /// normals are off): `(M⁻¹)ᵀ`, or the cofactor matrix of a singular `M`.
    pub fn normal_matrix(&self, i: usize) -> Option<Mat3A> {
        self.scene.prop.normal(dense(i)?)
    }

    /// Whether the world matrix at `i` mirrors (negative determinant); `false` out of
    /// range. The flag stored by propagation (computed on request when normals are off).
    pub fn is_mirrored(&self, i: usize) -> bool {
        dense(i).and_then(|d| self.scene.prop.mirrored(d)) == Some(true)
    }

    /// Whether the world matrix at `i` is singular (its normal matrix is the cofactor
    /// matrix); `false` out of range.
    pub fn is_singular(&self, i: usize) -> bool {
        dense(i).and_then(|d| self.scene.prop.singular(d)) == Some(true)
    }

    /// The node at dense index `i`.
    pub fn node_id(&self, i: usize) -> Option<NodeId> {
        self.scene.propagated_key(i).map(|k| self.scene.id(k))
    }

    /// The ids of the nodes in dense order.
    pub fn ids(&self) -> impl ExactSizeIterator<Item = NodeId> + 'a {
        self.scene.propagated_ids()
    }

    /// The dense index of `id`, or `None` when it is not a live node of this frame (stale,
    /// foreign, or spawned after the update).
    pub fn index_of(&self, id: NodeId) -> Option<usize> {
        self.scene.dense_index(id).ok().flatten()
    }

    /// The dense ranges the last update rewrote.
    pub fn changed_ranges(&self) -> &'a [Range<usize>] {
        self.scene.changed_ranges()
    }

    /// A number that changes whenever the dense order is rebuilt (after any topology
    /// change): dense indices of an older generation mean other nodes.
    pub fn order_generation(&self) -> u64 {
        self.scene.order_generation()
    }

    /// How many updates the scene has run (the reference propagation included).
    pub fn update_count(&self) -> u64 {
        self.scene.update_count()
    }

    /// This frame's identity, to keep and compare later.
    pub fn stamp(&self) -> FrameStamp {
        FrameStamp {
            scene: self.scene.instance_id(),
            order_generation: self.order_generation(),
            update: self.update_count(),
        }
    }

    /// What changed since the frame `seen` (a stamp kept from an earlier frame, or `None`
    /// for "nothing seen yet"): [`FrameChanges::Everything`] unless `seen` is this scene,
    /// this dense order and this update or the one before it, in which case the ranges
    /// rewritten since (none when `seen` is this very frame).
    pub fn changes_since(&self, seen: Option<FrameStamp>) -> FrameChanges<'a> {
        let now = self.stamp();
        match seen {
            Some(s) if s == now => FrameChanges::Ranges(&[]),
            Some(s)
                if s.scene == now.scene
                    && s.order_generation == now.order_generation
                    && s.update + 1 == now.update =>
            {
                FrameChanges::Ranges(self.changed_ranges())
            }
            _ => FrameChanges::Everything,
        }
    }
}

/// Dense index `i` of the public API as the cache's index (which has a sentinel at 0).
#[inline]
fn dense(i: usize) -> Option<u32> {
    u32::try_from(i).ok()?.checked_add(1)
}

#[cfg(test)]
mod tests {
    use glam::{Quat, Vec3};

    use super::*;
    use crate::Transform;

    #[test]
    fn flags_and_normals_are_propagations_own() {
        let mut scene = Scene::new();
        let a = scene
            .spawn(None, Transform::from_scale(Vec3::new(2.0, -1.0, 0.5)))
            .unwrap();
        let b = scene
            .spawn(
                Some(a),
                Transform::from_rotation(Quat::from_rotation_z(0.3)),
            )
            .unwrap();
        let flat = scene
            .spawn(None, Transform::from_scale(Vec3::new(1.0, 0.0, 1.0)))
            .unwrap();
        scene.update();
        let frame = scene.frame();
        assert_eq!(frame.len(), 3);
        for id in [a, b, flat] {
            let i = frame.index_of(id).unwrap();
            assert_eq!(frame.node_id(i), Some(id));
            assert_eq!(frame.is_mirrored(i), scene.is_mirrored(id).unwrap());
            assert_eq!(frame.is_singular(i), scene.is_singular(id).unwrap());
            assert_eq!(
                frame.normal_matrix(i),
                Some(scene.normal_matrix(id).unwrap())
            );
            assert_eq!(frame.world(i), Some(scene.world(id).unwrap()));
        }
        // a and b: det = 2 · (−1) · 0.5 = −1 (mirrored); flat: det 0 (singular, not mirrored).
        let ia = frame.index_of(a).unwrap();
        let ib = frame.index_of(b).unwrap();
        let iflat = frame.index_of(flat).unwrap();
        assert!(frame.is_mirrored(ia) && frame.is_mirrored(ib) && !frame.is_mirrored(iflat));
        assert!(frame.is_singular(iflat) && !frame.is_singular(ia));
        assert!(!frame.is_mirrored(3) && frame.node_id(3).is_none());

        // With normals off the view still answers, from the world matrices.
        scene.set_compute_normals(false);
        scene.set_local(b, Transform::IDENTITY).unwrap();
        scene.update();
        let frame = scene.frame();
        assert!(frame.normal_matrices().is_none());
        assert!(frame.is_mirrored(ib) && frame.is_singular(iflat));
        let n = frame.normal_matrix(ia).unwrap();
        let m = frame.world(ia).unwrap().matrix3;
        assert!(n.abs_diff_eq(m.inverse().transpose(), 1e-6));
    }

    /// The mirror flag comes from the normal-matrix result's determinant, which saturates
    /// instead of rounding to zero: a tiny mirrored scale (det −1e-60, 0 in `f32`
    /// arithmetic) is mirrored with normals on and off, and so is a huge one.
    #[test]
    fn mirror_flags_survive_extreme_scales() {
        let mut scene = Scene::new();
        let tiny = scene
            .spawn(None, Transform::from_scale(Vec3::new(1e-20, 1e-20, -1e-20)))
            .unwrap();
        let huge = scene
            .spawn(None, Transform::from_scale(Vec3::new(-1e20, 1e20, 1e20)))
            .unwrap();
        let plain = scene
            .spawn(None, Transform::from_scale(Vec3::new(1e-20, 1e-20, 1e-20)))
            .unwrap();
        // The naive f32 determinant loses the sign of the tiny one.
        let m = Transform::from_scale(Vec3::new(1e-20, 1e-20, -1e-20)).to_affine();
        assert_eq!(m.matrix3.determinant(), 0.0);
        for normals in [true, false] {
            scene.set_compute_normals(normals);
            scene
                .set_local(plain, Transform::from_scale(Vec3::splat(1e-20)))
                .unwrap();
            scene.update();
            assert_eq!(scene.normal_matrices().is_some(), normals);
            let frame = scene.frame();
            for (id, mirrored) in [(tiny, true), (huge, true), (plain, false)] {
                let i = frame.index_of(id).unwrap();
                assert_eq!(frame.is_mirrored(i), mirrored, "normals {normals}, {id}");
                assert_eq!(scene.is_mirrored(id).unwrap(), mirrored);
                assert!(!frame.is_singular(i));
            }
        }
    }

    #[test]
    fn changes_follow_updates_and_rebuilds() {
        let mut scene = Scene::new();
        let a = scene.spawn(None, Transform::IDENTITY).unwrap();
        let b = scene.spawn(None, Transform::IDENTITY).unwrap();
        assert!(!scene.frame().is_complete());
        assert!(scene.frame().is_empty());
        scene.update();
        let s1 = scene.frame().stamp();
        assert_eq!(
            scene.frame().changes_since(Some(s1)),
            FrameChanges::Ranges(&[])
        );
        assert_eq!(scene.frame().changes_since(None), FrameChanges::Everything);

        // One moved node: its range only.
        scene
            .set_local(b, Transform::from_translation(Vec3::X))
            .unwrap();
        scene.update();
        let ib = scene.frame().index_of(b).unwrap();
        assert_eq!(ib, 1);
        let s2 = scene.frame().stamp();
        assert_eq!(
            scene.frame().changes_since(Some(s1)),
            FrameChanges::Ranges(std::slice::from_ref(&(1..2)))
        );
        // Two updates since s1: everything.
        scene.update();
        assert_eq!(
            scene.frame().changes_since(Some(s1)),
            FrameChanges::Everything
        );
        assert_eq!(
            scene.frame().changes_since(Some(s2)),
            FrameChanges::Ranges(&[])
        );

        // Despawn then spawn: same count, new order generation, another node at index 0.
        let s3 = scene.frame().stamp();
        scene.despawn(a).unwrap();
        let c = scene.spawn(None, Transform::IDENTITY).unwrap();
        assert!(!scene.frame().is_complete());
        scene.update();
        let frame = scene.frame();
        assert!(frame.is_complete());
        assert_eq!(frame.len(), 2);
        assert_ne!(frame.order_generation(), s3.order_generation());
        assert_eq!(frame.changes_since(Some(s3)), FrameChanges::Everything);
        assert_eq!(frame.ids().collect::<Vec<_>>(), [b, c]);

        // The reference propagation counts as an update that rewrote everything.
        let s4 = scene.frame().stamp();
        scene.update_with_matrix_stack();
        assert_eq!(
            scene.frame().changes_since(Some(s4)),
            FrameChanges::Ranges(std::slice::from_ref(&(0..2)))
        );

        // Another scene's stamp is never taken for this one's.
        let mut other = Scene::new();
        other.spawn(None, Transform::IDENTITY).unwrap();
        other.update();
        assert_eq!(
            scene.frame().changes_since(Some(other.frame().stamp())),
            FrameChanges::Everything
        );
    }
}
