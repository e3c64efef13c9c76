//! Issue 20, "Hostile files, round two": the formats added since the first trust review
//! (COLLADA, OBJ/MTL, glTF animations, skins and morph targets, RON animations) stay
//! bounded, confined and finite. Every case builds its small hostile file here and
//! asserts the typed refusal (and, where the point is that nothing big was allocated or
//! walked, that it comes at once), or the bounded result.

use std::path::Path;
use std::time::{Duration, Instant};

use armature_loader::{LoadError, LoadOptions, load, load_bytes};
use serde_json::json;

fn write(path: &Path, bytes: impl AsRef<[u8]>) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, bytes).unwrap();
}

/// `f` must return within `seconds` (nothing big was allocated, nothing walked twice).
fn within<T>(seconds: u64, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let v = f();
    assert!(
        t.elapsed() < Duration::from_secs(seconds),
        "took {:?}",
        t.elapsed()
    );
    v
}

fn budget(bytes: u64) -> LoadOptions {
    let mut opts = LoadOptions::default();
    opts.limits.max_memory_bytes = bytes;
    opts
}

/// The refusal as the CLI prints it: one line, naming the file.
fn one_line_naming(e: &LoadError, file: &Path) -> String {
    let m = e.to_string();
    assert!(!m.contains('\n'), "several lines: {m}");
    assert!(
        m.contains(&file.display().to_string()),
        "{m:?} does not name {}",
        file.display()
    );
    m
}

fn dae(geometry: &str, scene: &str) -> String {
    format!(
        r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><created>2026-01-01T00:00:00</created><modified>2026-01-01T00:00:00</modified><unit meter="1"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries>{geometry}</library_geometries>
  <library_visual_scenes><visual_scene id="s">{scene}</visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##
    )
}

fn triangle_geometry(float_count: &str, accessor: &str, group: &str) -> String {
    format!(
        r##"<geometry id="g"><mesh>
  <source id="p"><float_array id="pa" count="{float_count}">0 0 0 1 0 0 0 1 0</float_array>
    <technique_common><accessor source="#pa" {accessor}>
      <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
    </accessor></technique_common></source>
  <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
  {group}
</mesh></geometry>"##
    )
}

const ONE_NODE: &str = r##"<node id="n"><instance_geometry url="#g"/></node>"##;
const TRIANGLES: &str = r##"<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>"##;

