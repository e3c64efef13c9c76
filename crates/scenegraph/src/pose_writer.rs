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
//!   ([`Scene::pose_writer`] takes the [`order_generation`](crate::PropagatedFrame::order_generation) the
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
//!   reports them as changed, as usual;
//! * **ranges**: a caller that holds its values in dense order (a whole pose, a slice of
//!   one) writes them with one [`PoseWriter::set_range`] call, the same writes as `set`
//!   one by one, streamed by a tighter loop;
//! * **parallel ranges**: [`PoseWriter::set_range_par`] takes the values by index and,
//!   for a long streamed run on a pool of several threads, writes and propagates them by
//!   the tasks of the scene's propagation plan ([`Scene::parallel_plan`]) on rayon's
//!   pool, bit for bit what `set_range` gives; [`PoseWriter::set_range_par_each`] does
//!   the same in one pass over the values, each checked by the task that writes it (for
//!   values valid by construction, such as an animation player's samples; a refused value
//!   is skipped, its node keeps its local, and the writes go on, where `set_range` and
//!   `set_range_par` stop at it).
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

use crate::propagate::WriteTarget;
use crate::trs::{Trs, fast_valid};
use crate::{Result, Scene, SceneError, Transform};

/// Writes TRS locals by dense propagation index, see the [module docs](self).
///
/// Obtained from [`Scene::pose_writer`]; borrows the scene mutably, so the order cannot
/// change while it lives. Indices are the public dense indices of
/// [`PropagatedFrame`](crate::PropagatedFrame) (`0..len()`).
pub struct PoseWriter<'a> {
    target: WriteTarget<'a>,
    tag: crate::id::SceneTag,
    /// Cache indices (sentinel at 0) written: `lo..hi`, `hi` past the written subtrees.
    lo: u32,
    hi: u32,
    /// Writes in dense order are propagated right away (see the module docs) while set.
    streaming: bool,
    /// The cache index that continues the run of writes, in order and without a gap,
    /// that streaming started with (0: no such run, or it is over). The usual case, and
    /// the one [`PoseWriter::set`] checks first: while it lasts, `next` is not kept.
    run: u32,
    /// The first cache index streaming computed (0: streaming never started).
    start: u32,
    /// The next cache index streaming computes (nodes before it are final).
    next: u32,
    /// Where streaming first computed an unwritten node (`u32::MAX`: never): every node
    /// in `start..gap` was written.
    gap: u32,
    /// The end of the subtrees of the streamed writes from `gap` on (those before are
    /// found at the end, from the ancestors of `next`): descendants from `next` up to it
    /// still need the pass.
    stream_end: u32,
}

/// Unwritten nodes that streaming computes to keep going past a gap in the writes (more
/// would cost what the writes save when only a few scattered nodes are written).
const STREAM_GAP: u32 = 64;

/// No gap yet.
const NO_GAP: u32 = u32::MAX;

