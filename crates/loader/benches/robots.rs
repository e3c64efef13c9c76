//! Forward and inverse kinematics of real robots read from URDF: UR5, Franka Panda,
//! PR2, iCub and Romeo from `../shared/urdf-samples` (skipped with a message when the
//! folder is missing). The 7-DoF arm built in code is in
//! `crates/scenegraph/benches/kinematics.rs`.
//!
//! Cases per robot, all measured in the same run:
//! * `baseline_loop`: the plain loop `world[i] = world[parent[i]] * local[i]` over the
//!   robot's links with the local matrices already computed: the floor;
//! * `fk_all_links`: `Robot::forward_kinematics_into`, every link's world pose from the
//!   joint positions (one sin/cos per revolute joint, mimic joints included);
//! * `scene_set_update`: the scene-graph way one joint at a time, every independent joint
//!   through `set_joint_position` (which indexes the scene's joints per call) and
//!   `Scene::update()`;
//! * `scene_set_all`: the same through a kept `JointIndex`: one all-or-nothing
//!   `set_joint_positions` call and `Scene::update()` (target: ≤ 5× `fk_all_links`);
//! * `scene_set_flat`: the same through `JointIndex::set_all_positions`, every independent
//!   joint's values in the index's order (no node ids to look up);
//! * `ik_pose` (UR5 and Panda): one damped-least-squares solve to a reachable full pose;
//! * `paired`: `fk_all_links`, `scene_set_all` and `scene_set_flat` in turns, 16 calls of
//!   each per turn, each turn timed: the ratios are printed as the median over the turns
//!   (with the quartiles). On a machine shared with other work, where the separate cases
//!   run seconds apart under different load, the paired ratio is the one to trust.
//!
//! The table at the end gives ns per call, ns per movable joint and the ratio to the
//! baseline. Run: `cargo bench -p armature-loader --bench robots`.

use std::cell::RefCell;
use std::hint::black_box;
use std::time::{Duration, Instant};

use armature_kinematics::{
    self as kinematics, IkOptions, IkTarget, Joint, JointIndex, JointKind, Robot,
};
use armature_loader::urdf::{self, UrdfOptions};
use armature_scenegraph::glam::Affine3A;
use armature_scenegraph::{NodeId, Transform};
use criterion::{Criterion, criterion_group};

type Results = Vec<(String, String, Duration, u64, usize)>;

/// Per robot, per turn of the `paired` case: the times of `fk_all_links`, `scene_set_all`
/// and `scene_set_flat` for the same number of calls.
type Turns = Vec<(String, [Duration; 3])>;

thread_local! {
    static RESULTS: RefCell<Results> = const { RefCell::new(Vec::new()) };
    static TURNS: RefCell<Turns> = const { RefCell::new(Vec::new()) };
}

/// Calls per case and turn in the `paired` case (enough to make the clock reads
/// negligible, few enough that a preemption spoils one turn, not the median).
const TURN: u64 = 16;

/// The median and quartiles of `v` (sorted here).
fn quartiles(v: &mut [f64]) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let at = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    (at(0.25), at(0.5), at(0.75))
}

fn record(robot: &str, case: &str, d: Duration, iters: u64, joints: usize) {
    RESULTS.with(|r| {
        let mut r = r.borrow_mut();
        match r.iter_mut().find(|e| e.0 == robot && e.1 == case) {
            Some(e) => {
                e.2 += d;
                e.3 += iters;
            }
            None => r.push((robot.to_owned(), case.to_owned(), d, iters, joints)),
        }
    });
}

/// (name, URDF path under the samples folder, IK chain from base link to tip link).
type RobotCase = (
    &'static str,
    &'static str,
    Option<(&'static str, &'static str)>,
);

const ROBOTS: [RobotCase; 5] = [
    (
        "ur5",
        "ur5/robots/ur_description/urdf/ur5_robot.urdf",
        Some(("base_link", "tool0")),
    ),
    (
        "panda",
        "panda/robots/panda_description/urdf/panda.urdf",
        Some(("panda_link0", "panda_hand")),
    ),
    ("pr2", "pr2/robots/pr2_description/urdf/pr2.urdf", None),
    (
        "icub",
        "icub/robots/icub_description/robots/icub.urdf",
        None,
    ),
    (
        "romeo",
        "romeo/robots/romeo_description/urdf/romeo.urdf",
        None,
    ),
];

