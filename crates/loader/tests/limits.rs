//! Issue 10's memory and size rows: huge shape counts, many big shapes, sparse huge
//! files, deep XML, many nodes, a glTF visual instanced thousands of times. Each case
//! asserts the error kind and that the refusal comes before the allocation (the budget
//! or limit error names a size the test computes by hand; sparse files are never read;
//! the cases run in milliseconds on a small stack where a recursion would overflow).

use std::path::Path;
use std::time::{Duration, Instant};

use armature_loader::ron::RonError;
use armature_loader::urdf::{self, UrdfError, UrdfOptions};
use armature_loader::{BudgetError, Limits, LoadError, LoadOptions, load, ron};
use armature_scenegraph::shapes::{Shape, ShapeError};

fn write(path: &Path, bytes: impl AsRef<[u8]>) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, bytes).unwrap();
}

/// `f` must return within a second (nothing big was allocated or generated).
fn quickly<T>(f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let v = f();
    assert!(
        t.elapsed() < Duration::from_secs(1),
        "took {:?}",
        t.elapsed()
    );
    v
}

fn budget(bytes: u64) -> LoadOptions {
    LoadOptions {
        limits: Limits {
            max_memory_bytes: bytes,
            ..Limits::default()
        },
        ..Default::default()
    }
}

#[test]
fn huge_shape_counts_are_shape_errors_not_wrapped_counts() {
    for mesh in [
        "Plane(size: (1, 1), subdivisions: 4294967295)",
        "Sphere(radius: 1, segments: 4294967295, rings: 4294967295)",
        "Capsule(radius: 1, height: 1, segments: 4294967295, rings: 4294967295)",
        "Capsule(radius: 1, height: 0, segments: 4294967295, rings: 4294967295)",
    ] {
        let text = format!("(version: 1, nodes: [(name: \"s\", mesh: {mesh})])");
        match quickly(|| ron::from_str(&text, None, &LoadOptions::default())) {
            Err(LoadError::Ron(RonError::Shape {
                source: ShapeError::TooManyVertices { vertices, .. },
                ..
            })) => assert_eq!(vertices, u64::MAX, "{mesh}"),
            other => panic!("{mesh}: {other:?}"),
        }
    }
}

