//! The parallel propagation path (large scenes) gives the same bits as the matrix stack.

#![cfg(feature = "parallel")]

use armature_scenegraph::glam::{Quat, Vec3};
use armature_scenegraph::{NodeId, Scene, Transform};

fn trs(i: usize) -> Transform {
    let f = i as f32;
    Transform::from_trs(
        Vec3::new((f * 0.37).sin(), (f * 0.11).cos(), 0.5),
        Quat::from_axis_angle(Vec3::new(1.0, f.sin(), 0.3).normalize(), f * 0.01),
        Vec3::new(
            1.0 + 0.01 * (f * 0.7).sin(),
            1.0,
            1.0 - 0.01 * (f * 0.3).cos(),
        ),
    )
}

/// A 4-ary tree, a fan and a forest of small arms, together above the parallel threshold.
fn big_scene() -> (Scene, Vec<NodeId>) {
    let mut s = Scene::new();
    let mut ids = Vec::new();
    let root = s.spawn(None, trs(0)).unwrap();
    ids.push(root);
    let mut i = 1;
    while ids.len() < 30_000 {
        let parent = ids[(ids.len() - 1) / 4];
        ids.push(s.spawn(Some(parent), trs(i)).unwrap());
        i += 1;
    }
    let fan = s.spawn(None, trs(i)).unwrap();
    for j in 0..10_000 {
        ids.push(s.spawn(Some(fan), trs(i + j)).unwrap());
    }
    for arm in 0..500 {
        let mut p = s.spawn(None, trs(arm)).unwrap();
        for link in 0..8 {
            p = s.spawn(Some(p), trs(arm * 8 + link)).unwrap();
            ids.push(p);
        }
    }
    (s, ids)
}

fn assert_matches_traversal(s: &Scene) {
    let mut n = 0;
    s.traverse(|id, w, _| {
        assert_eq!(&s.world(id).unwrap(), w, "node {id}");
        let expected = armature_scenegraph::math::normal_matrix(w.matrix3).matrix;
        assert_eq!(s.normal_matrix(id).unwrap(), expected, "normal of {id}");
        n += 1;
    });
    assert_eq!(n, s.node_count());
}

#[test]
fn parallel_update_is_bit_identical() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        let (mut s, ids) = big_scene();
        let stats = s.update();
        assert!(stats.rebuilt && stats.parallel, "{stats:?}");
        assert_matches_traversal(&s);
        // Everything moved: parallel again.
        for (k, &id) in ids.iter().enumerate() {
            s.set_local(id, trs(k + 7)).unwrap();
        }
        let stats = s.update();
        assert!(stats.parallel && !stats.rebuilt, "{stats:?}");
        assert_matches_traversal(&s);
        // One leaf: serial, one node.
        s.set_local(*ids.last().unwrap(), trs(3)).unwrap();
        let stats = s.update();
        assert_eq!((stats.recomputed, stats.parallel), (1, false));
        assert_matches_traversal(&s);
        assert_eq!(s.update().recomputed, 0);
    });
}

#[test]
fn matrix_stack_reference_writes_the_same_results() {
    let (mut fast, fast_ids) = big_scene();
    let (mut reference, ref_ids) = big_scene();
    fast.update();
    assert_eq!(
        reference.update_with_matrix_stack().recomputed,
        reference.node_count()
    );
    assert_eq!(
        fast.frame().world_matrices(),
        reference.frame().world_matrices()
    );
    for (&a, &b) in fast_ids.iter().zip(&ref_ids).step_by(97) {
        assert_eq!(
            fast.normal_matrix(a).unwrap(),
            reference.normal_matrix(b).unwrap()
        );
        assert_eq!(
            fast.is_mirrored(a).unwrap(),
            reference.is_mirrored(b).unwrap()
        );
    }
    // After the reference pass the fast path carries on incrementally.
    reference.set_local(ref_ids[5], trs(1)).unwrap();
    fast.set_local(fast_ids[5], trs(1)).unwrap();
    assert!(reference.update().recomputed < reference.node_count());
    fast.update();
    assert_eq!(
        fast.frame().world_matrices(),
        reference.frame().world_matrices()
    );
}
