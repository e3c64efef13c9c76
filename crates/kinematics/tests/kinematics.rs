//! Joints, the Robot view, forward kinematics by hand, Jacobians by finite differences,
//! and inverse kinematics.

mod common;

use std::f32::consts::{FRAC_PI_2, PI};

use armature_kinematics::{
    self as kinematics, IkOptions, IkTarget, Joint, JointIndex, JointKind, KinematicsError, Robot,
};
use armature_scenegraph::glam::{Affine3A, Mat3, Quat, Vec3, Vec3A};
use armature_scenegraph::{NodeId, Scene, Transform};
use proptest::prelude::*;

const BASE_HEIGHT: f32 = 10.0;
const UPPER_ARM: f32 = 5.0;
const LOWER_ARM: f32 = 4.0;

/// The lecture robot with joints: upper arm α about y (origin 10 up), lower arm β about x
/// (origin 5 up), hand fixed 4 along x.
fn lecture_robot(pos: Vec3) -> (Scene, NodeId, NodeId) {
    let mut s = Scene::new();
    let base = s
        .spawn_named("base", None, Transform::from_translation(pos))
        .unwrap();
    let upper = s
        .spawn_named("upper_arm", Some(base), Transform::IDENTITY)
        .unwrap();
    s.insert(
        upper,
        Joint::revolute("alpha", Vec3::Y, -PI, PI)
            .unwrap()
            .with_origin(Transform::from_translation(Vec3::Y * BASE_HEIGHT))
            .unwrap(),
    )
    .unwrap();
    let lower = s
        .spawn_named("lower_arm", Some(upper), Transform::IDENTITY)
        .unwrap();
    s.insert(
        lower,
        Joint::revolute("beta", Vec3::X, -PI, PI)
            .unwrap()
            .with_origin(Transform::from_translation(Vec3::Y * UPPER_ARM))
            .unwrap(),
    )
    .unwrap();
    let hand = s
        .spawn_named(
            "hand",
            Some(lower),
            Transform::from_translation(Vec3::X * LOWER_ARM),
        )
        .unwrap();
    kinematics::apply_joints(&mut s).unwrap();
    (s, base, hand)
}

fn close(a: Affine3A, b: Affine3A, tol: f32) -> bool {
    a.abs_diff_eq(b, tol)
}

/// Ry(α)·Rx(β) written out by hand.
fn ry_rx(alpha: f32, beta: f32) -> Mat3 {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    Mat3::from_cols(
        Vec3::new(ca, 0.0, -sa),
        Vec3::new(sa * sb, cb, ca * sb),
        Vec3::new(sa * cb, -sb, ca * cb),
    )
}

#[test]
fn lecture_robot_forward_kinematics_by_hand() {
    let p = Vec3::new(2.0, 0.0, 3.0);
    let (mut scene, base, hand) = lecture_robot(p);
    let mut robot = Robot::from_scene(&scene, base).unwrap();
    assert_eq!(robot.joints().len(), 2);
    assert_eq!(robot.positions(), &[0.0, 0.0]);
    let (upper, lower, h) = (
        robot.link("upper_arm").unwrap(),
        robot.link("lower_arm").unwrap(),
        robot.link("hand").unwrap(),
    );
    for (a_deg, b_deg) in [
        (0.0, 0.0),
        (90.0, 90.0),
        (30.0, -45.0),
        (-120.0, 10.0),
        (45.0, 180.0),
    ] {
        let (a, b): (f32, f32) = (f32::to_radians(a_deg), f32::to_radians(b_deg));
        robot.set_positions(&[a, b]).unwrap();
        let poses = robot.forward_kinematics().to_vec();
        let (sa, ca) = a.sin_cos();
        // Upper arm: at p + (0,10,0), rotated Ry(α).
        let up = Affine3A::from_mat3_translation(Mat3::from_rotation_y(a), p + Vec3::Y * 10.0);
        assert!(close(poses[upper], up, 1e-5), "({a_deg}, {b_deg}) upper");
        // Lower arm: Ry(α) keeps the y axis, so it sits at p + (0,15,0), rotated Ry(α)Rx(β).
        let lo = Affine3A::from_mat3_translation(ry_rx(a, b), p + Vec3::Y * 15.0);
        assert!(close(poses[lower], lo, 1e-5), "({a_deg}, {b_deg}) lower");
        // Hand: 4 along the lower arm's x axis = Ry(α)·x = (cos α, 0, −sin α).
        let hp = p + Vec3::new(4.0 * ca, 15.0, -4.0 * sa);
        let hm = Affine3A::from_mat3_translation(ry_rx(a, b), hp);
        assert!(
            close(poses[h], hm, 1e-5),
            "({a_deg}, {b_deg}) hand {:?}",
            poses[h]
        );
        // The single-link query agrees with the full pass, and so does the scene.
        assert!(close(robot.link_pose(h), hm, 1e-5));
        robot.apply(&mut scene).unwrap();
        scene.update();
        assert!(close(scene.world(hand).unwrap(), hm, 1e-5));
        // Pose of the hand in the upper arm's frame: Translate(0,5,0)·Rx(β)·Translate(4,0,0).
        let rel = robot.link_pose_in(h, upper).unwrap();
        let expected = Affine3A::from_translation(Vec3::Y * 5.0)
            * Affine3A::from_rotation_x(b)
            * Affine3A::from_translation(Vec3::X * 4.0);
        assert!(close(rel, expected, 1e-5), "({a_deg}, {b_deg}) relative");
    }
}

