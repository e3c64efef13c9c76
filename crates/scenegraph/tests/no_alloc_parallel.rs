//! A parallel range write (`PoseWriter::set_range_par` on a pool of two threads) and the
//! update after it do not allocate in the steady state. Its own test binary: the
//! allocation counter is global, and another test's threads (or the harness printing its
//! result) would count.

#![cfg(feature = "parallel")]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use armature_scenegraph::glam::{Quat, Vec3};
use armature_scenegraph::{Scene, Transform};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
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

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    f();
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn parallel_range_writes_and_update_do_not_allocate() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        let n = 40_000usize;
        let mut s = Scene::new();
        let mut ids = vec![s.spawn(None, Transform::IDENTITY).unwrap()];
        for i in 1..n {
            let parent = ids[(i - 1) / 4];
            ids.push(
                s.spawn(Some(parent), Transform::from_translation(Vec3::X))
                    .unwrap(),
            );
        }
        s.update();
        assert!(s.parallel_plan().tasks >= 2, "{:?}", s.parallel_plan());
        let generation = s.frame().order_generation();
        let frame = |s: &mut Scene, k: usize| {
            let r = Quat::from_rotation_z(k as f32 * 0.01);
            let mut w = s.pose_writer(generation).unwrap();
            assert_eq!(w.set_range_par(0, n, |_| (Vec3::X, r, Vec3::ONE)), Ok(n));
            drop(w);
            s.update();
        };
        for k in 0..10 {
            frame(&mut s, k);
        }
        let count = allocations_during(|| {
            for k in 10..30 {
                frame(&mut s, k);
            }
        });
        assert_eq!(
            count, 0,
            "parallel range write + update() allocated {count} times"
        );
        let leaf = *ids.last().unwrap();
        assert_eq!(
            s.local(leaf).unwrap(),
            Transform::from_trs(Vec3::X, Quat::from_rotation_z(29.0 * 0.01), Vec3::ONE)
        );
    });
}
