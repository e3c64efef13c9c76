//! Transform propagation: turning local transforms into world and normal matrices.
//!
//! The scene keeps, beside the slotmap, a dense copy of the hierarchy in depth-first
//! pre-order (parents before children): per node its slot key, the dense index of its
//! parent, the end of its subtree, its local matrix, and the results (world matrix,
//! normal matrix, flags). Index 0 is a sentinel with the identity as world matrix: roots
//! point at it, so the inner loop is one branch-free line,
//! `world[i] = world[parent[i]] * local[i]`.
//!
//! * The order is rebuilt only when the topology changes (spawn, despawn, re-link,
//!   reorder); [`Scene::set_local`] writes the dense local in place and records the node as
//!   dirty.
//! * [`Scene::update`] sorts the dirty list (already sorted when nodes were set in
//!   hierarchy order) and recomputes the subtree of each dirty node that is not already
//!   inside a recomputed subtree. A subtree is a contiguous range in pre-order, so one
//!   moved node costs its subtree, and a frame where nothing moved returns at once.
//! * When most of a large scene must be recomputed, the `parallel` feature splits the
//!   order into disjoint contiguous ranges of sibling subtrees ("tasks") below a small
//!   serial "spine", and runs the tasks on rayon with `join` over split slices (safe code,
//!   no allocation per frame).
//!
//! The reference algorithm, the matrix-stack traversal, is [`Scene::traverse`]; tests
//! check that both give bit-identical matrices.

use std::ops::Range;

use glam::{Affine3A, Mat3A, Quat, Vec3};
use slotmap::{Key, SlotMap};

use crate::Scene;
use crate::id::NodeKey;
use crate::node::{NONE, Node};
use crate::transform::Transform;
use crate::trs::Trs;

const FLAG_MIRRORED: u8 = 1;
const FLAG_SINGULAR: u8 = 2;
/// `trs[i]` is the authoritative local of dense node `i` (see [`Scene::local_of_key`]):
/// kept in the flags byte that streaming and the pass write anyway, so marking a written
/// node costs no store of its own. Every writer of `flags` keeps this bit.
const FLAG_OWNED: u8 = 4;

/// Scenes smaller than this are always propagated on the calling thread.
#[cfg(feature = "parallel")]
pub(crate) const PARALLEL_MIN_NODES: usize = 16 * 1024;
/// The smallest range of nodes worth a rayon task.
#[cfg(feature = "parallel")]
pub(crate) const MIN_TASK_NODES: usize = 4096;
/// The plan aims at this many tasks (of at least [`MIN_TASK_NODES`] each): enough for
/// rayon's work stealing to even out uneven subtrees on many cores (a task of 4 096 nodes
/// costs about 0.1 ms, its scheduling about a microsecond).
#[cfg(feature = "parallel")]
const TARGET_TASKS: usize = 256;

/// What one [`Scene::update`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct UpdateStats {
    /// The depth-first order was rebuilt (the topology had changed).
    pub rebuilt: bool,
    /// How many nodes had their world matrix recomputed.
    pub recomputed: usize,
    /// The recomputation ran on rayon's pool.
    pub parallel: bool,
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Task {
    start: u32,
    end: u32,
    #[cfg_attr(not(feature = "parallel"), allow(dead_code))]
    parent: u32,
}

#[derive(Default)]
pub(crate) struct Propagation {
    /// The dense order matches the topology.
    valid: bool,
    /// The dense arrays hold the result of an update.
    propagated: bool,
    /// Normal matrices are computed by `update` (default) or on request.
    skip_normals: bool,
    /// `normal`/`flags` match `world`.
    normals_fresh: bool,
    pub(crate) keys: Vec<NodeKey>,
    parent: Vec<u32>,
    pub(crate) end: Vec<u32>,
    local: Vec<Affine3A>,
    /// Per dense index, a TRS local written by a [`PoseWriter`](crate::PoseWriter); it is
    /// the node's local (the node's own copy is stale) where `flags` has [`FLAG_OWNED`],
    /// and the pass composes it.
    trs: Vec<Trs>,
    /// Some [`FLAG_OWNED`] bit is set (so a rebuild must copy those locals back first).
    pub(crate) any_owned: bool,
    /// Dense range `lo..hi` written by pose writers since the last update (`lo >= hi`:
    /// none); `hi` covers the written nodes' subtrees.
    pub(crate) bulk: (u32, u32),
    /// Nodes `1..streamed` were propagated by pose writers as they wrote (see
    /// [`Propagation::stream_start`]) since the last update; 0 or 1: none.
    pub(crate) streamed: u32,
    world: Vec<Affine3A>,
    normal: Vec<Mat3A>,
    flags: Vec<u8>,
    /// Per dense index: the node is in `dirty`.
    marked: Vec<bool>,
    dirty: Vec<u32>,
    changed: Vec<Range<usize>>,
    generation: u64,
    /// How many times `update` ran.
    updates: u64,
    stack: Vec<(NodeKey, u32)>,
    spine: Vec<u32>,
    tasks: Vec<Task>,
    task_parent_world: Vec<Affine3A>,
}

