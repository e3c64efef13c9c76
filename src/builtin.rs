//! Built-in scenes, ready to render or inspect without a file.

use armature_scenegraph::Scene;

/// The RON text of the built-in robot (`examples/scenes/robot.ron`), embedded.
pub const ROBOT_RON: &str = include_str!("../examples/scenes/robot.ron");

/// The built-in robot — a base of height 10, an upper arm of length 5 rotated by
/// α = 30° about y, a lower arm rotated by β = −45° about x, and a hand — with visible
/// primitive geometry and materials, a floor, a sun light and a camera. Joints `alpha`
/// and `beta` move the arms ([`armature_kinematics`]). Already propagated.
///
/// ```
/// let scene = armature::builtin::robot_scene();
/// let hand = scene.find_by_name("hand").unwrap();
/// assert!((scene.world(hand).unwrap().translation.y - 15.0).abs() < 1e-5);
/// ```
pub fn robot_scene() -> Scene {
    // The embedded file is checked by this crate's tests, so it always loads.
    armature_loader::ron::from_str(ROBOT_RON, None, &Default::default())
        .expect("the embedded robot.ron is valid (tested)")
        .scene
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_builtin_robot_has_geometry_materials_camera_and_light() {
        let s = super::robot_scene();
        let meshes = s.iter::<armature_scenegraph::MeshRef>().count();
        assert_eq!(
            meshes, 7,
            "base, two arm segments, shoulder, elbow, hand, floor"
        );
        assert!(s.iter::<armature_scenegraph::Camera>().count() == 1);
        assert!(s.iter::<armature_scenegraph::Light>().count() == 1);
        for (_, m) in s.iter::<armature_scenegraph::MeshRef>() {
            assert!(s.assets.meshes[m.0].primitives[0].material.is_some());
        }
    }
}