/// A joint nobody mimics is written without a joint index: the result must be the bulk
/// setter's, bit for bit, and refusals must change nothing.
#[test]
fn single_joint_fast_path_equals_the_bulk_setter() {
    let (mut fast, _, hand) = lecture_robot(Vec3::new(1.0, 2.0, 3.0));
    let (mut bulk, _, b_hand) = lecture_robot(Vec3::new(1.0, 2.0, 3.0));
    let (b_upper, b_lower) = (
        bulk.find_by_name("upper_arm").unwrap(),
        bulk.find_by_name("lower_arm").unwrap(),
    );
    let (upper, lower) = (
        fast.find_by_name("upper_arm").unwrap(),
        fast.find_by_name("lower_arm").unwrap(),
    );
    for (a, b) in [(0.3f32, -1.2f32), (-2.9, 3.1), (0.0, 0.0)] {
        kinematics::set_joint_position(&mut fast, upper, &[a]).unwrap();
        kinematics::set_joint_position(&mut fast, lower, &[b]).unwrap();
        kinematics::set_joint_positions(&mut bulk, &[(b_upper, &[a]), (b_lower, &[b])]).unwrap();
        fast.update();
        bulk.update();
        assert_eq!(fast.local(upper).unwrap(), bulk.local(b_upper).unwrap());
        assert_eq!(fast.local(lower).unwrap(), bulk.local(b_lower).unwrap());
        assert_eq!(fast.world(hand).unwrap(), bulk.world(b_hand).unwrap());
        assert_eq!(fast.get::<Joint>(lower).unwrap().value(), b);
    }
    let before = (
        fast.local(upper).unwrap(),
        fast.get::<Joint>(upper).unwrap().value(),
    );
    assert!(matches!(
        kinematics::set_joint_position(&mut fast, upper, &[f32::NAN]),
        Err(KinematicsError::BadPosition { .. })
    ));
    assert!(matches!(
        kinematics::set_joint_position(&mut fast, upper, &[3.5]),
        Err(KinematicsError::OutOfLimits { .. })
    ));
    assert!(matches!(
        kinematics::set_joint_position(&mut fast, upper, &[0.1, 0.2]),
        Err(KinematicsError::PositionLength { .. })
    ));
    assert_eq!(
        (
            fast.local(upper).unwrap(),
            fast.get::<Joint>(upper).unwrap().value()
        ),
        before
    );
}

#[test]
fn scene_level_joint_setters_write_locals_and_follow_mimics() {
    let (mut scene, base, hand) = lecture_robot(Vec3::ZERO);
    let upper = scene.find_by_name("upper_arm").unwrap();
    let lower = scene.find_by_name("lower_arm").unwrap();
    // beta mimics alpha: β = −2α + 0.1
    let j = scene
        .get::<Joint>(lower)
        .unwrap()
        .clone()
        .with_mimic(upper, -2.0, 0.1)
        .unwrap();
    scene.insert(lower, j).unwrap();
    kinematics::set_joint_position(&mut scene, upper, &[0.5]).unwrap();
    assert_eq!(scene.get::<Joint>(lower).unwrap().value(), -2.0 * 0.5 + 0.1);
    scene.update();
    let expected = Affine3A::from_mat3_translation(
        ry_rx(0.5, -0.9),
        Vec3::new(4.0 * 0.5f32.cos(), 15.0, -4.0 * 0.5f32.sin()),
    );
    assert!(close(scene.world(hand).unwrap(), expected, 1e-5));
    // Errors leave the scene unchanged.
    let before = scene.local(upper).unwrap();
    assert!(matches!(
        kinematics::set_joint_position(&mut scene, upper, &[4.0]),
        Err(KinematicsError::OutOfLimits { .. })
    ));
    let refused = kinematics::set_joint_position(&mut scene, lower, &[0.0]).unwrap_err();
    assert!(matches!(refused, KinematicsError::BadMimic { .. }));
    // Issue 21: the refusal names the leader to set instead (both scene setters).
    let leader = kinematics::set_joint_positions(&mut scene, &[(lower, &[0.0][..])]).unwrap_err();
    for e in [refused, leader] {
        let want = "set \"alpha\" instead";
        assert!(e.to_string().contains(want), "{e}");
    }
    assert_eq!(kinematics::settable_joint_names(&scene), ["alpha"]);
    assert!(
        kinematics::set_joint_position(&mut scene, base, &[0.0]).is_err(),
        "no joint on the base"
    );
    assert_eq!(scene.local(upper).unwrap(), before);
    assert_eq!(kinematics::find_joint(&scene, "beta"), Some(lower));
    // The robot folds the mimic into its model: one independent value.
    let mut robot = Robot::from_scene(&scene, base).unwrap();
    assert_eq!(robot.positions(), &[0.5]);
    let m = robot.joints()[1].mimic.unwrap();
    assert_eq!((m.leader, m.multiplier, m.offset), (0, -2.0, 0.1));
    robot.set_positions(&[-0.25]).unwrap();
    assert_eq!(robot.joint_position(1).unwrap(), vec![0.6]);
    assert!(robot.set_joint_position(1, &[0.0]).is_err());
}

