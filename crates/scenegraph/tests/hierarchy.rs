//! Structural operations, queries, components and error paths.

use armature_scenegraph::glam::{Affine3A, Quat, Vec3};
use armature_scenegraph::{NodeId, Scene, SceneError, Transform};

fn t(x: f32, y: f32, z: f32) -> Transform {
    Transform::from_translation(Vec3::new(x, y, z))
}

/// root ─┬─ a ─┬─ a1
///       │     └─ a2
///       └─ b ─── b1
fn sample() -> (Scene, [NodeId; 6]) {
    let mut s = Scene::new();
    let root = s.spawn_named("root", None, t(1.0, 0.0, 0.0)).unwrap();
    let a = s.spawn_named("a", Some(root), t(0.0, 1.0, 0.0)).unwrap();
    let a1 = s.spawn_named("a1", Some(a), t(0.0, 0.0, 1.0)).unwrap();
    let a2 = s.spawn_named("a2", Some(a), t(0.0, 0.0, 2.0)).unwrap();
    let b = s.spawn_named("b", Some(root), t(0.0, 2.0, 0.0)).unwrap();
    let b1 = s.spawn_named("b1", Some(b), t(3.0, 0.0, 0.0)).unwrap();
    (s, [root, a, a1, a2, b, b1])
}

fn names(s: &Scene, ids: impl Iterator<Item = NodeId>) -> Vec<String> {
    ids.map(|id| s.name(id).unwrap().unwrap_or("?").to_owned())
        .collect()
}

/// Topology, names and locals, to check that rejected operations change nothing.
fn snapshot(s: &Scene) -> Vec<(String, Option<String>, Vec<String>, Transform)> {
    s.iter_pre_order()
        .map(|id| {
            (
                s.name(id).unwrap().unwrap_or("").to_owned(),
                s.parent(id)
                    .unwrap()
                    .map(|p| s.name(p).unwrap().unwrap_or("").to_owned()),
                names(s, s.children(id).unwrap()),
                s.local(id).unwrap(),
            )
        })
        .collect()
}

#[test]
fn walks_in_every_order() {
    let (s, [root, a, a1, _a2, _b, b1]) = sample();
    assert_eq!(
        names(&s, s.pre_order(root).unwrap()),
        ["root", "a", "a1", "a2", "b", "b1"]
    );
    assert_eq!(
        names(&s, s.post_order(root).unwrap()),
        ["a1", "a2", "a", "b1", "b", "root"]
    );
    assert_eq!(
        names(&s, s.breadth_first(root).unwrap()),
        ["root", "a", "b", "a1", "a2", "b1"]
    );
    assert_eq!(names(&s, s.descendants(a).unwrap()), ["a1", "a2"]);
    assert_eq!(names(&s, s.ancestors(b1).unwrap()), ["b", "root"]);
    assert_eq!(names(&s, s.children(root).unwrap()), ["a", "b"]);
    assert_eq!(s.parent(a1).unwrap(), Some(a));
    assert_eq!(s.parent(root).unwrap(), None);
    assert_eq!(s.depth(b1).unwrap(), 2);
    assert!(s.is_ancestor_of(root, b1).unwrap());
    assert!(!s.is_ancestor_of(a, b1).unwrap());
    assert_eq!(s.find_by_name("b1"), Some(b1));
    assert_eq!(s.find_path("root/b/b1").unwrap(), b1);
    assert_eq!(s.path_of(b1).unwrap(), "root/b/b1");
    assert!(matches!(
        s.find_path("root/c/b1"),
        Err(SceneError::PathNotFound { segment, .. }) if segment == "c"
    ));
    assert_eq!(s.node_count(), 6);
    assert_eq!(s.roots().collect::<Vec<_>>(), [root]);
}

