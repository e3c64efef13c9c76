//! A 7-joint arm (shoulder, elbow and wrist like a Franka Panda or KUKA iiwa: axes z y z
//! y z y z) reaching a sequence of targets by damped-least-squares inverse kinematics,
//! then the same targets with cyclic coordinate descent, position only.
//!
//! Run: `cargo run --example ik`

use armature::kinematics::{IkOptions, IkTarget, Joint, KinematicsError, Robot};
use armature::scenegraph::glam::{Quat, Vec3};
use armature::scenegraph::{Scene, Transform};

fn main() -> Result<(), KinematicsError> {
    let mut scene = Scene::new();
    let base = scene.spawn_named("base", None, Transform::IDENTITY)?;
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
    for (i, (axis, up)) in axes.into_iter().zip(offsets).enumerate() {
        let link =
            scene.spawn_named(format!("link{}", i + 1), Some(parent), Transform::IDENTITY)?;
        let limit = if axis == Vec3::Y { 2.0 } else { 2.9 };
        scene.insert(
            link,
            Joint::revolute(format!("joint{}", i + 1), axis, -limit, limit)?
                .with_origin(Transform::from_translation(Vec3::Z * up))?,
        )?;
        parent = link;
    }
    scene.spawn_named(
        "tool",
        Some(parent),
        Transform::from_translation(Vec3::Z * 0.1),
    )?;

    let mut robot = Robot::from_scene(&scene, base)?;
    let chain = robot.chain_by_name("base", "tool")?;
    println!(
        "{} links, {} joints, reach ≈ 1.13",
        robot.links().len(),
        robot.joints().len()
    );
    let options = IkOptions {
        orientation_weight: 0.5,
        ..IkOptions::default()
    };
    let down = Quat::from_rotation_x(std::f32::consts::PI);
    let targets = [
        IkTarget::Position(Vec3::new(0.5, 0.0, 0.5)),
        IkTarget::Pose {
            position: Vec3::new(0.4, 0.3, 0.3),
            rotation: down,
        },
        IkTarget::Pose {
            position: Vec3::new(-0.3, 0.4, 0.6),
            rotation: Quat::from_rotation_y(1.2),
        },
        IkTarget::Position(Vec3::new(0.0, -0.6, 0.2)),
        IkTarget::Position(Vec3::new(2.0, 0.0, 0.5)), // out of reach
    ];
    // Each solve starts from a "ready" pose with the elbow bent (away from the
    // stretched-out singularity), as robot controllers usually do.
    let ready = [0.0, 0.4, 0.0, 1.2, 0.0, 0.8, 0.0];
    for (i, target) in targets.iter().enumerate() {
        robot.set_positions(&ready)?;
        let r = robot.solve_ik(&chain, *target, &options)?;
        let tip = robot.link_pose(chain.tip()).translation;
        println!(
            "target {i}: {:<9} after {:3} iterations: position error {:.2e}, orientation error {:.2e}, tool at ({:.3}, {:.3}, {:.3})",
            if r.converged {
                "reached"
            } else {
                "NOT reached"
            },
            r.iterations,
            r.position_error,
            r.orientation_error,
            tip.x,
            tip.y,
            tip.z
        );
    }
    println!("\ncyclic coordinate descent (position only):");
    for (i, target) in targets.iter().enumerate() {
        robot.set_positions(&ready)?;
        let p = match *target {
            IkTarget::Position(p) | IkTarget::Pose { position: p, .. } => p,
        };
        let r = robot.solve_ccd(
            &chain,
            p,
            &IkOptions {
                max_iterations: 500,
                ..options
            },
        )?;
        println!(
            "target {i}: {:<9} after {:3} sweeps: position error {:.2e}",
            if r.converged {
                "reached"
            } else {
                "NOT reached"
            },
            r.iterations,
            r.position_error
        );
    }
    // Write the final positions into the scene.
    robot.apply(&mut scene)?;
    scene.update();
    Ok(())
}
