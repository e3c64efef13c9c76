//! Transform propagation benchmarks.
//!
//! Shapes: a chain 10 000 deep, one root with 100 000 children, 4-ary trees of 100 000 and
//! 1 000 000 nodes, 1 000 robot arms of 8 links; random TRS with non-uniform scales.
//!
//! Cases per shape, all measured in the same run:
//! * `ideal`: the baseline, a plain loop over pre-sorted flat arrays
//!   (`world[i] = world[parent[i]] * compose(trs[i])`, glam `Affine3A`), world matrices only;
//! * `ideal_normals`: the same loop plus each node's normal matrix (inverse-transpose,
//!   `armature_math::normal_matrix`, stored beside the world matrix): the baseline of the
//!   default, normals-on cases;
//! * `bulk_set_all_and_update`: every node's TRS local written through a
//!   [`PoseWriter`](armature_scenegraph::PoseWriter) by dense index, then `update()` with
//!   normals (what an animation player that moves everything pays);
//! * `bulk_range_and_update`: the same values in one `PoseWriter::set_range` call (a
//!   caller that keeps a whole pose in dense order), then `update()`;
//! * `update_all`: `Scene::update()` when every node is dirty (marking them is not timed);
//! * `update_all_no_normals`: the same without normal matrices and mirror flags;
//! * `set_all_and_update`: `set_local` on every node plus `update()` (what an animation
//!   system that moves everything pays);
//! * `one_leaf`: `set_local` on one leaf plus `update()`;
//! * `nothing`: `update()` when nothing changed.
//! * on the 1 M tree also `update_all` on rayon pools of 1 and 2 threads.
//!
//! At the end a table prints ns/node and the ratios to `ideal` and `ideal_normals` (means
//! over all timed iterations, warm-up included), then the same from the median iteration
//! and from the fastest single iteration of each case (`min`): on a machine shared with
//! other work the means include the time the process waited for a core, the medians and
//! minima hardly. Everything but the 2-thread case runs on one
//! thread: a rayon pool of one thread, the kernels included (see `bench_propagation`). Run:
//! `cargo bench -p armature-scenegraph --bench propagation`.
//!
//! After the 1 M tree's cases, paired rounds run `update_all` (and `set_range_par` +
//! `update()`) on one and two threads alternately in one process, beside three ceiling
//! kernels of the same bytes without a tree (see `Ceiling`): the machine's own two-thread
//! speed-up for memory bandwidth, for the pass's arithmetic on those bytes and for the
//! arithmetic alone. `PROP_ROUNDS=N` sets the rounds (default 20; `PROP_MAX_SECONDS=S`
//! stops them early once S seconds are spent); `PROP_PAIRED_ONLY=1` runs only those rounds
//! (no criterion cases, no other shapes).

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::hint::black_box;
use std::time::{Duration, Instant};

use armature_scenegraph::glam::{Affine3A, Mat3A, Quat, Vec3};
use armature_scenegraph::math::normal_matrix;
use armature_scenegraph::{NodeId, Scene, Transform};
use criterion::{Criterion, criterion_group};

/// A tiny deterministic generator (xorshift), so every run measures the same scenes.
struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f()
    }
    fn trs(&mut self, scale_spread: f32) -> (Vec3, Quat, Vec3) {
        let t = Vec3::new(
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
        );
        let axis = Vec3::new(
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
        )
        .try_normalize()
        .unwrap_or(Vec3::Y);
        let r = Quat::from_axis_angle(axis, self.range(-3.0, 3.0));
        let s = Vec3::new(
            self.range(1.0 - scale_spread, 1.0 + scale_spread),
            self.range(1.0 - scale_spread, 1.0 + scale_spread),
            self.range(1.0 - scale_spread, 1.0 + scale_spread),
        );
        (t, r, s)
    }
}