#[test]
fn display_dumps_the_tree() {
    let (mut s, [_, a, ..]) = sample();
    s.insert(a, 42u32).unwrap();
    let dump = s.to_string();
    let lines: Vec<&str> = dump.lines().collect();
    assert_eq!(lines.len(), 6);
    assert!(lines[0].starts_with("root #"), "{dump}");
    assert!(
        lines[1].starts_with("  a #")
            && lines[1].contains("t=(0.0000, 1.0000, 0.0000)")
            && lines[1].ends_with("[u32]"),
        "{dump}"
    );
    assert!(lines[2].starts_with("    a1 #"), "{dump}");
}

#[test]
fn reparent_keeping_local_and_keeping_world() {
    let (mut s, [root, a, a1, _, b, _]) = sample();
    s.update();
    // Keep local: a1 moves with its new parent b: (1,0,0)+(0,2,0)+(0,0,1).
    s.set_parent(a1, Some(b)).unwrap();
    assert_eq!(
        s.compute_world(a1).unwrap().translation,
        Vec3::new(1.0, 2.0, 1.0).into()
    );
    assert_eq!(names(&s, s.children(b).unwrap()), ["b1", "a1"]);
    // Keep world: move a1 back under a without moving it in the world.
    let before = s.compute_world(a1).unwrap();
    s.set_parent_in_place(a1, Some(a)).unwrap();
    assert!(s.compute_world(a1).unwrap().abs_diff_eq(before, 1e-6));
    assert_eq!(s.local(a1).unwrap(), t(0.0, 1.0, 1.0));
    // Detach keeps the local; detach in place keeps the world.
    s.detach(a1).unwrap();
    assert_eq!(
        s.compute_world(a1).unwrap().translation,
        Vec3::new(0.0, 1.0, 1.0).into()
    );
    assert_eq!(s.roots().count(), 2);
    s.set_parent(a1, Some(root)).unwrap();
    s.set_parent_in_place(a1, None).unwrap();
    assert_eq!(
        s.compute_world(a1).unwrap().translation,
        Vec3::new(1.0, 1.0, 1.0).into()
    );
}

#[test]
fn reparent_in_place_under_non_uniform_scale_keeps_the_world_matrix_exactly() {
    let mut s = Scene::new();
    let squash = s
        .spawn(None, Transform::from_scale(Vec3::new(2.0, 1.0, 1.0)))
        .unwrap();
    let spun = s
        .spawn(
            None,
            Transform::from_rotation(Quat::from_rotation_z(0.7)).with_translation(Vec3::X),
        )
        .unwrap();
    let world = s.compute_world(spun).unwrap();
    s.set_parent_in_place(spun, Some(squash)).unwrap();
    // S⁻¹·R is not TRS (it shears): the local becomes a matrix and the world is exact.
    assert!(s.local(spun).unwrap().is_matrix());
    assert!(s.compute_world(spun).unwrap().abs_diff_eq(world, 1e-6));
    // Under a uniform scale it stays TRS.
    let uni = s
        .spawn(None, Transform::from_scale(Vec3::splat(2.0)))
        .unwrap();
    let other = s
        .spawn(None, Transform::from_rotation(Quat::from_rotation_z(0.7)))
        .unwrap();
    let w = s.compute_world(other).unwrap();
    s.set_parent_in_place(other, Some(uni)).unwrap();
    assert!(!s.local(other).unwrap().is_matrix());
    assert!(s.compute_world(other).unwrap().abs_diff_eq(w, 1e-6));
}

#[test]
fn cycles_are_rejected_and_change_nothing() {
    let (mut s, [root, a, a1, ..]) = sample();
    let before = snapshot(&s);
    for (child, parent) in [(root, a1), (a, a), (a, a1), (root, root)] {
        let err = s.set_parent(child, Some(parent)).unwrap_err();
        assert_eq!(err, SceneError::Cycle { child, parent });
        assert!(s.set_parent_in_place(child, Some(parent)).is_err());
        assert!(s.insert_child(Some(parent), 0, child).is_err());
        assert!(s.add_child(parent, child).is_err());
    }
    assert_eq!(snapshot(&s), before);
    assert!(err_message(s.set_parent(root, Some(a1))).contains("cycle"));
}

fn err_message<T: std::fmt::Debug>(r: Result<T, SceneError>) -> String {
    r.unwrap_err().to_string()
}