#[test]
fn collada_array_counts_are_checked_before_dae_parser_preallocates() {
    let dir = tempfile::tempdir().unwrap();
    // 4 000 000 000 floats (a 16 GB preallocation) and a count near u64::MAX (a
    // "capacity overflow" panic) in a file of a kilobyte; an accessor whose
    // offset + stride × count overflows.
    for (name, count, accessor) in [
        ("four_billion.dae", "4000000000", r#"count="3" stride="3""#),
        ("max.dae", "18446744073709551615", r#"count="3" stride="3""#),
        (
            "overflow.dae",
            "9",
            r#"count="4611686018427387904" stride="4611686018427387904""#,
        ),
    ] {
        let path = dir.path().join(name);
        write(
            &path,
            dae(&triangle_geometry(count, accessor, TRIANGLES), ONE_NODE),
        );
        let e = within(2, || load(&path, &LoadOptions::default())).unwrap_err();
        let m = one_line_naming(&e, &path);
        assert!(m.contains("is larger than the file"), "{m}");
    }
    // The same file with honest counts loads: one triangle.
    let path = dir.path().join("honest.dae");
    write(
        &path,
        dae(
            &triangle_geometry("9", r#"count="3" stride="3""#, TRIANGLES),
            ONE_NODE,
        ),
    );
    let loaded = load(&path, &LoadOptions::default()).unwrap();
    let mesh = &loaded.scene.assets.meshes[loaded.meshes[0]];
    assert_eq!(mesh.primitives[0].positions.len(), 3);
}

#[test]
fn a_wrapping_vcount_sum_is_refused_before_any_triangle_is_made() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("vcount.dae");
    // u32 sum 4294967295 + 4 wraps to 3; as usize it asks for four billion corners of a
    // <p> of three vertices.
    let group = r##"<polylist count="2"><input semantic="VERTEX" source="#v" offset="0"/><vcount>4294967295 4</vcount><p>0 1 2</p></polylist>"##;
    write(
        &path,
        dae(
            &triangle_geometry("9", r#"count="3" stride="3""#, group),
            ONE_NODE,
        ),
    );
    let e = within(2, || load(&path, &LoadOptions::default())).unwrap_err();
    let m = one_line_naming(&e, &path);
    assert!(m.contains("<vcount>"), "{m}");
}

#[test]
fn an_obj_file_of_faces_is_checked_for_its_parse_at_twenty_bytes_per_byte() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("faces.obj");
    let mut text = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    for _ in 0..20_000 {
        text.push_str("f 1 2 3\n");
    }
    write(&path, &text);
    let len = text.len() as u64;
    // Between the old estimate (8 bytes per input byte) and the measured 15 of a file of
    // faces: refused before mesh-loader runs.
    let e = load(&path, &budget(12 * len)).unwrap_err();
    assert!(
        matches!(e.cause(), LoadError::Budget(b) if b.what.starts_with("parsing OBJ mesh")),
        "{e}"
    );
    one_line_naming(&e, &path);
    // With room for the parse and the triangles beside it, it loads.
    let loaded = load(&path, &budget(64 * len)).unwrap();
    let mesh = &loaded.scene.assets.meshes[loaded.meshes[0]];
    assert_eq!(mesh.primitives[0].positions.len(), 60_000);
}

#[test]
fn a_standalone_obj_whose_material_library_is_refused_names_the_obj() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("part.obj");
    write(
        &path,
        "mtllib /etc/passwd\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    let e = load(&path, &LoadOptions::default()).unwrap_err();
    let m = one_line_naming(&e, &path);
    assert!(m.contains("/etc/passwd"), "{m}");
    assert!(matches!(e.cause(), LoadError::UriRefused { .. }), "{e:?}");
}

#[test]
fn gltf_errors_name_the_file_and_cause_is_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cycle.gltf");
    let doc = json!({
        "asset": {"version": "2.0"},
        "nodes": [{"children": [1]}, {"children": [0]}],
    });
    write(&path, doc.to_string());
    let e = load(&path, &LoadOptions::default()).unwrap_err();
    let m = one_line_naming(&e, &path);
    assert!(
        m.ends_with("the node hierarchy has a cycle through node 0"),
        "{m}"
    );
    assert!(matches!(e.cause(), LoadError::Cycle { node: 0 }), "{e:?}");
    // A message that names the file already is not wrapped again.
    let missing = dir.path().join("missing.gltf");
    let e = load(&missing, &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, LoadError::Io { .. }), "{e:?}");
    assert_eq!(
        e.to_string()
            .matches(&missing.display().to_string())
            .count(),
        1
    );
}

/// A buffer of 64 zero bytes as a data URI, and two views into it: the sparse indices
/// and values accessors without a buffer view need (glTF requires `sparse` then).
fn sparse_buffer() -> (serde_json::Value, serde_json::Value) {
    use base64::Engine;
    let data = base64::engine::general_purpose::STANDARD.encode([0u8; 128]);
    (
        json!([{"byteLength": 128, "uri": format!("data:application/octet-stream;base64,{data}")}]),
        json!([{"buffer": 0, "byteOffset": 0, "byteLength": 64}, {"buffer": 0, "byteOffset": 64, "byteLength": 64}]),
    )
}

/// `sparse` of one entry (index 0, value zero) for an accessor without a buffer view.
fn one_sparse_entry() -> serde_json::Value {
    json!({"count": 1, "indices": {"bufferView": 0, "componentType": 5125}, "values": {"bufferView": 1}})
}

/// A glTF document of one animation whose samplers read accessors without buffer views.
fn animation_without_views(count: u64, samplers: usize) -> Vec<u8> {
    let (buffers, views) = sparse_buffer();
    json!({
        "asset": {"version": "2.0"},
        "buffers": buffers,
        "bufferViews": views,
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{}],
        "accessors": [
            {"componentType": 5126, "count": count, "type": "SCALAR", "min": [0.0], "max": [0.0], "sparse": one_sparse_entry()},
            {"componentType": 5126, "count": count, "type": "VEC3", "sparse": one_sparse_entry()},
        ],
        "animations": [{
            "samplers": (0..samplers).map(|_| json!({"input": 0, "output": 1})).collect::<Vec<_>>(),
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}],
        }],
    })
    .to_string()
    .into_bytes()
}

