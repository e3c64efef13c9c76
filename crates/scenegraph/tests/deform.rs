//! The CPU deformation reference against hand-computed values: two-joint blends, a skin
//! shared by two mesh nodes, a skinned node under a transformed parent, joints outside the
//! mesh node's subtree, a joint that draws its own mesh, eight influences, renormalised
//! weights and morph targets.

use armature_scenegraph::deform::{
    self, DeformError, DeformInput, deform_primitive, influences, node_world_bounds,
};
use armature_scenegraph::mesh::MorphTarget;
use armature_scenegraph::{
    Mesh, MeshRef, MorphWeights, NodeId, Primitive, Scene, Skin, SkinRef, Transform,
};
use glam::{Mat3A, Mat4, Quat, Vec3, Vec4};

/// A strip of 4 vertices along y (y = 0, 1, 2, 3) as two quads, bound to joint 0 below
/// y = 1.5 and joint 1 above, the middle vertices half and half.
fn strip() -> Primitive {
    let positions = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 2.0, 0.0),
        Vec3::new(0.0, 3.0, 0.0),
    ];
    let mut p = Primitive::triangles(positions, vec![0, 1, 2, 1, 3, 2]);
    p.normals = vec![Vec3::X; 4];
    p.joints = vec![[0, 0, 0, 0], [0, 1, 0, 0], [0, 1, 0, 0], [1, 0, 0, 0]];
    p.weights = vec![
        Vec4::new(1.0, 0.0, 0.0, 0.0),
        Vec4::new(0.75, 0.25, 0.0, 0.0),
        Vec4::new(0.25, 0.75, 0.0, 0.0),
        Vec4::new(1.0, 0.0, 0.0, 0.0),
    ];
    p
}

/// root joint at the origin, child joint at y = 2 rotated 90° about z; inverse bind
/// matrices of the bind pose (child bound at y = 2 unrotated).
fn two_joint_scene() -> (Scene, NodeId, NodeId, armature_scenegraph::SkinId) {
    let mut scene = Scene::new();
    let j0 = scene.spawn_named("j0", None, Transform::IDENTITY).unwrap();
    let j1 = scene
        .spawn_named(
            "j1",
            Some(j0),
            Transform::from_translation(Vec3::Y * 2.0)
                .with_rotation(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)),
        )
        .unwrap();
    let skin = Skin::new(
        vec![j0, j1],
        Some(vec![Mat4::IDENTITY, Mat4::from_translation(-Vec3::Y * 2.0)]),
    );
    let id = scene.assets.skins.insert(skin);
    (scene, j0, j1, id)
}

fn spawn_mesh(scene: &mut Scene, parent: Option<NodeId>, t: Transform, mesh: Mesh) -> NodeId {
    let id = scene.assets.meshes.insert(mesh);
    let n = scene.spawn(parent, t).unwrap();
    scene.insert(n, MeshRef(id)).unwrap();
    n
}

#[test]
fn two_joints_blend_by_hand() {
    let (mut scene, _, _, skin) = two_joint_scene();
    let n = spawn_mesh(
        &mut scene,
        None,
        Transform::IDENTITY,
        Mesh::from_primitive(None, strip()),
    );
    scene.insert(n, SkinRef(skin)).unwrap();
    scene.update();
    let (mesh, placement) = deform::deformed_mesh(&scene, n).unwrap();
    assert_eq!(placement, glam::Affine3A::IDENTITY);
    let p = &mesh.primitives[0].positions;
    // Joint 1's matrix: T(0,2,0) · Rz(90°) · T(0,-2,0); Rz maps (x, y) to (-y, x).
    let j1 = |v: Vec3| Vec3::new(-(v.y - 2.0), v.x, v.z) + Vec3::Y * 2.0;
    assert!(p[0].abs_diff_eq(Vec3::ZERO, 1e-6));
    let v1 = Vec3::Y;
    assert!(
        p[1].abs_diff_eq(v1 * 0.75 + j1(v1) * 0.25, 1e-6),
        "{}",
        p[1]
    );
    let v2 = Vec3::Y * 2.0;
    assert!(p[2].abs_diff_eq(v2 * 0.25 + j1(v2) * 0.75, 1e-6));
    assert!(p[3].abs_diff_eq(Vec3::new(-1.0, 2.0, 0.0), 1e-6));
    // Normal (1,0,0) under joint 1 alone is rotated to (0,1,0); blended ones normalised.
    let nrm = &mesh.primitives[0].normals;
    assert!(nrm[3].abs_diff_eq(Vec3::Y, 1e-6));
    assert!(nrm[0].abs_diff_eq(Vec3::X, 1e-6));
    let b = Vec3::new(0.75, 0.25, 0.0).normalize();
    assert!(nrm[1].abs_diff_eq(b, 1e-6), "{}", nrm[1]);
}

