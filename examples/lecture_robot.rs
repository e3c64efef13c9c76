//! The lecture's robot built in code: a base of height 10, an upper arm of length 5
//! rotated by α about y, a lower arm rotated by β about x, and a hand. Prints the tree
//! and every node's world matrix after propagation.
//!
//! Run: `cargo run --example lecture_robot [ALPHA_DEG BETA_DEG]`

use armature::scenegraph::glam::{Quat, Vec3};
use armature::scenegraph::{Scene, SceneError, Transform};

fn main() -> Result<(), SceneError> {
    let mut args = std::env::args().skip(1).map(|a| a.parse::<f32>());
    let alpha = args.next().and_then(Result::ok).unwrap_or(30.0);
    let beta = args.next().and_then(Result::ok).unwrap_or(45.0);

    let mut scene = Scene::new();
    let base = scene.spawn_named("base", None, Transform::IDENTITY)?;
    let upper = scene.spawn_named(
        "upper_arm",
        Some(base),
        Transform::from_trs(
            Vec3::new(0.0, 10.0, 0.0),
            Quat::from_rotation_y(alpha.to_radians()),
            Vec3::ONE,
        ),
    )?;
    let lower = scene.spawn_named(
        "lower_arm",
        Some(upper),
        Transform::from_trs(
            Vec3::new(0.0, 5.0, 0.0),
            Quat::from_rotation_x(beta.to_radians()),
            Vec3::ONE,
        ),
    )?;
    scene.spawn_named(
        "hand",
        Some(lower),
        Transform::from_translation(Vec3::new(4.0, 0.0, 0.0)),
    )?;
    scene.update();

    println!("lecture robot, α = {alpha}°, β = {beta}°\n");
    print!("{scene}");
    println!("\nworld matrices (rows):");
    for id in scene.iter_pre_order() {
        let m = armature::scenegraph::glam::Mat4::from(scene.world(id)?);
        println!("{}:", scene.path_of(id)?);
        for r in 0..4 {
            let row = m.row(r);
            println!(
                "  [{:9.4} {:9.4} {:9.4} {:9.4}]",
                row.x, row.y, row.z, row.w
            );
        }
    }
    Ok(())
}
