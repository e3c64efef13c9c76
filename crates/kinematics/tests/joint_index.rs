//! `JointIndex`'s bulk setters against independent paths: the per-joint
//! `set_joint_position`, and positions and locals computed joint by joint with
//! `Joint::set_position` / `Joint::local_transform` (mimic relations folded by hand). Both
//! must agree bit for bit, every refusal must leave the scene as it was, and a kept index
//! must stay right across topology changes (new order generations).

use armature_kinematics::{self as kinematics, Joint, JointIndex, KinematicsError, Mimic};
use armature_scenegraph::glam::{Affine3A, Quat, Vec3};
use armature_scenegraph::{NodeId, Scene, SceneError, Transform};
use proptest::prelude::*;

/// A robot with every joint kind, a matrix origin (non-uniform scale), non-joint nodes,
/// a mimic chain, and a follower placed before its leader in component order (spawned
/// first, re-parented under it).
struct Mixed {
    scene: Scene,
    /// Every node, in spawn order.
    all: Vec<NodeId>,
    /// The independent joints and their position lengths, in component order.
    independent: Vec<(NodeId, usize)>,
    /// (follower, leader, multiplier, offset), the leader independent (folded by hand).
    followers: Vec<(NodeId, NodeId, f32, f32)>,
    tool: NodeId,
}

fn trs(t: [f32; 3], angle: f32) -> Transform {
    Transform::from_trs(
        Vec3::from(t),
        Quat::from_rotation_y(angle) * Quat::from_rotation_x(0.3),
        Vec3::ONE,
    )
}

fn mixed() -> Mixed {
    let mut s = Scene::new();
    let root = s
        .spawn(None, Transform::from_translation(Vec3::new(0.5, 0.0, 1.0)))
        .unwrap();
    let early = s.spawn(None, Transform::IDENTITY).unwrap();
    let shoulder = s.spawn(Some(root), Transform::IDENTITY).unwrap();
    let elbow = s.spawn(Some(shoulder), Transform::IDENTITY).unwrap();
    s.set_parent(early, Some(elbow)).unwrap();
    let slider = s.spawn(Some(elbow), Transform::IDENTITY).unwrap();
    let finger = s.spawn(Some(slider), Transform::IDENTITY).unwrap();
    let tip = s.spawn(Some(finger), Transform::IDENTITY).unwrap();
    let wrist = s.spawn(Some(slider), Transform::IDENTITY).unwrap();
    let plane = s.spawn(Some(wrist), Transform::IDENTITY).unwrap();
    let skewed = s.spawn(Some(plane), Transform::IDENTITY).unwrap();
    let fixed = s.spawn(Some(skewed), Transform::IDENTITY).unwrap();
    let tool = s
        .spawn(Some(fixed), Transform::from_translation(Vec3::X))
        .unwrap();
    let spin = s.spawn(Some(root), Transform::IDENTITY).unwrap();
    let joint = |j: Result<Joint, KinematicsError>, origin: Transform| {
        j.unwrap().with_origin(origin).unwrap()
    };
    s.insert(
        early,
        joint(
            Joint::continuous("early", Vec3::Y),
            trs([0.0, 0.2, 0.1], 0.4),
        )
        .with_mimic(elbow, -0.5, 0.1)
        .unwrap(),
    )
    .unwrap();
    s.insert(
        shoulder,
        joint(
            Joint::revolute("shoulder", Vec3::Z, -2.0, 2.0),
            trs([0.0, 0.0, 1.0], 0.2),
        ),
    )
    .unwrap();
    s.insert(
        elbow,
        joint(
            Joint::revolute("elbow", Vec3::new(1.0, 0.0, 1.0), -2.0, 2.0),
            trs([0.3, 0.0, 0.5], -0.7),
        ),
    )
    .unwrap();
    s.insert(
        slider,
        joint(
            Joint::prismatic("slider", Vec3::Y, -0.5, 0.5),
            trs([0.0, 0.1, 0.0], 1.1),
        ),
    )
    .unwrap();
    s.insert(
        finger,
        joint(
            Joint::revolute("finger", Vec3::X, -3.0, 3.0),
            trs([0.1, 0.0, 0.0], 0.0),
        )
        .with_mimic(slider, 2.0, 0.25)
        .unwrap(),
    )
    .unwrap();
    s.insert(
        tip,
        joint(
            Joint::continuous("tip", Vec3::X),
            trs([0.05, 0.0, 0.0], 0.1),
        )
        .with_mimic(finger, 1.5, -0.05)
        .unwrap(),
    )
    .unwrap();
    s.insert(wrist, Joint::floating("wrist")).unwrap();
    s.insert(
        plane,
        joint(
            Joint::planar("plane", Vec3::new(0.0, 1.0, 1.0)),
            trs([0.0, 0.0, 0.2], 0.5),
        ),
    )
    .unwrap();
    s.insert(
        skewed,
        joint(
            Joint::revolute("skewed", Vec3::Z, -1.0, 1.0),
            Transform::from_trs(
                Vec3::Y,
                Quat::from_rotation_z(0.3),
                Vec3::new(1.0, 2.0, 0.5),
            ),
        ),
    )
    .unwrap();
    s.insert(
        fixed,
        Joint::fixed("fixed")
            .with_origin(trs([0.0, 0.3, 0.0], 0.9))
            .unwrap(),
    )
    .unwrap();
    s.insert(
        spin,
        Joint::continuous("spin", Vec3::new(1.0, 1.0, 0.0)).unwrap(),
    )
    .unwrap();
    kinematics::apply_joints(&mut s).unwrap();
    s.update();
    let all = vec![
        root, early, shoulder, elbow, slider, finger, tip, wrist, plane, skewed, fixed, tool, spin,
    ];
    let independent = vec![
        (shoulder, 1),
        (elbow, 1),
        (slider, 1),
        (wrist, 7),
        (plane, 3),
        (skewed, 1),
        (fixed, 0),
        (spin, 1),
    ];
    let followers = vec![
        (early, elbow, -0.5, 0.1),
        (finger, slider, 2.0, 0.25),
        (tip, slider, 1.5 * 2.0, 1.5 * 0.25 - 0.05),
    ];
    Mixed {
        scene: s,
        all,
        independent,
        followers,
        tool,
    }
}