#[test]
fn robot_setters_check_and_leave_positions_alone_on_error() {
    let (scene, base, _) = lecture_robot(Vec3::ZERO);
    let mut robot = Robot::from_scene(&scene, base).unwrap();
    robot.set_positions(&[0.1, 0.2]).unwrap();
    assert!(matches!(
        robot.set_positions(&[0.1]),
        Err(KinematicsError::PositionsLength {
            expected: 2,
            got: 1
        })
    ));
    assert!(matches!(
        robot.set_positions(&[0.0, 4.0]),
        Err(KinematicsError::OutOfLimits { .. })
    ));
    assert!(robot.set_positions(&[f32::NAN, 0.0]).is_err());
    assert_eq!(robot.positions(), &[0.1, 0.2]);
    robot.set_positions_clamped(&[0.0, 4.0]).unwrap();
    assert_eq!(robot.positions(), &[0.0, PI]);
    robot.set_positions_unchecked(&[9.0, 9.0]).unwrap();
    assert_eq!(robot.positions(), &[9.0, 9.0]);
    robot.set_joint_position_by_name("alpha", &[1.0]).unwrap();
    assert!(matches!(
        robot.set_joint_position_by_name("gamma", &[1.0]),
        Err(KinematicsError::UnknownJoint(_))
    ));
    assert!(robot.link_pose_in(99, 0).is_err());
}

#[test]
fn apply_rejects_nan_without_touching_the_scene() {
    let (mut scene, base, _) = lecture_robot(Vec3::ZERO);
    let mut robot = Robot::from_scene(&scene, base).unwrap();
    let upper = scene.find_by_name("upper_arm").unwrap();
    let before = scene.local(upper).unwrap();
    robot.set_positions_unchecked(&[0.3, f32::NAN]).unwrap();
    assert!(robot.apply(&mut scene).is_err());
    assert_eq!(scene.local(upper).unwrap(), before);
    assert_eq!(scene.get::<Joint>(upper).unwrap().value(), 0.0);
}

#[test]
fn bad_mimic_relations_are_errors() {
    let mut s = Scene::new();
    let root = s.spawn(None, Transform::IDENTITY).unwrap();
    let a = s.spawn(Some(root), Transform::IDENTITY).unwrap();
    let b = s.spawn(Some(a), Transform::IDENTITY).unwrap();
    let outside = s.spawn(None, Transform::IDENTITY).unwrap();
    s.insert(outside, Joint::continuous("out", Vec3::Z).unwrap())
        .unwrap();
    s.insert(
        a,
        Joint::continuous("a", Vec3::Z)
            .unwrap()
            .with_mimic(b, 1.0, 0.0)
            .unwrap(),
    )
    .unwrap();
    s.insert(
        b,
        Joint::continuous("b", Vec3::Z)
            .unwrap()
            .with_mimic(a, 1.0, 0.0)
            .unwrap(),
    )
    .unwrap();
    let e = Robot::from_scene(&s, root).unwrap_err();
    assert!(e.to_string().contains("cycle"), "{e}");
    assert!(
        kinematics::apply_joints(&mut s)
            .unwrap_err()
            .to_string()
            .contains("cycle")
    );
    s.insert(
        b,
        Joint::continuous("b", Vec3::Z)
            .unwrap()
            .with_mimic(outside, 1.0, 0.0)
            .unwrap(),
    )
    .unwrap();
    let e = Robot::from_scene(&s, root).unwrap_err();
    assert!(e.to_string().contains("outside"), "{e}");
    s.insert(
        b,
        Joint::continuous("b", Vec3::Z)
            .unwrap()
            .with_mimic(root, 1.0, 0.0)
            .unwrap(),
    )
    .unwrap();
    let e = Robot::from_scene(&s, root).unwrap_err();
    assert!(e.to_string().contains("fixed link"), "{e}");
}

/// A 7-DoF arm (axes z y z y z y z, like a Panda/iiwa) with links of 0.3–0.4.
fn seven_dof(limits: f32) -> (Scene, NodeId) {
    let mut s = Scene::new();
    let base = s.spawn_named("base", None, Transform::IDENTITY).unwrap();
    let mut parent = base;
    let axes = [
        Vec3::Z,
        Vec3::Y,
        Vec3::Z,
        Vec3::Y,
        Vec3::Z,
        Vec3::Y,
        Vec3::Z,
    ];
    let lengths = [0.3, 0.0, 0.4, 0.0, 0.4, 0.0, 0.1];
    for (i, (axis, len)) in axes.into_iter().zip(lengths).enumerate() {
        let n = s
            .spawn_named(format!("link{}", i + 1), Some(parent), Transform::IDENTITY)
            .unwrap();
        let origin = if i == 0 {
            Vec3::ZERO
        } else {
            Vec3::Z * lengths[i - 1]
        };
        s.insert(
            n,
            Joint::revolute(format!("j{}", i + 1), axis, -limits, limits)
                .unwrap()
                .with_origin(Transform::from_translation(origin))
                .unwrap(),
        )
        .unwrap();
        parent = n;
        let _ = len;
    }
    s.spawn_named(
        "tool",
        Some(parent),
        Transform::from_translation(Vec3::Z * 0.1),
    )
    .unwrap();
    kinematics::apply_joints(&mut s).unwrap();
    (s, base)
}

#[test]
fn jacobian_matches_finite_differences() {
    let (scene, base) = seven_dof(PI);
    let mut robot = Robot::from_scene(&scene, base).unwrap();
    let q0 = [0.3, -0.5, 0.8, 1.1, -0.4, 0.7, 0.2];
    robot.set_positions(&q0).unwrap();
    let chain = robot.chain_by_name("base", "tool").unwrap();
    assert_eq!(chain.variables().len(), 7);
    let jac = robot.jacobian(&chain).unwrap();
    let tip = chain.tip();
    let p0 = robot.link_pose(tip);
    let h = 1e-3;
    for c in 0..7 {
        let mut q = q0;
        q[c] += h;
        robot.set_positions(&q).unwrap();
        let p1 = robot.link_pose(tip);
        common::assert_column_matches(&jac, c, p0, p1, h, 2e-3);
    }
}