impl Propagation {
    pub(crate) fn reserve(&mut self, n: usize) {
        let n = n + 1;
        self.keys.reserve(n);
        self.parent.reserve(n);
        self.end.reserve(n);
        self.local.reserve(n);
        self.trs.reserve(n);
        self.world.reserve(n);
        self.normal.reserve(n);
        self.flags.reserve(n);
        self.marked.reserve(n);
    }

    pub(crate) fn invalidate(&mut self) {
        self.valid = false;
    }

    /// The dense arrays hold a propagation of the current topology.
    pub(crate) fn covers_topology(&self) -> bool {
        self.valid && self.propagated
    }

    /// The dense order is current and of `generation` (what a pose writer needs).
    pub(crate) fn order_is(&self, generation: u64) -> bool {
        self.valid && self.generation == generation
    }

    /// The local that a pose writer stored for dense node `dense`, if it is the node's
    /// current local.
    #[inline]
    pub(crate) fn owned_local(&self, dense: u32) -> Option<Transform> {
        let i = dense as usize;
        let owned = self.flags.get(i).is_some_and(|f| f & FLAG_OWNED != 0);
        (self.any_owned && owned).then(|| self.trs[i].into())
    }

    #[inline]
    pub(crate) fn local_changed(&mut self, dense: u32, local: &Transform) {
        if dense == NONE {
            return;
        }
        let i = dense as usize;
        // The node's own copy is authoritative again (also before a pending rebuild).
        if let Some(f) = self.flags.get_mut(i) {
            *f &= !FLAG_OWNED;
        }
        if !self.valid {
            return;
        }
        self.local[i] = local.to_affine();
        if !self.marked[i] {
            self.marked[i] = true;
            self.dirty.push(dense);
        }
    }

    /// Makes the order valid without computing anything (for the reference algorithm).
    fn ensure_order(&mut self, nodes: &mut SlotMap<NodeKey, Node>, roots: &[NodeKey]) -> bool {
        let rebuilt = !self.valid;
        if rebuilt {
            self.rebuild(nodes, roots);
        }
        rebuilt
    }

    /// Where a pose writer may propagate as it writes (the first cache index it may
    /// compute), or `None`: only when every world matrix is that of the last update (or of
    /// an earlier writer's streamed prefix), i.e. nothing is dirty, no writer range is
    /// pending and the normals are current. A writer that writes nodes in dense order from
    /// there then computes each world (and normal) matrix right away — its parent's is
    /// final — and `update` has nothing left to do for them.
    pub(crate) fn stream_start(&self) -> Option<u32> {
        let normals_ok = self.skip_normals || self.normals_fresh;
        let clean = self.valid
            && self.propagated
            && normals_ok
            && self.dirty.is_empty()
            && self.bulk.0 >= self.bulk.1;
        clean.then_some(self.streamed.max(1))
    }