#[test]
fn the_mesh_nodes_transform_and_parents_do_not_move_skinned_vertices() {
    let (mut scene, _, _, skin) = two_joint_scene();
    let parent = scene
        .spawn(
            None,
            Transform::from_translation(Vec3::new(5.0, 0.0, 0.0)).with_scale(Vec3::splat(3.0)),
        )
        .unwrap();
    let mesh = Mesh::from_primitive(None, strip());
    // Two mesh nodes share the skin: one at the root, one under the transformed parent.
    let a = spawn_mesh(&mut scene, None, Transform::IDENTITY, mesh.clone());
    let b = spawn_mesh(
        &mut scene,
        Some(parent),
        Transform::from_rotation(Quat::from_rotation_x(1.0)),
        mesh,
    );
    scene.insert(a, SkinRef(skin)).unwrap();
    scene.insert(b, SkinRef(skin)).unwrap();
    scene.update();
    let (ma, _) = deform::deformed_mesh(&scene, a).unwrap();
    let (mb, pb) = deform::deformed_mesh(&scene, b).unwrap();
    assert_eq!(pb, glam::Affine3A::IDENTITY);
    assert_eq!(ma.primitives[0].positions, mb.primitives[0].positions);
    let bounds = node_world_bounds(&scene, b).unwrap();
    assert!(bounds.min.abs_diff_eq(Vec3::new(-1.0, 0.0, 0.0), 1e-5));
    assert!(bounds.max.abs_diff_eq(Vec3::new(0.25, 2.0, 0.0), 1e-5));
}

#[test]
fn joints_outside_the_mesh_subtree_and_a_joint_with_its_own_mesh() {
    let (mut scene, j0, j1, skin) = two_joint_scene();
    // The mesh node is a child of j1 (a joint that also draws), its joints are not under it.
    let n = spawn_mesh(
        &mut scene,
        Some(j1),
        Transform::from_translation(Vec3::Z * 7.0),
        Mesh::from_primitive(None, strip()),
    );
    scene.insert(n, SkinRef(skin)).unwrap();
    let cube = Mesh::from_primitive(None, strip());
    let joint_mesh = scene.assets.meshes.insert(cube);
    scene.insert(j1, MeshRef(joint_mesh)).unwrap();
    scene
        .set_local(j0, Transform::from_translation(Vec3::X * 10.0))
        .unwrap();
    scene.update();
    let (m, _) = deform::deformed_mesh(&scene, n).unwrap();
    // Everything moved by j0's translation only; the mesh node's +7 z does not count.
    assert!(m.primitives[0].positions[0].abs_diff_eq(Vec3::X * 10.0, 1e-6));
    assert!(
        m.primitives[0].positions[3].abs_diff_eq(Vec3::new(9.0, 2.0, 0.0), 1e-6),
        "{}",
        m.primitives[0].positions[3]
    );
    // The joint's own (unskinned) mesh is drawn with its world matrix.
    let b = node_world_bounds(&scene, j1).unwrap();
    assert!(b.min.abs_diff_eq(Vec3::new(7.0, 2.0, 0.0), 1e-5), "{:?}", b);
}

#[test]
fn eight_influences_and_renormalisation() {
    let mut p = Primitive::triangles(vec![Vec3::ONE; 3], vec![0, 1, 2]);
    p.joints = vec![[0, 1, 2, 3]; 3];
    p.joints_1 = vec![[4, 5, 6, 7]; 3];
    p.weights = vec![Vec4::splat(0.125); 3];
    p.weights_1 = vec![Vec4::splat(0.125); 3];
    let joints: Vec<Mat4> = (0..8)
        .map(|i| Mat4::from_translation(Vec3::X * i as f32))
        .collect();
    let d = deform_primitive(
        &p,
        DeformInput {
            weights: &[],
            joints: Some(&joints),
        },
    )
    .unwrap();
    // Mean translation (0 + … + 7) / 8 = 3.5.
    assert!(d.positions[0].abs_diff_eq(Vec3::ONE + Vec3::X * 3.5, 1e-6));
    // Weights summing to 2 are halved; ones within the tolerance are kept.
    p.weights_1 = vec![Vec4::splat(0.375); 3];
    let inf = influences(&p, 0).unwrap();
    let sum: f32 = inf.iter().map(|i| i.1).sum();
    assert!((sum - 1.0).abs() < 1e-6 && (inf[0].1 - 0.0625).abs() < 1e-7);
    p.weights_1 = vec![Vec4::new(0.125, 0.125, 0.125, 0.125 + 1e-7); 3];
    assert_eq!(influences(&p, 0).unwrap()[7].1, 0.125 + 1e-7);
    // All-zero weights keep the bind position.
    p.weights = vec![Vec4::ZERO; 3];
    p.weights_1 = vec![Vec4::ZERO; 3];
    let d = deform_primitive(
        &p,
        DeformInput {
            weights: &[],
            joints: Some(&joints),
        },
    )
    .unwrap();
    assert_eq!(d.positions[0], Vec3::ONE);
}

