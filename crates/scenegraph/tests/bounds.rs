//! Exact world bounds (`Scene::node_bounds`, `Scene::bounds`, `HullPoints`) against a
//! second path: every referenced vertex transformed one by one in f64.

use armature_scenegraph::bounds::HullPoints;
use armature_scenegraph::{
    Aabb, Mesh, MeshRef, MorphWeights, Primitive, Scene, SceneError, Skin, SkinRef, Transform,
    deform::DeformError,
};
use glam::{Affine3A, DAffine3, DVec3, Mat4, Quat, Vec3, Vec4};
use proptest::prelude::*;

/// The box of the referenced positions under `m`, in f64.
fn reference(prims: &[Primitive], m: &Affine3A) -> Option<(DVec3, DVec3)> {
    let m = DAffine3::from_cols_array(&m.to_cols_array().map(f64::from));
    let mut out: Option<(DVec3, DVec3)> = None;
    for p in prims {
        let idx: Vec<usize> = match &p.indices {
            Some(i) => i.iter().map(|&i| i as usize).collect(),
            None => (0..p.positions.len()).collect(),
        };
        for i in idx {
            let q = m.transform_point3(p.positions[i].as_dvec3());
            out = Some(match out {
                None => (q, q),
                Some((lo, hi)) => (lo.min(q), hi.max(q)),
            });
        }
    }
    out
}

fn close(b: Aabb, r: (DVec3, DVec3), scale: f64) {
    let tol = 1e-5 * scale.max(1.0);
    assert!(
        (b.min.as_dvec3() - r.0).abs().max_element() < tol
            && (b.max.as_dvec3() - r.1).abs().max_element() < tol,
        "{b:?} vs {r:?}"
    );
}

fn one_node(mesh: Mesh, local: Transform) -> (Scene, armature_scenegraph::NodeId) {
    let mut scene = Scene::new();
    let id = scene.assets.meshes.insert(mesh);
    let parent = scene
        .spawn(None, Transform::from_translation(Vec3::new(1.0, -2.0, 3.0)))
        .unwrap();
    let n = scene.spawn(Some(parent), local).unwrap();
    scene.insert(n, MeshRef(id)).unwrap();
    scene.update();
    (scene, n)
}