    /// The arrays a pose writer writes and streams into, borrowed apart (so that a
    /// writer's loop keeps their addresses in registers).
    pub(crate) fn write_target(&mut self) -> WriteTarget<'_> {
        WriteTarget {
            trs: &mut self.trs,
            flags: &mut self.flags,
            parent: &self.parent,
            end: &self.end,
            local: &self.local,
            world: &mut self.world,
            normal: &mut self.normal,
            normals: !self.skip_normals,
            keys: &self.keys,
            bulk: &mut self.bulk,
            streamed: &mut self.streamed,
            spine: &self.spine,
            tasks: &self.tasks,
            task_parent_world: &mut self.task_parent_world,
        }
    }

    /// Stores a world matrix computed elsewhere (the matrix-stack traversal).
    fn store(&mut self, dense: u32, world: Affine3A) {
        let i = dense as usize;
        self.world[i] = world;
        let (n, f) = normal_and_flags(&world);
        self.normal[i] = n;
        self.flags[i] = f | (self.flags[i] & FLAG_OWNED);
    }

    #[inline]
    fn index(&self, dense: u32) -> Option<usize> {
        (self.propagated && dense != NONE && (dense as usize) < self.world.len())
            .then_some(dense as usize)
    }

    pub(crate) fn world(&self, dense: u32) -> Option<Affine3A> {
        self.index(dense).map(|i| self.world[i])
    }

    pub(crate) fn normal(&self, dense: u32) -> Option<Mat3A> {
        let i = self.index(dense)?;
        Some(if self.normals_fresh {
            self.normal[i]
        } else {
            crate::math::normal_matrix(self.world[i].matrix3).matrix
        })
    }

    pub(crate) fn mirrored(&self, dense: u32) -> Option<bool> {
        let i = self.index(dense)?;
        Some(if self.normals_fresh {
            self.flags[i] & FLAG_MIRRORED != 0
        } else {
            // The stored flags' own rule, from the same normal-matrix result.
            normal_and_flags(&self.world[i]).1 & FLAG_MIRRORED != 0
        })
    }

    pub(crate) fn singular(&self, dense: u32) -> Option<bool> {
        let i = self.index(dense)?;
        Some(if self.normals_fresh {
            self.flags[i] & FLAG_SINGULAR != 0
        } else {
            crate::math::normal_matrix(self.world[i].matrix3).singular
        })
    }

    /// Copies the locals that pose writers own back into their nodes (before the dense
    /// order is rebuilt). Despawned nodes are skipped: their keys no longer resolve.
    fn return_owned(&mut self, nodes: &mut SlotMap<NodeKey, Node>) {
        if !self.any_owned {
            return;
        }
        for (i, f) in self.flags.iter_mut().enumerate() {
            let owned = *f & FLAG_OWNED != 0;
            *f &= !FLAG_OWNED;
            if owned && let Some(node) = nodes.get_mut(self.keys[i]) {
                node.local = self.trs[i].into();
            }
        }
        self.any_owned = false;
    }

    /// Rebuilds the dense pre-order from the slotmap. Allocates only when the scene grew.
    fn rebuild(&mut self, nodes: &mut SlotMap<NodeKey, Node>, roots: &[NodeKey]) {
        self.return_owned(nodes);
        self.bulk = (0, 0);
        self.streamed = 0;
        let n = nodes.len() + 1;
        self.keys.clear();
        self.parent.clear();
        self.local.clear();
        self.keys.push(NodeKey::null());
        self.parent.push(0);
        self.local.push(Affine3A::IDENTITY);
        self.stack.clear();
        self.stack.extend(roots.iter().rev().map(|&k| (k, 0u32)));
        while let Some((k, p)) = self.stack.pop() {
            let i = self.keys.len() as u32;
            let node = &mut nodes[k];
            node.dense = i;
            self.keys.push(k);
            self.parent.push(p);
            self.local.push(node.local.to_affine());
            self.stack
                .extend(node.children.iter().rev().map(|&c| (c, i)));
        }
        debug_assert_eq!(self.keys.len(), n, "every node is reachable from a root");
        self.end.clear();
        self.end.extend((0..n as u32).map(|i| i + 1));
        self.end[0] = n as u32;
        for i in (1..n).rev() {
            let p = self.parent[i] as usize;
            if self.end[i] > self.end[p] {
                self.end[p] = self.end[i];
            }
        }
        self.trs.resize(n, Trs::IDENTITY);
        self.world.resize(n, Affine3A::IDENTITY);
        self.normal.resize(n, Mat3A::IDENTITY);
        // No FLAG_OWNED is left (`return_owned` above); the rest is recomputed.
        self.flags.resize(n, 0);
        self.marked.clear();
        self.marked.resize(n, false);
        self.dirty.clear();
        self.world[0] = Affine3A::IDENTITY;
        self.normal[0] = Mat3A::IDENTITY;
        self.plan();
        self.valid = true;
        self.generation += 1;
    }

    /// Splits the order into a serial spine and parallel tasks (see the module docs).
    fn plan(&mut self) {
        self.spine.clear();
        self.tasks.clear();
        #[cfg(feature = "parallel")]
        {
            let n = self.keys.len();
            if n < PARALLEL_MIN_NODES {
                return;
            }
            let target = (n / TARGET_TASKS).max(MIN_TASK_NODES) as u32;
            let mut i = 1u32;
            while (i as usize) < n {
                let size = self.end[i as usize] - i;
                if size <= target {
                    let p = self.parent[i as usize];
                    let start = i;
                    let mut e = self.end[i as usize];
                    while (e as usize) < n
                        && self.parent[e as usize] == p
                        && self.end[e as usize] - start <= target
                    {
                        e = self.end[e as usize];
                    }
                    self.tasks.push(Task {
                        start,
                        end: e,
                        parent: p,
                    });
                    i = e;
                } else {
                    self.spine.push(i);
                    i += 1;
                }
            }
            self.task_parent_world
                .resize(self.tasks.len(), Affine3A::IDENTITY);
        }
    }

    /// Recomputes `range` serially. The parent of `range.start` must be up to date.
    fn run_range(&mut self, range: Range<usize>) {
        let (start, end) = (range.start, range.end);
        let parent = &self.parent[start..end];
        let local = &self.local[start..end];
        let trs = &self.trs[start..end];
        let world = &mut self.world[..end];
        let flags = &mut self.flags[start..end];
        if self.skip_normals {
            let nodes = parent.iter().zip(local).zip(trs).zip(flags.iter());
            for (k, (((&p, l), t), &f)) in nodes.enumerate() {
                world[start + k] = world[p as usize] * local_of(f, l, t);
            }
        } else {
            let normal = &mut self.normal[start..end];
            let nodes = parent.iter().zip(local).zip(trs).zip(flags.iter_mut());
            for (k, (((&p, l), t), f)) in nodes.enumerate() {
                let w = world[p as usize] * local_of(*f, l, t);
                world[start + k] = w;
                let (n, computed) = normal_and_flags(&w);
                normal[k] = n;
                *f = computed | (*f & FLAG_OWNED);
            }
        }
    }

    /// The full pass on rayon's pool: the spine on the calling thread, then the tasks; with
    /// `clear_marked`, [`Propagation::marked`] is reset beside the tasks (a job that the
    /// other threads take first), not after them on the calling thread.
    #[cfg(feature = "parallel")]
    fn run_parallel(&mut self, clear_marked: bool) {
        let normals = !self.skip_normals;
        for s in 0..self.spine.len() {
            let i = self.spine[s] as usize;
            self.run_range(i..i + 1);
        }
        for (t, task) in self.tasks.iter().enumerate() {
            self.task_parent_world[t] = self.world[task.parent as usize];
        }
        let Some(first) = self.tasks.first() else {
            if clear_marked {
                self.marked.fill(false);
            }
            return;
        };
        let base = first.start as usize;
        let n = self.world.len();
        let (local, parent) = (&self.local[..], &self.parent[..]);
        let out = Out {
            world: &mut self.world[base..n],
            normal: &mut self.normal[base..n],
            flags: &mut self.flags[base..n],
            trs: &mut self.trs[base..n],
        };
        let (tasks, parent_world) = (&self.tasks[..], &self.task_parent_world[..]);
        let pass = || {
            split_tasks(tasks, parent_world, base, out, &|task, pw, base, out| {
                let (start, end) = (task.start as usize, task.end as usize);
                run_task(
                    start,
                    pw,
                    normals,
                    &parent[start..end],
                    &local[start..end],
                    out.trim(start - base, end - base),
                );
            });
        };
        if clear_marked {
            let marked = &mut self.marked;
            rayon::join(pass, || marked.fill(false));
        } else {
            pass();
        }
    }

    /// How [`Scene::update`] splits a full pass of the current order (see
    /// [`Scene::parallel_plan`]).
    fn parallel_plan(&self) -> ParallelPlan {
        let sizes = self.tasks.iter().map(|t| (t.end - t.start) as usize);
        ParallelPlan {
            nodes: self.keys.len().saturating_sub(1),
            spine: self.spine.len(),
            tasks: self.tasks.len(),
            largest_task: sizes.clone().max().unwrap_or(0),
            smallest_task: sizes.min().unwrap_or(0),
        }
    }

    /// The full pass (in parallel when the plan has tasks and the pool several threads);
    /// with `clear_marked`, also resets [`Propagation::marked`]. Returns whether it ran in
    /// parallel.
    fn run_all(&mut self, clear_marked: bool) -> bool {
        let n = self.keys.len();
        #[cfg(feature = "parallel")]
        if !self.tasks.is_empty() && n >= PARALLEL_MIN_NODES && rayon::current_num_threads() > 1 {
            self.run_parallel(clear_marked);
            return true;
        }
        self.run_range(1..n);
        if clear_marked {
            self.marked.fill(false);
        }
        false
    }

    fn update(&mut self, nodes: &mut SlotMap<NodeKey, Node>, roots: &[NodeKey]) -> UpdateStats {
        let mut stats = UpdateStats::default();
        self.updates += 1;
        self.changed.clear();
        let n_total = nodes.len() + 1;
        // Normals were off and are wanted again: every node needs them.
        let normals_stale = !self.skip_normals && !self.normals_fresh;
        if !self.valid {
            self.rebuild(nodes, roots);
            stats.rebuilt = true;
        }
        let (lo, hi) = std::mem::take(&mut self.bulk);
        let bulk = lo..hi.max(lo);
        // What pose writers propagated as they wrote is final (and changed).
        let streamed = std::mem::take(&mut self.streamed).max(1) as usize;
        if streamed > 1 {
            self.changed.push(0..streamed - 1);
            stats.recomputed += streamed - 1;
        }
        if stats.rebuilt || (normals_stale && self.propagated) || bulk.len() * 2 > n_total {
            stats.parallel = self.run_all(false);
            stats.recomputed = n_total - 1;
            self.changed.push(0..n_total - 1);
        } else if self.dirty.len() * 2 > n_total {
            // Most nodes were set one by one: a full pass is cheaper than sorting them.
            stats.parallel = self.run_all(true);
            stats.recomputed = n_total - 1;
            self.changed.push(0..n_total - 1);
            self.dirty.clear();
        } else if !self.dirty.is_empty() || !bulk.is_empty() {
            // The pose writers' range first, then the dirty subtrees outside it (a dirty
            // subtree overlapping it is recomputed again, after it: parents first).
            if !bulk.is_empty() {
                self.run_range(bulk.start as usize..bulk.end as usize);
                self.changed
                    .push(bulk.start as usize - 1..bulk.end as usize - 1);
                stats.recomputed += bulk.len();
            }
            let inside = |i: u32, end: &[u32]| bulk.contains(&i) && end[i as usize] <= bulk.end;
            self.dirty.sort_unstable();
            let mut covered = 0u32;
            let mut total = 0usize;
            for &i in &self.dirty {
                if i >= covered && !inside(i, &self.end) {
                    covered = self.end[i as usize];
                    total += (covered - i) as usize;
                }
            }
            stats.recomputed += total;
            if total * 2 > n_total {
                stats.parallel = self.run_all(false);
                self.changed.clear();
                self.changed.push(0..n_total - 1);
                stats.recomputed = n_total - 1;
            } else {
                let mut covered = 0u32;
                for d in 0..self.dirty.len() {
                    let i = self.dirty[d];
                    if i >= covered && !inside(i, &self.end) {
                        covered = self.end[i as usize];
                        self.run_range(i as usize..covered as usize);
                        self.changed.push(i as usize - 1..covered as usize - 1);
                    }
                }
            }
        }
        for &i in &self.dirty {
            self.marked[i as usize] = false;
        }
        self.dirty.clear();
        self.normals_fresh = !self.skip_normals;
        self.propagated = true;
        stats
    }
}