fn random_config(seed: u32, limit: f32) -> [f32; 7] {
    // A small deterministic generator (no extra dependency).
    let mut x = seed.wrapping_mul(2654435761).wrapping_add(12345);
    std::array::from_fn(|_| {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        (x as f32 / u32::MAX as f32 * 2.0 - 1.0) * limit
    })
}

#[test]
fn ik_reaches_reachable_targets_position_and_pose() {
    // Limits of ±2π (like UR5's): with ±π some random goals sit behind a limit that a
    // local solver cannot cross from the start (a local minimum, reported as such).
    let (scene, base) = seven_dof(2.0 * PI);
    let mut robot = Robot::from_scene(&scene, base).unwrap();
    let chain = robot.chain_by_name("base", "tool").unwrap();
    let tip = chain.tip();
    let opts = IkOptions::default();
    for seed in 1..=40 {
        // A target made by FK from a random configuration is reachable.
        let goal = random_config(seed, 2.0);
        robot.set_positions(&goal).unwrap();
        let target = robot.link_pose(tip);
        robot
            .set_positions(&random_config(seed + 100, 0.3))
            .unwrap();
        let full = seed % 2 == 0;
        let t = if full {
            IkTarget::from_affine(target)
        } else {
            IkTarget::Position(target.translation.into())
        };
        let r = robot.solve_ik(&chain, t, &opts).unwrap();
        assert!(r.converged, "seed {seed} full {full}: {r:?}");
        // Check independently with a fresh FK.
        let reached = robot.link_pose(tip);
        assert!(
            (reached.translation - target.translation).length() < 1e-4,
            "seed {seed}"
        );
        if full {
            assert!(
                reached.matrix3.abs_diff_eq(target.matrix3, 1e-3),
                "seed {seed}"
            );
        }
        assert!(r.position_error < 1e-4);
    }
}

#[test]
fn ik_reports_unreachable_targets_and_respects_limits() {
    let (scene, base) = seven_dof(1.0);
    let mut robot = Robot::from_scene(&scene, base).unwrap();
    let chain = robot.chain_by_name("base", "tool").unwrap();
    // The arm's reach is 0.3 + 0.4 + 0.4 + 0.1 + 0.1 = 1.3 from the base.
    let far = Vec3::new(2.0, 1.0, 1.0);
    let r = robot
        .solve_ik(&chain, IkTarget::Position(far), &IkOptions::default())
        .unwrap();
    assert!(!r.converged);
    let reached = robot.link_pose(chain.tip());
    let dist = (Vec3::from(reached.translation) - far).length();
    assert!(
        (r.position_error - dist).abs() < 1e-4,
        "reported error is the real one"
    );
    assert!(r.position_error > far.length() - 1.3 - 1e-3);
    for &q in robot.positions() {
        assert!((-1.0..=1.0).contains(&q), "limit violated: {q}");
    }
    // A target straight behind the arm needs more than ±1 rad: not reached, limits kept.
    let behind = Vec3::new(0.0, 0.0, -0.5);
    let r = robot
        .solve_ik(&chain, IkTarget::Position(behind), &IkOptions::default())
        .unwrap();
    assert!(!r.converged, "{r:?}");
    assert!(robot.positions().iter().all(|q| (-1.0..=1.0).contains(q)));
    // Bad input is an error, not a result.
    assert!(matches!(
        robot.solve_ik(&chain, IkTarget::Position(Vec3::NAN), &IkOptions::default()),
        Err(KinematicsError::BadTarget)
    ));
    let wrong = robot.chain(chain.tip(), 0);
    assert!(matches!(wrong, Err(KinematicsError::NotAChain { .. })));
}

#[test]
fn ik_on_the_lecture_robot_and_ccd() {
    let (scene, base, _) = lecture_robot(Vec3::ZERO);
    let mut robot = Robot::from_scene(&scene, base).unwrap();
    let chain = robot.chain_by_name("base", "hand").unwrap();
    // The hand can reach any point on the circle of radius 4 at height 15.
    let target = Vec3::new(4.0 * 0.3f32.cos(), 15.0, -4.0 * 0.3f32.sin());
    let r = robot
        .solve_ik(&chain, IkTarget::Position(target), &IkOptions::default())
        .unwrap();
    assert!(r.converged && r.position_error < 1e-4, "{r:?}");
    assert!((robot.positions()[0] - 0.3).abs() < 1e-3);
    robot.set_positions(&[0.0, 0.0]).unwrap();
    let r = robot
        .solve_ccd(&chain, target, &IkOptions::default())
        .unwrap();
    assert!(r.converged, "{r:?}");
    // Off the circle: unreachable.
    let r = robot
        .solve_ik(
            &chain,
            IkTarget::Position(Vec3::new(0.0, 20.0, 0.0)),
            &IkOptions::default(),
        )
        .unwrap();
    assert!(
        !r.converged && (r.position_error - (25.0f32 + 16.0).sqrt()).abs() < 1e-3,
        "{r:?}"
    );
}