#[test]
fn a_joint_index_past_the_skin_is_an_error() {
    let p = strip();
    let err = deform_primitive(
        &p,
        DeformInput {
            weights: &[],
            joints: Some(&[Mat4::IDENTITY]),
        },
    )
    .unwrap_err();
    assert_eq!(
        err,
        DeformError::JointOutOfRange {
            vertex: 1,
            joint: 1,
            joints: 1
        }
    );
}

#[test]
fn mirrored_joints_keep_normals_outward() {
    // A joint scaling x by -1: the normal (1,0,0) becomes (-1,0,0), as the inverse
    // transpose of the mirror says.
    let mut p = strip();
    p.weights = vec![Vec4::X; 4];
    p.joints = vec![[0; 4]; 4];
    let m = [Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0))];
    let d = deform_primitive(
        &p,
        DeformInput {
            weights: &[],
            joints: Some(&m),
        },
    )
    .unwrap();
    assert_eq!(d.normals[0], -Vec3::X);
}

#[test]
fn morph_then_skin_with_node_weights_overriding_the_mesh() {
    let mut p = strip();
    p.morph_targets = vec![
        MorphTarget {
            positions: vec![Vec3::Z, Vec3::ZERO, Vec3::ZERO, Vec3::ZERO],
            normals: vec![],
            tangents: vec![],
        },
        // Sparse-like: only vertex 3 is displaced.
        MorphTarget {
            positions: vec![Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, Vec3::X * 2.0],
            normals: vec![Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, Vec3::Y],
            tangents: vec![],
        },
    ];
    let mut mesh = Mesh::from_primitive(None, p);
    mesh.weights = vec![1.0, 0.0];
    let mut scene = Scene::new();
    let n = spawn_mesh(&mut scene, None, Transform::from_translation(Vec3::Y), mesh);
    scene.update();
    let (m, placement) = deform::deformed_mesh(&scene, n).unwrap();
    assert_eq!(placement.translation, Vec3::Y.into());
    assert_eq!(m.primitives[0].positions[0], Vec3::Z);
    scene.insert(n, MorphWeights(vec![0.0, 0.5])).unwrap();
    let (m, _) = deform::deformed_mesh(&scene, n).unwrap();
    assert_eq!(m.primitives[0].positions[0], Vec3::ZERO);
    assert_eq!(m.primitives[0].positions[3], Vec3::new(1.0, 3.0, 0.0));
    assert!(m.primitives[0].normals[3].abs_diff_eq(Vec3::new(1.0, 0.5, 0.0).normalize(), 1e-6));
    let b = node_world_bounds(&scene, n).unwrap();
    assert_eq!(b.max, Vec3::new(1.0, 4.0, 0.0));
}

mod props {
    use super::*;
    use proptest::prelude::*;

    fn affine() -> impl Strategy<Value = Mat4> {
        (
            prop::array::uniform3(-3.0f32..3.0),
            prop::array::uniform3(-1.0f32..1.0),
            0.2f32..3.0,
            any::<bool>(),
        )
            .prop_map(|(t, axis, s, mirror)| {
                let axis = Vec3::from(axis).try_normalize().unwrap_or(Vec3::Z);
                let sx = if mirror { -s } else { s };
                Mat4::from_scale_rotation_translation(
                    Vec3::new(sx, s, s),
                    Quat::from_axis_angle(axis, t[0]),
                    Vec3::from(t),
                )
            })
    }

    proptest! {
        /// Whatever the eight weights (renormalised), blending one matrix repeated gives
        /// that matrix: positions move by it, normals by its inverse transpose.
        #[test]
        fn blending_one_matrix_is_that_matrix(
            m in affine(),
            w in prop::array::uniform8(0.0f32..1.0),
            v in prop::array::uniform3(-2.0f32..2.0),
        ) {
            prop_assume!(w.iter().sum::<f32>() > 0.05);
            let mut p = Primitive::triangles(vec![Vec3::from(v); 3], vec![0, 1, 2]);
            p.normals = vec![Vec3::Y; 3];
            p.joints = vec![[0, 1, 2, 3]; 3];
            p.joints_1 = vec![[4, 5, 6, 7]; 3];
            p.weights = vec![Vec4::new(w[0], w[1], w[2], w[3]); 3];
            p.weights_1 = vec![Vec4::new(w[4], w[5], w[6], w[7]); 3];
            let joints = [m; 8];
            let d = deform_primitive(&p, DeformInput { weights: &[], joints: Some(&joints) })
                .unwrap();
            let expected = m.transform_point3(Vec3::from(v));
            prop_assert!(d.positions[0].abs_diff_eq(expected, 1e-4 * expected.length().max(1.0)));
            let n = (Mat3A::from_mat4(m).inverse().transpose() * Vec3::Y).normalize();
            prop_assert!(d.normals[0].abs_diff_eq(n, 1e-4));
            let sum: f32 = influences(&p, 0).unwrap().iter().map(|i| i.1).sum();
            prop_assert!((sum - 1.0).abs() <= 2e-7 * 8.0 + 1e-6);
        }
    }
}