impl Propagation {
    fn finish_reference(&mut self) {
        self.updates += 1;
        self.bulk = (0, 0);
        self.streamed = 0;
        self.marked.fill(false);
        self.dirty.clear();
        self.changed.clear();
        self.changed.push(0..self.keys.len() - 1);
        self.normals_fresh = true;
        self.propagated = true;
    }
}

/// What a [`PoseWriter`](crate::PoseWriter) writes into: the dense arrays of
/// [`Propagation`], borrowed apart ([`Propagation::write_target`]).
pub(crate) struct WriteTarget<'a> {
    trs: &'a mut [Trs],
    flags: &'a mut [u8],
    parent: &'a [u32],
    pub(crate) end: &'a [u32],
    local: &'a [Affine3A],
    world: &'a mut [Affine3A],
    normal: &'a mut [Mat3A],
    normals: bool,
    pub(crate) keys: &'a [NodeKey],
    /// [`Propagation::bulk`].
    pub(crate) bulk: &'a mut (u32, u32),
    /// [`Propagation::streamed`].
    pub(crate) streamed: &'a mut u32,
    /// The parallel plan ([`Propagation::plan`]), for `WriteTarget::stream_parallel`.
    #[cfg_attr(not(feature = "parallel"), allow(dead_code))]
    spine: &'a [u32],
    #[cfg_attr(not(feature = "parallel"), allow(dead_code))]
    tasks: &'a [Task],
    #[cfg_attr(not(feature = "parallel"), allow(dead_code))]
    task_parent_world: &'a mut [Affine3A],
}