#[test]
fn floating_and_planar_joints_in_ik_and_fk() {
    let mut s = Scene::new();
    let root = s.spawn_named("world", None, Transform::IDENTITY).unwrap();
    let body = s
        .spawn_named("body", Some(root), Transform::IDENTITY)
        .unwrap();
    s.insert(
        body,
        Joint::floating("free")
            .with_origin(Transform::from_translation(Vec3::Z))
            .unwrap(),
    )
    .unwrap();
    let sled = s
        .spawn_named("sled", Some(body), Transform::IDENTITY)
        .unwrap();
    s.insert(sled, Joint::planar("plane", Vec3::Z).unwrap())
        .unwrap();
    let tip = s
        .spawn_named("tip", Some(sled), Transform::from_translation(Vec3::X))
        .unwrap();
    kinematics::apply_joints(&mut s).unwrap();
    let mut robot = Robot::from_scene(&s, root).unwrap();
    assert_eq!(robot.position_len(), 10);
    assert_eq!(
        robot.neutral_positions(),
        vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    );
    let q = Quat::from_rotation_x(FRAC_PI_2);
    robot
        .set_positions(&[1.0, 2.0, 3.0, q.x, q.y, q.z, q.w, 0.5, 0.0, FRAC_PI_2])
        .unwrap();
    // body: (1,2,4) rotated Rx(90); sled: +0.5 along body x, rotated 90° about body z;
    // tip: 1 along sled x = body y = world z.
    let t = robot.link_pose(robot.link("tip").unwrap());
    assert!(
        Vec3::from(t.translation).abs_diff_eq(Vec3::new(1.5, 2.0, 5.0), 1e-5),
        "{t:?}"
    );
    robot.apply(&mut s).unwrap();
    s.update();
    assert!(s.world(tip).unwrap().abs_diff_eq(t, 1e-5));
    let chain = robot.chain_by_name("world", "tip").unwrap();
    assert_eq!(chain.variables().len(), 9);
    let goal = IkTarget::Pose {
        position: Vec3::new(-1.0, 0.5, 2.0),
        rotation: Quat::from_rotation_y(0.7),
    };
    let r = robot.solve_ik(&chain, goal, &IkOptions::default()).unwrap();
    assert!(r.converged, "{r:?}");
    let qn = robot.positions();
    let quat_len = Quat::from_xyzw(qn[3], qn[4], qn[5], qn[6]).length();
    assert!((quat_len - 1.0).abs() < 1e-5);
}

#[test]
fn robot_over_a_subtree_uses_the_parent_world_as_base() {
    let (scene, _, _) = lecture_robot(Vec3::new(1.0, 2.0, 3.0));
    let upper = scene.find_by_name("upper_arm").unwrap();
    let robot = Robot::from_scene(&scene, upper).unwrap();
    assert_eq!(robot.links().len(), 3);
    assert_eq!(
        robot.base(),
        Affine3A::from_translation(Vec3::new(1.0, 2.0, 3.0))
    );
    let hand = robot.link("hand").unwrap();
    assert_eq!(
        robot.link_pose(hand).translation,
        Vec3A::new(5.0, 17.0, 3.0)
    );
    assert_eq!(robot.link_of_node(upper), Some(0));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Robot FK, the single-link query and the scene's propagation agree for any
    /// positions.
    #[test]
    fn fk_agrees_with_scene_propagation(q in prop::array::uniform7(-3.0f32..3.0)) {
        let (mut scene, base) = seven_dof(PI);
        let mut robot = Robot::from_scene(&scene, base).unwrap();
        robot.set_positions(&q).unwrap();
        let poses = robot.forward_kinematics().to_vec();
        robot.apply(&mut scene).unwrap();
        scene.update();
        for (i, l) in robot.links().iter().enumerate() {
            let w = scene.world(l.node).unwrap();
            prop_assert!(w.abs_diff_eq(poses[i], 1e-5), "link {i}");
            prop_assert!(robot.link_pose(i).abs_diff_eq(poses[i], 1e-5));
        }
        let mut out = vec![Affine3A::IDENTITY; poses.len()];
        robot.forward_kinematics_into(&q, &mut out).unwrap();
        prop_assert_eq!(out, poses);
    }

    /// Every kind's motion is rigid and origin · motion is what the scene stores.
    #[test]
    fn joint_locals_are_rigid(kind in prop::sample::select(JointKind::ALL.to_vec()),
                              axis in prop::array::uniform3(-1.0f32..1.0),
                              q in prop::array::uniform7(-2.0f32..2.0)) {
        let axis = Vec3::from(axis);
        prop_assume!(axis.length() > 0.1);
        let mut j = Joint::new("j", kind, axis).unwrap();
        j.set_position(&q[..kind.position_len()]).ok();
        let m = j.motion();
        prop_assert!((m.matrix3.determinant() - 1.0).abs() < 1e-4);
        let rtr = Mat3::from(m.matrix3).transpose() * Mat3::from(m.matrix3);
        prop_assert!(rtr.abs_diff_eq(Mat3::IDENTITY, 1e-4));
    }
}

#[test]
fn restarts_escape_limit_minima() {
    // With ±π limits some random goals are behind a limit from the start; restarts from
    // random positions within the limits find them.
    let (scene, base) = seven_dof(PI);
    let mut robot = Robot::from_scene(&scene, base).unwrap();
    let chain = robot.chain_by_name("base", "tool").unwrap();
    let tip = chain.tip();
    let once = IkOptions::default();
    let with_restarts = IkOptions {
        restarts: 8,
        ..IkOptions::default()
    };
    let (mut failed_once, mut failed_restarts) = (0, 0);
    for seed in 1..=60 {
        robot.set_positions(&random_config(seed, 2.5)).unwrap();
        let target = IkTarget::from_affine(robot.link_pose(tip));
        let start = random_config(seed + 1000, 0.3);
        robot.set_positions(&start).unwrap();
        failed_once += usize::from(!robot.solve_ik(&chain, target, &once).unwrap().converged);
        robot.set_positions(&start).unwrap();
        let r = robot.solve_ik(&chain, target, &with_restarts).unwrap();
        if r.converged {
            let reached = robot.link_pose(tip);
            let IkTarget::Pose { position, .. } = target else {
                unreachable!()
            };
            assert!((Vec3::from(reached.translation) - position).length() < 1e-4);
        } else {
            failed_restarts += 1;
        }
        assert!(robot.positions().iter().all(|q| (-PI..=PI).contains(q)));
    }
    assert!(failed_once > 0, "the case is meant to have local minima");
    assert_eq!(
        failed_restarts, 0,
        "restarts found every reachable pose (once: {failed_once} failures)"
    );
}

