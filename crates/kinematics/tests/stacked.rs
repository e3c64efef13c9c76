//! Nodes carrying several joints ([`Joint::with_stacked`], MuJoCo's bodies with two or
//! three hinges): the local transform by hand, the `JointId` setters (all or nothing),
//! `JointIndex::set_all_positions` against setting each joint, and `Robot` (FK against the
//! scene, the Jacobian against finite differences, IK and CCD through a stacked node).

mod common;

use std::f32::consts::FRAC_PI_2;

use armature_kinematics::{
    self as kinematics, IkOptions, IkTarget, Joint, JointId, JointIndex, KinematicsError, Robot,
    find_joint_id, set_joints,
};
use armature_scenegraph::glam::{Affine3A, Quat, Vec3, Vec3A};
use armature_scenegraph::{NodeId, Scene, Transform};
use proptest::prelude::*;

fn close(a: Affine3A, b: Affine3A, tol: f32) -> bool {
    a.abs_diff_eq(b, tol)
}

/// base -> hip (three joints: a hinge about z through (1, 0, 0), a slide along x, a hinge
/// about y through (0, 0, 0.2), under an origin at (0, 0, 1)) -> knee (a hinge about y
/// through its origin, 0.5 below) -> tip (0.4 below).
fn leg() -> (Scene, NodeId, NodeId) {
    let mut s = Scene::new();
    let base = s.spawn_named("base", None, Transform::IDENTITY).unwrap();
    let hip = s
        .spawn_named("hip", Some(base), Transform::IDENTITY)
        .unwrap();
    let joints = Joint::revolute("hip_z", Vec3::Z, -2.0, 2.0)
        .unwrap()
        .with_origin(Transform::from_translation(Vec3::new(0.0, 0.0, 1.0)))
        .unwrap()
        .with_anchor(Vec3::X)
        .unwrap()
        .with_stacked(Joint::prismatic("hip_slide", Vec3::X, -3.0, 3.0).unwrap())
        .unwrap()
        .with_stacked(
            Joint::continuous("hip_y", Vec3::Y)
                .unwrap()
                .with_anchor(Vec3::new(0.0, 0.0, 0.2))
                .unwrap(),
        )
        .unwrap();
    s.insert(hip, joints).unwrap();
    let knee = s
        .spawn_named("knee", Some(hip), Transform::IDENTITY)
        .unwrap();
    s.insert(
        knee,
        Joint::revolute("knee", Vec3::Y, -2.5, 2.5)
            .unwrap()
            .with_origin(Transform::from_translation(Vec3::new(0.0, 0.0, -0.5)))
            .unwrap(),
    )
    .unwrap();
    s.spawn_named(
        "tip",
        Some(knee),
        Transform::from_translation(Vec3::new(0.0, 0.0, -0.4)),
    )
    .unwrap();
    kinematics::apply_joints(&mut s).unwrap();
    s.update();
    (s, base, hip)
}

#[test]
fn two_stacked_joints_by_hand_in_document_order() {
    // A hinge about z through (1, 0, 0) at 90°, then a slide along x by 2 (in the frame
    // the hinge turned): the origin goes to (1, −1, 0) and then 2 along the turned x,
    // (0, 1, 0): (1, 1, 0). The other order would put it at (3, −1, 0).
    let mut s = Scene::new();
    let n = s.spawn(None, Transform::IDENTITY).unwrap();
    let j = Joint::continuous("h", Vec3::Z)
        .unwrap()
        .with_anchor(Vec3::X)
        .unwrap()
        .with_stacked(Joint::prismatic("p", Vec3::X, -5.0, 5.0).unwrap())
        .unwrap();
    s.insert(n, j).unwrap();
    set_joints(
        &mut s,
        &[
            (JointId::new(n, 0), &[FRAC_PI_2]),
            (JointId::new(n, 1), &[2.0]),
        ],
    )
    .unwrap();
    s.update();
    let w = s.world(n).unwrap();
    assert!(
        w.translation.abs_diff_eq(Vec3A::new(1.0, 1.0, 0.0), 1e-6),
        "{}",
        w.translation
    );
    assert!(w.transform_vector3a(Vec3A::X).abs_diff_eq(Vec3A::Y, 1e-6));
    let joint = s.get::<Joint>(n).unwrap();
    assert_eq!(joint.joint_count(), 2);
    assert_eq!(joint.value(), FRAC_PI_2);
    assert_eq!(joint.joint(1).unwrap().value(), 2.0);
    assert!(joint.joint(2).is_none());
    // Each joint's own local composes to the node's.
    let l0 = Joint::continuous("h", Vec3::Z)
        .unwrap()
        .with_anchor(Vec3::X)
        .unwrap();
    let mut l0 = l0;
    l0.set_position(&[FRAC_PI_2]).unwrap();
    let l1 = joint.joint(1).unwrap().local_transform().to_affine();
    let both = l0.local_transform().to_affine() * l1;
    assert!(close(both, s.local(n).unwrap().to_affine(), 1e-6));
}