#[test]
fn stale_and_foreign_ids_are_errors() {
    let (mut s, [root, a, a1, ..]) = sample();
    s.despawn(a1).unwrap();
    assert_eq!(s.local(a1), Err(SceneError::StaleNode(a1)));
    assert_eq!(s.set_parent(a1, Some(root)), Err(SceneError::StaleNode(a1)));
    assert_eq!(s.set_parent(a, Some(a1)), Err(SceneError::StaleNode(a1)));
    assert!(s.get::<u32>(a1).is_err());
    // The freed slot is reused, but the old id stays stale.
    let fresh = s.spawn(None, Transform::IDENTITY).unwrap();
    assert_ne!(fresh, a1);
    assert_eq!(s.world(a1), Err(SceneError::StaleNode(a1)));
    let other = Scene::new();
    assert_eq!(other.local(root), Err(SceneError::ForeignNode(root)));
    let mut other = other;
    let o = other.spawn(None, Transform::IDENTITY).unwrap();
    assert_eq!(s.despawn(o), Err(SceneError::ForeignNode(o)));
    assert!(!s.contains(o) && s.contains(root));
    assert!(err_message(s.local(a1)).contains("despawned"));
}

#[test]
fn despawn_keeps_children_world_pose_and_order() {
    let mut s = Scene::new();
    let root = s.spawn_named("root", None, Transform::IDENTITY).unwrap();
    let first = s
        .spawn_named("first", Some(root), Transform::IDENTITY)
        .unwrap();
    let mid = s
        .spawn_named(
            "mid",
            Some(root),
            Transform::from_trs(
                Vec3::new(0.0, 1.0, 0.0),
                Quat::from_rotation_y(0.5),
                Vec3::new(1.0, 3.0, 1.0),
            ),
        )
        .unwrap();
    let last = s
        .spawn_named("last", Some(root), Transform::IDENTITY)
        .unwrap();
    let c1 = s.spawn_named("c1", Some(mid), t(1.0, 0.0, 0.0)).unwrap();
    let c2 = s
        .spawn_named(
            "c2",
            Some(mid),
            Transform::from_rotation(Quat::from_rotation_x(0.3)),
        )
        .unwrap();
    s.insert(mid, "tag").unwrap();
    let (w1, w2) = (s.compute_world(c1).unwrap(), s.compute_world(c2).unwrap());
    s.despawn(mid).unwrap();
    assert_eq!(
        names(&s, s.children(root).unwrap()),
        ["first", "c1", "c2", "last"]
    );
    assert!(s.compute_world(c1).unwrap().abs_diff_eq(w1, 1e-6));
    assert!(s.compute_world(c2).unwrap().abs_diff_eq(w2, 1e-6));
    assert_eq!(s.iter::<&str>().count(), 0, "components went with the node");
    assert_eq!(s.parent(c1).unwrap(), Some(root));
    let _ = (first, last);
}

#[test]
fn despawn_recursive_removes_subtree_and_components() {
    let (mut s, [root, a, a1, a2, b, b1]) = sample();
    s.insert(a1, 1u8).unwrap();
    s.insert(b1, 2u8).unwrap();
    assert_eq!(s.despawn_recursive(a).unwrap(), 3);
    assert_eq!(s.node_count(), 3);
    for gone in [a, a1, a2] {
        assert!(!s.contains(gone));
    }
    assert_eq!(
        s.iter::<u8>().map(|(id, v)| (id, *v)).collect::<Vec<_>>(),
        [(b1, 2)]
    );
    assert_eq!(names(&s, s.pre_order(root).unwrap()), ["root", "b", "b1"]);
    let _ = b;
}