/// A joint as a snapshot compares it across scenes: name and position (the only field
/// the setters write; a mimic leader's id belongs to its scene).
type JointState = Option<(String, Vec<f32>)>;

/// Everything a setter may change: every node's local and world, every joint's position.
fn snapshot(scene: &Scene, nodes: &[NodeId]) -> Vec<(Transform, Affine3A, JointState)> {
    nodes
        .iter()
        .map(|&n| {
            let joint = scene.get::<Joint>(n).ok();
            (
                scene.local(n).unwrap(),
                scene.world(n).unwrap(),
                joint.map(|j| (j.name().to_owned(), j.position().to_vec())),
            )
        })
        .collect()
}

/// Where two snapshots differ first: the node's position in `all` and both entries.
fn first_difference(
    a: &[(Transform, Affine3A, JointState)],
    b: &[(Transform, Affine3A, JointState)],
) -> Option<String> {
    a.iter()
        .zip(b)
        .position(|(x, y)| x != y)
        .map(|i| {
            let (x, y) = (&a[i], &b[i]);
            let what = [x.0 != y.0, x.1 != y.1, x.2 != y.2];
            format!("node {i} (local, world, joint differ: {what:?}):\n{x:?}\n{y:?}")
        })
        .or_else(|| (a.len() != b.len()).then(|| "lengths differ".to_owned()))
}

/// Values for the independent joints of `mixed()` in order, from 8 numbers in [−1, 1].
fn positions(u: [f32; 8]) -> Vec<Vec<f32>> {
    vec![
        vec![2.0 * u[0]],
        vec![1.9 * u[1]],
        vec![0.5 * u[2]],
        // Not normalised: the setters normalise the quaternion (all paths alike).
        vec![u[3], -u[4], 0.5, 0.3 * u[5], 1.0, u[6], 2.0],
        vec![u[4], u[5], 3.0 * u[6]],
        vec![u[7]],
        vec![],
        vec![10.0 * u[0] * u[1]],
    ]
}