/// A shape as a parent list in depth-first pre-order (`u32::MAX` for roots).
struct Shape {
    name: &'static str,
    parent: Vec<u32>,
    scale_spread: f32,
}

fn chain(n: usize) -> Vec<u32> {
    (0..n)
        .map(|i| if i == 0 { u32::MAX } else { i as u32 - 1 })
        .collect()
}

fn fan(children: usize) -> Vec<u32> {
    (0..=children)
        .map(|i| if i == 0 { u32::MAX } else { 0 })
        .collect()
}

/// A k-ary tree of n nodes, in pre-order.
fn kary(k: usize, n: usize) -> Vec<u32> {
    // Build breadth-first (parent = (i-1)/k), then renumber in pre-order.
    let mut children = vec![Vec::new(); n];
    for i in 1..n {
        children[(i - 1) / k].push(i);
    }
    let mut order = Vec::with_capacity(n);
    let mut new_index = vec![0u32; n];
    let mut stack = vec![0usize];
    while let Some(i) = stack.pop() {
        new_index[i] = order.len() as u32;
        order.push(i);
        stack.extend(children[i].iter().rev());
    }
    order
        .iter()
        .map(|&i| {
            if i == 0 {
                u32::MAX
            } else {
                new_index[(i - 1) / k]
            }
        })
        .collect()
}

fn arms(count: usize, links: usize) -> Vec<u32> {
    let mut p = Vec::with_capacity(count * links);
    for _ in 0..count {
        let base = p.len() as u32;
        for l in 0..links {
            p.push(if l == 0 {
                u32::MAX
            } else {
                base + l as u32 - 1
            });
        }
    }
    p
}

struct Built {
    scene: Scene,
    ids: Vec<NodeId>,
    trs: Vec<(Vec3, Quat, Vec3)>,
    leaf: NodeId,
}

fn build(shape: &Shape) -> Built {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let n = shape.parent.len();
    let mut scene = Scene::with_capacity(n);
    let mut ids = Vec::with_capacity(n);
    let mut trs = Vec::with_capacity(n);
    for &p in &shape.parent {
        let t = rng.trs(shape.scale_spread);
        let parent = (p != u32::MAX).then(|| ids[p as usize]);
        ids.push(
            scene
                .spawn(parent, Transform::from_trs(t.0, t.1, t.2))
                .unwrap(),
        );
        trs.push(t);
    }
    scene.update();
    let leaf = *ids.last().unwrap();
    Built {
        scene,
        ids,
        trs,
        leaf,
    }
}

#[inline(never)]
fn ideal_kernel(parent: &[u32], trs: &[(Vec3, Quat, Vec3)], world: &mut [Affine3A]) {
    for i in 0..parent.len() {
        let (t, r, s) = trs[i];
        let local = Affine3A::from_scale_rotation_translation(s, r, t);
        let p = parent[i];
        world[i] = if p == u32::MAX {
            local
        } else {
            world[p as usize] * local
        };
    }
}

/// The ideal kernel with normal matrices: compose, multiply by the parent, invert-transpose.
#[inline(never)]
fn ideal_kernel_normals(
    parent: &[u32],
    trs: &[(Vec3, Quat, Vec3)],
    world: &mut [Affine3A],
    normal: &mut [Mat3A],
) {
    for i in 0..parent.len() {
        let (t, r, s) = trs[i];
        let local = Affine3A::from_scale_rotation_translation(s, r, t);
        let p = parent[i];
        let w = if p == u32::MAX {
            local
        } else {
            world[p as usize] * local
        };
        world[i] = w;
        normal[i] = normal_matrix(w.matrix3).matrix;
    }
}

/// Every node's TRS through the bulk writer, in dense order (`dense` from binding, kept
/// as `u32` as the animation player's and the kinematics setter's bindings are).
fn bulk_write_all(b: &mut Built, generation: u64, dense: &[u32]) {
    let mut w = b.scene.pose_writer(generation).expect("order unchanged");
    for (&i, &(t, r, s)) in dense.iter().zip(&b.trs) {
        w.set(i as usize, t, r, s).unwrap();
    }
}