#[test]
fn sibling_order_can_be_changed() {
    let (mut s, [root, a, _, a2, b, _]) = sample();
    s.set_sibling_index(b, 0).unwrap();
    assert_eq!(names(&s, s.children(root).unwrap()), ["b", "a"]);
    assert_eq!(s.sibling_index(a).unwrap(), 1);
    assert_eq!(
        s.set_sibling_index(b, 2),
        Err(SceneError::IndexOutOfRange { index: 2, len: 2 })
    );
    s.insert_child(Some(root), 1, a2).unwrap();
    assert_eq!(names(&s, s.children(root).unwrap()), ["b", "a2", "a"]);
    assert!(s.insert_child(Some(root), 4, a2).is_err());
    s.update();
    assert_eq!(
        names(&s, s.frame().ids()),
        ["root", "b", "b1", "a2", "a", "a1"]
    );
}

#[test]
fn components_and_queries() {
    #[derive(Debug, PartialEq)]
    struct Mesh(u32);
    #[derive(Debug, PartialEq)]
    struct Material(&'static str);
    let (mut s, [root, a, a1, a2, b, _]) = sample();
    s.insert(a, Mesh(1)).unwrap();
    s.insert(a1, Mesh(2)).unwrap();
    s.insert(a2, Mesh(3)).unwrap();
    s.insert(a1, Material("red")).unwrap();
    s.insert(b, Material("blue")).unwrap();
    assert_eq!(s.insert(a2, Mesh(4)).unwrap(), Some(Mesh(3)));
    let mut both: Vec<_> = s
        .query::<(&Mesh, &Material)>()
        .map(|(id, (m, mat))| (id, m.0, mat.0))
        .collect();
    both.sort();
    assert_eq!(both, [(a1, 2, "red")]);
    let mut opt: Vec<_> = s
        .query::<(&Mesh, Option<&Material>)>()
        .map(|(_, (m, mat))| (m.0, mat.map(|x| x.0)))
        .collect();
    opt.sort();
    assert_eq!(opt, [(1, None), (2, Some("red")), (4, None)]);
    for (_, m) in s.iter_mut::<Mesh>() {
        m.0 *= 10;
    }
    assert_eq!(s.get::<Mesh>(a2).unwrap(), &Mesh(40));
    assert!(matches!(
        s.get::<Mesh>(root),
        Err(SceneError::MissingComponent { .. })
    ));
    assert!(s.has::<Material>(b).unwrap());
    assert_eq!(s.remove::<Material>(b).unwrap(), Some(Material("blue")));
    assert!(!s.has::<Material>(b).unwrap());
    assert_eq!(s.query::<&String>().count(), 0);
    assert_eq!(s.query::<(&Mesh, &String)>().count(), 0);
}

#[test]
fn set_world_transform_between_and_frame_conversions() {
    let (mut s, [root, a, a1, _, b, b1]) = sample();
    let target = Affine3A::from_scale_rotation_translation(
        Vec3::ONE,
        Quat::from_rotation_z(1.0),
        Vec3::new(5.0, 6.0, 7.0),
    );
    s.set_world(a1, target).unwrap();
    assert!(s.compute_world(a1).unwrap().abs_diff_eq(target, 1e-5));
    assert!(!s.local(a1).unwrap().is_matrix());
    // b1 in a1's frame = world(a1)⁻¹ · world(b1), through the common ancestor root.
    let rel = s.transform_between(a1, b1).unwrap();
    let expected = s.compute_world(a1).unwrap().inverse() * s.compute_world(b1).unwrap();
    assert!(rel.abs_diff_eq(expected, 1e-5));
    assert_eq!(s.lowest_common_ancestor(a1, b1).unwrap(), Some(root));
    assert_eq!(s.lowest_common_ancestor(b1, b).unwrap(), Some(b));
    // A point at b1's origin: (1,0,0)+(0,2,0)+(3,0,0) = (4,2,0).
    assert_eq!(
        s.local_to_world_point(b1, Vec3::ZERO).unwrap(),
        Vec3::new(4.0, 2.0, 0.0)
    );
    assert_eq!(
        s.world_to_local_point(b1, Vec3::new(4.0, 2.0, 1.0))
            .unwrap(),
        Vec3::Z
    );
    assert_eq!(s.local_to_world_vector(b1, Vec3::X).unwrap(), Vec3::X);
    let _ = a;
}

#[test]
fn singular_parent_rejects_world_space_requests() {
    let mut s = Scene::new();
    let flat = s
        .spawn(None, Transform::from_scale(Vec3::new(1.0, 0.0, 1.0)))
        .unwrap();
    let child = s.spawn(Some(flat), t(1.0, 0.0, 0.0)).unwrap();
    let loose = s.spawn(None, t(0.0, 5.0, 0.0)).unwrap();
    let before = s.local(child).unwrap();
    assert!(matches!(
        s.set_world(child, Affine3A::IDENTITY),
        Err(SceneError::Singular { .. })
    ));
    assert!(matches!(
        s.set_parent_in_place(loose, Some(flat)),
        Err(SceneError::Singular { .. })
    ));
    assert!(matches!(
        s.world_to_local_point(child, Vec3::ONE),
        Err(SceneError::Singular { .. })
    ));
    assert_eq!(s.local(child).unwrap(), before);
    assert_eq!(s.parent(loose).unwrap(), None);
    assert!(err_message(s.set_world(child, Affine3A::IDENTITY)).contains("singular"));
}

#[test]
fn nan_transforms_are_rejected() {
    let (mut s, [root, ..]) = sample();
    let before = snapshot(&s);
    assert!(matches!(
        s.set_local(root, Transform::from_translation(Vec3::new(f32::NAN, 0.0, 0.0))),
        Err(SceneError::InvalidTransform { node: Some(n), .. }) if n == root
    ));
    assert!(
        s.set_local(
            root,
            Transform::from_rotation(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0))
        )
        .is_err()
    );
    assert!(
        s.set_world(root, Affine3A::from_translation(Vec3::INFINITY))
            .is_err()
    );
    assert!(
        s.spawn(Some(root), Transform::from_scale(Vec3::NAN))
            .is_err()
    );
    assert_eq!(snapshot(&s), before);
}

