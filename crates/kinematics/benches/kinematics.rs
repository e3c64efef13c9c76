//! Forward and inverse kinematics of a 7-DoF arm built in code (the real robots, UR5,
//! Panda and Romeo, are in `crates/loader/benches/robots.rs`, which reads their URDFs).
//!
//! Cases, all measured in the same run:
//! * `baseline_loop`: the plain loop `world[i] = world[parent[i]] * local[i]` over the same
//!   links with the local matrices already computed (no joint motion at all): the floor;
//! * `fk_all_links`: `Robot::forward_kinematics_into` — every link's world pose from the
//!   joint positions (sin/cos per revolute joint included);
//! * `fk_one_link`: `Robot::link_pose` of the tool (ancestors only);
//! * `scene_set_update`: the scene-graph way one joint at a time, `set_joint_position` on
//!   every joint and `Scene::update()`;
//! * `scene_set_all`: one all-or-nothing `JointIndex::set_joint_positions` call for every
//!   joint and `Scene::update()` (target: ≤ 5× `fk_all_links`);
//! * `ik_pose`: one damped-least-squares solve to a full pose from a fixed start.
//!
//! A table at the end prints ns per call, ns per movable joint and the ratio to the
//! baseline. Run: `cargo bench -p armature-kinematics --bench kinematics`.

use std::cell::RefCell;
use std::hint::black_box;
use std::time::{Duration, Instant};

use armature_kinematics::{self as kinematics, IkOptions, IkTarget, Joint, JointIndex, Robot};
use armature_scenegraph::glam::{Affine3A, Vec3};
use armature_scenegraph::{NodeId, Scene, Transform};
use criterion::{Criterion, criterion_group};

thread_local! {
    static RESULTS: RefCell<Vec<(String, Duration, u64)>> = const { RefCell::new(Vec::new()) };
}

fn record(case: &str, d: Duration, iters: u64) {
    RESULTS.with(|r| {
        let mut r = r.borrow_mut();
        match r.iter_mut().find(|(c, _, _)| c == case) {
            Some(e) => {
                e.1 += d;
                e.2 += iters;
            }
            None => r.push((case.to_owned(), d, iters)),
        }
    });
}

fn arm() -> (Scene, NodeId, Vec<NodeId>) {
    let mut s = Scene::new();
    let base = s.spawn_named("base", None, Transform::IDENTITY).unwrap();
    let axes = [
        Vec3::Z,
        Vec3::Y,
        Vec3::Z,
        Vec3::Y,
        Vec3::Z,
        Vec3::Y,
        Vec3::Z,
    ];
    let offsets = [0.0, 0.33, 0.0, 0.32, 0.0, 0.38, 0.0];
    let mut parent = base;
    let mut joints = Vec::new();
    for (i, (axis, up)) in axes.into_iter().zip(offsets).enumerate() {
        let n = s
            .spawn_named(format!("link{i}"), Some(parent), Transform::IDENTITY)
            .unwrap();
        s.insert(
            n,
            Joint::revolute(format!("j{i}"), axis, -2.9, 2.9)
                .unwrap()
                .with_origin(Transform::from_translation(Vec3::Z * up))
                .unwrap(),
        )
        .unwrap();
        joints.push(n);
        parent = n;
    }
    s.spawn_named(
        "tool",
        Some(parent),
        Transform::from_translation(Vec3::Z * 0.1),
    )
    .unwrap();
    kinematics::apply_joints(&mut s).unwrap();
    s.update();
    (s, base, joints)
}

