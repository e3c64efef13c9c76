//! `Scene::update()` does not allocate in the steady state (same topology, nodes moving).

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
fn steady_state_update_does_not_allocate() {
    for n in [1_000usize, 40_000] {
        let mut s = Scene::new();
        let mut ids = vec![s.spawn(None, Transform::IDENTITY).unwrap()];
        for i in 1..n {
            let parent = ids[(i - 1) / 4];
            ids.push(
                s.spawn(Some(parent), Transform::from_translation(Vec3::X))
                    .unwrap(),
            );
        }
        let frame = |s: &mut Scene, k: usize| {
            let angle = k as f32 * 0.01;
            for (i, &id) in ids.iter().enumerate() {
                if i % 3 == k % 3 || k % 5 == 0 {
                    s.set_local(id, Transform::from_rotation(Quat::from_rotation_z(angle)))
                        .unwrap();
                }
            }
            s.update();
        };
        // Warm up: the first frames size the buffers (and start rayon's pool).
        for k in 0..10 {
            frame(&mut s, k);
        }
        let count = allocations_during(|| {
            for k in 10..30 {
                frame(&mut s, k);
            }
            s.set_local(ids[n - 1], Transform::IDENTITY).unwrap();
            s.update();
            s.update();
        });
        assert_eq!(count, 0, "{n} nodes: update() allocated {count} times");
    }
}
