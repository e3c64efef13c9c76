//! A whole animated frame — advance, sample, blend, bulk write, propagate with normals —
//! does not allocate in the steady state.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use armature_animation::{Channel, Clip, Interpolation, Player, Property, Sampler};
use armature_scenegraph::{NodeId, Scene, Transform};
use glam::{Quat, Vec3};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// This thread runs a test's frames (set by the tests).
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

/// The pool the frames run on, from inside (a rayon call from outside a pool injects a
/// job into the pool's shared queue, which allocates a block of slots every 63 jobs);
/// never dropped, so that no thread of it exits while a test counts.
fn pool() -> &'static rayon::ThreadPool {
    static POOL: std::sync::OnceLock<rayon::ThreadPool> = std::sync::OnceLock::new();
    POOL.get_or_init(|| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
    })
}

fn clip(ids: &[NodeId]) -> Clip {
    let lin = Interpolation::Linear;
    let mut channels = Vec::new();
    for (i, &id) in ids.iter().enumerate() {
        let times = vec![0.0, 0.2 + (i % 7) as f32 * 0.1, 1.5, 2.0];
        let t = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        let r = [0.0, 1.0, 2.0, 3.0].map(Quat::from_rotation_y);
        let s = [Vec3::ONE, Vec3::splat(1.5), Vec3::splat(0.5), Vec3::ONE];
        for (property, sampler) in [
            (Property::Translation, Sampler::vec3(lin, times.clone(), &t)),
            (Property::Rotation, Sampler::quat(lin, times.clone(), &r)),
            (Property::Scale, Sampler::vec3(lin, times, &s)),
        ] {
            channels.push(Channel::new(id, property, sampler.unwrap()).unwrap());
        }
    }
    Clip::new("all", channels).unwrap()
}

#[test]
fn an_animated_frame_does_not_allocate() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    COUNTED.with(|c| c.set(true));
    pool().install(|| {
        let mut scene = Scene::new();
        let mut ids = vec![scene.spawn(None, Transform::IDENTITY).unwrap()];
        for i in 1..5_000 {
            let parent = ids[(i - 1) / 4];
            ids.push(scene.spawn(Some(parent), Transform::IDENTITY).unwrap());
        }
        scene.update();
        let mut player = Player::new(&scene, vec![clip(&ids), clip(&ids)]).unwrap();
        let a = player.add_layer(0).unwrap();
        let b = player.add_layer(1).unwrap();
        let frame = |player: &mut Player, scene: &mut Scene| {
            player.update(scene, 1.0 / 60.0).unwrap();
            scene.update();
        };
        for _ in 0..10 {
            frame(&mut player, &mut scene);
        }
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for _ in 0..20 {
            frame(&mut player, &mut scene); // one layer at weight 1: sampled straight
        }
        player.set_weight(b, 0.5).unwrap(); // two layers: blended
        player.set_weight(a, 0.5).unwrap();
        for _ in 0..20 {
            frame(&mut player, &mut scene);
        }
        let count = ALLOCATIONS.load(Ordering::Relaxed) - before;
        assert_eq!(count, 0, "an animated frame allocated {count} times");
        // The frames really moved the nodes.
        assert_ne!(scene.local(ids[1]).unwrap(), Transform::IDENTITY);
    });
}

/// A crowd frame (sampled on rayon's pool by ranges of players when the pool has more
/// than one thread) and a dense clip's frame (sample, write, update) allocate nothing in
/// the steady state either.
#[test]
fn crowd_and_dense_frames_do_not_allocate() {
    let _turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    COUNTED.with(|c| c.set(true));
    pool().install(|| {
        let mut scene = Scene::new();
        let mut crowd = armature_animation::Crowd::new();
        let mut all = Vec::new();
        let mut characters = Vec::new();
        for _ in 0..700 {
            let mut ids = vec![scene.spawn(None, Transform::IDENTITY).unwrap()];
            for i in 1..5 {
                let parent = ids[(i - 1) / 2];
                ids.push(scene.spawn(Some(parent), Transform::IDENTITY).unwrap());
            }
            all.extend_from_slice(&ids);
            characters.push(ids);
        }
        scene.update();
        for ids in &characters {
            let mut p = Player::new(&scene, vec![clip(ids)]).unwrap();
            p.add_layer(0).unwrap();
            crowd.push(p);
        }
        let mut dense = armature_animation::DenseClip::new(&scene, clip(&all)).unwrap();
        let mut pose = dense.rest_pose();
        let mut t = 0.0;
        let mut frame = |crowd: &mut armature_animation::Crowd, scene: &mut Scene| {
            crowd.update(scene, 1.0 / 60.0).unwrap();
            scene.update();
            t += 0.01;
            dense.sample(t, &mut pose).unwrap();
            let mut writer = scene.pose_writer(dense.order_generation()).unwrap();
            dense.write(&mut writer, &pose).unwrap();
            drop(writer);
            scene.update();
        };
        for _ in 0..10 {
            frame(&mut crowd, &mut scene);
        }
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for _ in 0..20 {
            frame(&mut crowd, &mut scene);
        }
        let count = ALLOCATIONS.load(Ordering::Relaxed) - before;
        assert_eq!(count, 0, "a crowd + dense frame allocated {count} times");
        assert_ne!(scene.local(characters[3][2]).unwrap(), Transform::IDENTITY);
    });
}