impl WriteTarget<'_> {
    /// Stores `trs` as the local of cache node `i` (marks it owned) without propagating.
    #[inline(always)]
    pub(crate) fn store(&mut self, i: usize, trs: Trs) {
        self.trs[i] = trs;
        self.flags[i] |= FLAG_OWNED;
    }

    /// Stores `trs` as the local of cache node `i` and recomputes the node from its
    /// parent's world matrix (final) and `local`, `trs` composed: the pass's arithmetic on
    /// the matrix the writer composed from the values in hand, not read back from the
    /// store (which may still be waiting for its cache line), and one flags store that
    /// marks the node owned as well.
    #[inline(always)]
    pub(crate) fn store_and_stream(&mut self, i: usize, trs: Trs, local: Affine3A) {
        // The product first, while `local` is still in registers.
        let w = self.world[self.parent[i] as usize] * local;
        self.trs[i] = trs;
        self.world[i] = w;
        if self.normals {
            // Straight into the arrays (a returned tuple would go through the stack).
            let n = crate::math::normal_matrix(w.matrix3);
            self.normal[i] = n.matrix;
            self.flags[i] = flag_bits(&n) | FLAG_OWNED;
        } else {
            self.flags[i] |= FLAG_OWNED;
        }
    }

    /// Streams the values of `values` into cache nodes `i`, `i + 1`, … as
    /// [`WriteTarget::store_and_stream`] does, while they pass the writer's fast checks
    /// (finite, unit rotation within float precision, inside the order). Returns how many
    /// it wrote and the value it stopped at, if any (for the writer's full path).
    #[inline]
    pub(crate) fn stream_run<I>(
        &mut self,
        i: usize,
        values: &mut I,
    ) -> (usize, Option<(Vec3, Quat, Vec3)>)
    where
        I: Iterator<Item = (Vec3, Quat, Vec3)>,
    {
        let n = self.keys.len();
        let mut j = i;
        for (t, r, s) in values.by_ref() {
            let trs = Trs::new(t, r, s);
            let local = trs.compose();
            if !(j < n && crate::trs::fast_valid(r, &local)) {
                return (j - i, Some((t, r, s)));
            }
            self.store_and_stream(j, trs, local);
            j += 1;
        }
        (j - i, None)
    }

    /// Streams cache nodes `a..b` on rayon's pool, node `j` from `value(j - a)`, as
    /// [`WriteTarget::store_and_stream`] one after the other would (bit for bit: each
    /// node's result depends only on its value and its parent's world matrix). Nodes before
    /// `a` must be final and every value must be one the writer stores as given (it passed
    /// its checks); a `None` value leaves the node's local as it is and recomputes the node
    /// as [`WriteTarget::stream_unwritten`] does (a value the writer's checks refused).
    /// On the calling thread first: the nodes before the first task of the plan that starts
    /// in `a..b` (the rest of a task begun before `a`, spine nodes) and the spine nodes
    /// between the tasks; then the tasks, clipped at `b`, in parallel. Returns `false`
    /// (nothing written) when fewer than two tasks start in `a..b`: then stream serially.
    #[cfg(feature = "parallel")]
    pub(crate) fn stream_parallel<F>(&mut self, a: usize, b: usize, value: &F) -> bool
    where
        F: Fn(usize) -> Option<(Vec3, Quat, Vec3)> + Sync,
    {
        let tasks: &[Task] = self.tasks;
        let first = tasks.partition_point(|t| (t.start as usize) < a);
        let last = tasks.partition_point(|t| (t.start as usize) < b);
        if last < first + 2 || b > self.keys.len() {
            return false;
        }
        let tasks = &tasks[first..last];
        let p0 = tasks[0].start as usize;
        for j in a..p0 {
            self.stream_value(j, value(j - a));
        }
        let spine: &[u32] = self.spine;
        let s0 = spine.partition_point(|&i| (i as usize) < p0);
        for &i in spine[s0..].iter().take_while(|&&i| (i as usize) < b) {
            let i = i as usize;
            self.stream_value(i, value(i - a));
        }
        let parent_world = &mut self.task_parent_world[first..last];
        for (w, t) in parent_world.iter_mut().zip(tasks) {
            *w = self.world[t.parent as usize];
        }
        let (parent, local, normals) = (self.parent, self.local, self.normals);
        let out = Out {
            world: &mut self.world[p0..b],
            normal: &mut self.normal[p0..b],
            flags: &mut self.flags[p0..b],
            trs: &mut self.trs[p0..b],
        };
        split_tasks(tasks, parent_world, p0, out, &|task, pw, base, out| {
            let (start, end) = (task.start as usize, (task.end as usize).min(b));
            for (j, &p) in parent.iter().enumerate().take(end).skip(start) {
                let p = p as usize;
                let pwj = if p < start { pw } else { out.world[p - base] };
                let Some((t, r, s)) = value(j - a) else {
                    // Refused: the node keeps its local (`stream_unwritten`'s arithmetic).
                    let owned = out.flags[j - base] & FLAG_OWNED;
                    let w = pwj * local_of(owned, &local[j], &out.trs[j - base]);
                    out.world[j - base] = w;
                    if normals {
                        let (n, f) = normal_and_flags(&w);
                        out.normal[j - base] = n;
                        out.flags[j - base] = f | owned;
                    }
                    continue;
                };
                let trs = Trs::new(t, r, s);
                // `store_and_stream`'s arithmetic and stores.
                let w = pwj * trs.compose();
                out.trs[j - base] = trs;
                out.world[j - base] = w;
                if normals {
                    let n = crate::math::normal_matrix(w.matrix3);
                    out.normal[j - base] = n.matrix;
                    out.flags[j - base] = flag_bits(&n) | FLAG_OWNED;
                } else {
                    out.flags[j - base] |= FLAG_OWNED;
                }
            }
        });
        true
    }

    /// [`WriteTarget::store_and_stream`] of a value that passed the writer's checks
    /// (`None`: [`WriteTarget::stream_unwritten`]).
    #[cfg(feature = "parallel")]
    #[inline]
    fn stream_value(&mut self, j: usize, value: Option<(Vec3, Quat, Vec3)>) {
        let Some((t, r, s)) = value else {
            self.stream_unwritten(j);
            return;
        };
        let trs = Trs::new(t, r, s);
        self.store_and_stream(j, trs, trs.compose());
    }

    /// Recomputes cache node `j`, not written now, from its parent's world matrix (final)
    /// and its current local, as the pass would.
    #[inline]
    pub(crate) fn stream_unwritten(&mut self, j: usize) {
        let owned = self.flags[j] & FLAG_OWNED;
        let w = self.world[self.parent[j] as usize] * local_of(owned, &self.local[j], &self.trs[j]);
        self.world[j] = w;
        if self.normals {
            let (n, f) = normal_and_flags(&w);
            self.normal[j] = n;
            self.flags[j] = f | owned;
        }
    }

    /// The largest subtree end over the ancestors of cache node `next` in `from..upto`
    /// (0 when there are none, or `next` is past the order): where the subtrees of nodes
    /// written in that range end when the writes stopped before `next`.
    pub(crate) fn ancestors_end(&self, next: u32, from: u32, upto: u32) -> u32 {
        let mut top = 0;
        let Some(&p) = self.parent.get(next as usize) else {
            return 0;
        };
        // Pre-order: an ancestor comes before its descendants, so the walk goes down in
        // index and stops below `from` (at the latest at the sentinel, 0).
        let mut a = p;
        while a >= from && a != 0 {
            if a < upto {
                top = top.max(self.end[a as usize]);
            }
            a = self.parent[a as usize];
        }
        top
    }
}