#[test]
fn bulk_setter_is_all_or_nothing_and_follows_mimics() {
    let (mut scene, base, _) = lecture_robot(Vec3::ZERO);
    let upper = scene.find_by_name("upper_arm").unwrap();
    let lower = scene.find_by_name("lower_arm").unwrap();
    let before: Vec<_> = [upper, lower]
        .iter()
        .map(|&n| {
            (
                scene.local(n).unwrap(),
                scene.get::<Joint>(n).unwrap().clone(),
            )
        })
        .collect();
    let snapshot = |s: &Scene| -> Vec<_> {
        [upper, lower]
            .iter()
            .map(|&n| (s.local(n).unwrap(), s.get::<Joint>(n).unwrap().clone()))
            .collect()
    };
    // The second value is out of limits ([−π, π]): the first is not written either.
    let err = kinematics::set_joint_positions(&mut scene, &[(upper, &[0.5]), (lower, &[4.0])])
        .unwrap_err();
    assert!(matches!(err, KinematicsError::OutOfLimits { .. }), "{err}");
    assert_eq!(snapshot(&scene), before);
    // A node without a joint, a wrong length: also refused before any write.
    assert!(
        kinematics::set_joint_positions(&mut scene, &[(upper, &[0.5]), (base, &[0.0])]).is_err()
    );
    assert!(matches!(
        kinematics::set_joint_positions(&mut scene, &[(upper, &[0.5]), (lower, &[0.1, 0.2])]),
        Err(KinematicsError::PositionLength {
            expected: 1,
            got: 2,
            ..
        })
    ));
    assert_eq!(snapshot(&scene), before);
    // Both valid: both written.
    kinematics::set_joint_positions(&mut scene, &[(upper, &[0.5]), (lower, &[-0.25])]).unwrap();
    assert_eq!(scene.get::<Joint>(upper).unwrap().value(), 0.5);
    assert_eq!(scene.get::<Joint>(lower).unwrap().value(), -0.25);

    // lower mimics upper: β = −2α + 0.1, through a kept index.
    let j = scene
        .get::<Joint>(lower)
        .unwrap()
        .clone()
        .with_mimic(upper, -2.0, 0.1)
        .unwrap();
    scene.insert(lower, j).unwrap();
    let index = JointIndex::new(&scene).unwrap();
    assert_eq!(index.followers(upper).collect::<Vec<_>>(), [lower]);
    assert_eq!(index.followers(lower).count(), 0);
    index
        .set_joint_positions(&mut scene, &[(upper, &[0.25])])
        .unwrap();
    assert_eq!(
        scene.get::<Joint>(lower).unwrap().value(),
        -2.0 * 0.25 + 0.1
    );
    let robot = Robot::from_scene(&scene, base).unwrap();
    assert_eq!(
        scene.local(lower).unwrap().to_affine(),
        robot.local_transforms()[robot.link("lower_arm").unwrap()].to_affine()
    );
    // Setting the follower is refused; re-wiring the scene makes the index stale.
    assert!(matches!(
        index.set_joint_positions(&mut scene, &[(lower, &[0.0])]),
        Err(KinematicsError::BadMimic { .. })
    ));
    let unwired = scene.get::<Joint>(lower).unwrap().clone();
    let mut unwired = unwired;
    unwired.set_mimic(None).unwrap();
    scene.insert(lower, unwired).unwrap();
    assert!(matches!(
        index.set_joint_positions(&mut scene, &[(upper, &[0.0])]),
        Err(KinematicsError::StaleJointIndex(_))
    ));
    assert_eq!(scene.get::<Joint>(upper).unwrap().value(), 0.25);
    let other = Scene::new();
    let mut other = other;
    assert!(matches!(
        index.set_joint_positions(&mut other, &[]),
        Err(KinematicsError::StaleJointIndex(_))
    ));
}

#[test]
fn a_long_mimic_chain_resolves_in_linear_time() {
    // Issue 10: 50 000 links, each mimicking the one before (q_k = q_{k−1} + 1/64).
    let n = 50_000;
    let mut scene = Scene::with_capacity(n + 1);
    let root = scene.spawn(None, Transform::IDENTITY).unwrap();
    let mut prev = scene.spawn(Some(root), Transform::IDENTITY).unwrap();
    scene
        .insert(prev, Joint::prismatic("j0", Vec3::X, -1e6, 1e6).unwrap())
        .unwrap();
    let first = prev;
    let mut nodes = vec![prev];
    for k in 1..n {
        let node = scene.spawn(Some(root), Transform::IDENTITY).unwrap();
        let j = Joint::continuous(format!("j{k}"), Vec3::Z)
            .unwrap()
            .with_mimic(prev, 1.0, 1.0 / 64.0)
            .unwrap();
        scene.insert(node, j).unwrap();
        nodes.push(node);
        prev = node;
    }
    kinematics::set_joint_positions(&mut scene, &[(first, &[2.0])]).unwrap();
    kinematics::apply_joints(&mut scene).unwrap();
    let robot = Robot::from_scene(&scene, root).unwrap();
    // No wall-clock assertion (flaky on a loaded machine; speed is the benchmarks' job):
    // quadratic resolution took 52 s, linear is well under a second even unoptimised.
    for k in [1, 2, 1000, n - 1] {
        let want = 2.0 + k as f32 / 64.0;
        assert_eq!(
            scene.get::<Joint>(nodes[k]).unwrap().value(),
            want,
            "joint {k}"
        );
        let ji = robot.joint(&format!("j{k}")).unwrap();
        assert_eq!(robot.joint_position(ji).unwrap(), vec![want]);
        let m = robot.joints()[ji].mimic.unwrap();
        assert_eq!(
            (m.leader, m.multiplier, m.offset),
            (0, 1.0, k as f32 / 64.0)
        );
    }
    assert_eq!(robot.positions(), &[2.0]);
}

