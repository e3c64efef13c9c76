//! The lecture robot built in code with joints: a base of height 10, an upper arm of
//! length 5 turning by α about y, a lower arm turning by β about x, a hand 4 along the
//! lower arm. Sweeps both joints and prints the hand's world position per step, checked
//! against the closed form `(4 cos α, 15, −4 sin α)` (β turns the hand about its own
//! axis, so it changes the orientation but not the position).
//!
//! Run: `cargo run --example robot_arm`

use armature::kinematics::{Joint, KinematicsError, Robot};
use armature::scenegraph::glam::Vec3;
use armature::scenegraph::{Scene, Transform};

fn main() -> Result<(), KinematicsError> {
    let mut scene = Scene::new();
    let base = scene.spawn_named("base", None, Transform::IDENTITY)?;
    let upper = scene.spawn_named("upper_arm", Some(base), Transform::IDENTITY)?;
    scene.insert(
        upper,
        Joint::revolute("alpha", Vec3::Y, -180f32.to_radians(), 180f32.to_radians())?
            .with_origin(Transform::from_translation(Vec3::new(0.0, 10.0, 0.0)))?,
    )?;
    let lower = scene.spawn_named("lower_arm", Some(upper), Transform::IDENTITY)?;
    scene.insert(
        lower,
        Joint::revolute("beta", Vec3::X, -120f32.to_radians(), 120f32.to_radians())?
            .with_origin(Transform::from_translation(Vec3::new(0.0, 5.0, 0.0)))?,
    )?;
    let hand = scene.spawn_named(
        "hand",
        Some(lower),
        Transform::from_translation(Vec3::new(4.0, 0.0, 0.0)),
    )?;

    let mut robot = Robot::from_scene(&scene, base)?;
    let h = robot.link("hand").expect("the hand is a link");
    println!(
        "{:>8} {:>8}   hand world position (x, y, z)   hand +y axis",
        "α [°]", "β [°]"
    );
    for step in 0..=8 {
        let alpha = -90.0 + 22.5 * step as f32;
        let beta = -90.0 + 22.5 * step as f32;
        robot.set_positions(&[alpha.to_radians(), beta.to_radians()])?;
        // Fresh forward kinematics of one link: no scene update needed.
        let pose = robot.link_pose(h);
        let p = Vec3::from(pose.translation);
        let a = alpha.to_radians();
        let expected = Vec3::new(4.0 * a.cos(), 15.0, -4.0 * a.sin());
        assert!(p.abs_diff_eq(expected, 1e-4), "{p} != {expected}");
        let up = Vec3::from(pose.matrix3.y_axis);
        println!(
            "{alpha:8.1} {beta:8.1}   ({:7.3}, {:7.3}, {:7.3})   ({:6.3}, {:6.3}, {:6.3})",
            p.x, p.y, p.z, up.x, up.y, up.z
        );
    }
    // The same pose through the scene graph.
    robot.apply(&mut scene)?;
    scene.update();
    assert!(scene.world(hand)?.abs_diff_eq(robot.link_pose(h), 1e-5));
    println!("\nscene graph after the sweep:\n{scene}");
    Ok(())
}