#[inline(always)]
fn normal_and_flags(w: &Affine3A) -> (Mat3A, u8) {
    let n = crate::math::normal_matrix(w.matrix3);
    (n.matrix, flag_bits(&n))
}

/// The mirrored and singular flags of a normal-matrix result.
#[inline(always)]
fn flag_bits(n: &crate::math::NormalMatrix) -> u8 {
    if n.singular {
        FLAG_SINGULAR
    } else if n.determinant < 0.0 {
        FLAG_MIRRORED
    } else {
        0
    }
}

/// A node's local as the pass reads it: the composed matrix, or the TRS a pose writer
/// stored (`flags` has [`FLAG_OWNED`]), composed here (the ideal kernel's
/// `compose(trs[i])`).
#[inline(always)]
fn local_of(flags: u8, matrix: &Affine3A, trs: &Trs) -> Affine3A {
    if flags & FLAG_OWNED != 0 {
        trs.compose()
    } else {
        *matrix
    }
}

/// Recomputes one task of the plan, dense nodes `start..start + parent.len()` (`parent`,
/// `local` and `out` are the task's own slices), whose nodes' parents are either inside it
/// or its common parent, of world matrix `pw`: the arithmetic of [`Propagation::run_range`]
/// (bit for bit) in a loop over the task's slices alone, so that the only index the loop
/// checks is the parent's.
#[cfg(feature = "parallel")]
#[inline(always)]
fn run_task(
    start: usize,
    pw: Affine3A,
    normals: bool,
    parent: &[u32],
    local: &[Affine3A],
    out: Out<'_>,
) {
    let len = parent.len();
    let local = &local[..len];
    let world = &mut out.world[..len];
    let trs = &out.trs[..len];
    let flags = &mut out.flags[..len];
    if normals {
        let normal = &mut out.normal[..len];
        for k in 0..len {
            let p = parent[k] as usize;
            let pwk = if p < start { pw } else { world[p - start] };
            let owned = flags[k] & FLAG_OWNED;
            let w = pwk * local_of(owned, &local[k], &trs[k]);
            world[k] = w;
            let (n, f) = normal_and_flags(&w);
            normal[k] = n;
            flags[k] = f | owned;
        }
    } else {
        for k in 0..len {
            let p = parent[k] as usize;
            let pwk = if p < start { pw } else { world[p - start] };
            world[k] = pwk * local_of(flags[k], &local[k], &trs[k]);
        }
    }
}