#[test]
fn base_and_kind_errors_say_what_is_wrong() {
    let (mut scene, base, _) = lecture_robot(Vec3::ZERO);
    let mut robot = Robot::from_scene(&scene, base).unwrap();
    let mut bad = Affine3A::IDENTITY;
    bad.translation.x = f32::NAN;
    assert_eq!(robot.set_base(bad), Err(KinematicsError::BadBase));
    assert!(robot.set_base(Affine3A::from_translation(Vec3::X)).is_ok());
    let upper = scene.find_by_name("upper_arm").unwrap();
    scene
        .insert(
            upper,
            Joint::prismatic("alpha", Vec3::X, -1.0, 1.0).unwrap(),
        )
        .unwrap();
    let err = robot.apply(&mut scene).unwrap_err();
    assert!(
        matches!(err, KinematicsError::JointKindChanged { node, expected: "revolute", found: "prismatic" } if node == upper),
        "{err}"
    );
    assert!(matches!(
        robot.read_positions(&scene),
        Err(KinematicsError::JointKindChanged { .. })
    ));
}

/// Issue 20: IK options out of range are refused with a typed error naming the field,
/// before anything moves.
#[test]
fn ik_options_out_of_range_are_refused() {
    let (scene, base) = seven_dof(PI);
    let mut robot = Robot::from_scene(&scene, base).unwrap();
    let chain = robot.chain_by_name("base", "tool").unwrap();
    let before = robot.positions().to_vec();
    let target = Vec3::new(0.2, 0.1, 0.8);
    let bad = [
        (
            "damping",
            IkOptions {
                damping: f32::NAN,
                ..IkOptions::default()
            },
        ),
        (
            "damping",
            IkOptions {
                damping: -1.0,
                ..IkOptions::default()
            },
        ),
        (
            "max_step",
            IkOptions {
                max_step: f32::NAN,
                ..IkOptions::default()
            },
        ),
        (
            "max_step",
            IkOptions {
                max_step: 0.0,
                ..IkOptions::default()
            },
        ),
        (
            "position_tolerance",
            IkOptions {
                position_tolerance: f32::NAN,
                ..IkOptions::default()
            },
        ),
    ];
    for (field, options) in bad {
        for result in [
            robot.solve_ik(&chain, IkTarget::Position(target), &options),
            robot.solve_ccd(&chain, target, &options),
        ] {
            match result {
                Err(KinematicsError::BadIkOption { option, .. }) => assert_eq!(option, field),
                other => panic!("{field}: expected BadIkOption, got {other:?}"),
            }
        }
        assert_eq!(robot.positions(), &before[..]);
    }
    assert!(IkOptions::default().validate().is_ok());
}

/// Issue 20: one CCD sweep moves the tip along with each joint instead of running FK
/// after every joint, so a sweep over a 30 000-joint chain is linear (it was n²: 31 s).
#[test]
fn ccd_over_a_long_chain_is_linear_per_sweep() {
    const N: usize = 30_000;
    let mut s = Scene::new();
    let base = s.spawn_named("base", None, Transform::IDENTITY).unwrap();
    let mut parent = base;
    for i in 0..N {
        let n = s.spawn(Some(parent), Transform::IDENTITY).unwrap();
        let axis = if i % 2 == 0 { Vec3::Z } else { Vec3::X };
        s.insert(
            n,
            Joint::revolute(format!("j{i}"), axis, -PI, PI)
                .unwrap()
                .with_origin(Transform::from_translation(Vec3::Y * 0.001))
                .unwrap(),
        )
        .unwrap();
        parent = n;
    }
    let tip = s
        .spawn_named("tip", Some(parent), Transform::IDENTITY)
        .unwrap();
    kinematics::apply_joints(&mut s).unwrap();
    let mut robot = Robot::from_scene(&s, base).unwrap();
    let chain = robot.chain_by_name("base", "tip").unwrap();
    let options = IkOptions {
        max_iterations: 2,
        ..IkOptions::default()
    };
    let target = Vec3::new(5.0, 20.0, 3.0);
    let start = std::time::Instant::now();
    let r = robot.solve_ccd(&chain, target, &options).unwrap();
    assert!(
        start.elapsed() < std::time::Duration::from_secs(20),
        "{:?}",
        start.elapsed()
    );
    assert!(r.iterations >= 1);
    // The error it reports improved on the straight chain's, and it is the FK's: the
    // tip's world position after the positions are written back.
    assert!(r.position_error < (target - Vec3::new(0.0, N as f32 * 0.001, 0.0)).length());
    robot.apply(&mut s).unwrap();
    s.update();
    let world = s.world(tip).unwrap().translation;
    assert!(
        ((target - Vec3::from(world)).length() - r.position_error).abs() < 1e-2,
        "{} vs {}",
        (target - Vec3::from(world)).length(),
        r.position_error
    );
}

