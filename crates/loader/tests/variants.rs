//! KHR_materials_variants: the variants are listed, `apply_variant` (and
//! `LoadOptions::variant`) switches each primitive to the material its mapping names and
//! back, an unknown name is a typed error that leaves the scene as it was, and mappings
//! naming what the file lacks are warnings.

use armature_loader::inspect::Inspection;
use armature_loader::{LoadError, LoadOptions, Loaded, load_bytes};
use armature_scenegraph::MeshRef;

/// Two triangles (two primitives of one mesh) and three materials; variant "red" maps
/// primitive 0 to material 1, variant "blue" maps both primitives to material 2;
/// primitive 1's default is material 0, primitive 0 has no default material.
const FILE: &str = r#"{
  "asset": {"version": "2.0"},
  "extensionsUsed": ["KHR_materials_variants"],
  "extensions": {"KHR_materials_variants": {"variants": [{"name": "red"}, {"name": "blue"}]}},
  "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],
  "materials": [{"name": "plain"}, {"name": "red"}, {"name": "blue"}],
  "meshes": [{"primitives": [
    {"attributes": {"POSITION": 0},
     "extensions": {"KHR_materials_variants": {"mappings": [
       {"material": 1, "variants": [0]}, {"material": 2, "variants": [1]}]}}},
    {"attributes": {"POSITION": 0}, "material": 0,
     "extensions": {"KHR_materials_variants": {"mappings": [
       {"material": 2, "variants": [1]}, {"material": 7, "variants": [0]},
       {"material": 1, "variants": [5]}]}}}
  ]}],
  "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]}]
}"#;

fn loaded(opts: &LoadOptions) -> Result<Loaded, LoadError> {
    load_bytes(FILE.as_bytes(), opts)
}

/// The material names of the mesh's two primitives.
fn materials(l: &Loaded) -> Vec<Option<String>> {
    let (_, MeshRef(mesh)) = l.scene.iter::<MeshRef>().next().unwrap();
    l.scene.assets.meshes[*mesh]
        .primitives
        .iter()
        .map(|p| {
            p.material
                .map(|m| l.scene.assets.materials[m].name.clone().unwrap())
        })
        .collect()
}

#[test]
fn variants_switch_materials_and_back() {
    let mut l = loaded(&LoadOptions::default()).unwrap();
    assert_eq!(l.variant_names(), ["red", "blue"]);
    let plain = vec![None, Some("plain".to_owned())];
    assert_eq!(materials(&l), plain);
    l.apply_variant(Some("red")).unwrap();
    assert_eq!(
        materials(&l),
        [Some("red".to_owned()), Some("plain".to_owned())]
    );
    l.apply_variant(Some("blue")).unwrap();
    assert_eq!(
        materials(&l),
        [Some("blue".to_owned()), Some("blue".to_owned())]
    );
    l.apply_variant(None).unwrap();
    assert_eq!(materials(&l), plain);
    // The two bad mappings of primitive 1 were warnings; "red" leaves it at its default.
    let bad: Vec<&String> = l
        .warnings
        .iter()
        .filter(|w| w.contains("KHR_materials_variants"))
        .collect();
    assert_eq!(bad.len(), 2, "{:?}", l.warnings);
    assert!(bad[0].contains("names no material") && bad[1].contains("variant 5"));
}

#[test]
fn an_unknown_variant_is_an_error_and_changes_nothing() {
    let mut l = loaded(&LoadOptions::default()).unwrap();
    l.apply_variant(Some("blue")).unwrap();
    let e = l.apply_variant(Some("green")).unwrap_err();
    assert_eq!(
        e.to_string(),
        r#"no material variant "green": its variants are "red", "blue""#
    );
    assert_eq!(
        materials(&l),
        [Some("blue".to_owned()), Some("blue".to_owned())]
    );
    let opts = LoadOptions {
        variant: Some("green".into()),
        ..LoadOptions::default()
    };
    assert!(matches!(
        loaded(&opts),
        Err(LoadError::NoSuchVariant { .. })
    ));
}

#[test]
fn load_options_and_inspect() {
    let opts = LoadOptions {
        variant: Some("red".into()),
        ..LoadOptions::default()
    };
    let l = loaded(&opts).unwrap();
    assert_eq!(materials(&l)[0].as_deref(), Some("red"));
    let d = Inspection::new("v.gltf", &l).to_json();
    assert_eq!(
        d["variants"],
        serde_json::json!([{"name": "red", "active": true}, {"name": "blue", "active": false}])
    );
    assert_eq!(d["extensions_used"][0]["status"], "read");
    let text = Inspection::new("v.gltf", &l).to_tree();
    assert!(
        text.contains("material variants: \"red\" (shown), \"blue\"\n"),
        "{text}"
    );
}