#[test]
fn accessors_without_a_buffer_view_are_checked_against_the_budget_in_samplers() {
    // 2^28 floats claimed by a few hundred bytes: 1 GiB of zeros, then decoded again.
    let file = animation_without_views(1 << 28, 1);
    let e = within(2, || load_bytes(&file, &budget(64 << 20))).unwrap_err();
    assert!(matches!(e.cause(), LoadError::Budget(_)), "{e}");
    assert!(e.to_string().contains("accessors[0]"), "{e}");
}

#[test]
fn inverse_bind_matrices_without_a_buffer_view_are_checked_against_the_budget() {
    let (buffers, views) = sparse_buffer();
    let file = json!({
        "asset": {"version": "2.0"},
        "buffers": buffers,
        "bufferViews": views,
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{}],
        "skins": [{"joints": [0], "inverseBindMatrices": 0}],
        "accessors": [{"componentType": 5126, "count": 1 << 22, "type": "MAT4", "sparse": one_sparse_entry()}],
    })
    .to_string();
    let e = within(2, || load_bytes(file.as_bytes(), &budget(64 << 20))).unwrap_err();
    assert!(matches!(e.cause(), LoadError::Budget(_)), "{e}");
    assert!(e.to_string().contains("inverseBindMatrices"), "{e}");
    // A skin of a few matrices without a view loads (zeros, charged).
    let small = file.replace("4194304", "1");
    assert!(small.contains("\"count\":1,"), "{small}");
    let loaded = load_bytes(small.as_bytes(), &budget(64 << 20)).unwrap();
    assert_eq!(
        loaded.skins[0].inverse_bind_matrices,
        vec![glam::Mat4::ZERO]
    );
}

#[test]
fn samplers_sharing_one_input_decode_it_once() {
    // 4 000 samplers sharing one input of 2^20 keys (4 MiB) and one output (12 MiB): the
    // clip's duration reads every sampler's input; decoded once, not 4 000 times.
    let file = animation_without_views(1 << 20, 4_000);
    let loaded = within(10, || load_bytes(&file, &LoadOptions::default())).unwrap();
    assert_eq!(loaded.animations.len(), 1);
    // Times of zeros are not increasing: the one channel is skipped, with a warning.
    assert!(
        loaded.warnings.iter().any(|w| w.contains("skipped")),
        "{:?}",
        loaded.warnings
    );
    // Each sampler's own copy is charged: under a budget that holds the shared decode
    // but not the copy, the load is refused.
    let e = load_bytes(&file, &budget(24 << 20)).unwrap_err();
    assert!(matches!(e.cause(), LoadError::Budget(_)), "{e}");
}

#[test]
fn morph_weights_of_every_instancing_node_are_charged() {
    const TARGETS: usize = 2_000;
    const NODES: usize = 2_000;
    let (buffers, views) = sparse_buffer();
    let file = json!({
        "asset": {"version": "2.0"},
        "buffers": buffers,
        "bufferViews": views,
        "scene": 0,
        "scenes": [{"nodes": (0..NODES).collect::<Vec<_>>()}],
        "nodes": (0..NODES).map(|_| json!({"mesh": 0})).collect::<Vec<_>>(),
        "meshes": [{"primitives": [{
            "attributes": {"POSITION": 0},
            "targets": (0..TARGETS).map(|_| json!({"POSITION": 0})).collect::<Vec<_>>(),
        }]}],
        "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [0.0, 0.0, 0.0], "sparse": one_sparse_entry()}],
    })
    .to_string();
    // 2 000 nodes × 2 000 weights × 4 bytes = 16 MB of weights: over an 8 MB budget that
    // holds everything else.
    let e = load_bytes(file.as_bytes(), &budget(8 << 20)).unwrap_err();
    assert!(e.to_string().contains("morph weights"), "{e}");
    let loaded = load_bytes(file.as_bytes(), &budget(64 << 20)).unwrap();
    assert_eq!(loaded.scene.node_count(), NODES);
}

