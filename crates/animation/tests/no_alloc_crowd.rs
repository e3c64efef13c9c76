//! A large crowd's frame on a pool of two threads (parallel sampling, the one-pass
//! parallel write, parallel joint matrices) does not allocate in the steady state. Its
//! own test binary: the allocation counter is global.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use armature_animation::{Channel, Clip, Crowd, Interpolation, Player, Property, Sampler};
use armature_scenegraph::{NodeId, Scene, Skin, SkinPoses, Transform};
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

/// On a pool of two threads, 600 characters of 40 joints (24 600 nodes: above the
/// one-pass threshold) sampled, written in one parallel pass, propagated and skinned
/// allocate nothing once warm.
#[test]
fn a_crowd_frame_on_two_threads_does_not_allocate() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        let mut scene = Scene::new();
        let mut crowd = Crowd::new();
        let times = vec![0.0, 0.5, 1.25, 2.0];
        let mut skeletons = Vec::new();
        for c in 0..600 {
            let root = scene
                .spawn(None, Transform::from_translation(Vec3::X * c as f32))
                .unwrap();
            let mut ids: Vec<NodeId> = Vec::new();
            for j in 0..40 {
                let parent = if j == 0 { root } else { ids[(j - 1) / 3] };
                let local = Transform::from_translation(Vec3::Y * 0.1);
                ids.push(scene.spawn(Some(parent), local).unwrap());
            }
            skeletons.push(ids);
        }
        scene.update();
        for ids in &skeletons {
            let channels = ids
                .iter()
                .enumerate()
                .map(|(j, &id)| {
                    let a = j as f32 * 0.01;
                    let r = [
                        Quat::IDENTITY,
                        Quat::from_rotation_z(1.0 + a),
                        Quat::from_rotation_x(0.5),
                        Quat::from_rotation_y(2.0),
                    ];
                    let s = Sampler::quat(Interpolation::Linear, times.clone(), &r).unwrap();
                    Channel::new(id, Property::Rotation, s).unwrap()
                })
                .collect();
            let mut p = Player::new(&scene, vec![Clip::new("walk", channels).unwrap()]).unwrap();
            p.add_layer(0).unwrap();
            crowd.push(p);
            scene.assets.skins.insert(Skin::new(ids.clone(), None));
        }
        let mut poses = SkinPoses::new();
        let frame = |crowd: &mut Crowd, scene: &mut Scene, poses: &mut SkinPoses| {
            crowd.update(scene, 1.0 / 60.0).unwrap();
            scene.update();
            poses.update(scene);
        };
        for _ in 0..10 {
            frame(&mut crowd, &mut scene, &mut poses);
        }
        assert!(crowd.wrote_one_pass());
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for _ in 0..20 {
            frame(&mut crowd, &mut scene, &mut poses);
        }
        let count = ALLOCATIONS.load(Ordering::Relaxed) - before;
        assert_eq!(count, 0, "a crowd frame allocated {count} times");
        assert_ne!(
            scene.local(skeletons[3][2]).unwrap(),
            Transform::from_translation(Vec3::Y * 0.1)
        );
    });
}