#[test]
fn many_big_shapes_exceed_the_budget_before_they_are_made() {
    // The issue's 489-byte file: 8 spheres of 4095 × 4095. Each is (4096²) vertices of
    // 32 bytes and 2·4095·4094 triangles of 12 bytes: 738 MB; the default budget (2 GiB)
    // takes two, so the third is refused before it is generated.
    let sphere = |r: u32| Shape::Sphere {
        radius: 1.0 + r as f32,
        segments: 4095,
        rings: 4095,
    };
    let each = 4096u64 * 4096 * 32 + 2 * 4095 * 4094 * 12;
    assert_eq!(sphere(0).byte_size(), each);
    let default = Limits::default().max_memory_bytes;
    assert!(2 * each < default && 3 * each > default);
    // The same structure at a size a test can afford: 8 spheres of 1023 × 1023 (58.7 MB
    // each) under a 128 MiB budget: two are made, the third is refused.
    let small = |r: u32| Shape::Sphere {
        radius: 1.0 + r as f32,
        segments: 1023,
        rings: 1023,
    };
    let nodes: Vec<String> = (0..8)
        .map(|r| {
            format!(
                "(name: \"s{r}\", mesh: Sphere(radius: {}, segments: 1023, rings: 1023))",
                1 + r
            )
        })
        .collect();
    let text = format!("(version: 1, nodes: [{}])", nodes.join(", "));
    match ron::from_str(&text, None, &budget(128 << 20)) {
        Err(LoadError::Ron(RonError::Budget {
            node,
            source: BudgetError { needed, limit, .. },
            ..
        })) => {
            assert_eq!(node, "s2");
            assert_eq!(needed, small(2).byte_size());
            assert_eq!(needed, 1024 * 1024 * 32 + 2 * 1023 * 1022 * 12);
            assert_eq!(limit, 128 << 20);
        }
        other => panic!("{other:?}"),
    }
    // The message names the limit and the option that raises it.
    let e = ron::from_str(&text, None, &budget(1 << 20))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("1048576") && e.contains("max_memory_bytes"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn huge_sparse_files_are_refused_from_their_size() {
    let dir = tempfile::tempdir().unwrap();
    let sparse = |name: &str, len: u64| {
        let p = dir.path().join(name);
        std::fs::File::create(&p).unwrap().set_len(len).unwrap();
        p
    };
    let limit = Limits::default().max_file_bytes;
    let ron_file = sparse("big.ron", 3_000_000_000);
    match quickly(|| load(&ron_file, &LoadOptions::default())) {
        Err(LoadError::LimitExceeded { size, limit: l, .. }) => {
            assert_eq!((size, l), (3_000_000_000, limit))
        }
        other => panic!("{other:?}"),
    }
    let urdf_file = sparse("big.urdf", 2 << 30);
    match quickly(|| urdf::load(&urdf_file, &UrdfOptions::default())) {
        Err(UrdfError::Read(armature_loader::ReadError::TooLarge { size, .. })) => {
            assert_eq!(size, 2 << 30)
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        quickly(|| load(&urdf_file, &LoadOptions::default())),
        Err(LoadError::Urdf(UrdfError::Read(_)))
    ));
    sparse("big.stl", 3_000_000_000);
    write(
        &dir.path().join("r.urdf"),
        r#"<robot name="r"><link name="a"><visual><geometry><mesh filename="big.stl"/></geometry></visual></link></robot>"#,
    );
    match quickly(|| urdf::load(dir.path().join("r.urdf"), &UrdfOptions::default())) {
        Err(UrdfError::Mesh { source, .. }) => {
            assert!(
                matches!(
                    *source,
                    LoadError::LimitExceeded {
                        size: 3_000_000_000,
                        ..
                    }
                ),
                "{source:?}"
            )
        }
        other => panic!("{other:?}"),
    }
    let gltf = sparse("big.gltf", 3_000_000_000);
    assert!(matches!(
        quickly(|| load(&gltf, &LoadOptions::default())),
        Err(LoadError::LimitExceeded { .. })
    ));
}

#[test]
fn an_stl_over_the_budget_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    // 20 000 triangles of binary STL (1 MB): over a 2 MB budget once parsed.
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&20_000u32.to_le_bytes());
    for i in 0..20_000u32 {
        stl.extend_from_slice(&[0u8; 12]);
        for v in [
            [i as f32, 0.0, 0.0],
            [i as f32, 1.0, 0.0],
            [i as f32, 0.0, 1.0],
        ] {
            for c in v {
                stl.extend_from_slice(&c.to_le_bytes());
            }
        }
        stl.extend_from_slice(&[0, 0]);
    }
    write(&dir.path().join("m.stl"), &stl);
    write(
        &dir.path().join("r.urdf"),
        r#"<robot name="r"><link name="a"><visual><geometry><mesh filename="m.stl"/></geometry></visual></link></robot>"#,
    );
    let opts = |bytes| UrdfOptions {
        load: budget(bytes),
        ..UrdfOptions::default()
    };
    match urdf::load(dir.path().join("r.urdf"), &opts(2 << 20)) {
        Err(UrdfError::Mesh { source, .. }) => match *source {
            LoadError::Budget(BudgetError { needed, left, .. }) => {
                // At least the triangles' positions and indices: 20 000 · 3 · (12 + 4).
                assert!(needed >= 20_000 * 3 * 16, "{needed}");
                assert!(needed > left);
            }
            other => panic!("{other:?}"),
        },
        other => panic!("{other:?}"),
    }
    // With room, it loads: 20 000 triangles.
    let r = urdf::load(dir.path().join("r.urdf"), &opts(64 << 20)).unwrap();
    let m = r.scene.get::<armature_scenegraph::MeshRef>(r.root).unwrap();
    assert_eq!(
        r.scene.assets.meshes[m.0].primitives[0].element_count(),
        60_000
    );
}

#[test]
fn deep_xml_is_a_typed_error_not_a_stack_overflow() {
    // 20 000 nested elements, 140 KB: refused before urdf-rs sees it, on a small stack.
    let mut text = String::from("<robot name='r'><link name='a'>");
    text.push_str(&"<x>".repeat(20_000));
    text.push_str(&"</x>".repeat(20_000));
    text.push_str("</link></robot>");
    assert!(text.len() < 150_000);
    let r = std::thread::Builder::new()
        .stack_size(256 << 10)
        .spawn(move || urdf::from_str(&text, None, &UrdfOptions::default()).map(|_| ()))
        .unwrap()
        .join()
        .unwrap();
    match r {
        Err(UrdfError::TooDeep { source, .. }) => {
            assert_eq!(source.limit, Limits::default().max_xml_depth);
            assert_eq!(source.line, 1);
        }
        other => panic!("{other:?}"),
    }
    // Nesting within the limit parses (urdf-rs ignores unknown elements).
    let ok = format!(
        "<robot name='r'><link name='a'>{}{}</link></robot>",
        "<x>".repeat(100),
        "</x>".repeat(100)
    );
    urdf::from_str(&ok, None, &UrdfOptions::default()).unwrap();
}

