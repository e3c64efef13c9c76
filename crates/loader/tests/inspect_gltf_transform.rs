//! The inspect document's `gltf-transform inspect` fields (its rules in
//! packages/functions/src/inspect.ts), by hand from the samples' JSON. (All 71 glTF
//! samples that gltf-transform 4.5 reads were also compared with its `inspect()`: equal.)

use armature_loader::inspect::Inspection;
use armature_loader::{LoadOptions, load};
use serde_json::{Value, json};

fn doc(rel: &str) -> Option<Value> {
    let dir = armature_testdata::shared_dir("gltf-samples")?;
    let loaded = load(dir.join(rel), &LoadOptions::default()).unwrap();
    Some(Inspection::new(rel, &loaded).to_json())
}

#[test]
fn box_textured() {
    let Some(d) = doc("glTF-Sample-Models/BoxTextured/glTF/BoxTextured.gltf") else {
        return;
    };
    // 24 vertices drawn through 36 u16 indices: 12 triangles.
    assert_eq!(d["render_vertex_count"], 36);
    assert_eq!(d["upload_vertex_count"], 24);
    assert_eq!(d["upload_naive_vertex_count"], 24);
    assert_eq!(d["generator"], "COLLADA2GLTF");
    assert_eq!(d["copyright"], Value::Null);
    let m = &d["meshes"][0];
    assert_eq!(m["mode"], "TRIANGLES");
    assert_eq!(m["gl_primitives"], 12.0);
    assert_eq!(m["index_type"], "u16");
    assert_eq!(
        m["attributes"],
        json!(["NORMAL:f32", "POSITION:f32", "TEXCOORD_0:f32"])
    );
    assert_eq!(
        (m["instances"].clone(), m["vertex_count"].clone()),
        (json!(1), json!(24))
    );
    // 24 × (12 + 12 + 8) + 36 × 2.
    assert_eq!(m["size_bytes"], 24 * 32 + 72);
    let mat = &d["materials"][0];
    assert_eq!(mat["instances"], 1);
    assert_eq!(mat["alpha_mode"], "OPAQUE");
    assert_eq!(mat["double_sided"], false);
    assert_eq!(mat["metallic_factor"], 0.0);
    let t = &d["textures"][0];
    assert_eq!(t["slots"], json!(["baseColorTexture"]));
    assert_eq!(t["instances"], 1);
    // 211×211 RGBA8 with its mip chain down to 1×1.
    let (mut w, mut h, mut bytes) = (211u64, 211u64, 0u64);
    while w > 1 || h > 1 {
        bytes += w * h * 4;
        (w, h) = ((w / 2).max(1), (h / 2).max(1));
    }
    assert_eq!(t["gpu_size_bytes"], bytes + 4);
    assert_eq!(t["gpu_size_bytes"], 236_564);
}

#[test]
fn animated_morph_cube() {
    let Some(d) = doc("glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf") else {
        return;
    };
    let m = &d["meshes"][0];
    // 24 × (12 + 12 + 16) attributes, 36 × 2 indices, 2 targets × 3 × 24 × 12.
    assert_eq!(m["size_bytes"], 960 + 72 + 1728);
    assert_eq!(
        m["attributes"],
        json!(["NORMAL:f32", "POSITION:f32", "TANGENT:f32"])
    );
    let a = &d["animations"][0];
    // One weights channel: 127 times (f32) and 127 × 2 weights (f32).
    assert_eq!(a["channel_count"], 1);
    assert_eq!(a["sampler_count"], 1);
    assert_eq!(a["keyframe_count"], 127);
    assert_eq!(a["size_bytes"], 127 * 4 + 254 * 4);
}

#[test]
fn modes_and_instances_over_the_whole_file() {
    let Some(d) = doc("glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_02.gltf") else {
        return;
    };
    // LINE_LOOP over 4 positions, not indexed: 4 lines.
    let m = &d["meshes"][0];
    assert_eq!(m["mode"], "LINE_LOOP");
    assert_eq!(m["gl_primitives"], 4.0);
    assert_eq!(m["index_type"], Value::Null);
    assert_eq!(d["render_vertex_count"], 4);
    let Some(d) = doc("glTF-Sample-Models/MultipleScenes/glTF-Embedded/MultipleScenes.gltf") else {
        return;
    };
    // The default scene is 1 (node 1, mesh 1: 4 vertices, 6 indices); mesh 0 is drawn by
    // node 0 of scene 0 only, not loaded: one instance in the file all the same.
    assert_eq!(d["scene"], 1);
    assert_eq!(d["meshes"][0]["instances"], 1);
    assert_eq!(d["render_vertex_count"], 6);
    assert_eq!(d["upload_vertex_count"], 4);
}