/// Every node's TRS through the bulk writer's range write (the values in dense order: the
/// shapes are spawned in pre-order, so dense index = spawn index).
fn bulk_write_range(b: &mut Built, generation: u64) {
    let mut w = b.scene.pose_writer(generation).expect("order unchanged");
    w.set_range(0, b.trs.iter().copied()).unwrap();
}

fn mark_all(b: &mut Built) {
    for (id, t) in b.ids.iter().zip(&b.trs) {
        b.scene
            .set_local(*id, Transform::from_trs(t.0, t.1, t.2))
            .unwrap();
    }
}

/// Per (shape, case): total time, iterations, node count, fastest iteration and every
/// iteration's time in nanoseconds (for the median).
type Results = BTreeMap<(String, String), (Duration, u64, usize, Duration, Vec<f32>)>;

thread_local! {
    static RESULTS: RefCell<Results> = const { RefCell::new(BTreeMap::new()) };
}

fn record(shape: &str, case: &str, nodes: usize, times: &[Duration]) {
    RESULTS.with(|r| {
        let mut r = r.borrow_mut();
        let e = r.entry((shape.to_owned(), case.to_owned())).or_insert((
            Duration::ZERO,
            0,
            nodes,
            Duration::MAX,
            Vec::new(),
        ));
        for &d in times {
            e.0 += d;
            e.3 = e.3.min(d);
            e.4.push(d.as_nanos() as f32);
        }
        e.1 += times.len() as u64;
    });
}

fn timed(
    shape: &str,
    case: &str,
    nodes: usize,
    iters: u64,
    mut f: impl FnMut() -> Duration,
) -> Duration {
    let times: Vec<Duration> = (0..iters).map(|_| f()).collect();
    record(shape, case, nodes, &times);
    times.iter().sum()
}

fn shapes() -> Vec<Shape> {
    vec![
        Shape {
            name: "chain_10k",
            parent: chain(10_000),
            scale_spread: 0.02,
        },
        Shape {
            name: "fan_100k",
            parent: fan(100_000),
            scale_spread: 0.5,
        },
        Shape {
            name: "tree4_100k",
            parent: kary(4, 100_000),
            scale_spread: 0.5,
        },
        Shape {
            name: "tree4_1m",
            parent: kary(4, 1_000_000),
            scale_spread: 0.5,
        },
        Shape {
            name: "arms_1000x8",
            parent: arms(1000, 8),
            scale_spread: 0.5,
        },
    ]
}