impl Scene {
    /// A [`PoseWriter`] for the dense order of `generation`, or `None` when the order is not
    /// that one (a spawn, despawn, re-link or reorder happened since the caller recorded
    /// [`PropagatedFrame::order_generation`](crate::PropagatedFrame::order_generation), or the order was never built): then call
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
            target: self.prop.write_target(),
            lo: u32::MAX,
            hi: 0,
            streaming: start.is_some(),
            run: start.unwrap_or(0),
            start: start.unwrap_or(0),
            next: start.unwrap_or(0),
            gap: NO_GAP,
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
        self.target.keys.len() - 1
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
        // One branch for the usual case: finite, unit within float precision, in range
        // (the cache index `index + 1` skips the sentinel at 0 and cannot overflow then).
        // Finiteness is read off the composed matrix (which streaming needs anyway), with
        // a few vector instructions: its translation column is `translation`, and column k
        // is `scale[k]` times a unit vector, so it is finite only if both are (a rotation
        // with a NaN or infinite component has a NaN or infinite `len2`). Whatever this
        // refuses (huge finite values too) goes through the full checks of
        // `validate_slow`, which decide.
        // (`Trs::compose` of these values, without building the packed value first: on
        // the hot path it goes straight from registers into the store.)
        let local = Affine3A::from_scale_rotation_translation(scale, rotation, translation);
        if fast_valid(rotation, &local) && index < self.len() {
            let i = index + 1;
            if i as u32 == self.run {
                // The next node of the gap-free run: its parent is final.
                let trs = Trs::new(translation, rotation, scale);
                self.target.store_and_stream(i, trs, local);
                self.run += 1;
            } else {
                self.store_other(i, &Trs::new(translation, rotation, scale), &local);
            }
            Ok(())
        } else {
            self.set_slow(index, Trs::new(translation, rotation, scale))
        }
    }

    /// [`PoseWriter::set`] for values the fast check sends to the full checks.
    #[cold]
    #[inline(never)]
    fn set_slow(&mut self, index: usize, trs: Trs) -> Result<()> {
        let trs = validate_slow(self.target.keys, self.tag, index, trs)?;
        self.store(index + 1, trs, trs.compose());
        Ok(())
    }

    /// Sets the locals of the nodes at dense indices `first`, `first + 1`, … from
    /// `values` (translation, rotation, scale), one after the other: the same as calling
    /// [`PoseWriter::set`] for each value in turn, with the same validation and the same
    /// stored bits, but faster when every node is written in dense order (an animation
    /// player or a simulation that keeps its poses in a dense-ordered buffer): while the
    /// writes continue the writer's run of streamed nodes, they are propagated in one tight
    /// loop that keeps the writer's state in registers.
    ///
    /// Returns how many values were written.
    ///
    /// ```
    /// use armature_scenegraph::{Scene, Transform};
    /// use glam::{Quat, Vec3};
    ///
    /// let mut scene = Scene::new();
    /// let root = scene.spawn(None, Transform::IDENTITY)?;
    /// let arm = scene.spawn(Some(root), Transform::IDENTITY)?;
    /// scene.update();
    /// let generation = scene.frame().order_generation();
    /// // A pose in dense order (here: root 0, arm 1), written in one call.
    /// let pose = [
    ///     (Vec3::Y, Quat::IDENTITY, Vec3::ONE),
    ///     (Vec3::X, Quat::from_rotation_z(0.5), Vec3::ONE),
    /// ];
    /// let mut writer = scene.pose_writer(generation).expect("the order is unchanged");
    /// assert_eq!(writer.set_range(0, pose)?, 2);
    /// drop(writer);
    /// scene.update();
    /// assert_eq!(scene.world(arm)?.translation, glam::Vec3A::new(1.0, 1.0, 0.0));
    /// # Ok::<(), armature_scenegraph::SceneError>(())
    /// ```
    ///
    /// # Errors
    /// The first error [`PoseWriter::set`] would give: [`SceneError::DenseIndexOutOfRange`]
    /// when the values run past `len()`, [`SceneError::InvalidTransform`] for a value that
    /// is not finite or not a unit rotation. That value and the ones after it are not
    /// written; the ones before it are (each write is complete on its own, as with `set`).
    pub fn set_range<I>(&mut self, first: usize, values: I) -> Result<usize>
    where
        I: IntoIterator<Item = (Vec3, Quat, Vec3)>,
    {
        let mut values = values.into_iter();
        let mut index = first;
        loop {
            // The fast loop, while the values continue the gap-free streamed run.
            if self.run != 0 && self.run as usize == index + 1 {
                let (written, rest) = self.target.stream_run(index + 1, &mut values);
                index += written;
                self.run += written as u32;
                match rest {
                    Some((t, r, s)) => self.set(index, t, r, s)?,
                    None => return Ok(index - first),
                }
            } else {
                match values.next() {
                    Some((t, r, s)) => self.set(index, t, r, s)?,
                    None => return Ok(index - first),
                }
            }
            index += 1;
        }
    }

    /// [`PoseWriter::set_range`] of `len` values given by index: node `first + k` gets
    /// `value(k)`. The same writes, stored bits, results and errors as
    /// `set_range(first, (0..len).map(value))`, and on rayon's pool when it pays: with the
    /// `parallel` feature, a pool of more than one thread, at least 16 384 values, and the
    /// writes continuing the writer's run of streamed nodes (a writer on a clean scene,
    /// written in dense order from its first node, as an animation player or a dense pose
    /// buffer writes). Then every value is checked first, in parallel (finite, at most
    /// 1e30 in magnitude, a unit rotation within float precision), and the nodes are
    /// written and propagated by the tasks of the scene's propagation plan (see
    /// [`Scene::parallel_plan`]), bit for bit what the serial writes give: each node's
    /// world matrix depends only on its value and its parent's. A value that fails those
    /// checks (an error, or a rotation the full checks renormalise) sends the whole range
    /// through the serial path, which then writes what `set_range` writes. `value` may be
    /// called more than once per index, from several threads; it should be a plain read.
    ///
    /// Returns how many values were written (`len` on success).
    ///
    /// ```
    /// use armature_scenegraph::{Scene, Transform};
    /// use glam::{Quat, Vec3};
    ///
    /// let mut scene = Scene::new();
    /// let root = scene.spawn(None, Transform::IDENTITY)?;
    /// let arm = scene.spawn(Some(root), Transform::IDENTITY)?;
    /// scene.update();
    /// let pose = [
    ///     (Vec3::Y, Quat::IDENTITY, Vec3::ONE),
    ///     (Vec3::X, Quat::from_rotation_z(0.5), Vec3::ONE),
    /// ];
    /// let mut writer = scene.pose_writer(scene.frame().order_generation()).unwrap();
    /// assert_eq!(writer.set_range_par(0, pose.len(), |k| pose[k])?, 2);
    /// drop(writer);
    /// scene.update();
    /// assert_eq!(scene.world(arm)?.translation, glam::Vec3A::new(1.0, 1.0, 0.0));
    /// # Ok::<(), armature_scenegraph::SceneError>(())
    /// ```
    ///
    /// # Errors
    /// As [`PoseWriter::set_range`] (the values before the failing one are written).
    pub fn set_range_par<F>(&mut self, first: usize, len: usize, value: F) -> Result<usize>
    where
        F: Fn(usize) -> (Vec3, Quat, Vec3) + Sync,
    {
        #[cfg(feature = "parallel")]
        if self.parallel_fits(first, len) && all_strict(len, &value) {
            let a = first + 1;
            if self.target.stream_parallel(a, a + len, &|k| Some(value(k))) {
                self.run = (a + len) as u32;
                return Ok(len);
            }
        }
        self.set_range(first, (0..len).map(value))
    }

    /// Writes node `first + k` from `value(k)` for every `k` in `0..len`, as calling
    /// [`PoseWriter::set`] for each index in turn **and going on past a refused value**
    /// would: every value that passes `set`'s checks is written (the same stored bits as
    /// `set`, including its renormalisation of nearly unit rotations), every refused one
    /// is not (its node keeps its local), and the error is that of the first refused
    /// value. One pass over the values: with the `parallel` feature, on a pool of more
    /// than one thread, for at least 16 384 values continuing the writer's run of streamed
    /// nodes (as for [`PoseWriter::set_range_par`]), each task of the scene's propagation
    /// plan checks each value as it writes and propagates it, instead of a parallel pass
    /// that checks every value before anything is written. Bit for bit the serial result
    /// either way (each node's world matrix depends only on its value and its parent's).
    ///
    /// For values that are valid by construction (an animation player's samples of
    /// validated, finite keys, whose finiteness it checked while sampling): a failure then
    /// cannot happen, and the check costs no pass of its own. Where a rejected range must
    /// stop at the first bad value, as [`PoseWriter::set_range`] does, use
    /// [`PoseWriter::set_range_par`]. `value` may be called more than once per index, from
    /// several threads; it should be a plain read.
    ///
    /// ```
    /// use armature_scenegraph::{Scene, SceneError, Transform};
    /// use glam::{Quat, Vec3};
    ///
    /// let mut scene = Scene::new();
    /// let root = scene.spawn(None, Transform::IDENTITY)?;
    /// let arm = scene.spawn(Some(root), Transform::IDENTITY)?;
    /// scene.update();
    /// let pose = [
    ///     (Vec3::NAN, Quat::IDENTITY, Vec3::ONE), // refused: the root keeps its local
    ///     (Vec3::X, Quat::IDENTITY, Vec3::ONE),
    /// ];
    /// let mut writer = scene.pose_writer(scene.frame().order_generation()).unwrap();
    /// let result = writer.set_range_par_each(0, pose.len(), |k| pose[k]);
    /// assert!(matches!(result, Err(SceneError::InvalidTransform { .. })));
    /// drop(writer);
    /// scene.update();
    /// assert_eq!(scene.local(root)?, Transform::IDENTITY);
    /// assert_eq!(scene.world(arm)?.translation, glam::Vec3A::X);
    /// # Ok::<(), SceneError>(())
    /// ```
    ///
    /// # Errors
    /// [`SceneError::DenseIndexOutOfRange`] when the values run past `len()` (those
    /// indices are not written), [`SceneError::InvalidTransform`] for the first value that
    /// is not finite or not a unit rotation.
    pub fn set_range_par_each<F>(&mut self, first: usize, len: usize, value: F) -> Result<usize>
    where
        F: Fn(usize) -> (Vec3, Quat, Vec3) + Sync,
    {
        #[cfg(feature = "parallel")]
        if self.parallel_fits(first, len) {
            use std::sync::atomic::{AtomicUsize, Ordering};
            let (keys, tag) = (self.target.keys, self.tag);
            let refused = AtomicUsize::new(usize::MAX);
            // `set`'s decision for one value, without its state: the strict check (it
            // implies `set`'s fast check and needs no composed matrix, which the task
            // composes anyway), else the fast check, else the full checks and their
            // renormalisation.
            let checked = |k: usize| {
                let (t, r, s) = value(k);
                if crate::trs::strict_valid(t, r, s) {
                    return Some((t, r, s));
                }
                let local = Affine3A::from_scale_rotation_translation(s, r, t);
                if fast_valid(r, &local) {
                    return Some((t, r, s));
                }
                match validate_slow(keys, tag, first + k, Trs::new(t, r, s)) {
                    Ok(trs) => Some((trs.translation, trs.rotation(), trs.scale)),
                    Err(_) => {
                        refused.fetch_min(k, Ordering::Relaxed);
                        None
                    }
                }
            };
            let a = first + 1;
            if self.target.stream_parallel(a, a + len, &checked) {
                self.run = (a + len) as u32;
                return match refused.into_inner() {
                    usize::MAX => Ok(len),
                    k => {
                        let (t, r, s) = value(k);
                        validate_slow(keys, tag, first + k, Trs::new(t, r, s)).map(|_| len)
                    }
                };
            }
        }
        // Serially: `set_range`'s tight loop, started again after each refused value (the
        // last value it took is the one it refused).
        let (mut error, mut from) = (None, 0);
        while from < len {
            let mut next = from;
            let values = (from..len).map(|k| {
                next = k + 1;
                value(k)
            });
            match self.set_range(first + from, values) {
                Ok(_) => break,
                Err(e @ SceneError::DenseIndexOutOfRange { .. }) => {
                    return Err(error.unwrap_or(e));
                }
                Err(e) => {
                    error.get_or_insert(e);
                }
            }
            from = next;
        }
        error.map_or(Ok(len), Err)
    }

    /// Whether [`PoseWriter::set_range_par`] may write `first..first + len` in parallel.
    #[cfg(feature = "parallel")]
    fn parallel_fits(&self, first: usize, len: usize) -> bool {
        len >= crate::propagate::PARALLEL_MIN_NODES
            && first.checked_add(len).is_some_and(|end| end <= self.len())
            && self.run != 0
            && self.run as usize == first + 1
            && rayon::current_num_threads() > 1
    }

    /// Stores `trs` (composed: `local`) at cache index `i`, streaming it when it can.
    #[inline(always)]
    fn store(&mut self, i: usize, trs: Trs, local: Affine3A) {
        let i32 = i as u32;
        if i32 == self.run {
            // The next node of the gap-free run: its parent is final.
            self.target.store_and_stream(i, trs, local);
            self.run += 1;
            return;
        }
        self.store_other(i, &trs, &local);
    }

    /// [`PoseWriter::store`] past the gap-free run: a gap, an out-of-order write, or no
    /// streaming.
    #[inline(never)]
    fn store_other(&mut self, i: usize, trs: &Trs, local: &Affine3A) {
        let i32 = i as u32;
        if self.run != 0 {
            self.next = self.run;
            self.run = 0;
        }
        if self.streaming {
            if i32 >= self.next && i32 - self.next <= STREAM_GAP {
                if i32 > self.next {
                    self.gap = self.gap.min(self.next);
                    for j in self.next as usize..i {
                        self.target.stream_unwritten(j);
                    }
                }
                self.target.store_and_stream(i, *trs, *local);
                // Before the first gap the subtree ends are not needed per write (see Drop).
                if self.gap != NO_GAP {
                    self.stream_end = self.stream_end.max(self.target.end[i]);
                }
                self.next = i32 + 1;
                return;
            }
            // Out of order (or far ahead): this write and all later ones are marked.
            self.streaming = false;
        }
        self.target.store(i, *trs);
        self.lo = self.lo.min(i32);
        self.hi = self.hi.max(self.target.end[i]);
    }
}

