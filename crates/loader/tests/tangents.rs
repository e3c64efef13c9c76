//! MikkTSpace tangents at load: a normal-mapped primitive without TANGENT (the
//! glTF-Asset-Generator's Node_NegativeScale_00, which has no NORMAL either) gets unit
//! tangents perpendicular to its (flat) normals with a handedness of ±1; the hand-computed
//! quads are in `src/tangents.rs`.

use armature_loader::{LoadOptions, load};
use armature_scenegraph::MeshRef;

#[test]
fn primitives_without_normals_get_tangents_from_their_flat_normals() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let path = root.join("glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_00.gltf");
    let l = load(&path, &LoadOptions::default()).unwrap();
    for (_, MeshRef(m)) in l.scene.iter::<MeshRef>() {
        for p in &l.scene.assets.meshes[*m].primitives {
            assert_eq!(p.tangents.len(), p.positions.len());
            for (t, n) in p.tangents.iter().zip(&p.normals) {
                // Unit, perpendicular to the normal, a handedness of ±1.
                assert!((t.truncate().length() - 1.0).abs() < 1e-4, "{t}");
                assert!(t.truncate().dot(*n).abs() < 1e-4, "{t} against {n}");
                assert_eq!(t.w.abs(), 1.0);
            }
        }
    }
    assert!(
        !l.warnings.iter().any(|w| w.contains("MikkTSpace")),
        "{:?}",
        l.warnings
    );
}