fn bench_propagation(c: &mut Criterion) {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    if std::env::var_os("PROP_PAIRED_ONLY").is_some() {
        // Only the paired 1- and 2-thread rounds on the 1 M tree (the quiet-machine check).
        let shape = shapes().into_iter().find(|s| s.name == "tree4_1m").unwrap();
        let mut b = build(&shape);
        paired_threads(&mut b, &shape.parent, &one, &two);
        return;
    }
    for shape in shapes() {
        let n = shape.parent.len();
        let name = shape.name;
        let mut b = build(&shape);
        let mut g = c.benchmark_group(name);
        g.sample_size(if n >= 1_000_000 { 10 } else { 30 });
        g.measurement_time(Duration::from_secs(if n >= 1_000_000 { 4 } else { 2 }));
        g.warm_up_time(Duration::from_millis(500));

        // The kernels run on the same single-threaded pool as the library's cases, so that
        // both are scheduled alike (a pool thread woken per iteration is preempted less on
        // a busy machine than the main thread running flat out).
        let mut world = vec![Affine3A::IDENTITY; n];
        g.bench_function("ideal", |bch| {
            bch.iter_custom(|iters| {
                timed(name, "ideal", n, iters, || {
                    one.install(|| {
                        let t = Instant::now();
                        ideal_kernel(black_box(&shape.parent), black_box(&b.trs), &mut world);
                        t.elapsed()
                    })
                })
            })
        });
        black_box(&world);
        let mut normal = vec![Mat3A::IDENTITY; n];
        g.bench_function("ideal_normals", |bch| {
            bch.iter_custom(|iters| {
                timed(name, "ideal_normals", n, iters, || {
                    one.install(|| {
                        let t = Instant::now();
                        ideal_kernel_normals(
                            black_box(&shape.parent),
                            black_box(&b.trs),
                            &mut world,
                            &mut normal,
                        );
                        t.elapsed()
                    })
                })
            })
        });
        black_box((&world, &normal));

        // Runs on the single-threaded pool, so every ratio compares one thread with one thread.
        for (case, normals) in [("update_all", true), ("update_all_no_normals", false)] {
            b.scene.set_compute_normals(normals);
            b.scene.update();
            g.bench_function(case, |bch| {
                bch.iter_custom(|iters| {
                    timed(name, case, n, iters, || {
                        one.install(|| {
                            mark_all(&mut b);
                            let t = Instant::now();
                            black_box(b.scene.update());
                            t.elapsed()
                        })
                    })
                })
            });
        }
        b.scene.set_compute_normals(true);
        b.scene.update();
        g.bench_function("set_all_and_update", |bch| {
            bch.iter_custom(|iters| {
                timed(name, "set_all_and_update", n, iters, || {
                    one.install(|| {
                        let t = Instant::now();
                        mark_all(&mut b);
                        black_box(b.scene.update());
                        t.elapsed()
                    })
                })
            })
        });
        // Bind once: the dense index of every node (spawned in pre-order: 0, 1, 2, …).
        let generation = b.scene.frame().order_generation();
        let dense: Vec<u32> = b
            .ids
            .iter()
            .map(|&id| b.scene.frame().index_of(id).unwrap() as u32)
            .collect();
        g.bench_function("bulk_range_and_update", |bch| {
            bch.iter_custom(|iters| {
                timed(name, "bulk_range_and_update", n, iters, || {
                    one.install(|| {
                        let t = Instant::now();
                        bulk_write_range(&mut b, generation);
                        black_box(b.scene.update());
                        t.elapsed()
                    })
                })
            })
        });
        g.bench_function("bulk_set_all_and_update", |bch| {
            bch.iter_custom(|iters| {
                timed(name, "bulk_set_all_and_update", n, iters, || {
                    one.install(|| {
                        let t = Instant::now();
                        bulk_write_all(&mut b, generation, &dense);
                        black_box(b.scene.update());
                        t.elapsed()
                    })
                })
            })
        });
        let leaf = b.leaf;
        let leaf_t = b.scene.local(leaf).unwrap();
        g.bench_function("one_leaf", |bch| {
            bch.iter_custom(|iters| {
                timed(name, "one_leaf", n, iters, || {
                    let t = Instant::now();
                    b.scene.set_local(leaf, leaf_t).unwrap();
                    black_box(b.scene.update());
                    t.elapsed()
                })
            })
        });
        g.bench_function("nothing", |bch| {
            bch.iter_custom(|iters| {
                timed(name, "nothing", n, iters, || {
                    let t = Instant::now();
                    black_box(b.scene.update());
                    t.elapsed()
                })
            })
        });
        if n >= 1_000_000 {
            for (case, pool) in [
                ("update_all_1_thread", &one),
                ("update_all_2_threads", &two),
            ] {
                g.bench_function(case, |bch| {
                    bch.iter_custom(|iters| {
                        timed(name, case, n, iters, || {
                            pool.install(|| {
                                mark_all(&mut b);
                                let t = Instant::now();
                                black_box(b.scene.update());
                                t.elapsed()
                            })
                        })
                    })
                });
            }
            paired_threads(&mut b, &shape.parent, &one, &two);
        }
        g.finish();
    }
}