/// Positions within the limits (a fixed pattern, the same every run).
fn config(robot: &Robot, phase: f32) -> Vec<f32> {
    let mut q = robot.neutral_positions();
    for (k, j) in robot.joints().iter().enumerate() {
        let (Some(i), JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic) =
            (j.q_index, j.kind)
        else {
            continue;
        };
        let s = ((k as f32 * 1.7 + phase).sin() + 1.0) * 0.5;
        q[i] = match j.limits {
            Some(l) if l.lower.is_finite() && l.upper.is_finite() => {
                l.lower + (l.upper - l.lower) * (0.1 + 0.8 * s)
            }
            _ => (s - 0.5) * 2.0,
        };
    }
    q
}

fn bench(c: &mut Criterion) {
    let Some(dir) = armature_testdata::shared_dir("urdf-samples") else {
        return;
    };
    let opts = UrdfOptions {
        load_meshes: false,
        ..Default::default()
    };
    for (name, file, ik) in ROBOTS {
        let imported = urdf::load(dir.join(file), &opts).unwrap();
        let mut scene = imported.scene;
        let mut robot = Robot::from_scene(&scene, imported.root).unwrap();
        let joints = robot.joints().len();
        let q = config(&robot, 0.3);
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
        let independent: Vec<(NodeId, usize, usize)> = robot
            .joints()
            .iter()
            .filter_map(|j| {
                j.q_index
                    .map(|i| (robot.links()[j.link].node, i, j.kind.position_len()))
            })
            .collect();

        let mut g = c.benchmark_group(name);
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
                record(name, "baseline_loop", d, iters, joints);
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
                record(name, "fk_all_links", d, iters, joints);
                d
            })
        });
        let q2 = config(&robot, 1.1);
        g.bench_function("scene_set_update", |b| {
            b.iter_custom(|iters| {
                let t = Instant::now();
                for k in 0..iters {
                    let src = if k % 2 == 0 { &q } else { &q2 };
                    for &(node, i, len) in &independent {
                        kinematics::set_joint_position(&mut scene, node, &src[i..i + len]).unwrap();
                    }
                    black_box(scene.update());
                }
                let d = t.elapsed();
                record(name, "scene_set_update", d, iters, joints);
                d
            })
        });
        let index = JointIndex::new(&scene).unwrap();
        let bulk: Vec<Vec<(NodeId, &[f32])>> = [&q, &q2]
            .iter()
            .map(|src| {
                independent
                    .iter()
                    .map(|&(node, i, len)| (node, &src[i..i + len]))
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
                record(name, "scene_set_all", d, iters, joints);
                d
            })
        });
        // The same values laid out as the index orders its independent joints (a joint
        // the robot does not move, e.g. a fixed one, keeps its position).
        let flat: Vec<Vec<f32>> = [&q, &q2]
            .iter()
            .map(|src| {
                let mut v = vec![0.0; index.position_len()];
                for (node, range) in index.independent_joints() {
                    match independent.iter().find(|e| e.0 == node) {
                        Some(&(_, i, len)) => v[range].copy_from_slice(&src[i..i + len]),
                        None => {
                            v[range].copy_from_slice(scene.get::<Joint>(node).unwrap().position())
                        }
                    }
                }
                v
            })
            .collect();
        g.bench_function("scene_set_flat", |b| {
            b.iter_custom(|iters| {
                let t = Instant::now();
                for k in 0..iters {
                    index
                        .set_all_positions(&mut scene, &flat[(k % 2) as usize])
                        .unwrap();
                    black_box(scene.update());
                }
                let d = t.elapsed();
                record(name, "scene_set_flat", d, iters, joints);
                d
            })
        });
        g.bench_function("paired", |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut done = 0;
                while done < iters {
                    let n = (iters - done).min(TURN);
                    let t = Instant::now();
                    for _ in 0..n {
                        robot
                            .forward_kinematics_into(black_box(&q), &mut out)
                            .unwrap();
                        black_box(&out);
                    }
                    let fk = t.elapsed();
                    let t = Instant::now();
                    for k in done..done + n {
                        index
                            .set_joint_positions(&mut scene, &bulk[(k % 2) as usize])
                            .unwrap();
                        black_box(scene.update());
                    }
                    let set = t.elapsed();
                    let t = Instant::now();
                    for k in done..done + n {
                        index
                            .set_all_positions(&mut scene, &flat[(k % 2) as usize])
                            .unwrap();
                        black_box(scene.update());
                    }
                    let set_flat = t.elapsed();
                    if n == TURN {
                        TURNS.with(|t| t.borrow_mut().push((name.to_owned(), [fk, set, set_flat])));
                    }
                    total += fk + set + set_flat;
                    done += n;
                }
                total
            })
        });
        if let Some((base, tip)) = ik {
            let chain = robot.chain_by_name(base, tip).unwrap();
            let tip_link = chain.tip();
            robot.set_positions(&q2).unwrap();
            let target = IkTarget::from_affine(robot.link_pose(tip_link));
            let start = config(&robot, 0.8);
            let opts = IkOptions::default();
            robot.set_positions(&start).unwrap();
            let r = robot.solve_ik(&chain, target, &opts).unwrap();
            assert!(r.converged, "{name}: {r:?}");
            g.bench_function("ik_pose", |b| {
                b.iter_custom(|iters| {
                    let t = Instant::now();
                    for _ in 0..iters {
                        robot.set_positions_unchecked(&start).unwrap();
                        black_box(robot.solve_ik(&chain, target, &opts).unwrap());
                    }
                    let d = t.elapsed();
                    record(name, "ik_pose", d, iters, joints);
                    d
                })
            });
        }
        g.finish();
        println!(
            "{name}: {n} links, {joints} movable joints, {} position values",
            robot.position_len()
        );
    }

    println!(
        "\n{:<8} {:<18} {:>12} {:>10} {:>11}",
        "robot", "case", "ns/call", "ns/joint", "× baseline"
    );
    RESULTS.with(|r| {
        let r = r.borrow();
        for (robot, case, d, iters, joints) in r.iter() {
            let ns = d.as_nanos() as f64 / *iters as f64;
            let base = r
                .iter()
                .find(|e| &e.0 == robot && e.1 == "baseline_loop")
                .map_or(f64::NAN, |e| e.2.as_nanos() as f64 / e.3 as f64);
            let fk = r
                .iter()
                .find(|e| &e.0 == robot && e.1 == "fk_all_links")
                .map_or(f64::NAN, |e| e.2.as_nanos() as f64 / e.3 as f64);
            let extra = match case.as_str() {
                "ik_pose" => format!("  ({:.0} solves/s)", 1e9 / ns),
                "scene_set_all" | "scene_set_flat" => format!("  ({:.2}× fk_all_links)", ns / fk),
                _ => String::new(),
            };
            println!(
                "{robot:<8} {case:<18} {ns:>12.1} {:>10.2} {:>11.2}{extra}",
                ns / *joints as f64,
                ns / base
            );
        }
    });
    println!(
        "\npaired turns ({TURN} calls of each case per turn): median ratio to fk_all_links \
         [quartiles]"
    );
    TURNS.with(|t| {
        let t = t.borrow();
        for (robot, _, _) in ROBOTS {
            let turns: Vec<&[Duration; 3]> =
                t.iter().filter(|e| e.0 == robot).map(|e| &e.1).collect();
            if turns.is_empty() {
                continue;
            }
            let ratio = |c: usize| -> Vec<f64> {
                turns
                    .iter()
                    .map(|d| d[c].as_secs_f64() / d[0].as_secs_f64())
                    .collect()
            };
            let (a25, a50, a75) = quartiles(&mut ratio(1));
            let (f25, f50, f75) = quartiles(&mut ratio(2));
            println!(
                "{robot:<8} scene_set_all {a50:.2}× [{a25:.2}, {a75:.2}]   \
                 scene_set_flat {f50:.2}× [{f25:.2}, {f75:.2}]   ({} turns)",
                turns.len()
            );
        }
    });
}

criterion_group!(benches, bench);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}