#[test]
fn skin_joints_outside_the_scene_walk_their_chain_once() {
    // A chain of 20 000 nodes outside the loaded scene, every one a joint: walking each
    // joint's whole parent chain is 2·10^8 matrix products; walked once, 20 000.
    const N: usize = 20_000;
    let nodes: Vec<_> = (0..N)
        .map(|i| {
            if i + 1 < N {
                json!({"children": [i + 1], "translation": [0.0, 1.0, 0.0]})
            } else {
                json!({"translation": [0.0, 1.0, 0.0]})
            }
        })
        .chain(std::iter::once(json!({"name": "loaded"})))
        .collect();
    let file = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [N]}, {"nodes": [0]}],
        "nodes": nodes,
        "skins": [{"joints": (0..N).collect::<Vec<_>>()}],
    })
    .to_string();
    let loaded = within(20, || load_bytes(file.as_bytes(), &LoadOptions::default())).unwrap();
    let worlds = &loaded.skins[0].unloaded_joint_worlds;
    // Joint i sits i + 1 units up its chain.
    for i in [0, 1, 999, N - 1] {
        let w = worlds[i].expect("outside the scene");
        assert_eq!(w.w_axis.y, (i + 1) as f32, "joint {i}");
    }
}

#[test]
fn ron_keyframe_numbers_are_charged_before_they_are_parsed() {
    let mut values = String::new();
    let mut times = String::new();
    for i in 0..200_000 {
        values.push_str("0,");
        times.push_str(&format!("{i},"));
    }
    let text = format!(
        "(version: 2, nodes: [(name: \"a\")], animations: [(name: \"c\", channels: [(node: \"a\", property: Scale, times: [{times}], values: [{}])])])",
        values.repeat(3)
    );
    // 600 000 numbers × 56 bytes = 34 MB: over 16 MB, though the text is 2.7 MB.
    let e = armature_loader::ron::from_str(&text, None, &budget(16 << 20)).unwrap_err();
    assert!(e.to_string().contains("600000 keyframe numbers"), "{e}");
}

#[test]
fn ron_emissive_must_be_finite() {
    let text = "(version: 1, nodes: [(name: \"a\", mesh: Box(size: (1, 1, 1)), material: (name: \"glow\", emissive: (0, inf, 0)))])";
    let e = armature_loader::ron::from_str(text, None, &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("emissive must be finite"), "{e}");
}

#[test]
fn gltf_material_factors_past_f32_are_refused() {
    // 1e300 is a valid JSON number and infinity as an f32: `convert` would write null.
    let file = json!({
        "asset": {"version": "2.0"},
        "materials": [{"emissiveFactor": [0.0, 1e300, 0.0]}],
    })
    .to_string();
    let e = load_bytes(file.as_bytes(), &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("materials[0].emissiveFactor"), "{e}");
}

