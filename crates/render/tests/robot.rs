//! The lecture robot (the scene behind `armature::builtin::robot_scene`, read here from its
//! RON file because this crate cannot depend on the facade): golden images from the
//! default framing and from the scene's own camera, and animation uploads.

mod common;

use armature_render::{CameraSelector, RenderCamera, RendererOptions};
use armature_scenegraph::{MeshRef, Scene, Transform};
use glam::Quat;

fn robot() -> Scene {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes/robot.ron");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut scene = armature_loader::ron::from_str(&text, path.parent(), &Default::default())
        .expect("robot.ron loads")
        .scene;
    scene.update();
    scene
}

#[test]
fn robot_golden_from_the_default_camera_and_its_own() {
    let scene = robot();
    let Some(mut r) = common::software(192, 144, RendererOptions::default()) else {
        return;
    };
    let aspect = 192.0 / 144.0;
    let (img, stats) = r
        .render_with_stats(&scene, &RenderCamera::default_for(&scene, aspect))
        .unwrap();
    // Every drawable appears in exactly one draw group.
    let drawables = scene.iter::<MeshRef>().count();
    assert_eq!(stats.instances, drawables);
    assert!(stats.draw_calls <= drawables);
    common::check_golden("robot", &img);
    let own = RenderCamera::from_scene(&scene, &CameraSelector::Index(0)).unwrap();
    common::check_golden("robot_camera", &r.render(&scene, &own).unwrap());
}

#[test]
fn moving_a_joint_moves_only_its_subtree_in_the_image() {
    let mut scene = robot();
    let Some(mut r) = common::software(96, 72, common::exact()) else {
        return;
    };
    let camera = RenderCamera::default_for(&scene, 96.0 / 72.0);
    let before = r.render(&scene, &camera).unwrap();
    let arm = scene
        .find_by_name("upper_arm")
        .expect("the robot has an upper_arm");
    let local = scene.local(arm).unwrap().to_affine();
    scene
        .set_local(
            arm,
            Transform::Matrix(local * glam::Affine3A::from_quat(Quat::from_rotation_y(1.2))),
        )
        .unwrap();
    scene.update();
    let subtree = scene.pre_order(arm).unwrap().count();
    let (after, stats) = r.render_with_stats(&scene, &camera).unwrap();
    assert_eq!(stats.uploaded_bytes, subtree as u64 * 96);
    assert!(!stats.regrouped);
    let changed = common::differing_fraction(&before, &after, 8);
    assert!(
        changed > 0.0005 && changed < 0.2,
        "{:.3} % changed",
        changed * 100.0
    );
}