/// Sets `q` on `m.scene` through the per-joint path, one call per joint.
fn set_one_by_one(m: &mut Mixed, q: &[Vec<f32>]) {
    for (&(node, _), q) in m.independent.iter().zip(q) {
        kinematics::set_joint_position(&mut m.scene, node, q).unwrap();
    }
}

/// Asserts `scene` has, bit for bit, the joints and locals computed joint by joint with
/// the public `Joint` API for positions `q` (followers from their leaders by hand).
fn assert_hand_computed(scene: &Scene, m: &Mixed, q: &[Vec<f32>]) {
    let mut expected: Vec<(NodeId, Joint)> = Vec::new();
    for (&(node, _), q) in m.independent.iter().zip(q) {
        let mut j = scene.get::<Joint>(node).unwrap().clone();
        j.set_position(q).unwrap();
        expected.push((node, j));
    }
    for &(f, leader, k, o) in &m.followers {
        let value = expected
            .iter()
            .find(|(n, _)| *n == leader)
            .unwrap()
            .1
            .value();
        let mut j = scene.get::<Joint>(f).unwrap().clone();
        j.set_position(&[k * value + o]).unwrap();
        expected.push((f, j));
    }
    for (node, j) in expected {
        let name = j.name().to_owned();
        assert_eq!(scene.get::<Joint>(node).unwrap(), &j, "joint {name}");
        assert_eq!(
            scene.local(node).unwrap(),
            j.local_transform(),
            "local of {name}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Both bulk setters write what the per-joint path and the hand computation do, and
    /// the world matrices after the update agree bit for bit (the bulk path writes through
    /// the pose writer, streaming; the per-joint path through set_local and the pass).
    #[test]
    fn bulk_setters_equal_the_per_joint_path(
        a in prop::array::uniform8(-1.0f32..1.0),
        b in prop::array::uniform8(-1.0f32..1.0),
    ) {
        let reference = &mut mixed();
        let by_node = &mut mixed();
        let in_order = &mut mixed();
        let index_node = JointIndex::new(&by_node.scene).unwrap();
        let index_order = JointIndex::new(&in_order.scene).unwrap();
        prop_assert_eq!(index_order.position_len(), 15);
        for u in [a, b] {
            let q = positions(u);
            set_one_by_one(reference, &q);
            let values: Vec<(NodeId, &[f32])> = by_node
                .independent
                .iter()
                .zip(&q)
                .map(|(&(n, _), q)| (n, &q[..]))
                .collect();
            index_node.set_joint_positions(&mut by_node.scene, &values).unwrap();
            // The flat vector, laid out as the index says.
            let mut flat = vec![f32::NAN; index_order.position_len()];
            for ((node, range), &(expected, width)) in
                index_order.independent_joints().zip(in_order.independent.iter().filter(|e| e.1 > 0))
            {
                prop_assert_eq!((node, range.len()), (expected, width));
                let k = in_order.independent.iter().position(|&(n, _)| n == node).unwrap();
                flat[range].copy_from_slice(&q[k]);
            }
            index_order.set_all_positions(&mut in_order.scene, &flat).unwrap();
            assert_hand_computed(&reference.scene, reference, &q);
            assert_hand_computed(&by_node.scene, by_node, &q);
            assert_hand_computed(&in_order.scene, in_order, &q);
            for m in [&mut *reference, &mut *by_node, &mut *in_order] {
                m.scene.update();
            }
            let want = snapshot(&reference.scene, &reference.all);
            let got = snapshot(&by_node.scene, &by_node.all);
            prop_assert_eq!(first_difference(&got, &want), None);
            let got = snapshot(&in_order.scene, &in_order.all);
            prop_assert_eq!(first_difference(&got, &want), None);
        }
    }
}

/// On a scene updated since its last change, the bulk setter writes in dense order, so
/// every joint's world matrix is final before `update()` (the pose writer propagated each
/// write at once); `update()` then reports them changed and computes the same matrices.
#[test]
fn writes_stream_in_dense_order() {
    let mut s = Scene::new();
    let mut chain: Vec<NodeId> = Vec::new();
    let mut joints = Vec::new();
    for k in 0..12 {
        let n = s.spawn(chain.last().copied(), Transform::IDENTITY).unwrap();
        // A non-joint node beside every joint link (like a URDF's visual frames).
        s.spawn(Some(n), Transform::from_translation(Vec3::Y))
            .unwrap();
        s.insert(
            n,
            Joint::revolute(format!("j{k}"), Vec3::Z, -3.0, 3.0)
                .unwrap()
                .with_origin(Transform::from_translation(Vec3::X))
                .unwrap(),
        )
        .unwrap();
        chain.push(n);
    }
    s.update();
    let index = JointIndex::new(&s).unwrap();
    // The index's order is the component order; the values come in reverse here.
    let q: Vec<[f32; 1]> = (0..12).map(|k| [0.1 * k as f32 - 0.5]).collect();
    let values: Vec<(NodeId, &[f32])> = chain
        .iter()
        .zip(&q)
        .rev()
        .map(|(&n, q)| (n, &q[..]))
        .collect();
    index.set_joint_positions(&mut s, &values).unwrap();
    joints.extend(chain.iter().map(|&n| s.world(n).unwrap()));
    let stats = s.update();
    assert!(stats.recomputed >= 12, "{stats:?}");
    for (k, &n) in chain.iter().enumerate() {
        assert_eq!(
            s.world(n).unwrap(),
            joints[k],
            "joint {k} was final before the update"
        );
    }
    // By hand: joint k is at x = k + 1 turned by the sum of the angles before it.
    let mut angle = 0.0f32;
    let mut p = Vec3::ZERO;
    for (k, &n) in chain.iter().enumerate() {
        p += Quat::from_rotation_z(angle) * Vec3::X;
        angle += q[k][0];
        let w = s.world(n).unwrap();
        assert!(Vec3::from(w.translation).abs_diff_eq(p, 1e-4), "joint {k}");
    }
}

/// Every refusal names the right joint and changes nothing (also not the world matrices
/// a streaming pose writer would have computed: the update after it keeps them).
#[test]
fn refusals_leave_the_scene_unchanged() {
    let m = mixed();
    let mut s = m.scene;
    let index = JointIndex::new(&s).unwrap();
    let id = |name: &str| {
        s.iter::<Joint>()
            .find(|(_, j)| j.name() == name)
            .map(|(n, _)| n)
            .unwrap()
    };
    let (shoulder, elbow, wrist, finger) = (id("shoulder"), id("elbow"), id("wrist"), id("finger"));
    let root = m.all[0];
    let before = snapshot(&s, &m.all);
    let ok: &[f32] = &[0.5];
    // Values, and the error they must give.
    type Case<'a> = (Vec<(NodeId, &'a [f32])>, &'a str);
    let cases: Vec<Case> = vec![
        (vec![(shoulder, ok), (elbow, &[5.0])], "OutOfLimits elbow"),
        (
            vec![(elbow, &[9.0]), (shoulder, &[f32::NAN])],
            "OutOfLimits elbow",
        ),
        (
            vec![(shoulder, &[9.0]), (shoulder, ok)],
            "OutOfLimits shoulder",
        ),
        (vec![(shoulder, ok), (finger, ok)], "BadMimic finger"),
        (
            vec![(elbow, ok), (shoulder, &[f32::INFINITY])],
            "BadPosition shoulder",
        ),
        (vec![(shoulder, ok), (wrist, ok)], "PositionLength wrist"),
        (vec![(shoulder, ok), (root, ok)], "MissingComponent"),
    ];
    for (values, want) in cases {
        let err = index.set_joint_positions(&mut s, &values).unwrap_err();
        let got = match &err {
            KinematicsError::OutOfLimits { joint, .. } => format!("OutOfLimits {joint}"),
            KinematicsError::BadMimic { joint, .. } => format!("BadMimic {joint}"),
            KinematicsError::BadPosition { joint, .. } => format!("BadPosition {joint}"),
            KinematicsError::PositionLength { joint, .. } => format!("PositionLength {joint}"),
            KinematicsError::Scene(SceneError::MissingComponent { .. }) => {
                "MissingComponent".to_owned()
            }
            other => format!("{other:?}"),
        };
        assert_eq!(got, want, "{err}");
        assert_eq!(
            first_difference(&snapshot(&s, &m.all), &before),
            None,
            "{want}"
        );
    }
    // The flat setter: a wrong length, and a bad value named by its joint.
    let mut flat = vec![0.0; index.position_len()];
    for (node, range) in index.independent_joints() {
        if node == wrist {
            flat[range.end - 1] = 1.0;
        }
    }
    assert!(matches!(
        index.set_all_positions(&mut s, &flat[1..]),
        Err(KinematicsError::PositionsLength {
            expected: 15,
            got: 14
        })
    ));
    let elbow_at = index
        .independent_joints()
        .find(|(n, _)| *n == elbow)
        .unwrap()
        .1
        .start;
    flat[elbow_at] = -2.5;
    assert!(matches!(
        index.set_all_positions(&mut s, &flat),
        Err(KinematicsError::OutOfLimits { ref joint, .. }) if joint == "elbow"
    ));
    assert_eq!(first_difference(&snapshot(&s, &m.all), &before), None);
    s.update();
    assert_eq!(
        first_difference(&snapshot(&s, &m.all), &before),
        None,
        "nothing was streamed either"
    );
    // A follower overflowing: checked before anything is written.
    let mut o = Scene::new();
    let lead = o.spawn(None, Transform::IDENTITY).unwrap();
    let far = o.spawn(Some(lead), Transform::IDENTITY).unwrap();
    o.insert(lead, Joint::continuous("lead", Vec3::Z).unwrap())
        .unwrap();
    o.insert(
        far,
        Joint::prismatic("far", Vec3::X, -1.0, 1.0)
            .unwrap()
            .with_mimic(lead, 3e38, 0.0)
            .unwrap(),
    )
    .unwrap();
    o.update();
    let oi = JointIndex::new(&o).unwrap();
    oi.set_joint_positions(&mut o, &[(lead, &[0.5])]).unwrap();
    let before_o = snapshot(&o, &[lead, far]);
    assert!(matches!(
        oi.set_all_positions(&mut o, &[2.0]),
        Err(KinematicsError::BadPosition { ref joint, .. }) if joint == "far"
    ));
    assert_eq!(
        first_difference(&snapshot(&o, &[lead, far]), &before_o),
        None
    );
}

/// A joint added, removed, re-wired or replaced by another kind makes the index stale;
/// the refusal changes nothing.
#[test]
fn a_stale_index_refuses() {
    let m = mixed();
    let mut s = m.scene;
    let index = JointIndex::new(&s).unwrap();
    let (shoulder, wrist, spin) = (m.independent[0].0, m.independent[3].0, m.independent[7].0);
    let stale =
        |r: Result<(), KinematicsError>| matches!(r, Err(KinematicsError::StaleJointIndex(_)));
    let mut flat = vec![0.0; index.position_len()];
    let wrist_at = index.independent_joints().nth(3).unwrap();
    assert_eq!(wrist_at.0, wrist);
    flat[wrist_at.1.end - 1] = 1.0; // qw
    let unchanged =
        |s: &Scene, before: &[_]| assert_eq!(first_difference(&snapshot(s, &m.all), before), None);
    // Another kind with another position length: the flat layout no longer fits.
    let revolute = Joint::revolute("wrist", Vec3::Z, -1.0, 1.0).unwrap();
    let old = s.insert(wrist, revolute).unwrap().unwrap();
    let before = snapshot(&s, &m.all);
    assert!(stale(index.set_all_positions(&mut s, &flat)));
    unchanged(&s, &before);
    // By node, the joint is checked as it is now.
    index
        .set_joint_positions(&mut s, &[(wrist, &[0.5])])
        .unwrap();
    assert_eq!(s.get::<Joint>(wrist).unwrap().value(), 0.5);
    s.insert(wrist, old).unwrap();
    index.set_all_positions(&mut s, &flat).unwrap();
    // A fixed joint (no values in the flat vector) replaced by a movable one.
    let fixed = m.independent[6].0;
    let old = s
        .insert(fixed, Joint::continuous("fixed", Vec3::Z).unwrap())
        .unwrap()
        .unwrap();
    let before = snapshot(&s, &m.all);
    assert!(stale(index.set_all_positions(&mut s, &flat)));
    unchanged(&s, &before);
    s.insert(fixed, old).unwrap();
    index.set_all_positions(&mut s, &flat).unwrap();
    // Re-wired: spin follows the shoulder now.
    let mimic = Mimic {
        leader: shoulder,
        multiplier: 1.0,
        offset: 0.0,
    };
    s.get_mut::<Joint>(spin)
        .unwrap()
        .set_mimic(Some(mimic))
        .unwrap();
    let before = snapshot(&s, &m.all);
    assert!(stale(index.set_all_positions(&mut s, &flat)));
    assert!(stale(
        index.set_joint_positions(&mut s, &[(shoulder, &[0.1])])
    ));
    unchanged(&s, &before);
    s.get_mut::<Joint>(spin).unwrap().set_mimic(None).unwrap();
    index
        .set_joint_positions(&mut s, &[(shoulder, &[0.1])])
        .unwrap();
    // Added, then removed.
    s.insert(m.tool, Joint::fixed("new")).unwrap();
    let before = snapshot(&s, &m.all);
    assert!(stale(
        index.set_joint_positions(&mut s, &[(shoulder, &[0.2])])
    ));
    unchanged(&s, &before);
    s.remove::<Joint>(m.tool).unwrap();
    index
        .set_joint_positions(&mut s, &[(shoulder, &[0.2])])
        .unwrap();
    s.remove::<Joint>(shoulder).unwrap();
    let before = snapshot(&s, &m.all);
    assert!(stale(index.set_all_positions(&mut s, &flat)));
    assert!(stale(index.set_joint_positions(&mut s, &[(spin, &[0.2])])));
    unchanged(&s, &before);
    let mut other = Scene::new();
    assert!(stale(index.set_all_positions(&mut other, &flat)));
}

/// A kept index across topology changes (a spawn, a re-link, a despawn, a re-order): the
/// setters fall back to set_local while the order is stale and re-read the dense indices
/// once a new order is built, matching the per-joint path bit for bit throughout.
#[test]
fn a_kept_index_follows_topology_changes() {
    let reference = &mut mixed();
    let kept = &mut mixed();
    let index = JointIndex::new(&kept.scene).unwrap();
    let cloned = index.clone();
    let generation0 = kept.scene.frame().order_generation();
    for step in 0..6 {
        // The same topology change in both scenes (nodes at the same positions of `all`).
        for m in [&mut *reference, &mut *kept] {
            let (elbow, wrist, tool, root) = (m.all[3], m.all[7], m.tool, m.all[0]);
            match step {
                1 => {
                    let extra = m
                        .scene
                        .spawn(Some(elbow), Transform::from_translation(Vec3::Z))
                        .unwrap();
                    m.all.push(extra);
                }
                2 => m.scene.set_parent(tool, Some(root)).unwrap(),
                3 => {
                    let extra = m.all.pop().unwrap();
                    m.scene.despawn(extra).unwrap();
                }
                4 => m.scene.set_sibling_index(wrist, 0).unwrap(),
                _ => {}
            }
        }
        // Steps 1–4 set joints with the order stale (set_local), then update; the next
        // step finds a new generation and re-reads the dense indices.
        let u = [0.1 * step as f32 - 0.3; 8].map(|v| v * if step % 2 == 0 { 1.0 } else { -1.0 });
        let q = positions(u);
        set_one_by_one(reference, &q);
        let values: Vec<(NodeId, &[f32])> = kept
            .independent
            .iter()
            .zip(&q)
            .map(|(&(n, _), q)| (n, &q[..]))
            .collect();
        let setter = if step % 2 == 0 { &index } else { &cloned };
        setter
            .set_joint_positions(&mut kept.scene, &values)
            .unwrap();
        // Right nodes written even with the dense order moved (before the update).
        assert_hand_computed(&kept.scene, kept, &q);
        reference.scene.update();
        kept.scene.update();
        let (got, want) = (
            snapshot(&kept.scene, &kept.all),
            snapshot(&reference.scene, &reference.all),
        );
        assert_eq!(first_difference(&got, &want), None, "step {step}");
    }
    assert_ne!(kept.scene.frame().order_generation(), generation0);
}