#[test]
fn look_at_turns_minus_z_to_the_target() {
    let mut s = Scene::new();
    let parent = s
        .spawn(
            None,
            Transform::from_rotation(Quat::from_rotation_y(0.4)).with_translation(Vec3::X),
        )
        .unwrap();
    let cam = s.spawn(Some(parent), t(0.0, 0.0, 5.0)).unwrap();
    let eye = s.local_to_world_point(cam, Vec3::ZERO).unwrap();
    let target = Vec3::new(3.0, 2.0, -1.0);
    s.look_at(cam, target, Vec3::Y).unwrap();
    let axes = s.axes(cam).unwrap();
    assert!(axes.origin.abs_diff_eq(eye, 1e-5));
    assert!((-axes.z).abs_diff_eq((target - eye).normalize(), 1e-5));
    assert!(
        axes.x.dot(Vec3::Y).abs() < 1e-5,
        "no roll: x stays horizontal"
    );
    assert!(s.look_at(cam, eye, Vec3::Y).is_err());
    assert!(s.look_at(cam, eye + Vec3::Y, Vec3::Y).is_err());
}

#[test]
fn moves_in_local_and_world_space() {
    let mut s = Scene::new();
    let parent = s
        .spawn(
            None,
            Transform::from_trs(
                Vec3::ZERO,
                Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
                Vec3::splat(2.0),
            ),
        )
        .unwrap();
    let n = s.spawn(Some(parent), t(1.0, 0.0, 0.0)).unwrap();
    // Parent maps x → 2y: node at world (0,2,0).
    assert!(
        s.local_to_world_point(n, Vec3::ZERO)
            .unwrap()
            .abs_diff_eq(Vec3::new(0.0, 2.0, 0.0), 1e-6)
    );
    s.translate_world(n, Vec3::new(1.0, 0.0, 0.0)).unwrap();
    assert!(
        s.local_to_world_point(n, Vec3::ZERO)
            .unwrap()
            .abs_diff_eq(Vec3::new(1.0, 2.0, 0.0), 1e-6)
    );
    s.translate_local(n, Vec3::new(0.0, 1.0, 0.0)).unwrap();
    // One local unit along local y is parent-scaled: world −x by 2.
    assert!(
        s.local_to_world_point(n, Vec3::ZERO)
            .unwrap()
            .abs_diff_eq(Vec3::new(-1.0, 2.0, 0.0), 1e-5)
    );
    s.rotate_world(n, Quat::from_rotation_z(0.3)).unwrap();
    assert!(
        s.local_to_world_point(n, Vec3::ZERO)
            .unwrap()
            .abs_diff_eq(Vec3::new(-1.0, 2.0, 0.0), 1e-5)
    );
    let x = s.axes(n).unwrap().x;
    assert!(x.abs_diff_eq(
        Quat::from_rotation_z(std::f32::consts::FRAC_PI_2 + 0.3) * Vec3::X,
        1e-5
    ));
    s.rotate_around(
        n,
        Vec3::new(0.0, 2.0, 0.0),
        Quat::from_rotation_z(std::f32::consts::PI),
    )
    .unwrap();
    assert!(
        s.local_to_world_point(n, Vec3::ZERO)
            .unwrap()
            .abs_diff_eq(Vec3::new(1.0, 2.0, 0.0), 1e-5)
    );
    s.rotate_local(n, Quat::from_rotation_x(0.2)).unwrap();
    assert!(
        s.local_to_world_point(n, Vec3::ZERO)
            .unwrap()
            .abs_diff_eq(Vec3::new(1.0, 2.0, 0.0), 1e-5)
    );
}

