//! The lecture's two-armed robot: a base at Translate(5, 0, 0) with a left arm rotated by
//! +75° and a right arm by −75° about y, relative to the base.
//!
//! The lecture's first attempt multiplies the transformations one after the other on a
//! single current matrix:
//!
//! ```text
//! Translate(5,0,0); draw base; Rotate(75, 0,1,0); draw left arm; Rotate(-75, 0,1,0); draw right arm
//! ```
//!
//! so the right arm's rotation is applied on top of the left arm's: it ends up rotated by
//! 75° − 75° = 0° relative to the base instead of −75°. The fix is a matrix stack (save
//! the base's matrix, restore it before the right arm), which is exactly what a scene
//! graph does: each arm is a child of the base. This example computes both and asserts
//! that they differ exactly as the lecture says.
//!
//! Run: `cargo run --example two_arms`

use std::path::Path;

use armature::scenegraph::glam::{Affine3A, Vec3};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/two_arm_robot.ron");
    let scene = armature::loader::ron::load(&path, &Default::default())?.scene;
    let world = |name: &str| -> Result<Affine3A, Box<dyn std::error::Error>> {
        let id = scene
            .find_by_name(name)
            .ok_or(format!("no node {name:?}"))?;
        Ok(scene.world(id)?)
    };

    // The wrong first attempt: one current matrix, transformations accumulate.
    let deg = |d: f32| d.to_radians();
    let mut m = Affine3A::IDENTITY;
    m *= Affine3A::from_translation(Vec3::new(5.0, 0.0, 0.0));
    let wrong_base = m;
    m *= Affine3A::from_rotation_y(deg(75.0));
    let wrong_left = m;
    m *= Affine3A::from_rotation_y(deg(-75.0));
    let wrong_right = m;

    // The matrix-stack solution, as the scene graph computes it (the arms' mounts, without
    // the 10 units up to the top of the base that both share).
    let base = world("base")?;
    let top = base * Affine3A::from_translation(Vec3::Y * 10.0);
    let left = base * top.inverse() * world("left_upper_arm")?;
    let right = base * top.inverse() * world("right_upper_arm")?;

    let angle_y = |m: &Affine3A| (-m.matrix3.x_axis.z).atan2(m.matrix3.x_axis.x).to_degrees();
    println!("                    rotation about y relative to the world");
    println!("                    wrong first attempt   scene graph (matrix stack)");
    println!(
        "base                {:>10.1}°           {:>10.1}°",
        angle_y(&wrong_base),
        angle_y(&base)
    );
    println!(
        "left arm            {:>10.1}°           {:>10.1}°",
        angle_y(&wrong_left),
        angle_y(&left)
    );
    println!(
        "right arm           {:>10.1}°           {:>10.1}°",
        angle_y(&wrong_right),
        angle_y(&right)
    );

    // Both agree on the base and the left arm …
    assert!(wrong_base.abs_diff_eq(base, 1e-5));
    assert!(wrong_left.abs_diff_eq(left, 1e-5));
    // … but the first attempt rotates the right arm relative to the LEFT arm: 75° − 75° =
    // 0° relative to the base, where the scene graph has −75°.
    assert!(wrong_right.abs_diff_eq(wrong_left * Affine3A::from_rotation_y(deg(-75.0)), 1e-5));
    assert!(
        wrong_right.abs_diff_eq(base, 1e-5),
        "the wrong right arm is not rotated at all"
    );
    assert!(right.abs_diff_eq(base * Affine3A::from_rotation_y(deg(-75.0)), 1e-5));
    // The difference is exactly the left arm's 75°.
    assert!(wrong_right.abs_diff_eq(right * Affine3A::from_rotation_y(deg(75.0)), 1e-5));
    println!(
        "\nthe first attempt's right arm is off by exactly +75°: the left arm's rotation leaked into it"
    );

    // Where the hands end up (each arm: 10 up, 5 up, 4 along the lower arm's x).
    for side in ["left", "right"] {
        let p = world(&format!("{side}_hand"))?.translation;
        println!("{side} hand at ({:.3}, {:.3}, {:.3})", p.x, p.y, p.z);
    }
    Ok(())
}