/// Every value of `value(0..len)` passes [`strict_valid`](crate::trs::strict_valid),
/// checked on rayon's pool (no allocation).
#[cfg(feature = "parallel")]
fn all_strict<F>(len: usize, value: &F) -> bool
where
    F: Fn(usize) -> (Vec3, Quat, Vec3) + Sync,
{
    use rayon::prelude::*;
    (0..len)
        .into_par_iter()
        .with_min_len(crate::propagate::MIN_TASK_NODES)
        .all(|k| {
            let (t, r, s) = value(k);
            crate::trs::strict_valid(t, r, s)
        })
}

/// The checks of [`Transform::validated`], with its error messages, and its
/// renormalisation of nearly unit quaternions, for the value of cache index `index + 1`.
#[cold]
#[inline(never)]
fn validate_slow(
    keys: &[crate::id::NodeKey],
    tag: crate::id::SceneTag,
    index: usize,
    trs: Trs,
) -> Result<Trs> {
    let (translation, rotation, scale) = (trs.translation, trs.rotation(), trs.scale);
    let len = keys.len() - 1;
    if index >= len {
        return Err(SceneError::DenseIndexOutOfRange { index, len });
    }
    let node = crate::NodeId {
        key: keys[index + 1],
        scene: tag,
    };
    Ok(
        match Transform::from_trs(translation, rotation, scale).validated_for(node)? {
            Transform::Trs {
                translation,
                rotation,
                scale,
            } => Trs::new(translation, rotation, scale),
            // Validation keeps TRS as TRS; were it ever to return a matrix, write its TRS.
            m @ Transform::Matrix(_) => {
                let (t, r, s) = m.to_trs();
                Trs::new(t, r, s)
            }
        },
    )
}