#[test]
fn world_before_first_update_and_for_new_nodes() {
    let mut s = Scene::new();
    let a = s.spawn(None, t(1.0, 0.0, 0.0)).unwrap();
    assert_eq!(s.world(a), Err(SceneError::NotPropagated(a)));
    s.update();
    let b = s.spawn(Some(a), t(1.0, 0.0, 0.0)).unwrap();
    assert_eq!(s.world(b), Err(SceneError::NotPropagated(b)));
    assert_eq!(
        s.world(a).unwrap().translation,
        Vec3::X.into(),
        "old results stay readable"
    );
    let stats = s.update();
    assert!(stats.rebuilt);
    assert_eq!(
        s.world(b).unwrap().translation,
        Vec3::new(2.0, 0.0, 0.0).into()
    );
}

#[test]
fn normals_can_be_turned_off_and_on() {
    let mut s = Scene::new();
    let a = s
        .spawn(None, Transform::from_scale(Vec3::new(2.0, 4.0, -1.0)))
        .unwrap();
    s.set_compute_normals(false);
    s.update();
    let expected = armature_scenegraph::glam::Mat3A::from_diagonal(Vec3::new(0.5, 0.25, -1.0));
    assert!(
        s.normal_matrix(a).unwrap().abs_diff_eq(expected, 1e-6),
        "computed on request"
    );
    assert!(s.is_mirrored(a).unwrap());
    s.set_compute_normals(true);
    assert_eq!(s.update().recomputed, 1, "normals refreshed for every node");
    assert!(s.normal_matrix(a).unwrap().abs_diff_eq(expected, 1e-6));
}

#[test]
fn a_very_deep_chain_needs_no_recursion() {
    let mut s = Scene::new();
    let mut last = s.spawn(None, t(0.0, 0.0, 0.0)).unwrap();
    let first = last;
    for _ in 0..100_000 {
        last = s.spawn(Some(last), t(0.001, 0.0, 0.0)).unwrap();
    }
    s.update();
    assert!((s.world(last).unwrap().translation.x - 100.0).abs() < 0.05);
    assert_eq!(s.depth(last).unwrap(), 100_000);
    assert_eq!(s.pre_order(first).unwrap().count(), 100_001);
    assert_eq!(s.post_order(first).unwrap().next(), Some(last));
    let mut deepest = 0;
    s.traverse(|_, _, d| deepest = deepest.max(d));
    assert_eq!(deepest, 100_000);
    assert_eq!(s.to_string().lines().count(), 100_001);
    assert_eq!(s.despawn_recursive(first).unwrap(), 100_001);
    assert!(s.is_empty());
}