/// Every node's TRS through `PoseWriter::set_range_par` (on the current pool).
fn bulk_write_range_par(b: &mut Built, generation: u64) {
    let mut w = b.scene.pose_writer(generation).expect("order unchanged");
    let trs = &b.trs;
    w.set_range_par(0, trs.len(), |k| trs[k]).unwrap();
}

/// The machine's own two-thread ceiling for a pass over the 1 M tree's bytes: arrays of
/// the sizes `update_all` reads (parent 4 B, composed local 64 B, flags 1 B a node) and
/// writes (world 64 B, normal 48 B, flags), and three kernels over them that have no tree
/// in them, so that they split perfectly into two halves:
/// * `stream`: copies the bytes (world = local, normal = its 3×3 part, flags from parent):
///   memory bandwidth alone;
/// * `flat`: the pass's arithmetic on the same bytes (world = W · local, its normal matrix
///   and flags) with one fixed parent `W`: the pass without its dependency on the tree,
///   on two threads in two halves, and in as many equal tasks as the plan has (and 64,
///   the old n/64 split's count, and 1 024), halved with `rayon::join` as the library
///   halves its task list: what the task count costs or gains by itself;
/// * `in_cache`: `flat` on 4 096 nodes per thread (about 0.7 MB, inside each core's L2),
///   repeated to the same node count: the arithmetic alone, i.e. whether the two virtual
///   CPUs are two whole cores.
struct Ceiling {
    parent: Vec<u32>,
    local: Vec<Affine3A>,
    world: Vec<Affine3A>,
    normal: Vec<Mat3A>,
    flags: Vec<u8>,
}

/// Nodes per thread of the `in_cache` kernel.
const IN_CACHE: usize = 4096;

impl Ceiling {
    fn new(b: &Built, parent: &[u32]) -> Ceiling {
        let n = parent.len();
        Ceiling {
            parent: parent.to_vec(),
            local: b
                .trs
                .iter()
                .map(|&(t, r, s)| Affine3A::from_scale_rotation_translation(s, r, t))
                .collect(),
            world: vec![Affine3A::IDENTITY; n],
            normal: vec![Mat3A::IDENTITY; n],
            flags: vec![0; n],
        }
    }

    /// `kernel` over all nodes on the calling thread (`threads` = 1) or, from inside a
    /// pool of two, over `tasks` equal ranges, halved with `rayon::join` as the library
    /// halves its plan's task list.
    fn run(&mut self, threads: usize, tasks: usize, kernel: Kernel) {
        let (p, l) = (&self.parent[..], &self.local[..]);
        let (w, nm, f) = (
            &mut self.world[..],
            &mut self.normal[..],
            &mut self.flags[..],
        );
        if threads == 1 {
            kernel(p, l, w, nm, f);
        } else {
            split(tasks, kernel, p, l, w, nm, f);
        }
    }

    /// `flat` over the first [`IN_CACHE`] nodes (thread 0) or the next (thread 1), repeated
    /// until as many nodes as the tree has are computed.
    fn run_in_cache(&mut self, threads: usize) {
        let reps = self.parent.len() / IN_CACHE;
        let (p, l) = (&self.parent[..], &self.local[..]);
        let (w, nm, f) = (
            &mut self.world[..],
            &mut self.normal[..],
            &mut self.flags[..],
        );
        let (p0, p1) = p[..2 * IN_CACHE].split_at(IN_CACHE);
        let (l0, l1) = l[..2 * IN_CACHE].split_at(IN_CACHE);
        let (w0, w1) = w[..2 * IN_CACHE].split_at_mut(IN_CACHE);
        let (n0, n1) = nm[..2 * IN_CACHE].split_at_mut(IN_CACHE);
        let (f0, f1) = f[..2 * IN_CACHE].split_at_mut(IN_CACHE);
        if threads == 1 {
            for _ in 0..reps {
                flat_kernel(p0, l0, w0, n0, f0);
            }
            return;
        }
        rayon::join(
            || (0..reps / 2).for_each(|_| flat_kernel(p0, l0, w0, n0, f0)),
            || (0..reps - reps / 2).for_each(|_| flat_kernel(p1, l1, w1, n1, f1)),
        );
    }
}

