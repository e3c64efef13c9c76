//! `Scene::update()`, the pose writer's writes (serial and `set_range_par`) and the update
//! after them do not allocate in the steady state (same topology, nodes moving), on a pool
//! of two threads (so that scenes of 16 384 nodes or more take the parallel path).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use armature_scenegraph::glam::{Quat, Vec3};
use armature_scenegraph::{NodeId, Scene, Transform};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// This thread runs a test's frames (set by [`on_pool`]).
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Counts the allocations of the threads a frame runs on: the test's own and rayon's
/// workers. Not the harness's (its main thread prints the results of the tests that
/// finished while another one counts).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTED.try_with(|c| c.get()).unwrap_or(false) || rayon::current_thread_index().is_some()
        {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above with the same layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The counter is process-wide: the tests take turns, so that one's setup is not counted
/// in the other's frames.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Runs a test's body on one long-lived pool of two threads, from inside it (a rayon call
/// from outside a pool injects a job into the pool's shared queue, which allocates a block
/// of slots every 63 jobs; the pool is never dropped, so that no thread of it exits while
/// a test counts), one test at a time.
fn on_pool(body: impl FnOnce() + Send) {
    static POOL: std::sync::OnceLock<rayon::ThreadPool> = std::sync::OnceLock::new();
    let pool = POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
    });
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    COUNTED.with(|c| c.set(true));
    pool.install(body);
}

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    f();
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

/// A 4-ary tree of `n` nodes (node `i`'s parent is node `(i - 1) / 4`), every local a unit
/// step along x.
fn quad_tree(n: usize) -> (Scene, Vec<NodeId>) {
    let mut s = Scene::new();
    let mut ids = vec![s.spawn(None, Transform::IDENTITY).unwrap()];
    for i in 1..n {
        let parent = ids[(i - 1) / 4];
        ids.push(
            s.spawn(Some(parent), Transform::from_translation(Vec3::X))
                .unwrap(),
        );
    }
    (s, ids)
}

/// `frame(scene, k)` for `k` in 0..10 (warming up: the first frames size the buffers and
/// start the pool's threads), then the allocations of `k` in 10..30.
fn steady_state_allocations(s: &mut Scene, mut frame: impl FnMut(&mut Scene, usize)) -> usize {
    for k in 0..10 {
        frame(s, k);
    }
    allocations_during(|| {
        for k in 10..30 {
            frame(s, k);
        }
    })
}

/// The leaf's local is the one the last frame (k = 29) wrote: the frames really ran.
fn assert_last_frame_written(s: &Scene, ids: &[NodeId]) {
    let leaf = *ids.last().unwrap();
    assert_eq!(
        s.local(leaf).unwrap(),
        Transform::from_trs(Vec3::X, Quat::from_rotation_z(29.0 * 0.01), Vec3::ONE)
    );
}

#[test]
fn steady_state_update_does_not_allocate() {
    on_pool(|| {
        for n in [1_000usize, 40_000] {
            let (mut s, ids) = quad_tree(n);
            let count = steady_state_allocations(&mut s, |s, k| {
                let angle = k as f32 * 0.01;
                for (i, &id) in ids.iter().enumerate() {
                    if i % 3 == k % 3 || k.is_multiple_of(5) {
                        s.set_local(id, Transform::from_rotation(Quat::from_rotation_z(angle)))
                            .unwrap();
                    }
                }
                let stats = s.update();
                // Every fifth frame moves every node: a full pass, in parallel when large.
                if k.is_multiple_of(5) && k > 0 {
                    let parallel = cfg!(feature = "parallel") && n >= 16_384;
                    assert_eq!(stats.parallel, parallel, "{n} nodes, frame {k}");
                }
            });
            assert_eq!(count, 0, "{n} nodes: update() allocated {count} times");
            let count = allocations_during(|| {
                s.set_local(ids[n - 1], Transform::IDENTITY).unwrap();
                s.update();
                s.update();
            });
            assert_eq!(
                count, 0,
                "{n} nodes: one leaf's update allocated {count} times"
            );
        }
    });
}

#[test]
fn bulk_writes_and_update_do_not_allocate() {
    on_pool(|| {
        for n in [1_000usize, 40_000] {
            let (mut s, ids) = quad_tree(n);
            s.update();
            let generation = s.frame().order_generation();
            let dense: Vec<usize> = ids
                .iter()
                .map(|&id| s.frame().index_of(id).unwrap())
                .collect();
            let count = steady_state_allocations(&mut s, |s, k| {
                let r = Quat::from_rotation_z(k as f32 * 0.01);
                let mut w = s.pose_writer(generation).unwrap();
                if k % 4 == 1 {
                    // Every node by one range write, in dense order.
                    let all = std::iter::repeat_n((Vec3::X, r, Vec3::ONE), dense.len());
                    assert_eq!(w.set_range(0, all), Ok(dense.len()));
                }
                for (j, &i) in dense.iter().enumerate() {
                    // Every node on most frames, a third of them on the others.
                    if !k.is_multiple_of(4) && k % 4 != 1 || j % 3 == 0 {
                        w.set(i, Vec3::X, r, Vec3::ONE).unwrap();
                    }
                }
                drop(w);
                s.update();
            });
            assert_eq!(
                count, 0,
                "{n} nodes: bulk write + update() allocated {count} times"
            );
            assert_last_frame_written(&s, &ids);
        }
    });
}

#[test]
fn parallel_range_writes_and_update_do_not_allocate() {
    on_pool(|| {
        let n = 40_000usize;
        let (mut s, ids) = quad_tree(n);
        s.update();
        if cfg!(feature = "parallel") {
            assert!(s.parallel_plan().tasks >= 2, "{:?}", s.parallel_plan());
        }
        let generation = s.frame().order_generation();
        let count = steady_state_allocations(&mut s, |s, k| {
            let r = Quat::from_rotation_z(k as f32 * 0.01);
            let mut w = s.pose_writer(generation).unwrap();
            assert_eq!(w.set_range_par(0, n, |_| (Vec3::X, r, Vec3::ONE)), Ok(n));
            drop(w);
            s.update();
        });
        assert_eq!(
            count, 0,
            "parallel range write + update() allocated {count} times"
        );
        assert_last_frame_written(&s, &ids);
    });
}
