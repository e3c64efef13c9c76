//! Finite in, finite out (issue 10): an operation whose result would not be finite is an
//! error that changes nothing, and a world matrix that overflows in `update()` is
//! flagged like a singular one, with a finite normal matrix, and is an error naming the
//! node where it overflows when asked for (issue 20).

use armature_scenegraph::glam::{Affine3A, Vec3};
use armature_scenegraph::{Scene, SceneError, Transform};

#[test]
fn a_despawn_that_would_overflow_a_child_changes_nothing() {
    let mut s = Scene::new();
    let parent = s
        .spawn_named("p", None, Transform::from_scale(Vec3::splat(3e38)))
        .unwrap();
    let child = s
        .spawn_named("c", Some(parent), Transform::from_scale(Vec3::splat(10.0)))
        .unwrap();
    let other = s
        .spawn_named("d", Some(parent), Transform::IDENTITY)
        .unwrap();
    s.update();
    match s.despawn(parent) {
        Err(SceneError::InvalidTransform { node, .. }) => assert_eq!(node, Some(child)),
        other => panic!("{other:?}"),
    }
    // Nothing changed: the parent is alive, with both children and their locals.
    assert_eq!(s.node_count(), 3);
    assert_eq!(s.parent(child).unwrap(), Some(parent));
    assert_eq!(s.parent(other).unwrap(), Some(parent));
    assert_eq!(
        s.local(child).unwrap(),
        Transform::from_scale(Vec3::splat(10.0))
    );
    assert_eq!(s.local(other).unwrap(), Transform::IDENTITY);
    // A despawn whose merged locals are finite still works.
    s.set_local(child, Transform::from_scale(Vec3::splat(0.5)))
        .unwrap();
    s.despawn(parent).unwrap();
    assert_eq!(s.parent(child).unwrap(), None);
    let l = s.local(child).unwrap().to_affine();
    assert!(l.is_finite());
    assert_eq!(l.matrix3.x_axis.x, 1.5e38);
}

#[test]
fn locals_that_multiply_past_f32_are_accepted_but_their_world_is_flagged() {
    // Each local is finite (1e30); their product (1e60) is not representable.
    let mut s = Scene::new();
    let a = s
        .spawn(None, Transform::from_scale(Vec3::splat(1e30)))
        .unwrap();
    let b = s
        .spawn(Some(a), Transform::from_scale(Vec3::splat(1e30)))
        .unwrap();
    let c = s
        .spawn(Some(b), Transform::from_translation(Vec3::X))
        .unwrap();
    s.update();
    for id in [b, c] {
        // Issue 20: the world matrix is not given out; both the propagated and the fresh
        // one are the same error, naming the node where the product overflows (b).
        for result in [s.world(id), s.compute_world(id)] {
            match result {
                Err(SceneError::InvalidTransform { node, reason }) => {
                    assert_eq!(node, Some(b));
                    assert!(reason.contains("overflows"), "{reason}");
                }
                other => panic!("expected the overflow named, got {other:?}"),
            }
        }
        let w: Affine3A =
            s.frame().world_matrices()[s.frame().ids().position(|n| n == id).unwrap()];
        assert!(!w.is_finite(), "the world overflows");
        assert!(
            s.is_singular(id).unwrap(),
            "an overflowing world is flagged"
        );
        let n = s.normal_matrix(id).unwrap();
        assert!(n.is_finite(), "the normal matrix is defined: {n:?}");
    }
    // The parent itself is fine.
    assert!(!s.is_singular(a).unwrap());
    assert!(s.normal_matrix(a).unwrap().is_finite());
    // A despawn that would fold the two into one non-finite local is refused.
    assert!(matches!(
        s.despawn(a),
        Err(SceneError::InvalidTransform { node, .. }) if node == Some(b)
    ));
    assert_eq!(s.parent(b).unwrap(), Some(a));
}