/// Issue 20: a floating joint's unit quaternion is kept as given, so a position read back
/// from a file does not drift by an ulp on every load.
#[test]
fn floating_joint_quaternions_are_normalised_idempotently() {
    let q = Quat::from_euler(armature_scenegraph::glam::EulerRot::XYZ, 0.3, -1.1, 2.0);
    let mut joint = Joint::floating("free");
    let position = [1.0, 2.0, 3.0, q.x, q.y, q.z, q.w];
    joint.set_position(&position).unwrap();
    assert_eq!(
        joint
            .position()
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>(),
        position.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    // Again and again: nothing changes.
    for _ in 0..10 {
        let p = joint.position().to_vec();
        joint.set_position(&p).unwrap();
        assert_eq!(joint.position(), &p[..]);
    }
    // A quaternion that is not unit is normalised.
    joint
        .set_position(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0])
        .unwrap();
    assert_eq!(&joint.position()[3..], &[0.0, 0.0, 0.0, 1.0]);
}

/// A chain with an anchored hinge, an anchored ball and an anchored slide (MuJoCo's
/// joints, whose `pos` is off the body origin).
fn anchored_chain() -> (Scene, NodeId) {
    let mut s = Scene::new();
    let base = s.spawn_named("base", None, Transform::IDENTITY).unwrap();
    let a = s.spawn_named("a", Some(base), Transform::IDENTITY).unwrap();
    s.insert(
        a,
        Joint::revolute("hinge", Vec3::Y, -PI, PI)
            .unwrap()
            .with_origin(Transform::from_translation(Vec3::new(0.0, 0.0, 0.5)))
            .unwrap()
            .with_anchor(Vec3::new(0.1, 0.0, 0.3))
            .unwrap(),
    )
    .unwrap();
    let b = s.spawn_named("b", Some(a), Transform::IDENTITY).unwrap();
    s.insert(
        b,
        Joint::ball("ball")
            .with_origin(Transform::from_translation(Vec3::new(0.0, 0.0, 0.4)))
            .unwrap()
            .with_anchor(Vec3::new(0.0, 0.05, -0.1))
            .unwrap(),
    )
    .unwrap();
    let c = s.spawn_named("c", Some(b), Transform::IDENTITY).unwrap();
    s.insert(
        c,
        Joint::prismatic("slide", Vec3::Z, -1.0, 1.0)
            .unwrap()
            .with_origin(Transform::from_translation(Vec3::new(0.0, 0.0, 0.3)))
            .unwrap()
            .with_anchor(Vec3::X)
            .unwrap(),
    )
    .unwrap();
    s.spawn_named(
        "tip",
        Some(c),
        Transform::from_translation(Vec3::new(0.2, 0.0, 0.1)),
    )
    .unwrap();
    kinematics::apply_joints(&mut s).unwrap();
    (s, base)
}

#[test]
fn anchored_and_ball_joints_in_fk_jacobian_and_ik() {
    let (mut s, base) = anchored_chain();
    let mut robot = Robot::from_scene(&s, base).unwrap();
    assert_eq!(robot.position_len(), 6);
    assert_eq!(
        robot.neutral_positions(),
        vec![0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
    );
    let r = Quat::from_euler(glam::EulerRot::XYZ, 0.4, -0.3, 0.9);
    let q0 = [0.7, r.x, r.y, r.z, r.w, 0.25];
    robot.set_positions(&q0).unwrap();
    // Robot FK = the scene's propagation of the joints' locals.
    robot.apply(&mut s).unwrap();
    s.update();
    for (i, link) in robot.links().iter().enumerate() {
        let w = s.world(link.node).unwrap();
        assert!(close(robot.link_pose(i), w, 1e-5), "{:?}", link.name);
    }
    // By hand: the hinge's anchor (0.1, 0, 0.8) in the base stays put.
    let a = robot.link_pose(robot.link("a").unwrap());
    let anchor = a.transform_point3(Vec3::new(0.1, 0.0, 0.3));
    assert!(
        anchor.abs_diff_eq(Vec3::new(0.1, 0.0, 0.8), 1e-6),
        "{anchor}"
    );
    // The Jacobian (3 ball columns) against finite differences.
    let chain = robot.chain_by_name("base", "tip").unwrap();
    assert_eq!(chain.variables().len(), 5);
    let jac = robot.jacobian(&chain).unwrap();
    let tip = chain.tip();
    let p0 = robot.link_pose(tip);
    let h = 1e-3;
    for c in 0..5 {
        let mut q = q0;
        match c {
            0 => q[0] += h,
            1..=3 => {
                let mut d = Vec3::ZERO;
                d[c - 1] = h;
                // A ball column turns about the joint frame's axis k.
                let turned = (Quat::from_scaled_axis(d) * r).normalize();
                q[1..5].copy_from_slice(&turned.to_array());
            }
            _ => q[5] += h,
        }
        robot.set_positions(&q).unwrap();
        let p1 = robot.link_pose(tip);
        common::assert_column_matches(&jac, c, p0, p1, h, 3e-3);
    }
    robot.set_positions(&q0).unwrap();
    // IK through the ball: a reachable target (the pose at other positions).
    let r2 = Quat::from_euler(glam::EulerRot::XYZ, -0.2, 0.5, 0.1);
    robot
        .set_positions(&[0.2, r2.x, r2.y, r2.z, r2.w, -0.1])
        .unwrap();
    let target = Vec3::from(robot.link_pose(tip).translation);
    robot.set_positions(&q0).unwrap();
    let result = robot
        .solve_ik(&chain, IkTarget::Position(target), &IkOptions::default())
        .unwrap();
    assert!(result.converged, "{result:?}");
    let qn = robot.positions();
    assert!((Quat::from_xyzw(qn[1], qn[2], qn[3], qn[4]).length() - 1.0).abs() < 1e-5);
}