/// The dense arrays a parallel task writes, from dense index `base` on.
#[cfg(feature = "parallel")]
struct Out<'a> {
    world: &'a mut [Affine3A],
    normal: &'a mut [Mat3A],
    flags: &'a mut [u8],
    trs: &'a mut [Trs],
}

#[cfg(feature = "parallel")]
impl<'a> Out<'a> {
    /// Relative indices `from..to` only.
    fn trim(self, from: usize, to: usize) -> Out<'a> {
        Out {
            world: &mut self.world[from..to],
            normal: &mut self.normal[from..to],
            flags: &mut self.flags[from..to],
            trs: &mut self.trs[from..to],
        }
    }

    /// The part before `at` (relative to the start) and the part from it.
    fn split_at(self, at: usize) -> (Out<'a>, Out<'a>) {
        let (wl, wr) = self.world.split_at_mut(at);
        let (nl, nr) = self.normal.split_at_mut(at);
        let (fl, fr) = self.flags.split_at_mut(at);
        let (tl, tr) = self.trs.split_at_mut(at);
        (
            Out {
                world: wl,
                normal: nl,
                flags: fl,
                trs: tl,
            },
            Out {
                world: wr,
                normal: nr,
                flags: fr,
                trs: tr,
            },
        )
    }
}

/// Runs `kernel(task, world of its parent, base, out)` for each of `tasks` (sorted,
/// disjoint) whose nodes lie in `out`, which starts at dense index `base`, halving both
/// with `rayon::join` (at the task boundary nearest the middle node: subtrees are uneven,
/// and halves of equal work keep the steals few).
#[cfg(feature = "parallel")]
fn split_tasks<K>(tasks: &[Task], parent_world: &[Affine3A], base: usize, out: Out<'_>, kernel: &K)
where
    K: Fn(&Task, Affine3A, usize, Out<'_>) + Sync,
{
    let (Some(first), Some(last)) = (tasks.first(), tasks.last()) else {
        return;
    };
    if tasks.len() == 1 {
        kernel(first, parent_world[0], base, out);
        return;
    }
    let half = first.start + (last.end - first.start) / 2;
    let mid = tasks
        .partition_point(|t| t.end <= half)
        .clamp(1, tasks.len() - 1);
    let split = tasks[mid].start as usize - base;
    let (ol, or) = out.split_at(split);
    let (tl, tr) = tasks.split_at(mid);
    let (pl, pr) = parent_world.split_at(mid);
    rayon::join(
        || split_tasks(tl, pl, base, ol, kernel),
        || split_tasks(tr, pr, base + split, or, kernel),
    );
}

/// How a full propagation pass of the current dense order is split across rayon's pool
/// ([`Scene::parallel_plan`]): a serial *spine* of the nodes whose subtrees are too large
/// for one task (propagated first, on the calling thread), then *tasks*, contiguous
/// ranges of sibling subtrees with a common parent, run in parallel. The plan depends on
/// the tree only, not on the number of threads: about 256 tasks of at least 4 096 nodes,
/// so that work stealing evens out uneven subtrees on up to a few dozen cores. Scenes of
/// fewer than 16 384 nodes (or built without the `parallel` feature) have no tasks and
/// always propagate on the calling thread; so do pools of one thread.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ParallelPlan {
    /// Nodes in the order.
    pub nodes: usize,
    /// Nodes on the serial spine.
    pub spine: usize,
    /// Parallel tasks (0: the pass is serial).
    pub tasks: usize,
    /// Nodes in the largest task.
    pub largest_task: usize,
    /// Nodes in the smallest task.
    pub smallest_task: usize,
}

impl Scene {
    /// Propagates transforms: recomputes the world matrix (and, unless turned off with
    /// [`Scene::set_compute_normals`], the normal matrix and mirror flag) of every node
    /// whose local transform or ancestor changed since the last update.
    ///
    /// Costs nothing measurable when nothing changed, a moved node's subtree when one
    /// node moved, and a linear pass over dense arrays (on rayon's pool for large scenes,
    /// with the `parallel` feature) when most nodes moved or the topology changed. Does not
    /// allocate unless the scene grew.
    pub fn update(&mut self) -> UpdateStats {
        self.prop.update(&mut self.nodes, &self.roots)
    }

    /// Propagates with the reference algorithm instead of the dense fast path:
    /// the depth-first matrix-stack traversal of [`Scene::traverse`], writing every node's
    /// world matrix, normal matrix and mirror flag into the same storage that
    /// [`Scene::update`] fills. Always recomputes every node (it is the reference, not the
    /// fast path); the results are bit-identical to `update()`'s.
    pub fn update_with_matrix_stack(&mut self) -> UpdateStats {
        let rebuilt = self.prop.ensure_order(&mut self.nodes, &self.roots);
        let mut results = Vec::with_capacity(self.nodes.len());
        self.traverse(|id, world, _| results.push((id.key, *world)));
        for (k, w) in results {
            let dense = self.nodes[k].dense;
            self.prop.store(dense, w);
        }
        self.prop.finish_reference();
        UpdateStats {
            rebuilt,
            recomputed: self.nodes.len(),
            parallel: false,
        }
    }

    /// Turns the computation of normal matrices and mirror flags during [`Scene::update`]
    /// on (the default) or off. When off, [`Scene::normal_matrix`] and
    /// [`Scene::is_mirrored`] compute their answer from the stored world matrix on request.
    pub fn set_compute_normals(&mut self, on: bool) {
        if self.prop.skip_normals == on {
            self.prop.skip_normals = !on;
            if !on {
                self.prop.normals_fresh = false;
            }
        }
    }

    /// How [`Scene::update`] (and a large [`PoseWriter::set_range_par`](crate::PoseWriter::set_range_par))
    /// splits the current dense order across rayon's pool: the serial spine and the
    /// parallel tasks (see [`ParallelPlan`]). All zero before the first update and after a
    /// topology change that no update has propagated yet.
    pub fn parallel_plan(&self) -> ParallelPlan {
        if self.prop.valid {
            self.prop.parallel_plan()
        } else {
            ParallelPlan::default()
        }
    }

    // The dense state below is read through one door, [`Scene::frame`]
    // ([`PropagatedFrame`](crate::PropagatedFrame)); these are its crate-private sources.

    /// The world matrices of the last update in dense depth-first pre-order. Empty before
    /// the first update.
    pub(crate) fn world_matrices(&self) -> &[Affine3A] {
        if self.prop.propagated {
            &self.prop.world[1..]
        } else {
            &[]
        }
    }

    /// The ids of the nodes of [`Scene::world_matrices`], in the same order.
    pub(crate) fn propagated_ids(&self) -> impl ExactSizeIterator<Item = crate::NodeId> + '_ {
        let keys: &[NodeKey] = if self.prop.propagated {
            &self.prop.keys[1..]
        } else {
            &[]
        };
        keys.iter().map(|&k| self.id(k))
    }

    /// The slot key at public dense index `i` of the last propagation.
    pub(crate) fn propagated_key(&self, i: usize) -> Option<NodeKey> {
        if self.prop.propagated {
            self.prop.keys.get(i + 1).copied()
        } else {
            None
        }
    }

    /// The node's position in [`Scene::world_matrices`], if it was propagated.
    pub(crate) fn dense_index(&self, id: crate::NodeId) -> crate::Result<Option<usize>> {
        let node = self.node(id)?;
        Ok(self.prop.index(node.dense).map(|i| i - 1))
    }

    /// The ranges of [`Scene::world_matrices`] that the last update rewrote.
    pub(crate) fn changed_ranges(&self) -> &[Range<usize>] {
        &self.prop.changed
    }

    /// A counter that increases whenever the dense order is rebuilt.
    pub(crate) fn order_generation(&self) -> u64 {
        self.prop.generation
    }

    /// A counter that increases by one with every update (either algorithm).
    pub(crate) fn update_count(&self) -> u64 {
        self.prop.updates
    }

    /// The stored normal matrices of the last update, or `None` when they were not
    /// computed.
    pub(crate) fn normal_matrices(&self) -> Option<&[Mat3A]> {
        (self.prop.propagated && self.prop.normals_fresh).then(|| &self.prop.normal[1..])
    }
}

#[cfg(test)]
mod dense_accessor_tests {
    use glam::{Quat, Vec3};

    use crate::{Scene, Transform};

    #[test]
    fn normal_matrices_and_update_count_follow_updates() {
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
        assert_eq!(scene.frame().update_count(), 0);
        assert!(scene.frame().normal_matrices().is_none());
        scene.update();
        assert_eq!(scene.frame().update_count(), 1);
        let normals = scene.frame().normal_matrices().unwrap();
        for id in [a, b] {
            let i = scene.frame().index_of(id).unwrap();
            assert_eq!(normals[i], scene.normal_matrix(id).unwrap());
            let m = scene.world(id).unwrap().matrix3;
            assert!(normals[i].abs_diff_eq(m.inverse().transpose(), 1e-6));
        }
        scene.set_compute_normals(false);
        scene.update();
        assert_eq!(scene.frame().update_count(), 2);
        assert!(scene.frame().normal_matrices().is_none());
    }
}