#[test]
fn joint_ids_name_every_joint_and_refusals_change_nothing() {
    let (mut s, _, hip) = leg();
    assert_eq!(find_joint_id(&s, "hip_slide"), Some(JointId::new(hip, 1)));
    assert_eq!(find_joint_id(&s, "hip_y"), Some(JointId::new(hip, 2)));
    assert_eq!(kinematics::find_joint(&s, "hip_y"), Some(hip));
    assert_eq!(
        kinematics::settable_joint_names(&s),
        ["hip_slide", "hip_y", "hip_z", "knee"]
    );
    let before: Vec<Affine3A> = s
        .iter_pre_order()
        .map(|n| s.local(n).unwrap().to_affine())
        .collect();
    let hip_joint = s.get::<Joint>(hip).unwrap().clone();
    // Out of limits on the third entry: nothing of the first two is written.
    let knee = find_joint_id(&s, "knee").unwrap();
    let err = set_joints(
        &mut s,
        &[
            (knee, &[0.3]),
            (JointId::new(hip, 2), &[1.0]),
            (JointId::new(hip, 1), &[9.0]),
        ],
    )
    .unwrap_err();
    assert!(
        matches!(err, KinematicsError::OutOfLimits { ref joint, .. } if joint == "hip_slide"),
        "{err}"
    );
    let err = set_joints(&mut s, &[(JointId::new(hip, 3), &[0.0])]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "the node of joint \"hip_z\" carries 3 joint(s): it has no joint #3"
    );
    let err = set_joints(&mut s, &[(JointId::new(hip, 2), &[0.0, 1.0])]).unwrap_err();
    assert!(
        matches!(err, KinematicsError::PositionLength { .. }),
        "{err}"
    );
    let after: Vec<Affine3A> = s
        .iter_pre_order()
        .map(|n| s.local(n).unwrap().to_affine())
        .collect();
    assert_eq!(before, after);
    assert_eq!(s.get::<Joint>(hip).unwrap(), &hip_joint);
    // Stacking rules: no mimic in a stack, no fixed joint, no nested stacks.
    let leader = s.spawn(None, Transform::IDENTITY).unwrap();
    let mimic = Joint::revolute("m", Vec3::Z, -1.0, 1.0)
        .unwrap()
        .with_mimic(leader, 1.0, 0.0)
        .unwrap();
    let stack = |j: Joint| Joint::continuous("a", Vec3::Z).unwrap().with_stacked(j);
    assert!(matches!(
        stack(mimic),
        Err(KinematicsError::BadStack { .. })
    ));
    assert!(matches!(
        stack(Joint::fixed("f")),
        Err(KinematicsError::BadStack { .. })
    ));
    let nested = stack(Joint::ball("b")).unwrap();
    assert!(matches!(
        stack(nested.clone()),
        Err(KinematicsError::BadStack { .. })
    ));
    let mut n2 = nested;
    assert!(
        n2.set_mimic(Some(kinematics::Mimic {
            leader,
            multiplier: 1.0,
            offset: 0.0
        }))
        .is_err()
    );
}