fn point() -> impl Strategy<Value = Vec3> {
    (-10.0f32..10.0, -10.0f32..10.0, -10.0f32..10.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn transform() -> impl Strategy<Value = Transform> {
    (
        point(),
        (-3.2f32..3.2, -3.2f32..3.2, -3.2f32..3.2),
        (0.2f32..3.0, 0.2f32..3.0, -3.0f32..-0.2),
    )
        .prop_map(|(t, (a, b, c), (sx, sy, sz))| {
            Transform::from_translation(t)
                .with_rotation(Quat::from_euler(glam::EulerRot::XYZ, a, b, c))
                .with_scale(Vec3::new(sx, sy, sz))
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// The direct passes, the hull points kept after them, and the f64 reference agree;
    /// the culling box contains the exact one; unreferenced vertices do not count.
    #[test]
    fn exact_bounds_are_every_referenced_vertex(
        pts in prop::collection::vec(point(), 3..300),
        picks in prop::collection::vec(0usize..1000, 3..300),
        flat in any::<bool>(),
        local in transform(),
    ) {
        let mut pts = pts;
        if flat {
            for p in &mut pts { p.z = 0.5; }
        }
        let n = pts.len();
        let indices: Vec<u32> = picks.iter().map(|&i| (i % n) as u32).collect();
        let mut prim = Primitive::triangles(pts.clone(), indices);
        prim.topology = armature_scenegraph::Topology::Points;
        let plain = Primitive { indices: None, ..Primitive::triangles(pts[..n / 2 + 1].to_vec(), vec![]) };
        let prims = vec![prim, plain];
        let mesh = Mesh { name: None, primitives: prims.clone(), weights: vec![] };
        let (scene, node) = one_node(mesh.clone(), local);
        let world = scene.world(node).unwrap();
        let r = reference(&prims, &world).unwrap();
        let first = scene.node_bounds(node).unwrap().unwrap();
        close(first, r, 30.0);
        // Direct passes until the hull points are built, then the hull points: the same
        // box to the bit.
        for _ in 1..=armature_scenegraph::bounds::HULL_AFTER_REQUESTS {
            prop_assert_eq!(scene.node_bounds(node).unwrap().unwrap(), first);
        }
        prop_assert_eq!(HullPoints::from_mesh(&mesh).transformed_bounds(&world), Some(first));
        let c = scene.node_culling_bounds(node).unwrap();
        prop_assert!(c.min.cmple(first.min + 1e-4).all() && c.max.cmpge(first.max - 1e-4).all());
    }
}

#[test]
fn the_hull_drops_interior_points_and_keeps_the_box() {
    // A fine sphere of radius 2 with 5000 points inside it: only surface points remain.
    let mut pts = Vec::new();
    for i in 0..40 {
        for j in 0..40 {
            let (t, p) = (i as f32 * 0.157, j as f32 * 0.08);
            pts.push(2.0 * Vec3::new(t.cos() * p.sin(), t.sin() * p.sin(), p.cos()));
        }
    }
    let surface = pts.len();
    let mut s = 12345u32;
    for _ in 0..5000 {
        let mut r = || {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (s >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
        };
        pts.push(Vec3::new(r(), r(), r()) * 0.9);
    }
    let hull = HullPoints::from_points(pts.clone());
    assert!(hull.len() <= surface, "{} points kept", hull.len());
    for m in [
        Affine3A::IDENTITY,
        Affine3A::from_scale_rotation_translation(
            Vec3::new(1.0, 3.0, -0.5),
            Quat::from_rotation_y(0.7) * Quat::from_rotation_x(0.3),
            Vec3::X,
        ),
    ] {
        let all = Aabb::from_points(pts.iter().map(|p| m.transform_point3(*p))).unwrap();
        assert_eq!(hull.transformed_bounds(&m), Some(all));
    }
}

#[test]
fn a_rotated_cube_is_boxed_by_its_corners_not_its_rotated_box() {
    let cube = armature_scenegraph::shapes::Shape::cuboid(Vec3::ONE)
        .mesh()
        .unwrap();
    let (scene, node) = one_node(
        cube,
        Transform::from_rotation(Quat::from_rotation_z(45f32.to_radians())),
    );
    let b = scene.node_bounds(node).unwrap().unwrap();
    let h = 0.5 * 2f32.sqrt();
    assert!(
        (b.max - Vec3::new(1.0 + h, -2.0 + h, 3.5))
            .abs()
            .max_element()
            < 1e-5
    );
    // The box of the rotated box is the same here (a cube's corners are its vertices)...
    let c = scene.node_culling_bounds(node).unwrap();
    assert!((c.max - b.max).abs().max_element() < 1e-5);
    // ...but not for a triangle whose local box is larger than it.
    let tri = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
    let (scene, node) = one_node(
        Mesh::from_primitive(None, tri),
        Transform::from_rotation(Quat::from_rotation_z(45f32.to_radians())),
    );
    let b = scene.node_bounds(node).unwrap().unwrap();
    let c = scene.node_culling_bounds(node).unwrap();
    assert!((b.max.y - (-2.0 + h)).abs() < 1e-6, "{b:?}");
    assert!((c.max.y - (-2.0 + 2.0 * h)).abs() < 1e-6, "{c:?}");
    assert_eq!(scene.bounds(), Some(b));
    assert_eq!(scene.culling_bounds(), Some(c));
}

#[test]
fn an_edited_mesh_is_measured_again() {
    let tri = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
    let (mut scene, node) = one_node(Mesh::from_primitive(None, tri), Transform::IDENTITY);
    let id = scene.get::<MeshRef>(node).unwrap().0;
    for _ in 0..3 {
        scene.node_bounds(node).unwrap();
    }
    scene.assets.meshes[id].primitives[0].positions[1] = Vec3::X * 5.0;
    let b = scene.node_bounds(node).unwrap().unwrap();
    assert_eq!(b.max, Vec3::new(6.0, -1.0, 3.0));
    assert_eq!(scene.node_bounds(node).unwrap().unwrap(), b);
}

#[test]
fn morphed_and_skinned_meshes_count_in_their_pose() {
    // Morph: target moves vertex 2 up by 4; weight 0.5.
    let mut tri = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
    tri.morph_targets = vec![armature_scenegraph::mesh::MorphTarget {
        positions: vec![Vec3::ZERO, Vec3::ZERO, Vec3::Y * 4.0],
        ..Default::default()
    }];
    let (mut scene, node) = one_node(Mesh::from_primitive(None, tri.clone()), Transform::IDENTITY);
    scene.insert(node, MorphWeights(vec![0.5])).unwrap();
    let b = scene.node_bounds(node).unwrap().unwrap();
    assert_eq!(b.max, Vec3::new(2.0, 1.0, 3.0));

    // Skin: vertex 1 fully on joint 1, which is moved 10 along z; the mesh node's own
    // transform does not apply to skinned vertices.
    let mut p = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
    p.joints = vec![[0, 0, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0]];
    p.weights = vec![Vec4::X; 3];
    let mut scene = Scene::new();
    let mesh = scene.assets.meshes.insert(Mesh::from_primitive(None, p));
    let j0 = scene.spawn(None, Transform::IDENTITY).unwrap();
    let j1 = scene
        .spawn(None, Transform::from_translation(Vec3::Z * 10.0))
        .unwrap();
    let skin = scene
        .assets
        .skins
        .insert(Skin::new(vec![j0, j1], Some(vec![Mat4::IDENTITY; 2])));
    let n = scene
        .spawn(None, Transform::from_translation(Vec3::X * 100.0))
        .unwrap();
    scene.insert(n, MeshRef(mesh)).unwrap();
    scene.insert(n, SkinRef(skin)).unwrap();
    scene.update();
    let b = scene.node_bounds(n).unwrap().unwrap();
    assert_eq!(b.min, Vec3::ZERO);
    assert_eq!(b.max, Vec3::new(1.0, 1.0, 10.0));
}

#[test]
fn stale_and_unpropagated_nodes_are_errors_and_meshless_nodes_draw_nothing() {
    let mut scene = Scene::new();
    let a = scene.spawn(None, Transform::IDENTITY).unwrap();
    assert!(matches!(
        scene.node_bounds(a),
        Err(DeformError::Scene(SceneError::NotPropagated(_)))
    ));
    scene.update();
    assert_eq!(scene.node_bounds(a).unwrap(), None);
    assert_eq!(scene.bounds(), None);
    scene.despawn(a).unwrap();
    assert!(scene.node_bounds(a).is_err());
    // Out-of-range indices and non-finite positions never panic.
    let mut p = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::NAN], vec![0, 1, 7]);
    let (scene, node) = one_node(Mesh::from_primitive(None, p.clone()), Transform::IDENTITY);
    assert_eq!(
        scene.node_bounds(node).unwrap().unwrap().max,
        Vec3::new(2.0, -2.0, 3.0)
    );
    p.indices = None;
    let (scene, node) = one_node(Mesh::from_primitive(None, p), Transform::IDENTITY);
    for _ in 0..2 {
        assert_eq!(scene.node_bounds(node).unwrap(), None);
    }
}
