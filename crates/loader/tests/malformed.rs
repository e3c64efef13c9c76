//! The malformed-input corpus: each kind of broken file gives its own typed error.

use armature_loader::{Limits, LoadError, LoadOptions, load_bytes};
use base64::Engine;
use serde_json::{Value, json};

fn b64(bytes: &[u8]) -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

/// A valid document: one indexed triangle (positions then u16 indices) in a data URI.
fn base() -> Value {
    let mut bin: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bin.extend([0u16, 1, 2, 0].iter().flat_map(|i| i.to_le_bytes()));
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "children": [1]}, {"name": "child"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ],
        "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 8}],
        "buffers": [{"byteLength": 44, "uri": b64(&bin)}]
    })
}

fn load_json(v: &Value) -> Result<armature_loader::Loaded, LoadError> {
    load_bytes(v.to_string().as_bytes(), &LoadOptions::default())
}

fn with(f: impl FnOnce(&mut Value)) -> Result<armature_loader::Loaded, LoadError> {
    let mut v = base();
    f(&mut v);
    load_json(&v)
}

#[test]
fn the_base_document_is_valid() {
    let l = load_json(&base()).unwrap();
    assert_eq!(l.scene.node_count(), 2);
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
}

#[test]
fn random_bytes_and_wrong_magic_are_not_gltf() {
    for bytes in [
        &b""[..],
        b"\x00\x01\x02\x03garbage",
        b"glTf\x02\x00\x00\x00",
        b"PK\x03\x04",
        b"   ",
        b"[1,2,3]",
    ] {
        match load_bytes(bytes, &LoadOptions::default()) {
            Err(LoadError::NotGltf { .. }) => {}
            other => panic!("{bytes:?}: {other:?}"),
        }
    }
    assert!(matches!(
        load_bytes(br#"{"foo": 1}"#, &LoadOptions::default()),
        Err(LoadError::NotGltf { .. })
    ));
    let pretty = b"{\n  \"scenes\": [],\n  \"nodes\": []\n}\n";
    assert!(matches!(
        load_bytes(pretty, &LoadOptions::default()),
        Err(LoadError::NotGltf { .. })
    ));
}

#[test]
fn bad_json_reports_line_and_column() {
    match load_bytes(
        b"{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [,]\n}",
        &LoadOptions::default(),
    ) {
        Err(LoadError::Json { line, column, .. }) => assert_eq!((line, column), (3, 13)),
        other => panic!("{other:?}"),
    }
    match load_bytes(
        b"{\"asset\": {\"version\": \"2.0\"}",
        &LoadOptions::default(),
    ) {
        Err(e @ LoadError::Json { .. }) => assert!(e.to_string().contains("line 1"), "{e}"),
        other => panic!("{other:?}"),
    }
    // Wrong types are schema errors with a position too.
    assert!(matches!(
        with(|v| v["nodes"][0]["translation"] = json!("up")),
        Err(LoadError::Json { .. })
    ));
}

#[test]
fn version_and_required_extensions_are_checked() {
    assert!(matches!(
        with(|v| v["asset"]["version"] = json!("1.0")),
        Err(LoadError::UnsupportedVersion { .. })
    ));
    // (KHR_draco_mesh_compression, which this test used, is read now: issue 25.)
    match with(|v| v["extensionsRequired"] = json!(["EXT_not_an_extension"])) {
        Err(LoadError::UnsupportedExtension { extension, reason }) => {
            assert_eq!(extension, "EXT_not_an_extension");
            assert!(!reason.is_empty());
        }
        other => panic!("{other:?}"),
    }
    let l = with(|v| v["extensionsUsed"] = json!(["EXT_unknown"])).unwrap();
    assert!(l.warnings.iter().any(|w| w.contains("EXT_unknown")));
}

#[test]
fn out_of_range_indices_name_their_json_path() {
    match with(|v| v["nodes"][0]["mesh"] = json!(7)) {
        Err(LoadError::IndexOutOfRange { path }) => assert_eq!(path, "nodes[0].mesh"),
        other => panic!("{other:?}"),
    }
    match with(|v| v["nodes"][0]["children"] = json!([9])) {
        Err(LoadError::IndexOutOfRange { path }) => {
            assert!(path.starts_with("nodes[0].children"), "{path}")
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        with(|v| v["scene"] = json!(3)),
        Err(LoadError::IndexOutOfRange { .. })
    ));
    assert!(matches!(
        with(|v| v["bufferViews"][0]["buffer"] = json!(1)),
        Err(LoadError::IndexOutOfRange { .. })
    ));
}

#[test]
fn vertex_indices_past_the_vertices_are_rejected() {
    let mut v = base();
    let mut bin: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bin.extend([0u16, 1, 3, 0].iter().flat_map(|i| i.to_le_bytes()));
    v["buffers"][0]["uri"] = json!(b64(&bin));
    match load_json(&v) {
        Err(LoadError::VertexIndexOutOfRange {
            index,
            at,
            vertices,
            ..
        }) => assert_eq!((index, at, vertices), (3, 2, 3)),
        other => panic!("{other:?}"),
    }
}

#[test]
fn cycles_and_two_parents_are_rejected() {
    match with(|v| v["nodes"] = json!([{"children": [1]}, {"children": [2]}, {"children": [1]}])) {
        Err(LoadError::TwoParents {
            node,
            first,
            second,
        }) => assert_eq!((node, first, second), (1, 0, 2)),
        other => panic!("{other:?}"),
    }
    match with(|v| {
        v["nodes"] = json!([{}, {"children": [2]}, {"children": [1]}]);
    }) {
        Err(LoadError::Cycle { node }) => assert!(node == 1 || node == 2),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        with(|v| v["nodes"] = json!([{"children": [0]}])),
        Err(LoadError::Cycle { node: 0 })
    ));
    assert!(matches!(
        with(|v| v["nodes"] = json!([{"children": [1, 1]}, {}])),
        Err(LoadError::TwoParents {
            node: 1,
            first: 0,
            second: 0
        })
    ));
    // A scene root must be a root, listed once.
    assert!(matches!(
        with(|v| v["scenes"][0]["nodes"] = json!([1])),
        Err(LoadError::BadSceneRoot { node: 1, .. })
    ));
    assert!(matches!(
        with(|v| v["scenes"][0]["nodes"] = json!([0, 0])),
        Err(LoadError::BadSceneRoot { node: 0, .. })
    ));
}

