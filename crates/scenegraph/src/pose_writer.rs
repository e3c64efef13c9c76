//! Bulk pose writes: [`PoseWriter`] writes TRS locals by dense propagation index.
//!
//! [`Scene::set_local`] looks the id up in the slotmap, validates the value with a
//! message-building error path, composes the matrix and stores the local twice (the node's
//! copy and the dense copy). A system that moves many nodes every frame (an animation
//! player, a robot's joint setter) knows its targets and binds them once to their dense
//! indices ([`PropagatedFrame::index_of`](crate::PropagatedFrame::index_of)); a
//! [`PoseWriter`] then writes by index:
//!
//! * the writer is handed out only while the dense order is the one the caller bound to
//!   ([`Scene::pose_writer`] takes the [`order_generation`](Scene::order_generation) the
//!   caller recorded, and refuses after any topology change), so an index always names
//!   the node it named when binding;
//! * the value goes into one dense TRS array; the node's own copy is left stale and the
//!   dense value is its local from then on (what [`Scene::local`] and every other reader
//!   return) until `set_local` writes the node again or the order is rebuilt, which copies
//!   it back first;
//! * composition moves into the propagation pass: [`Scene::update`] computes
//!   `world[i] = world[parent[i]] · compose(trs[i])` for written nodes, the ideal kernel;
//! * dirtiness is one range of dense indices (the written nodes and their subtrees), not a
//!   list: writing every node makes the next `update()` one full pass;
//! * **streaming**: when the writer starts on a clean scene (every world matrix that of
//!   the last update: nothing set or written since) and the writes come in increasing
//!   dense order, each write is propagated at once — its parent is final — with the same
//!   arithmetic as the pass (bit-identical), and `update()` has nothing left to do for
//!   those nodes. Small gaps (up to 64 unwritten nodes) are computed on the way; a write
//!   out of order, or far ahead, ends streaming for the rest of the writer's life, and
//!   those writes are marked as above. Consequence: between such a writer and the next
//!   `update()`, [`Scene::world`] and [`Scene::frame`] already show the new world
//!   matrices of the streamed nodes (and the old ones of the rest); `update()` then
//!   reports them as changed, as usual.
//!
//! Values are checked, cheaply: every component must be finite and the rotation a unit
//! quaternion within the tolerance [`Transform::validated`] allows (`|q|² − 1| ≤ 2e-3`),
//! renormalised by the same rule, so a written local is bit for bit what `set_local` would
//! store and a bad value is refused ([`SceneError::InvalidTransform`], nothing written).
//! The locals-are-finite invariant therefore holds for writer-written nodes too; what the
//! caller vouches for is only that it wants *these* values at *these* indices.
//!
//! ```
//! use armature_scenegraph::{Scene, Transform};
//! use glam::{Quat, Vec3};
//!
//! let mut scene = Scene::new();
//! let root = scene.spawn(None, Transform::IDENTITY)?;
//! let child = scene.spawn(Some(root), Transform::from_translation(Vec3::X))?;
//! scene.update();
//! // Bind once: dense indices and the order generation.
//! let frame = scene.frame();
//! let (generation, i_root) = (frame.order_generation(), frame.index_of(root).unwrap());
//! // Every frame: write by index, then propagate.
//! let mut writer = scene.pose_writer(generation).expect("the order is unchanged");
//! writer.set(i_root, Vec3::Y, Quat::IDENTITY, Vec3::splat(2.0))?;
//! drop(writer); // the writes are marked for the next update
//! scene.update();
//! assert_eq!(scene.world(child)?.translation, glam::Vec3A::new(2.0, 1.0, 0.0));
//! assert_eq!(scene.local(root)?, Transform::from_trs(Vec3::Y, Quat::IDENTITY, Vec3::splat(2.0)));
//! # Ok::<(), armature_scenegraph::SceneError>(())
//! ```

use glam::{Affine3A, Quat, Vec3};

use crate::propagate::Propagation;
use crate::{Result, Scene, SceneError, Transform};

/// A TRS local as the dense arrays keep it (48 bytes, no enum tag).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Trs {
    pub(crate) rotation: Quat,
    pub(crate) translation: Vec3,
    pub(crate) scale: Vec3,
}

impl Trs {
    pub(crate) const IDENTITY: Trs = Trs {
        rotation: Quat::IDENTITY,
        translation: Vec3::ZERO,
        scale: Vec3::ONE,
    };