/// A ceiling kernel: reads parent, local and flags, writes world, normal and flags.
type Kernel = fn(&[u32], &[Affine3A], &mut [Affine3A], &mut [Mat3A], &mut [u8]);

/// `kernel` over `tasks` equal ranges of the slices, halved recursively with `rayon::join`.
fn split(
    tasks: usize,
    kernel: Kernel,
    p: &[u32],
    l: &[Affine3A],
    w: &mut [Affine3A],
    nm: &mut [Mat3A],
    f: &mut [u8],
) {
    if tasks <= 1 {
        kernel(p, l, w, nm, f);
        return;
    }
    let left = tasks / 2;
    let h = p.len() * left / tasks;
    let (p0, p1) = p.split_at(h);
    let (l0, l1) = l.split_at(h);
    let (w0, w1) = w.split_at_mut(h);
    let (n0, n1) = nm.split_at_mut(h);
    let (f0, f1) = f.split_at_mut(h);
    rayon::join(
        || split(left, kernel, p0, l0, w0, n0, f0),
        || split(tasks - left, kernel, p1, l1, w1, n1, f1),
    );
}

#[inline(never)]
fn stream_kernel(
    parent: &[u32],
    local: &[Affine3A],
    world: &mut [Affine3A],
    normal: &mut [Mat3A],
    flags: &mut [u8],
) {
    let nodes = parent.iter().zip(local).zip(world).zip(normal).zip(flags);
    for ((((&p, l), w), nm), f) in nodes {
        *w = *l;
        *nm = l.matrix3;
        *f = (*f & 4) | (p as u8 & 3);
    }
}

#[inline(never)]
fn flat_kernel(
    parent: &[u32],
    local: &[Affine3A],
    world: &mut [Affine3A],
    normal: &mut [Mat3A],
    flags: &mut [u8],
) {
    let root = Affine3A::from_rotation_translation(Quat::from_rotation_y(0.5), Vec3::X);
    let nodes = parent.iter().zip(local).zip(world).zip(normal).zip(flags);
    for ((((&p, l), w), nm), f) in nodes {
        let wk = if p == u32::MAX { *l } else { root * *l };
        *w = wk;
        let n = normal_matrix(wk.matrix3);
        *nm = n.matrix;
        *f = (*f & 4) | u8::from(n.singular) << 1 | u8::from(n.determinant < 0.0);
    }
}

