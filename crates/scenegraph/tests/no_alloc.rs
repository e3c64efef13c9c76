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

/// The counter is global: tests that count run one at a time.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    f();
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn steady_state_update_does_not_allocate() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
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
                if i % 3 == k % 3 || k.is_multiple_of(5) {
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

#[test]
fn bulk_writes_and_update_do_not_allocate() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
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
        s.update();
        let generation = s.frame().order_generation();
        let dense: Vec<usize> = ids
            .iter()
            .map(|&id| s.frame().index_of(id).unwrap())
            .collect();
        let frame = |s: &mut Scene, k: usize| {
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
            "{n} nodes: bulk write + update() allocated {count} times"
        );
        // The pose is really written: the leaf's world follows the last frame's rotation.
        let leaf = *ids.last().unwrap();
        assert_eq!(
            s.local(leaf).unwrap(),
            Transform::from_trs(Vec3::X, Quat::from_rotation_z(29.0 * 0.01), Vec3::ONE)
        );
    }
}