/// A large skinned primitive (above the parallel threshold) deforms on two threads bit
/// for bit as on one, and a bad joint index reports the first bad vertex either way.
#[test]
fn large_meshes_deform_in_parallel_as_serially() {
    let n = 40_000;
    let positions: Vec<Vec3> = (0..n)
        .map(|i| Vec3::new((i % 97) as f32 * 0.1, (i / 97) as f32 * 0.01, 0.5))
        .collect();
    let mut p = Primitive::triangles(positions, vec![0, 1, 2]);
    p.normals = (0..n)
        .map(|i| Vec3::new(1.0, (i % 5) as f32, 0.5).normalize())
        .collect();
    p.joints = (0..n)
        .map(|i| [(i % 3) as u16, ((i + 1) % 3) as u16, 0, 0])
        .collect();
    p.weights = (0..n)
        .map(|i| Vec4::new(0.3 + (i % 7) as f32 * 0.1, 0.2, 0.0, 0.0))
        .collect();
    let joints = [
        Mat4::from_rotation_z(0.4),
        Mat4::from_scale_rotation_translation(
            Vec3::new(1.0, -2.0, 0.5),
            Quat::from_rotation_x(1.0),
            Vec3::Y,
        ),
        Mat4::from_translation(Vec3::new(3.0, 0.0, -1.0)),
    ];
    let input = DeformInput {
        weights: &[],
        joints: Some(&joints),
    };
    let pool = |t| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| deform_primitive(&p, input)).unwrap();
    let two = pool(2).install(|| deform_primitive(&p, input)).unwrap();
    assert_eq!(one, two);
    // The serial reference, vertex by vertex.
    let v = 31_337;
    let m = deform::skin_matrix(&p, v, &joints).unwrap();
    assert_eq!(
        one.positions[v],
        glam::Affine3A::from_mat4(m).transform_point3(p.positions[v])
    );
    // Bad joint indices in two places: the first is reported, on any pool.
    p.joints[25_000] = [7, 0, 0, 0];
    p.joints[39_000] = [9, 0, 0, 0];
    for t in [1, 2] {
        let err = pool(t).install(|| deform_primitive(&p, input)).unwrap_err();
        assert_eq!(
            err,
            DeformError::JointOutOfRange {
                vertex: 25_000,
                joint: 7,
                joints: 3
            }
        );
    }
}

#[test]
fn tangents_are_morphed_then_carried_by_the_skin_with_the_mirror_in_w() {
    let mut p = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
    p.tangents = vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 3];
    p.morph_targets = vec![MorphTarget {
        positions: Vec::new(),
        normals: Vec::new(),
        tangents: vec![Vec3::new(-1.0, 1.0, 0.0); 3],
    }];
    // Morphed at half weight: (0.5, 0.5, 0) normalised, w kept.
    let half = deform::deform_tangents(
        &p,
        DeformInput {
            weights: &[0.5],
            joints: None,
        },
    )
    .unwrap();
    let r = std::f32::consts::FRAC_1_SQRT_2;
    assert!(half[1].abs_diff_eq(Vec4::new(r, r, 0.0, 1.0), 1e-6));
    // Fully morphed (+y), then skinned by a mirror x → −x with a quarter turn about z:
    // the direction is the matrix times +y, and w flips with the mirror.
    p.joints = vec![[0; 4]; 3];
    p.weights = vec![Vec4::X; 3];
    let m = Mat4::from_quat(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2))
        * Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    let skinned = deform::deform_tangents(
        &p,
        DeformInput {
            weights: &[1.0],
            joints: Some(&[m]),
        },
    )
    .unwrap();
    assert!(
        skinned[0].abs_diff_eq(Vec4::new(-1.0, 0.0, 0.0, -1.0), 1e-6),
        "{}",
        skinned[0]
    );
    // No tangents: none out.
    p.tangents.clear();
    assert!(
        deform::deform_tangents(
            &p,
            DeformInput {
                weights: &[1.0],
                joints: None
            }
        )
        .unwrap()
        .is_empty()
    );
}
