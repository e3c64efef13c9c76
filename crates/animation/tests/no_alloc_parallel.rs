//! A large player's frame on a pool of two threads (parallel sampling, blending and pose
//! write) does not allocate in the steady state. Its own test binary: the allocation
//! counter is global, and another test's threads (or the harness printing its result)
//! would count.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use armature_animation::{Channel, Clip, Interpolation, Player, Property, Sampler};
use armature_scenegraph::{NodeId, Scene, Transform};
use glam::{Quat, Vec3};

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

/// T, R and S LINEAR channels on every node.
fn clip(ids: &[NodeId]) -> Clip {
    let lin = Interpolation::Linear;
    let times = vec![0.0, 0.4, 1.1, 2.0];
    let mut channels = Vec::new();
    for (i, &id) in ids.iter().enumerate() {
        let a = i as f32 * 0.01;
        let t = [Vec3::ZERO, Vec3::X, Vec3::new(a, 1.0, 0.0), Vec3::Y];
        let r = [
            Quat::IDENTITY,
            Quat::from_rotation_z(1.0 + a),
            Quat::from_rotation_x(0.5),
            Quat::from_rotation_y(2.0),
        ];
        let s = [Vec3::ONE, Vec3::splat(1.5), Vec3::splat(0.5), Vec3::ONE];
        for (property, sampler) in [
            (Property::Translation, Sampler::vec3(lin, times.clone(), &t)),
            (Property::Rotation, Sampler::quat(lin, times.clone(), &r)),
            (Property::Scale, Sampler::vec3(lin, times.clone(), &s)),
        ] {
            channels.push(Channel::new(id, property, sampler.unwrap()).unwrap());
        }
    }
    Clip::new("all", channels).unwrap()
}

/// On a pool of two threads, a large player's frame (parallel sampling, parallel blending
/// by ranges of slots, the parallel pose write by ranges of dense nodes) and a dense
/// clip's frame (sampling by rows, the one-pass write) allocate nothing in the steady
/// state.
#[test]
fn a_parallel_frame_does_not_allocate() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        let mut scene = Scene::new();
        let mut ids = vec![scene.spawn(None, Transform::IDENTITY).unwrap()];
        for i in 1..20_000 {
            let parent = ids[(i - 1) / 4];
            ids.push(scene.spawn(Some(parent), Transform::IDENTITY).unwrap());
        }
        scene.update();
        assert!(scene.parallel_plan().tasks >= 2);
        let mut player = Player::new(&scene, vec![clip(&ids), clip(&ids)]).unwrap();
        let a = player.add_layer(0).unwrap();
        let b = player.add_layer(1).unwrap();
        player.set_weight(b, 0.0).unwrap();
        let frame = |player: &mut Player, scene: &mut Scene| {
            player.update(scene, 1.0 / 60.0).unwrap();
            scene.update();
        };
        let frames = |player: &mut Player, scene: &mut Scene| {
            player.set_weight(b, 0.0).unwrap();
            player.set_weight(a, 1.0).unwrap();
            for _ in 0..5 {
                frame(player, scene); // one layer at weight 1
            }
            player.set_weight(b, 0.5).unwrap(); // two layers: blended
            player.set_weight(a, 0.5).unwrap();
            for _ in 0..5 {
                frame(player, scene);
            }
        };
        frames(&mut player, &mut scene); // sizes the buffers
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        frames(&mut player, &mut scene);
        let count = ALLOCATIONS.load(Ordering::Relaxed) - before;
        assert_eq!(count, 0, "a parallel frame allocated {count} times");
        assert_eq!(
            player.last_write(),
            Some(armature_animation::WritePath::Dense)
        );
        assert_ne!(scene.local(ids[1]).unwrap(), Transform::IDENTITY);
        // The dense path: parallel sampling by rows, the one-pass parallel write.
        let mut dense = armature_animation::DenseClip::new(&scene, clip(&ids)).unwrap();
        let mut pose = dense.rest_pose();
        let mut dense_frames = |scene: &mut Scene| {
            for f in 0..5 {
                dense.sample(f as f32 * 0.1, &mut pose).unwrap();
                let mut writer = scene.pose_writer(dense.order_generation()).unwrap();
                assert_eq!(dense.write(&mut writer, &pose).unwrap(), ids.len());
                drop(writer);
                scene.update();
            }
        };
        dense_frames(&mut scene);
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        dense_frames(&mut scene);
        let count = ALLOCATIONS.load(Ordering::Relaxed) - before;
        assert_eq!(count, 0, "a parallel dense frame allocated {count} times");
    });
}