#[test]
fn robot_lists_stacked_joints_and_its_fk_jacobian_and_ik_go_through_them() {
    let (mut s, base, hip) = leg();
    let mut robot = Robot::from_scene(&s, base).unwrap();
    let names: Vec<&str> = robot.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["hip_z", "hip_slide", "hip_y", "knee"]);
    let index: Vec<usize> = robot.joints().iter().map(|j| j.index).collect();
    assert_eq!(index, [0, 1, 2, 0]);
    assert_eq!(robot.position_len(), 4);
    let q0 = [0.7, 0.3, -0.6, 0.9];
    robot.set_positions(&q0).unwrap();
    // Robot FK = the scene's propagation of the joints' locals (Robot::apply).
    robot.apply(&mut s).unwrap();
    s.update();
    for (i, link) in robot.links().iter().enumerate() {
        let w = s.world(link.node).unwrap();
        assert!(close(robot.link_pose(i), w, 1e-5), "{:?}", link.name);
    }
    let joint = s.get::<Joint>(hip).unwrap();
    let stacked: Vec<f32> = joint.joints().map(Joint::value).collect();
    assert_eq!(stacked, q0[..3]);
    // read_positions reads the stack back.
    let mut other = Robot::from_scene(&s, base).unwrap();
    other.set_positions(&[0.0; 4]).unwrap();
    other.read_positions(&s).unwrap();
    assert_eq!(other.positions(), q0);
    // The Jacobian against finite differences: every column, the stacked ones included.
    let chain = robot.chain_by_name("base", "tip").unwrap();
    assert_eq!(chain.variables().len(), 4);
    let jac = robot.jacobian(&chain).unwrap();
    let tip = chain.tip();
    let p0 = robot.link_pose(tip);
    let h = 1e-3;
    for c in 0..4 {
        let mut q = q0;
        q[c] += h;
        robot.set_positions(&q).unwrap();
        let p1 = robot.link_pose(tip);
        common::assert_column_matches(&jac, c, p0, p1, h, 3e-3);
    }
    // IK and CCD reach a pose made by other positions.
    robot.set_positions(&[0.2, -0.4, 0.3, 0.5]).unwrap();
    let target = Vec3::from(robot.link_pose(tip).translation);
    for ccd in [false, true] {
        robot.set_positions(&q0).unwrap();
        let result = if ccd {
            robot
                .solve_ccd(&chain, target, &IkOptions::default())
                .unwrap()
        } else {
            robot
                .solve_ik(&chain, IkTarget::Position(target), &IkOptions::default())
                .unwrap()
        };
        assert!(result.converged, "ccd {ccd}: {result:?}");
        let got = Vec3::from(robot.link_pose(tip).translation);
        assert!(
            got.abs_diff_eq(target, 1e-3),
            "ccd {ccd}: {got} vs {target}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Setting every joint at once in the index's order, each joint by id, and the
    /// Robot's FK agree.
    #[test]
    fn all_at_once_each_by_id_and_robot_fk_agree(
        q in prop::array::uniform4(-1.5f32..1.5),
        order in any::<bool>(),
    ) {
        let (mut a, base, hip) = leg();
        let (mut b, _, hip_b) = leg();
        let index = JointIndex::new(&a).unwrap();
        prop_assert_eq!(index.position_len(), 4);
        // The index's order is the component order: hip first (spawned first).
        let layout: Vec<(NodeId, std::ops::Range<usize>)> = index.independent_joints().collect();
        prop_assert_eq!(&layout[0], &(hip, 0..3));
        index.set_all_positions(&mut a, &q).unwrap();
        a.update();
        let knee_b = find_joint_id(&b, "knee").unwrap();
        let mut writes = vec![
            (JointId::new(hip_b, 2), &q[2..3]),
            (knee_b, &q[3..4]),
            (JointId::new(hip_b, 0), &q[0..1]),
            (JointId::new(hip_b, 1), &q[1..2]),
        ];
        if order {
            writes.reverse();
        }
        if order {
            set_joints(&mut b, &writes).unwrap();
        } else {
            for w in &writes {
                set_joints(&mut b, std::slice::from_ref(w)).unwrap();
            }
        }
        b.update();
        let mut robot = Robot::from_scene(&a, base).unwrap();
        robot.set_positions(&q).unwrap();
        let poses = robot.forward_kinematics().to_vec();
        for ((na, nb), (i, pose)) in a.iter_pre_order().zip(b.iter_pre_order()).zip(poses.iter().enumerate()) {
            let (wa, wb) = (a.world(na).unwrap(), b.world(nb).unwrap());
            prop_assert!(close(wa, wb, 1e-6), "{:?}: {:?} vs {:?}", a.name(na), wa, wb);
            prop_assert!(close(*pose, wa, 1e-5), "link {}: {:?} vs {:?}", i, pose, wa);
        }
    }
}

#[test]
fn a_stack_under_a_rotated_scaled_origin_stays_consistent() {
    // A uniform scale in the origin: the TRS composition and the matrix path agree.
    let mut s = Scene::new();
    let n = s.spawn(None, Transform::IDENTITY).unwrap();
    let origin = Transform::from_trs(
        Vec3::new(0.1, 0.2, 0.3),
        Quat::from_rotation_x(0.4),
        Vec3::splat(2.0),
    );
    let mut j = Joint::continuous("a", Vec3::Y)
        .unwrap()
        .with_origin(origin)
        .unwrap()
        .with_stacked(
            Joint::continuous("b", Vec3::Z)
                .unwrap()
                .with_anchor(Vec3::new(0.0, 0.3, 0.0))
                .unwrap(),
        )
        .unwrap();
    j.set_position_of(0, &[0.5]).unwrap();
    j.set_position_of(1, &[-0.7]).unwrap();
    let by_hand = origin.to_affine()
        * Affine3A::from_axis_angle(Vec3::Y, 0.5)
        * Affine3A::from_translation(Vec3::new(0.0, 0.3, 0.0))
        * Affine3A::from_axis_angle(Vec3::Z, -0.7)
        * Affine3A::from_translation(Vec3::new(0.0, -0.3, 0.0));
    assert!(close(j.local_transform().to_affine(), by_hand, 1e-6));
    assert!(matches!(j.local_transform(), Transform::Trs { .. }));
    s.insert(n, j).unwrap();
    kinematics::apply_joints(&mut s).unwrap();
    assert!(close(s.local(n).unwrap().to_affine(), by_hand, 1e-6));
}