    /// The matrix, exactly as [`Transform::to_affine`] composes it.
    #[inline(always)]
    pub(crate) fn compose(&self) -> Affine3A {
        Affine3A::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

impl From<Trs> for Transform {
    #[inline]
    fn from(t: Trs) -> Transform {
        Transform::from_trs(t.translation, t.rotation, t.scale)
    }
}

/// Writes TRS locals by dense propagation index, see the [module docs](self).
///
/// Obtained from [`Scene::pose_writer`]; borrows the scene mutably, so the order cannot
/// change while it lives. Indices are the public dense indices of
/// [`PropagatedFrame`](crate::PropagatedFrame) (`0..len()`).
pub struct PoseWriter<'a> {
    prop: &'a mut Propagation,
    tag: crate::id::SceneTag,
    /// Cache indices (sentinel at 0) written: `lo..hi`, `hi` past the written subtrees.
    lo: u32,
    hi: u32,
    /// Writes in dense order are propagated right away (see the module docs) while set.
    streaming: bool,
    /// The next cache index streaming computes (nodes before it are final).
    next: u32,
    /// The end of the subtrees of the streamed writes: descendants from `next` up to it
    /// still need the pass.
    stream_end: u32,
}

/// Unwritten nodes that streaming computes to keep going past a gap in the writes (more
/// would cost what the writes save when only a few scattered nodes are written).
const STREAM_GAP: u32 = 64;

impl Scene {
    /// A [`PoseWriter`] for the dense order of `generation`, or `None` when the order is not
    /// that one (a spawn, despawn, re-link or reorder happened since the caller recorded
    /// [`Scene::order_generation`], or the order was never built): then call
    /// [`Scene::update`], look the dense indices up again and ask with the new generation.
    pub fn pose_writer(&mut self, generation: u64) -> Option<PoseWriter<'_>> {
        if !self.prop.order_is(generation) {
            return None;
        }
        // Conservative: a rebuild then scans the owned flags once.
        self.prop.any_owned = true;
        let start = self.prop.stream_start();
        Some(PoseWriter {
            tag: self.tag,
            prop: &mut self.prop,
            lo: u32::MAX,
            hi: 0,
            streaming: start.is_some(),
            next: start.unwrap_or(0),
            stream_end: 0,
        })
    }

    /// The node's current local: the dense copy a pose writer stored, else the node's own.
    #[inline]
    pub(crate) fn local_of_key(&self, k: crate::id::NodeKey) -> Transform {
        let node = &self.nodes[k];
        self.prop.owned_local(node.dense).unwrap_or(node.local)
    }
}

impl PoseWriter<'_> {
    /// How many nodes the order holds (valid indices are `0..len()`).
    pub fn len(&self) -> usize {
        self.prop.keys.len() - 1
    }

    /// `true` when the order holds no node.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Sets the local transform of the node at dense index `index` to
    /// `translation · rotation · scale`, as [`Scene::set_local`] with
    /// [`Transform::from_trs`] would (same validation, same stored bits), and marks its
    /// subtree for the next [`Scene::update`].
    ///
    /// # Errors
    /// [`SceneError::DenseIndexOutOfRange`] for an index `>= len()`;
    /// [`SceneError::InvalidTransform`] naming the node for a NaN or infinite component or
    /// a rotation that is not a unit quaternion (within 1e-3). Nothing is written then.
    #[inline]
    pub fn set(
        &mut self,
        index: usize,
        translation: Vec3,
        rotation: Quat,
        scale: Vec3,
    ) -> Result<()> {
        let len2 = rotation.length_squared();
        // One branch for the usual case: finite, unit within float precision, in range
        // (the cache index `index + 1` skips the sentinel at 0 and cannot overflow then).
        let finite = translation.is_finite() & scale.is_finite() & rotation.is_finite();
        if !(finite && (len2 - 1.0).abs() <= 4.0 * f32::EPSILON && index < self.len()) {
            return self.set_slow(index, translation, rotation, scale);
        }
        self.store(index + 1, translation, rotation, scale);
        Ok(())
    }

    #[inline(always)]
    fn store(&mut self, i: usize, translation: Vec3, rotation: Quat, scale: Vec3) {
        self.prop.trs[i] = Trs {
            rotation,
            translation,
            scale,
        };
        self.prop.owned[i] = true;
        let i32 = i as u32;
        if self.streaming {
            if i32 >= self.next && i32 - self.next <= STREAM_GAP {
                for j in self.next as usize..=i {
                    self.prop.stream_node(j);
                }
                self.next = i32 + 1;
                self.stream_end = self.stream_end.max(self.prop.end[i]);
                return;
            }
            // Out of order (or far ahead): this write and all later ones are marked.
            self.streaming = false;
        }
        self.lo = self.lo.min(i32);
        self.hi = self.hi.max(self.prop.end[i]);
    }

    /// The checks of [`Transform::validated`], with its error messages, and its
    /// renormalisation of nearly unit quaternions.
    #[cold]
    #[inline(never)]
    fn set_slow(
        &mut self,
        index: usize,
        translation: Vec3,
        rotation: Quat,
        scale: Vec3,
    ) -> Result<()> {
        let len = self.len();
        if index >= len {
            return Err(SceneError::DenseIndexOutOfRange { index, len });
        }
        let i = index + 1;
        let node = crate::NodeId {
            key: self.prop.keys[i],
            scene: self.tag,
        };
        match Transform::from_trs(translation, rotation, scale).validated_for(node)? {
            Transform::Trs {
                translation,
                rotation,
                scale,
            } => self.store(i, translation, rotation, scale),
            // Validation keeps TRS as TRS; were it ever to return a matrix, write its TRS.
            m @ Transform::Matrix(_) => {
                let (t, r, s) = m.to_trs();
                self.store(i, t, r, s)
            }
        }
        Ok(())
    }
}

impl Drop for PoseWriter<'_> {
    fn drop(&mut self) {
        if self.next > 0 {
            self.prop.streamed = self.next;
            // The streamed writes' descendants after the prefix are not computed yet.
            if self.stream_end > self.next {
                self.lo = self.lo.min(self.next);
                self.hi = self.hi.max(self.stream_end);
            }
        }
        if self.lo < self.hi {
            let (lo, hi) = self.prop.bulk;
            self.prop.bulk = if lo < hi {
                (lo.min(self.lo), hi.max(self.hi))
            } else {
                (self.lo, self.hi)
            };
        }
    }
}