#[test]
fn unusable_transforms_are_rejected() {
    assert!(matches!(
        with(|v| v["nodes"][1]["rotation"] = json!([0, 0, 0, 0])),
        Err(LoadError::InvalidTransform { node: 1, .. })
    ));
    assert!(matches!(
        with(
            |v| v["nodes"][1]["matrix"] = json!([1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])
        ),
        Err(LoadError::InvalidTransform { node: 1, .. })
    ));
    // The scene graph's refusal of the projective matrix is kept as the source.
    let e = with(|v| {
        v["nodes"][1]["matrix"] = json!([1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])
    })
    .unwrap_err();
    let source = std::error::Error::source(&e)
        .and_then(|s| s.downcast_ref::<armature_scenegraph::SceneError>());
    assert!(
        matches!(
            source,
            Some(armature_scenegraph::SceneError::InvalidTransform { .. })
        ),
        "{e:?}"
    );
    // A slightly denormalised quaternion is renormalised with a warning.
    let l = with(|v| v["nodes"][1]["rotation"] = json!([0, 0, 0, 2])).unwrap();
    assert!(l.warnings.iter().any(|w| w.contains("normalised")));
}

#[test]
fn buffers_shorter_than_declared_and_views_past_the_end() {
    match with(|v| v["buffers"][0]["byteLength"] = json!(100)) {
        Err(LoadError::BufferTooShort {
            buffer: 0,
            declared: 100,
            available: 44,
        }) => {}
        other => panic!("{other:?}"),
    }
    match with(|v| v["bufferViews"][1]["byteOffset"] = json!(40)) {
        Err(LoadError::OutOfBounds {
            what,
            end: 48,
            len: 44,
            ..
        }) => assert_eq!(what, "bufferViews[1]"),
        other => panic!("{other:?}"),
    }
    // A huge declared accessor count is checked against the data, not allocated.
    match with(|v| v["accessors"][0]["count"] = json!(4_000_000_000u64)) {
        Err(LoadError::OutOfBounds { what, .. }) => {
            assert!(what.starts_with("accessors[0]"), "{what}")
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        with(|v| v["bufferViews"][0]["byteStride"] = json!(8)),
        Err(LoadError::BadAccessor { accessor: 0, .. })
    ));
    // An accessor without a buffer view is zeros; a huge one would be allocated from
    // nothing, so it is bounded by the buffer limit.
    let r = with(|v| {
        v["accessors"][0] = json!({"componentType": 5126, "count": 1_000_000_000u64, "type": "VEC3",
            "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5123}, "values": {"bufferView": 0}}});
    });
    assert!(matches!(r, Err(LoadError::LimitExceeded { .. })), "{r:?}");
}

#[test]
fn sparse_indices_out_of_range_are_rejected() {
    let mut v = base();
    let mut bin: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bin.extend([0u16, 1, 2, 0].iter().flat_map(|i| i.to_le_bytes()));
    bin.extend([5u16, 0].iter().flat_map(|i| i.to_le_bytes()));
    bin.extend([9f32, 9., 9.].iter().flat_map(|f| f.to_le_bytes()));
    v["buffers"][0] = json!({"byteLength": bin.len(), "uri": b64(&bin)});
    v["bufferViews"].as_array_mut().unwrap().extend([
        json!({"buffer": 0, "byteOffset": 44, "byteLength": 4}),
        json!({"buffer": 0, "byteOffset": 48, "byteLength": 12}),
    ]);
    v["accessors"][0]["sparse"] = json!({"count": 1, "indices": {"bufferView": 2, "componentType": 5123}, "values": {"bufferView": 3}});
    match load_json(&v) {
        Err(LoadError::BadAccessor {
            accessor: 0,
            reason,
            ..
        }) => assert!(reason.contains("sparse index 5"), "{reason}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn truncated_and_inconsistent_glb() {
    let json = base().to_string();
    let good = armature_loader::gltf::build_glb(json.as_bytes(), None).unwrap();
    assert!(load_bytes(&good, &LoadOptions::default()).is_ok());
    for n in [4, 11, 12, 19, good.len() - 1] {
        match load_bytes(&good[..n], &LoadOptions::default()) {
            Err(LoadError::Glb { .. }) => {}
            other => panic!("truncated to {n}: {other:?}"),
        }
    }
    // Declared total length larger than the data.
    let mut bad = good.clone();
    bad[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(
        load_bytes(&bad, &LoadOptions::default()),
        Err(LoadError::Glb { .. })
    ));
    // Chunk length larger than the file.
    let mut bad = good.clone();
    bad[12..16].copy_from_slice(&0x7fff_ffffu32.to_le_bytes());
    assert!(matches!(
        load_bytes(&bad, &LoadOptions::default()),
        Err(LoadError::Glb { .. })
    ));
    // Version 1 container.
    let mut bad = good;
    bad[4] = 1;
    assert!(matches!(
        load_bytes(&bad, &LoadOptions::default()),
        Err(LoadError::UnsupportedVersion { .. })
    ));
    // A buffer naming the BIN chunk of a .glb without one.
    let mut v = base();
    v["buffers"][0] = json!({"byteLength": 44});
    let glb = armature_loader::gltf::build_glb(v.to_string().as_bytes(), None).unwrap();
    assert!(matches!(
        load_bytes(&glb, &LoadOptions::default()),
        Err(LoadError::BufferTooShort { available: 0, .. })
    ));
}

#[test]
fn size_limits_reject_before_allocating() {
    let small = |f: fn(&mut Limits)| {
        let mut o = LoadOptions::default();
        f(&mut o.limits);
        o
    };
    let text = base().to_string();
    let bytes = text.as_bytes();
    type Shrink = fn(&mut Limits);
    let cases: [(Shrink, &str); 4] = [
        (|l| l.max_nodes = 1, "node count"),
        (|l| l.max_buffer_bytes = 43, "buffer 0"),
        (|l| l.max_total_buffer_bytes = 43, "buffers together"),
        (|l| l.max_file_bytes = 100, "the file"),
    ];
    for (f, what) in cases {
        match load_bytes(bytes, &small(f)) {
            Err(e @ LoadError::LimitExceeded { .. }) => {
                assert!(e.to_string().contains(what), "{e}")
            }
            other => panic!("{what}: {other:?}"),
        }
    }
    // A buffer declaring 1 TB is refused by the default limits without reading anything.
    match with(|v| v["buffers"][0]["byteLength"] = json!(1u64 << 40)) {
        Err(LoadError::LimitExceeded { size, .. }) => assert_eq!(size, 1 << 40),
        other => panic!("{other:?}"),
    }
}

#[test]
fn image_dimensions_are_checked_before_decoding() {
    let mut png = Vec::new();
    let img = image::RgbaImage::from_pixel(64, 32, image::Rgba([255, 0, 0, 255]));
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let doc = {
        let mut v = base();
        v["images"] = json!([{"uri": format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(&png))}]);
        v["textures"] = json!([{"source": 0}]);
        v["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
        v["meshes"][0]["primitives"][0]["material"] = json!(0);
        v.to_string()
    };
    let l = load_bytes(doc.as_bytes(), &LoadOptions::default()).unwrap();
    let t = &l.scene.assets.textures[l.textures[0].unwrap()];
    assert_eq!(
        (t.width, t.height, &t.rgba8[..4]),
        (64, 32, &[255u8, 0, 0, 255][..])
    );
    let mut o = LoadOptions::default();
    o.limits.max_image_dimension = 63;
    assert!(matches!(
        load_bytes(doc.as_bytes(), &o),
        Err(LoadError::LimitExceeded { size: 64, .. })
    ));
    let mut o = LoadOptions::default();
    o.limits.max_image_pixels = 2047;
    assert!(matches!(
        load_bytes(doc.as_bytes(), &o),
        Err(LoadError::LimitExceeded { size: 2048, .. })
    ));
    // skip_images: no decoding at all.
    let o = LoadOptions {
        skip_images: true,
        ..Default::default()
    };
    assert_eq!(
        load_bytes(doc.as_bytes(), &o)
            .unwrap()
            .scene
            .assets
            .textures
            .len(),
        0
    );
}

#[test]
fn attribute_lengths_must_agree() {
    let r = with(|v| {
        v["accessors"]
            .as_array_mut()
            .unwrap()
            .push(json!({"bufferView": 0, "componentType": 5126, "count": 2, "type": "VEC3"}));
        v["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = json!(2);
    });
    match r {
        Err(LoadError::BadPrimitive { reason, .. }) => {
            assert!(reason.contains("NORMAL has 2"), "{reason}")
        }
        other => panic!("{other:?}"),
    }
    // Wrong accessor type for an attribute.
    let r = with(|v| v["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(0));
    assert!(
        matches!(r, Err(LoadError::BadAccessor { accessor: 0, .. })),
        "{r:?}"
    );
}

/// Regressions found by the fuzz tests: the `gltf` crate panics on these unless the
/// loader checks them first.
#[test]
fn indices_the_gltf_crate_does_not_validate() {
    match with(|v| v["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(5126)) {
        Err(LoadError::IndexOutOfRange { path }) => {
            assert_eq!(path, "meshes[0].primitives[0].attributes[\"POSITION\"]")
        }
        other => panic!("{other:?}"),
    }
    let anim = |node: u64, path: &str| {
        let path = path.to_owned();
        with(move |v| {
            v["accessors"].as_array_mut().unwrap().push(
                json!({"bufferView": 1, "componentType": 5126, "count": 1, "type": "SCALAR"}),
            );
            v["animations"] = json!([{"channels": [{"sampler": 0, "target": {"node": node, "path": path}}],
                "samplers": [{"input": 2, "output": 2}]}]);
        })
    };
    match anim(9, "scale") {
        Err(LoadError::IndexOutOfRange { path }) => {
            assert_eq!(path, "animations[0].channels[0].target.node")
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(anim(1, "colour"), Err(LoadError::Invalid { .. })));
    let r = with(|v| {
        v["cameras"] = json!([{"type": "orthographic", "perspective": {"yfov": 1, "znear": 0.1}}])
    });
    assert!(
        matches!(r, Err(LoadError::Invalid { ref path, .. }) if path == "cameras[0]"),
        "{r:?}"
    );
    for img in [
        json!({}),
        json!({"bufferView": 0}),
        json!({"bufferView": 0, "uri": "a.png", "mimeType": "image/png"}),
    ] {
        let r = with(|v| v["images"] = json!([img]));
        assert!(
            matches!(r, Err(LoadError::Invalid { ref path, .. }) if path == "images[0]"),
            "{r:?}"
        );
    }
}

#[test]
fn unusable_cameras_and_lights_are_warnings_and_the_node_has_none() {
    // The same rules as RON files (`Projection::validate`, `Light::validate`).
    let cases = [
        (
            json!({"type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": -1, "zfar": 10}}),
            "znear -1",
        ),
        (
            json!({"type": "perspective", "perspective": {"yfov": 1, "aspectRatio": 0, "znear": 0.1}}),
            "aspect ratio 0",
        ),
        (
            json!({"type": "perspective", "perspective": {"yfov": 4, "znear": 0.1}}),
            "yfov 4",
        ),
    ];
    for (camera, needle) in cases {
        let loaded = with(|v| {
            v["cameras"] = json!([camera]);
            v["nodes"][1]["camera"] = json!(0);
        })
        .unwrap();
        let child = loaded.nodes.node(1).unwrap();
        assert!(
            loaded
                .scene
                .get::<armature_scenegraph::Camera>(child)
                .is_err()
        );
        assert!(
            loaded
                .warnings
                .iter()
                .any(|w| w.starts_with("cameras[0] is ignored") && w.contains(needle)),
            "{needle}: {:?}",
            loaded.warnings
        );
    }
    let loaded = with(|v| {
        v["extensionsUsed"] = json!(["KHR_lights_punctual"]);
        v["extensions"] = json!({"KHR_lights_punctual": {"lights": [
            {"type": "spot", "spot": {"innerConeAngle": 0.8, "outerConeAngle": 0.5}}
        ]}});
        v["nodes"][1]["extensions"] = json!({"KHR_lights_punctual": {"light": 0}});
    })
    .unwrap();
    let child = loaded.nodes.node(1).unwrap();
    assert!(
        loaded
            .scene
            .get::<armature_scenegraph::Light>(child)
            .is_err()
    );
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("lights[0] is ignored") && w.contains("cone angles")),
        "{:?}",
        loaded.warnings
    );
}
