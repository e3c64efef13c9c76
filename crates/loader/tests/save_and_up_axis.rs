//! `LoadOptions::y_up` through `load` (no URDF-specific call) and `save` (what
//! `armature convert` writes) as library calls.

use armature_loader::{Format, LoadOptions, SaveError, SaveOptions, load, save};
use glam::{Quat, Vec3};

const URDF: &str = r#"<robot name="r">
  <link name="base"/><link name="arm"/>
  <joint name="j" type="fixed"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 1"/></joint>
</robot>"#;

#[test]
fn y_up_turns_a_urdf_upright_through_load() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.urdf");
    std::fs::write(&path, URDF).unwrap();
    let raw = load(&path, &LoadOptions::default()).unwrap();
    let up = load(&path, &LoadOptions::default().with_y_up(true)).unwrap();
    let arm = |l: &armature_loader::Loaded| {
        let id = l.scene.find_by_name("arm").unwrap();
        Vec3::from(l.scene.world(id).unwrap().translation)
    };
    // z-up: the arm 1 m above the base along z; upright (Rx(−90°) on the root) along y.
    assert!(arm(&raw).abs_diff_eq(Vec3::Z, 1e-6), "{}", arm(&raw));
    assert!(arm(&up).abs_diff_eq(Vec3::Y, 1e-6), "{}", arm(&up));
    let base = up.scene.find_by_name("base").unwrap();
    let r = up.scene.local(base).unwrap().to_trs().1;
    assert!(r.abs_diff_eq(Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2), 1e-6));
}

#[test]
fn save_writes_gltf_and_ron_and_names_refused_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.urdf");
    std::fs::write(&path, URDF).unwrap();
    let mut loaded = load(&path, &LoadOptions::default().with_y_up(true)).unwrap();
    let glb = dir.path().join("r.glb");
    let warnings = save(&mut loaded, Some(&path), &glb, &SaveOptions::default()).unwrap();
    assert_eq!(
        warnings,
        [
            "1 joint is not written (glTF has no joints): each node keeps its joint's current pose as a fixed transform"
        ]
    );
    let back = load(&glb, &LoadOptions::default()).unwrap();
    assert_eq!(back.format, Format::Glb);
    let arm = back.scene.find_by_name("arm").unwrap();
    assert!(Vec3::from(back.scene.world(arm).unwrap().translation).abs_diff_eq(Vec3::Y, 1e-6));
    // glTF → RON beside it refers to the glb's meshes; the RON loads again.
    let ron = dir.path().join("r.ron");
    let mut from_glb = load(&glb, &LoadOptions::default()).unwrap();
    save(&mut from_glb, Some(&glb), &ron, &SaveOptions::default()).unwrap();
    let again = load(&ron, &LoadOptions::default()).unwrap();
    assert_eq!(again.scene.node_count(), back.scene.node_count());
    for (out, want) in [
        ("x", "give it an extension"),
        ("x.urdf", "writing URDF"),
        ("x.png", "\"png\""),
    ] {
        let e = save(
            &mut loaded,
            None,
            &dir.path().join(out),
            &SaveOptions::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains(want), "{out}: {e}");
        assert!(!matches!(e, SaveError::Gltf(_) | SaveError::Ron(_)));
    }
}