impl Drop for PoseWriter<'_> {
    fn drop(&mut self) {
        if self.run != 0 {
            self.next = self.run;
        }
        if self.next > 0 {
            *self.target.streamed = self.next;
            // The streamed writes' descendants after the prefix are not computed yet: those
            // of the writes from the first gap on end at `stream_end`, and those of the
            // gap-free run before it are ancestors of `next` (a subtree is contiguous).
            let upto = self.gap.min(self.next);
            let end = self
                .stream_end
                .max(self.target.ancestors_end(self.next, self.start, upto));
            if end > self.next {
                self.lo = self.lo.min(self.next);
                self.hi = self.hi.max(end);
            }
        }
        if self.lo < self.hi {
            let (lo, hi) = *self.target.bulk;
            *self.target.bulk = if lo < hi {
                (lo.min(self.lo), hi.max(self.hi))
            } else {
                (self.lo, self.hi)
            };
        }
    }
}

/// Sparse writes of a dense range (a crowd), see [`PoseWriter::set_sparse_par`].
impl PoseWriter<'_> {
    /// Writes node `first + k` for each `k` in `0..len` where `value(k)` is
    /// `Some((translation, rotation, scale))`, and leaves the others as they are: the same
    /// writes, stored bits, results and errors as calling [`PoseWriter::set`] for each
    /// `Some` value in increasing order, on rayon's pool when it pays (as
    /// [`PoseWriter::set_range_par`]: the `parallel` feature, a range of at least 16 384
    /// nodes continuing the writer's run of streamed nodes, or starting a few unwritten
    /// nodes after it, and every value passing the strict check; on a pool of one thread
    /// too, where the tasks run in turn). Then the range is written and propagated by the
    /// tasks of the scene's propagation plan, a node that is not written recomputed from
    /// its own local, as the serial writer computes the gaps it streams over. This writes
    /// poses that are kept apart but lie in dense order one after the other (a crowd's
    /// characters: each a run of joints under an unwritten root) in one parallel pass.
    /// Every node of the range is then streamed, written or not: until the next
    /// [`Scene::update`] the frame already shows the new world matrices of all of them,
    /// also past a run of more than 64 unwritten nodes or after the last written one,
    /// which serial writes leave to the update (after it the scene is the same either
    /// way). `value` may be called more than once per index, from several threads; it
    /// should be a plain read.
    ///
    /// Returns how many values were written.
    ///
    /// ```
    /// use armature_scenegraph::{Scene, Transform};
    /// use glam::{Quat, Vec3};
    ///
    /// let mut scene = Scene::new();
    /// let root = scene.spawn(None, Transform::from_translation(Vec3::Z))?;
    /// let arm = scene.spawn(Some(root), Transform::IDENTITY)?;
    /// scene.update();
    /// let arm_pose = (Vec3::X, Quat::IDENTITY, Vec3::ONE);
    /// let mut writer = scene.pose_writer(scene.frame().order_generation()).unwrap();
    /// // Dense order: root 0 (kept), arm 1 (written).
    /// assert_eq!(writer.set_sparse_par(0, 2, |k| (k == 1).then_some(arm_pose))?, 1);
    /// drop(writer);
    /// scene.update();
    /// assert_eq!(scene.world(arm)?.translation, glam::Vec3A::new(1.0, 0.0, 1.0));
    /// # Ok::<(), armature_scenegraph::SceneError>(())
    /// ```
    ///
    /// # Errors
    /// As [`PoseWriter::set`], for the first value it refuses (the values before it are
    /// written).
    pub fn set_sparse_par<F>(&mut self, first: usize, len: usize, value: F) -> Result<usize>
    where
        F: Fn(usize) -> Option<(Vec3, Quat, Vec3)> + Sync,
    {
        #[cfg(feature = "parallel")]
        {
            // Unwritten nodes between the streamed run and `first` (a crowd's first
            // root) join the range as nodes to keep: the serial writes would stream over
            // that gap the same way.
            let lead = (first + 1)
                .checked_sub(self.run as usize)
                .filter(|&lead| self.run != 0 && lead <= STREAM_GAP as usize)
                .unwrap_or(0);
            let value = |k: usize| if k < lead { None } else { value(k - lead) };
            if self.sparse_fits(first - lead, len + lead)
                && let Some(written) = count_strict(len + lead, &value)
            {
                let a = first + 1 - lead;
                if self.target.stream_parallel(a, a + lead + len, &value) {
                    self.run = (a + lead + len) as u32;
                    return Ok(written);
                }
            }
        }
        let mut written = 0;
        for k in 0..len {
            if let Some((t, r, s)) = value(k) {
                self.set(first + k, t, r, s)?;
                written += 1;
            }
        }
        Ok(written)
    }
}