/// Paired, interleaved rounds on the 1 M tree: each round runs every case once on one
/// thread and once on two (which pool goes first alternates from round to round):
/// `update_all`, `set_range_par` + `update()`, the ceiling kernels of [`Ceiling`] and
/// `update_all` again right after them (the pool's threads awake, not after tens of
/// milliseconds of marking). Prints the median times, the median paired speed-ups,
/// `update_all`'s speed-up as a share of each ceiling's and the work split (`PROP_ROUNDS`
/// rounds, default 20, fewer when `PROP_MAX_SECONDS` is set and spent).
fn paired_threads(b: &mut Built, parent: &[u32], one: &rayon::ThreadPool, two: &rayon::ThreadPool) {
    let rounds: usize = std::env::var("PROP_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(20);
    let generation = b.scene.frame().order_generation();
    let mut ceiling = Ceiling::new(b, parent);
    let plan_tasks = b.scene.parallel_plan().tasks.max(2);
    let flat_plan = format!("ceiling: flat in {plan_tasks} tasks (the plan's count)");
    let cases = [
        "update_all",
        "set_range_par + update",
        "ceiling: stream (bandwidth)",
        "ceiling: flat (same bytes and arithmetic, no tree)",
        &flat_plan,
        "ceiling: flat in 64 tasks (the old n/64 split)",
        "ceiling: flat in 1 024 tasks",
        "ceiling: in_cache (arithmetic only)",
        "update_all, pool awake (the same full pass right after the ceilings' jobs)",
    ];
    // times[case][threads - 1]
    let mut times = [const { [const { Vec::new() }; 2] }; 9];
    let load = || std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("\nload before the paired thread rounds: {}", load().trim());
    // `PROP_MAX_SECONDS`: stop after an odd round (both orders equally often) once spent.
    let budget = std::env::var("PROP_MAX_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .map(Duration::from_secs_f64);
    let started = Instant::now();
    let mut done = 0;
    for round in 0..rounds {
        if round % 2 == 0 && budget.is_some_and(|b| started.elapsed() > b) {
            break;
        }
        done += 1;
        let order = if round % 2 == 0 { [1, 2] } else { [2, 1] };
        for threads in order {
            let pool = if threads == 1 { one } else { two };
            let k = threads - 1;
            mark_all(b);
            let t = Instant::now();
            pool.install(|| black_box(b.scene.update()));
            times[0][k].push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            pool.install(|| {
                bulk_write_range_par(b, generation);
                black_box(b.scene.update())
            });
            times[1][k].push(t.elapsed().as_secs_f64());
            for (case, tasks, kernel) in [
                (2, 2, stream_kernel as Kernel),
                (3, 2, flat_kernel),
                (4, plan_tasks, flat_kernel),
                (5, 64, flat_kernel),
                (6, 1024, flat_kernel),
            ] {
                let t = Instant::now();
                pool.install(|| ceiling.run(threads, tasks, kernel));
                times[case][k].push(t.elapsed().as_secs_f64());
            }
            let t = Instant::now();
            pool.install(|| ceiling.run_in_cache(threads));
            times[7][k].push(t.elapsed().as_secs_f64());
            // Normals turned off and on again: the next update is a full pass with normals,
            // as `update_all`'s, without marking every node first (so the pool's threads
            // have not gone to sleep during tens of milliseconds of `set_local`).
            b.scene.set_compute_normals(false);
            b.scene.set_compute_normals(true);
            let t = Instant::now();
            let stats = pool.install(|| black_box(b.scene.update()));
            times[8][k].push(t.elapsed().as_secs_f64());
            assert_eq!(stats.recomputed, parent.len());
            black_box((&ceiling.world, &ceiling.normal, &ceiling.flags));
        }
    }
    println!("load after: {}", load().trim());
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let speedup = |c: &[Vec<f64>; 2]| {
        let ratios: Vec<f64> = c[0].iter().zip(&c[1]).map(|(x, y)| x / y).collect();
        median(&ratios)
    };
    println!(
        "\ntree4_1m, {done} paired rounds (1 and 2 threads alternately; medians):\n\n| case | 1 thread | 2 threads | paired speed-up | speed-up of the medians |\n|---|---:|---:|---:|---:|"
    );
    for (case, t) in cases.iter().zip(&times) {
        let (m1, m2) = (median(&t[0]), median(&t[1]));
        println!(
            "| {case} | {:.2} ms | {:.2} ms | {:.2}× | {:.2}× |",
            m1 * 1e3,
            m2 * 1e3,
            speedup(t),
            m1 / m2
        );
    }
    let ours = speedup(&times[0]);
    let share = |c: usize| {
        let ceiling = speedup(&times[c]);
        let name = cases[c].trim_start_matches("ceiling: ");
        if ceiling < 1.05 {
            // No gain to share: the machine gave this kernel no second core.
            format!("– of {name}'s {ceiling:.2}×")
        } else {
            let share = 100.0 * (ours - 1.0) / (ceiling - 1.0);
            format!("{share:.0} % of {name}'s {ceiling:.2}×")
        }
    };
    println!(
        "\nupdate_all's paired two-thread speed-up {ours:.2}×, as a share of each ceiling's gain over one thread ((ours - 1) / (ceiling - 1)): {}; {}; {}; {}",
        share(2),
        share(3),
        share(4),
        share(7)
    );
    println!(
        "one-thread update_all at {:.2}× the flat kernel's one-thread time; {:.1} GB/s of the pass's bytes on one thread, {:.1} on two (181 B a node read or written, not counting the write-allocate reads); the stream ceiling moves {:.1} GB/s on one thread, {:.1} on two",
        median(&times[0][0]) / median(&times[3][0]),
        181e-3 / median(&times[0][0]) * parent.len() as f64 * 1e-6,
        181e-3 / median(&times[0][1]) * parent.len() as f64 * 1e-6,
        181e-3 / median(&times[2][0]) * parent.len() as f64 * 1e-6,
        181e-3 / median(&times[2][1]) * parent.len() as f64 * 1e-6,
    );
    let plan = b.scene.parallel_plan();
    println!(
        "work split (the same for every thread count): {} serial spine nodes, {} tasks of {}–{} nodes ({} nodes); on 2 threads ~{} tasks a thread, on 16 ~{}",
        plan.spine,
        plan.tasks,
        plan.smallest_task,
        plan.largest_task,
        plan.nodes,
        plan.tasks / 2,
        plan.tasks / 16
    );
}

fn print_table() {
    RESULTS.with(|r| {
        let r = r.borrow();
        if r.is_empty() {
            return;
        }
        println!(
            "\n| shape | case | time/update | ns/node | ratio to ideal | ratio to ideal_normals | median ns/node | median ratio to ideal_normals | min ns/node | min ratio to ideal_normals |"
        );
        println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
        let mut shapes: Vec<&String> = r.keys().map(|(s, _)| s).collect();
        shapes.dedup();
        for shape in shapes {
            // (mean, nodes, min, median), in seconds.
            let stats = |case: &str| {
                r.get(&(shape.clone(), case.to_owned()))
                    .map(|(d, it, n, min, samples)| {
                        let mut v = samples.clone();
                        v.sort_by(f32::total_cmp);
                        let median = f64::from(v[v.len() / 2]) * 1e-9;
                        (d.as_secs_f64() / *it as f64, *n, min.as_secs_f64(), median)
                    })
            };
            let Some((ideal, ..)) = stats("ideal") else {
                continue;
            };
            let (ideal_n, ideal_n_min, ideal_n_median) = stats("ideal_normals")
                .map_or((f64::NAN, f64::NAN, f64::NAN), |m| (m.0, m.2, m.3));
            for case in [
                "ideal",
                "ideal_normals",
                "bulk_range_and_update",
                "bulk_set_all_and_update",
                "update_all",
                "update_all_no_normals",
                "set_all_and_update",
                "update_all_1_thread",
                "update_all_2_threads",
                "one_leaf",
                "nothing",
            ] {
                if let Some((t, n, min, median)) = stats(case) {
                    let per_node = t * 1e9 / n as f64;
                    let time = if t >= 1e-3 {
                        format!("{:.2} ms", t * 1e3)
                    } else {
                        format!("{:.2} µs", t * 1e6)
                    };
                    println!(
                        "| {shape} | {case} | {time} | {per_node:.2} | {:.2}× | {:.2}× | {:.2} | {:.2}× | {:.2} | {:.2}× |",
                        t / ideal,
                        t / ideal_n,
                        median * 1e9 / n as f64,
                        median / ideal_n_median,
                        min * 1e9 / n as f64,
                        min / ideal_n_min
                    );
                }
            }
        }
    });
}

criterion_group!(benches, bench_propagation);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    print_table();
}