#[test]
fn world_matrices_that_overflow_are_refused_naming_the_node() {
    // Finite scales whose product overflows f32: 3e38 × 10.
    let file = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [
            {"name": "huge", "scale": [3.0e38, 1.0, 1.0], "children": [1]},
            {"name": "times ten", "scale": [10.0, 1.0, 1.0], "children": [2]},
            {"name": "leaf"},
        ],
    })
    .to_string();
    let e = load_bytes(file.as_bytes(), &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(e.cause(), LoadError::InvalidTransform { node: 1, .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("overflows"), "{e}");
}

#[cfg(feature = "urdf")] // a URDF robot
/// An OBJ in `meshes/` with the material library it names, a second `.mtl` beside it that
/// no OBJ names (a link to a file outside the root), and a URDF using the OBJ.
fn robot_with_obj(dir: &Path, secret: &Path) -> std::path::PathBuf {
    let meshes = dir.join("robot/meshes");
    write(
        &meshes.join("arm.obj"),
        "mtllib arm_colours.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
    );
    write(&meshes.join("arm_colours.mtl"), "newmtl red\nKd 1 0 0\n");
    #[cfg(unix)]
    std::os::unix::fs::symlink(secret, meshes.join("arm.mtl")).unwrap();
    let urdf = dir.join("robot/robot.urdf");
    write(
        &urdf,
        r#"<robot name="r"><link name="base"><visual><geometry><mesh filename="meshes/arm.obj"/></geometry></visual></link></robot>"#,
    );
    urdf
}

#[cfg(feature = "urdf")]
#[test]
fn converting_copies_only_the_material_libraries_the_obj_names() {
    let dir = tempfile::tempdir().unwrap();
    let secret = dir.path().join("outside/secret.txt");
    write(&secret, "not for the output");
    let urdf = robot_with_obj(dir.path(), &secret);
    let mut loaded = load(&urdf, &LoadOptions::default()).unwrap();
    let out = dir.path().join("out/robot.ron");
    std::fs::create_dir_all(out.parent().unwrap()).unwrap();
    let copies = armature_loader::ron::reference_mesh_files(&mut loaded.scene, &out).unwrap();
    let names: Vec<String> = copies
        .iter()
        .map(|c| c.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["arm.obj", "arm_colours.mtl"]);
    let copy_dir = dir.path().join("out/robot_meshes");
    assert!(!copy_dir.join("arm.mtl").exists());
    for entry in std::fs::read_dir(&copy_dir).unwrap() {
        let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        assert!(!text.contains("not for the output"));
    }
    // The copy loads with its material.
    armature_loader::ron::save(&loaded.scene, &out).unwrap();
    let back = load(&out, &LoadOptions::default()).unwrap();
    assert!(back.warnings.is_empty(), "{:?}", back.warnings);
    let red = back
        .scene
        .assets
        .materials
        .iter()
        .any(|(_, m)| m.base_color.x == 1.0 && m.base_color.y == 0.0);
    assert!(red, "the OBJ's material was not read back");
}

#[test]
fn the_default_budget_is_at_most_the_address_space_share() {
    let limits = armature_loader::Limits::default();
    assert!(limits.max_memory_bytes <= 2 << 30);
    if let Some(share) = armature_loader::address_space_budget() {
        assert!(limits.max_memory_bytes <= share);
    }
}

#[test]
fn a_collada_file_of_many_instances_is_one_primitive_per_material() {
    // Each node instances the next twice, 12 deep: 4 096 placed copies of one triangle.
    let mut nodes = String::new();
    for i in 1..12 {
        nodes.push_str(&format!(
            r##"<node id="n{i}"><translate>1 0 0</translate><instance_node url="#n{}"/><instance_node url="#n{}"/></node>"##,
            i + 1,
            i + 1
        ));
    }
    nodes.push_str(r##"<node id="n12"><instance_geometry url="#g"/></node>"##);
    let text = dae(
        &triangle_geometry("9", r#"count="3" stride="3""#, TRIANGLES),
        r##"<node id="n0"><instance_node url="#n1"/><instance_node url="#n1"/></node>"##,
    )
    .replace(
        "<library_visual_scenes>",
        &format!("<library_nodes>{nodes}</library_nodes><library_visual_scenes>"),
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("many.dae");
    write(&path, text);
    let loaded = within(20, || load(&path, &LoadOptions::default())).unwrap();
    let mesh = &loaded.scene.assets.meshes[loaded.meshes[0]];
    assert_eq!(mesh.primitives.len(), 1);
    let p = &mesh.primitives[0];
    assert_eq!(p.positions.len(), 4096 * 3);
    assert_eq!(p.indices.as_ref().unwrap().len(), 4096 * 3);
    // Every copy is placed: 11 translations of 1 along x, so each triangle starts at
    // x = 11.
    assert!(
        p.positions
            .chunks(3)
            .all(|t| t[0].x == 11.0 && t[1].x == 12.0)
    );
}

/// Found by the `load_collada` fuzz target (a mutated seed): the XML parser's message
/// quotes the file across a line break; the refusal is still one line.
#[test]
fn a_collada_xml_error_quoting_a_line_break_is_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.dae");
    let text = dae(
        &triangle_geometry("9", r#"count="3" stride="3""#, TRIANGLES),
        ONE_NODE,
    )
    .replace(
        "</up_axis>",
        "</up_\">s>\n    <polylist count=\"1\"><input semantic\">",
    );
    write(&path, text);
    let e = load(&path, &LoadOptions::default()).unwrap_err();
    one_line_naming(&e, &path);
}