fn bench(c: &mut Criterion) {
    let (mut scene, base, joint_nodes) = arm();
    let mut robot = Robot::from_scene(&scene, base).unwrap();
    let q = [0.3, -0.7, 0.5, 1.2, -0.4, 0.9, 0.1];
    robot.set_positions(&q).unwrap();
    let n = robot.links().len();
    let mut out = vec![Affine3A::IDENTITY; n];
    let parent: Vec<u32> = robot
        .links()
        .iter()
        .map(|l| l.parent.map_or(u32::MAX, |p| p as u32))
        .collect();
    let locals: Vec<Affine3A> = robot
        .local_transforms()
        .iter()
        .map(Transform::to_affine)
        .collect();

    let mut g = c.benchmark_group("arm7");
    g.measurement_time(Duration::from_secs(2));
    g.warm_up_time(Duration::from_millis(300));
    g.bench_function("baseline_loop", |b| {
        b.iter_custom(|iters| {
            let t = Instant::now();
            for _ in 0..iters {
                let locals = black_box(&locals);
                for i in 0..n {
                    let p = parent[i];
                    out[i] = if p == u32::MAX {
                        locals[i]
                    } else {
                        out[p as usize] * locals[i]
                    };
                }
                black_box(&out);
            }
            let d = t.elapsed();
            record("baseline_loop", d, iters);
            d
        })
    });
    g.bench_function("fk_all_links", |b| {
        b.iter_custom(|iters| {
            let t = Instant::now();
            for _ in 0..iters {
                robot
                    .forward_kinematics_into(black_box(&q), &mut out)
                    .unwrap();
                black_box(&out);
            }
            let d = t.elapsed();
            record("fk_all_links", d, iters);
            d
        })
    });
    let tool = robot.link("tool").unwrap();
    g.bench_function("fk_one_link", |b| {
        b.iter_custom(|iters| {
            let t = Instant::now();
            for _ in 0..iters {
                black_box(robot.link_pose(black_box(tool)));
            }
            let d = t.elapsed();
            record("fk_one_link", d, iters);
            d
        })
    });
    g.bench_function("scene_set_update", |b| {
        b.iter_custom(|iters| {
            let t = Instant::now();
            for k in 0..iters {
                for (j, &node) in joint_nodes.iter().enumerate() {
                    let v = q[j] + if k % 2 == 0 { 1e-3 } else { 0.0 };
                    kinematics::set_joint_position(&mut scene, node, &[v]).unwrap();
                }
                black_box(scene.update());
            }
            let d = t.elapsed();
            record("scene_set_update", d, iters);
            d
        })
    });
    let index = JointIndex::new(&scene).unwrap();
    let q_moved: Vec<f32> = q.iter().map(|v| v + 1e-3).collect();
    let bulk: Vec<Vec<(NodeId, &[f32])>> = [&q[..], &q_moved[..]]
        .iter()
        .map(|src| {
            joint_nodes
                .iter()
                .enumerate()
                .map(|(j, &node)| (node, &src[j..j + 1]))
                .collect()
        })
        .collect();
    g.bench_function("scene_set_all", |b| {
        b.iter_custom(|iters| {
            let t = Instant::now();
            for k in 0..iters {
                index
                    .set_joint_positions(&mut scene, &bulk[(k % 2) as usize])
                    .unwrap();
                black_box(scene.update());
            }
            let d = t.elapsed();
            record("scene_set_all", d, iters);
            d
        })
    });
    // IK: a reachable pose (made by FK), solved from the same start every time.
    let chain = robot.chain_by_name("base", "tool").unwrap();
    robot
        .set_positions(&[0.8, 0.4, -0.6, 1.5, 0.7, -0.3, 0.9])
        .unwrap();
    let target = IkTarget::from_affine(robot.link_pose(tool));
    let start = [0.0, 0.2, 0.0, 0.5, 0.0, 0.2, 0.0];
    let opts = IkOptions::default();
    robot.set_positions(&start).unwrap();
    let r = robot.solve_ik(&chain, target, &opts).unwrap();
    assert!(r.converged, "{r:?}");
    let iterations = r.iterations;
    g.bench_function("ik_pose", |b| {
        b.iter_custom(|iters| {
            let t = Instant::now();
            for _ in 0..iters {
                robot.set_positions_unchecked(&start).unwrap();
                black_box(robot.solve_ik(&chain, target, &opts).unwrap());
            }
            let d = t.elapsed();
            record("ik_pose", d, iters);
            d
        })
    });
    g.finish();

    let joints = robot.joints().len();
    println!(
        "\n7-DoF arm built in code: {n} links, {joints} revolute joints (IK: {iterations} iterations to 1e-5 / 1e-4 rad)"
    );
    println!(
        "{:<18} {:>12} {:>14} {:>10}",
        "case", "ns/call", "ns/joint", "× baseline"
    );
    RESULTS.with(|r| {
        let r = r.borrow();
        let base = r
            .iter()
            .find(|(c, _, _)| c == "baseline_loop")
            .map(|(_, d, i)| d.as_nanos() as f64 / *i as f64);
        let fk = r
            .iter()
            .find(|(c, _, _)| c == "fk_all_links")
            .map_or(f64::NAN, |(_, d, i)| d.as_nanos() as f64 / *i as f64);
        for (case, d, iters) in r.iter() {
            let ns = d.as_nanos() as f64 / *iters as f64;
            let ratio = base.map_or(f64::NAN, |b| ns / b);
            let extra = match case.as_str() {
                "ik_pose" => format!("   ({:.0} solves/s)", 1e9 / ns),
                "scene_set_all" => format!("   ({:.2}× fk_all_links)", ns / fk),
                _ => String::new(),
            };
            println!(
                "{case:<18} {ns:>12.1} {:>14.2} {ratio:>10.2}{extra}",
                ns / joints as f64
            );
        }
    });
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}