#[cfg(feature = "parallel")]
impl PoseWriter<'_> {
    /// Whether [`PoseWriter::set_sparse_par`] may write `first..first + len` by the
    /// plan's tasks: [`PoseWriter::set_range_par`]'s conditions, on any pool. On a pool
    /// of one thread the tasks run one after the other: the tasks' tight loop then beats
    /// the writer's per-index path over the gaps between sparse runs (every write after
    /// a gap takes the writer's out-of-line path).
    fn sparse_fits(&self, first: usize, len: usize) -> bool {
        len >= crate::propagate::PARALLEL_MIN_NODES
            && first.checked_add(len).is_some_and(|end| end <= self.len())
            && self.run != 0
            && self.run as usize == first + 1
    }
}

/// How many of `value(0..len)` are `Some`, when every one of them passes
/// [`strict_valid`](crate::trs::strict_valid) (`None` otherwise), checked on rayon's
/// pool.
#[cfg(feature = "parallel")]
fn count_strict<F>(len: usize, value: &F) -> Option<usize>
where
    F: Fn(usize) -> Option<(Vec3, Quat, Vec3)> + Sync,
{
    use rayon::prelude::*;
    (0..len)
        .into_par_iter()
        .with_min_len(crate::propagate::MIN_TASK_NODES)
        .map(|k| match value(k) {
            None => Some(0),
            Some((t, r, s)) => crate::trs::strict_valid(t, r, s).then_some(1),
        })
        .try_reduce(|| 0, |x, y| Some(x + y))
}