#[test]
fn many_nodes_are_charged_before_they_are_spawned() {
    // 100 000 empty nodes in 300 KB of JSON (the issue's 3 M nodes in 9 MB are 2.7 GB
    // with the default limits: over the 2 GiB budget, refused before parsing).
    let nodes = vec!["{}"; 100_000].join(",");
    let json = format!(r#"{{"asset":{{"version":"2.0"}},"nodes":[{nodes}]}}"#);
    // Before parsing, the JSON is charged at 640 bytes per `{` (100 002 of them).
    match armature_loader::load_bytes(json.as_bytes(), &budget(1 << 20)) {
        Err(LoadError::Budget(BudgetError { needed, .. })) => {
            assert_eq!(needed, 100_002 * 640)
        }
        other => panic!("{other:?}"),
    }
    // Then the nodes, at 256 bytes each.
    match armature_loader::load_bytes(json.as_bytes(), &budget(100_002 * 640 + 1000)) {
        Err(LoadError::Budget(BudgetError { needed, .. })) => {
            assert_eq!(needed, 100_000 * 256)
        }
        other => panic!("{other:?}"),
    }
    let l = armature_loader::load_bytes(json.as_bytes(), &budget(128 << 20)).unwrap();
    assert_eq!(l.scene.node_count(), 100_000);
}

/// A glTF with one mesh of `vertices` points (a triangle fan's worth) drawn by `copies`
/// nodes.
fn instanced_gltf(vertices: usize, copies: usize) -> (String, Vec<u8>) {
    let bin: Vec<u8> = (0..vertices)
        .flat_map(|i| [i as f32, (i % 7) as f32, 0.0])
        .flat_map(f32::to_le_bytes)
        .collect();
    let nodes: Vec<String> = (0..copies)
        .map(|i| format!(r#"{{"mesh":0,"translation":[{i},0,0]}}"#))
        .collect();
    let roots: Vec<String> = (0..copies).map(|i| i.to_string()).collect();
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[{}]}}],"nodes":[{}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"mode":0}}]}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":{vertices},"type":"VEC3","min":[0,0,0],"max":[{},6,0]}}],
        "bufferViews":[{{"buffer":0,"byteLength":{}}}],
        "buffers":[{{"byteLength":{},"uri":"m.bin"}}]}}"#,
        roots.join(","),
        nodes.join(","),
        vertices - 1,
        bin.len(),
        bin.len()
    );
    (json, bin)
}

#[test]
fn a_urdf_visual_instancing_one_mesh_thousands_of_times_is_charged_per_copy() {
    let dir = tempfile::tempdir().unwrap();
    // 1000 vertices (12 KB) drawn 5000 times: 60 MB of copies from a 400 KB glTF.
    let (json, bin) = instanced_gltf(1000, 5000);
    write(&dir.path().join("m.gltf"), json);
    write(&dir.path().join("m.bin"), bin);
    write(
        &dir.path().join("r.urdf"),
        r#"<robot name="r"><link name="a"><visual><geometry><mesh filename="m.gltf"/></geometry></visual></link></robot>"#,
    );
    let opts = |bytes| UrdfOptions {
        load: budget(bytes),
        ..UrdfOptions::default()
    };
    match quickly(|| urdf::load(dir.path().join("r.urdf"), &opts(16 << 20))) {
        Err(UrdfError::Mesh { source, .. }) => match *source {
            LoadError::Budget(BudgetError { needed, what, .. }) => {
                assert_eq!(needed, 12_000, "one copy");
                assert!(what.contains("copy"), "{what}");
            }
            other => panic!("{other:?}"),
        },
        other => panic!("{other:?}"),
    }
    // With room: one primitive per copy, each placed by its node.
    let r = urdf::load(dir.path().join("r.urdf"), &opts(256 << 20)).unwrap();
    let m = r.scene.get::<armature_scenegraph::MeshRef>(r.root).unwrap();
    let prims = &r.scene.assets.meshes[m.0].primitives;
    assert_eq!(prims.len(), 5000);
    assert_eq!(prims[4999].positions[1].x, 4999.0 + 1.0);
}

#[test]
fn a_ron_file_of_many_nodes_is_charged_before_it_is_parsed() {
    // 100 000 empty nodes in 300 KB.
    let text = format!("(version: 1, nodes: [{}])", vec!["()"; 100_000].join(","));
    match quickly(|| ron::from_str(&text, None, &budget(1 << 20))) {
        Err(LoadError::Ron(RonError::Budget {
            source: BudgetError { needed, what, .. },
            ..
        })) => {
            // One struct per node and the file's own `(version:`.
            assert!(what.contains("100001"), "{what}");
            assert_eq!(needed % 100_001, 0);
        }
        other => panic!("{other:?}"),
    }
    // Tuples of numbers are not counted: a big inline mesh parses under a small budget.
    let positions = vec!["(0, 0, 0)"; 30_000].join(",");
    let text = format!(
        "(version: 1, nodes: [(name: \"m\", mesh: Inline(primitives: [(positions: [{positions}])]))])"
    );
    let l = ron::from_str(&text, None, &budget(4 << 20)).unwrap();
    assert_eq!(l.meshes.len(), 1);
    let l = ron::from_str(
        &format!("(version: 1, nodes: [{}])", vec!["()"; 1000].join(",")),
        None,
        &budget(64 << 20),
    )
    .unwrap();
    assert_eq!(l.scene.node_count(), 1000);
}
