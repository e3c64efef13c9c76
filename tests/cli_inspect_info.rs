//! `armature inspect`'s file contents: meshes (counts, attributes, GPU size), materials,
//! textures, bounds, animations and extensions, in `--json` and the tree. Expected values
//! come from a second path: the file's own JSON read with serde_json (accessor counts,
//! min/max, slots, extensions), image headers read by the `image` crate, the reference
//! world matrices in `../shared/gltf-samples/expected/`, or hand computation.

use std::path::{Path, PathBuf};
use std::process::Output;

use armature_testdata::armature_cli;

use serde_json::{Value, json};

fn armature(args: &[&str]) -> Output {
    armature_cli!().run(args)
}

fn inspect_json(args: &[&str]) -> Value {
    let mut all = vec!["inspect", "--json"];
    all.extend_from_slice(args);
    let out = armature(&all);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The JSON of a `.gltf`, or the JSON chunk of a `.glb` (12-byte header, then the first
/// chunk: length, type `JSON`, data).
fn file_json(path: &Path) -> Value {
    let bytes = std::fs::read(path).unwrap();
    if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        assert_eq!(&bytes[16..20], b"JSON");
        return serde_json::from_slice(&bytes[20..20 + len]).unwrap();
    }
    serde_json::from_slice(&bytes).unwrap()
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn close(a: &[f64], e: &[f64], tol: f64) -> bool {
    a.len() == e.len()
        && a.iter()
            .zip(e)
            .all(|(a, e)| (a - e).abs() <= tol * e.abs().max(1.0))
}

/// The bytes of an accessor's elements, packed: `count × components × component size`
/// (what `gltf-transform inspect` adds up, the byte length of each accessor's array).
fn accessor_bytes(a: &Value) -> u64 {
    let components = match a["type"].as_str().unwrap() {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" | "MAT2" => 4,
        "MAT3" => 9,
        "MAT4" => 16,
        t => panic!("accessor type {t}"),
    };
    let component = match a["componentType"].as_u64().unwrap() {
        5120 | 5121 => 1,
        5122 | 5123 => 2,
        5125 | 5126 => 4,
        c => panic!("component type {c}"),
    };
    a["count"].as_u64().unwrap() * components * component
}

/// The accessor indices a primitive uses: attributes, morph targets, indices.
fn primitive_accessors(p: &Value) -> Vec<u64> {
    let mut out: Vec<u64> = p["attributes"]
        .as_object()
        .unwrap()
        .values()
        .map(|a| a.as_u64().unwrap())
        .collect();
    for t in p
        .get("targets")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
    {
        out.extend(t.as_object().unwrap().values().map(|a| a.as_u64().unwrap()));
    }
    out.extend(p.get("indices").and_then(Value::as_u64));
    out
}

/// The summed bytes of the accessors, each counted once.
fn unique_bytes(file: &Value, accessors: impl IntoIterator<Item = u64>) -> u64 {
    let mut seen = std::collections::BTreeSet::new();
    accessors
        .into_iter()
        .filter(|&a| seen.insert(a))
        .map(|a| accessor_bytes(&file["accessors"][a as usize]))
        .sum()
}

/// Files of the corpus whose primitives are triangle lists.
const PLAIN: &[&str] = &[
    "glTF-Sample-Models/TextureTransformTest/glTF/TextureTransformTest.gltf",
    "glTF-Sample-Models/BoxTextured/glTF/BoxTextured.gltf",
    "glTF-Sample-Models/BoxTextured/glTF-Binary/BoxTextured.glb",
    "glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb",
    "glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf",
    "glTF-Sample-Models/MorphPrimitivesTest/glTF/MorphPrimitivesTest.gltf",
    "glTF-Asset-Generator/Animation_Skin/Animation_Skin_01.gltf",
];

#[test]
fn mesh_counts_attributes_and_gpu_size_match_the_accessors() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    for rel in PLAIN {
        let path = root.join(rel);
        let file = file_json(&path);
        let got = inspect_json(&[path.to_str().unwrap()]);
        // The reference lists the nodes the scene reaches, with their meshes.
        let reference: Value = serde_json::from_str(
            &std::fs::read_to_string(root.join("expected").join(format!("{rel}.json"))).unwrap(),
        )
        .unwrap();
        let accessors = file["accessors"].as_array().unwrap();
        let count = |i: &Value| {
            accessors[i.as_u64().unwrap() as usize]["count"]
                .as_u64()
                .unwrap()
        };
        let fmeshes = file["meshes"].as_array().unwrap();
        let gmeshes = got["meshes"].as_array().unwrap();
        assert_eq!(gmeshes.len(), fmeshes.len(), "{rel}");
        for (m, (g, f)) in gmeshes.iter().zip(fmeshes).enumerate() {
            let tag = format!("{rel} mesh {m}");
            assert_eq!(g["index"], m, "{tag}");
            assert_eq!(g["name"], f["name"], "{tag}");
            let drawn_by = reference["nodes"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|n| n["mesh"] == m)
                .count();
            assert_eq!(g["instances"], drawn_by, "{tag}");
            let fprims = f["primitives"].as_array().unwrap();
            let gprims = g["primitives"].as_array().unwrap();
            assert_eq!(g["primitive_count"], fprims.len(), "{tag}");
            assert_eq!(gprims.len(), fprims.len(), "{tag}");
            let (mut vertices, mut indices, mut max_targets) = (0, 0, 0);
            let (mut file_vertices, mut file_indices) = (0, 0);
            for (gp, fp) in gprims.iter().zip(fprims) {
                let attrs = fp["attributes"].as_object().unwrap();
                assert!(fp["mode"].as_u64().unwrap_or(4) == 4, "{tag}");
                let (fv, fi) = (count(&attrs["POSITION"]), fp.get("indices").map(count));
                // The file's counts, as gltf-transform reports them.
                assert_eq!(gp["vertex_count"], fv, "{tag}");
                assert_eq!(gp["index_count"], json!(fi), "{tag}");
                assert_eq!(
                    gp["size_bytes"],
                    unique_bytes(&file, primitive_accessors(fp)),
                    "{tag}"
                );
                file_vertices += fv;
                file_indices += fi.unwrap_or(0);
                let (mut v, mut i) = (fv, fi);
                if !attrs.contains_key("NORMAL") {
                    // Flat normals: one vertex per corner, not indexed (the loader's rule).
                    (v, i) = (i.unwrap_or(v), None);
                }
                let targets = fp.get("targets").map_or(0, |t| t.as_array().unwrap().len());
                assert_eq!(gp["drawn_vertex_count"], v, "{tag}");
                assert_eq!(gp["drawn_index_count"], json!(i), "{tag}");
                assert_eq!(gp["morph_targets"], targets, "{tag}");
                assert_eq!(gp["material"], fp["material"], "{tag}");
                assert_eq!(gp["topology"], "triangles", "{tag}");
                let mut want: Vec<&str> = attrs.keys().map(String::as_str).collect();
                let mut have: Vec<&str> = gp["attributes"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|a| a.as_str().unwrap())
                    .collect();
                want.sort_unstable();
                have.sort_unstable();
                assert_eq!(have, want, "{tag}");
                // Not deformed: 48-byte vertices and u32 indices; skinned or morphed: the
                // deformation buffers on top (see src/cli/inspect/assets.rs).
                let skinned = attrs.contains_key("JOINTS_0") && attrs.contains_key("WEIGHTS_0");
                // Triangles with TANGENT: a 16-byte tangent stream, and 16 bytes more per
                // vertex and target when a target moves TANGENT (armature_render::gpu_mesh).
                let tangents = attrs.contains_key("TANGENT");
                let base = v * 48 + i.unwrap_or(0) * 4 + if tangents { v * 16 } else { 0 };
                let morphs_tangents = tangents
                    && fp["targets"]
                        .as_array()
                        .is_some_and(|t| t.iter().any(|t| t.get("TANGENT").is_some()));
                let per_target = if morphs_tangents { 48 } else { 32 };
                let deformable = fmeshes[m]["primitives"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|p| {
                        p.get("targets").is_some()
                            || (p["attributes"].get("JOINTS_0").is_some()
                                && p["attributes"].get("WEIGHTS_0").is_some())
                    });
                let expected = if deformable {
                    let skin = if skinned { v * 64 } else { 0 }.max(64);
                    let morph = (v * targets as u64 * per_target).max(64);
                    base + 16 + skin + morph
                } else {
                    base
                };
                assert_eq!(gp["gpu_bytes"], expected, "{tag}");
                vertices += v;
                indices += i.unwrap_or(0);
                max_targets = max_targets.max(targets);
            }
            assert_eq!(g["vertex_count"], file_vertices, "{tag}");
            assert_eq!(g["index_count"], file_indices, "{tag}");
            assert_eq!(g["drawn_vertex_count"], vertices, "{tag}");
            assert_eq!(g["drawn_index_count"], indices, "{tag}");
            assert_eq!(
                g["size_bytes"],
                unique_bytes(&file, fprims.iter().flat_map(primitive_accessors)),
                "{tag}"
            );
            assert_eq!(g["morph_targets"], max_targets, "{tag}");
            let sum: u64 = gprims
                .iter()
                .map(|p| p["gpu_bytes"].as_u64().unwrap())
                .sum();
            assert_eq!(g["gpu_bytes"], sum, "{tag}");
        }
    }
}

/// Every primitive mode, with and without indices (`Mesh_PrimitiveMode_*`), and a sparse
/// `POSITION` (SimpleSparseAccessor): the counts are the file's accessors' counts, the
/// size their packed bytes; the drawn counts are the converted lists' (strips, fans and
/// loops become indexed lists, then a triangle list without `NORMAL` is unwelded).
#[test]
fn file_counts_and_sizes_for_every_primitive_mode() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    let mut files: Vec<PathBuf> = (0..=15)
        .map(|n| {
            root.join(format!(
                "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_{n:02}.gltf"
            ))
        })
        .collect();
    files.push(
        root.join(
            "glTF-Sample-Models/SimpleSparseAccessor/glTF-Embedded/SimpleSparseAccessor.gltf",
        ),
    );
    let mut modes = std::collections::BTreeSet::new();
    for path in &files {
        let file = file_json(path);
        let got = inspect_json(&[path.to_str().unwrap()]);
        let count = |i: u64| file["accessors"][i as usize]["count"].as_u64().unwrap();
        for (m, f) in file["meshes"].as_array().unwrap().iter().enumerate() {
            let g = &got["meshes"][m];
            let tag = format!("{} mesh {m}", path.display());
            let fprims = f["primitives"].as_array().unwrap();
            for (p, fp) in fprims.iter().enumerate() {
                let gp = &g["primitives"][p];
                let vertices = count(fp["attributes"]["POSITION"].as_u64().unwrap());
                let indices = fp.get("indices").and_then(Value::as_u64).map(count);
                assert_eq!(gp["vertex_count"], vertices, "{tag}");
                assert_eq!(gp["index_count"], json!(indices), "{tag}");
                let size = unique_bytes(&file, primitive_accessors(fp));
                assert_eq!(gp["size_bytes"], size, "{tag}");
                // What is drawn: the corners of the converted list.
                let mode = fp["mode"].as_u64().unwrap_or(4);
                modes.insert(mode);
                let n = indices.unwrap_or(vertices);
                let corners = match mode {
                    0 | 1 | 4 => n,
                    2 => 2 * n,
                    3 => 2 * (n - 1),
                    5 | 6 => 3 * (n - 2),
                    _ => unreachable!(),
                };
                let drawn = gp["drawn_index_count"]
                    .as_u64()
                    .unwrap_or_else(|| gp["drawn_vertex_count"].as_u64().unwrap());
                assert_eq!(drawn, corners, "{tag} mode {mode}");
                let flat = mode >= 4 && fp["attributes"].get("NORMAL").is_none();
                if flat {
                    assert_eq!(gp["drawn_vertex_count"], corners, "{tag}");
                    assert_eq!(gp["drawn_index_count"], Value::Null, "{tag}");
                }
            }
            assert_eq!(
                g["size_bytes"],
                unique_bytes(&file, fprims.iter().flat_map(primitive_accessors)),
                "{tag}"
            );
        }
    }
    assert_eq!(modes.len(), 7, "every mode: {modes:?}");
}

/// A skinned triangle list without `NORMAL`: the file's 6 vertices and 12 indices, the
/// 12 unwelded corners drawn; the size is that of its five accessors.
#[test]
fn animation_skin_01_counts_by_hand_in_json_and_tree() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    let f = root.join("glTF-Asset-Generator/Animation_Skin/Animation_Skin_01.gltf");
    let v = inspect_json(&[f.to_str().unwrap()]);
    let m = &v["meshes"][0];
    let p = &m["primitives"][0];
    // POSITION and COLOR_0 (6 × VEC3 f32), indices (12 u32), WEIGHTS_0 (6 × VEC4 f32),
    // JOINTS_0 (6 × VEC4 u16).
    let size = 6 * 12 + 6 * 12 + 12 * 4 + 6 * 16 + 6 * 8;
    for g in [m, p] {
        assert_eq!(g["vertex_count"], 6, "{g}");
        assert_eq!(g["drawn_vertex_count"], 12, "{g}");
        assert_eq!(g["size_bytes"], size, "{g}");
        // 12 skinned vertices: 48 + 64 bytes each, 16 of counts, an empty morph buffer.
        assert_eq!(g["gpu_bytes"], 12 * 48 + 16 + 12 * 64 + 64, "{g}");
    }
    assert_eq!(
        (&m["index_count"], &m["drawn_index_count"]),
        (&json!(12), &json!(0))
    );
    assert_eq!(
        (&p["index_count"], &p["drawn_index_count"]),
        (&json!(12), &Value::Null)
    );
    let out = armature(&["inspect", f.to_str().unwrap()]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains(
            "  [0] (unnamed)  1 primitive, 6 vertices, 12 indices (drawn: 12 vertices, 0 indices), 336 B of accessors, 1.39 KiB on the GPU\n"
        ),
        "{text}"
    );
    assert!(
        text.contains(
            "      primitive 0: triangles, 6 vertices, 12 indices (drawn: 12 vertices, not indexed), POSITION COLOR_0 JOINTS_0 WEIGHTS_0, material 0\n"
        ),
        "{text}"
    );
}

/// The mesh objects keep every key they had, beside the new ones.
#[test]
fn mesh_json_keeps_its_keys() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    let f = root.join("glTF-Sample-Models/BoxTextured/glTF/BoxTextured.gltf");
    let v = inspect_json(&[f.to_str().unwrap()]);
    let keys = |v: &Value| -> Vec<String> { v.as_object().unwrap().keys().cloned().collect() };
    let mesh = keys(&v["meshes"][0]);
    for k in [
        "index",
        "name",
        "instances",
        "primitive_count",
        "vertex_count",
        "index_count",
        "gpu_bytes",
        "morph_targets",
        "primitives",
        "drawn_vertex_count",
        "drawn_index_count",
        "size_bytes",
    ] {
        assert!(mesh.iter().any(|m| m == k), "{k} in {mesh:?}");
    }
    let prim = keys(&v["meshes"][0]["primitives"][0]);
    for k in [
        "topology",
        "vertex_count",
        "index_count",
        "attributes",
        "material",
        "morph_targets",
        "gpu_bytes",
        "drawn_vertex_count",
        "drawn_index_count",
        "size_bytes",
    ] {
        assert!(prim.iter().any(|m| m == k), "{k} in {prim:?}");
    }
}

#[test]
fn box_textured_mesh_by_hand_in_json_and_tree() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    let f = root.join("glTF-Sample-Models/BoxTextured/glTF/BoxTextured.gltf");
    let v = inspect_json(&[f.to_str().unwrap()]);
    // 24 vertices (4 per face), 36 indices (2 triangles per face): 24·48 + 36·4 bytes on
    // the GPU; in the file 36 u16 indices, 24 × (position, normal: 12 bytes; uv: 8).
    assert_eq!(v["meshes"][0]["vertex_count"], 24);
    assert_eq!(v["meshes"][0]["index_count"], 36);
    assert_eq!(v["meshes"][0]["drawn_vertex_count"], 24);
    assert_eq!(v["meshes"][0]["drawn_index_count"], 36);
    assert_eq!(v["meshes"][0]["gpu_bytes"], 24 * 48 + 36 * 4);
    assert_eq!(v["meshes"][0]["size_bytes"], 36 * 2 + 24 * (12 + 12 + 8));
    assert_eq!(v["meshes"][0]["size_bytes"], 840);
    let out = armature(&["inspect", f.to_str().unwrap()]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains(
            "meshes:\n  [0] \"Mesh\"  1 primitive, 24 vertices, 36 indices, 840 B of accessors, 1.27 KiB on the GPU\n"
        ),
        "{text}"
    );
    assert!(
        text.contains("      primitive 0: triangles, 24 vertices, 36 indices, POSITION NORMAL TEXCOORD_0, material 0\n"),
        "{text}"
    );
    assert!(
        text.contains("materials:\n  [0] \"Texture\"  baseColor texture 0\n"),
        "{text}"
    );
}

#[test]
fn materials_name_the_files_slots() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    let slot_paths = [
        ("baseColor", "/pbrMetallicRoughness/baseColorTexture/index"),
        (
            "metallicRoughness",
            "/pbrMetallicRoughness/metallicRoughnessTexture/index",
        ),
        ("normal", "/normalTexture/index"),
        ("occlusion", "/occlusionTexture/index"),
        ("emissive", "/emissiveTexture/index"),
    ];
    let mut checked_slots = 0;
    for rel in [
        "glTF-Sample-Models/TextureTransformTest/glTF/TextureTransformTest.gltf",
        "glTF-Sample-Models/BoxTextured/glTF-Embedded/BoxTextured.gltf",
        // Its metallic-roughness image is missing: the slot still shows.
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_00.gltf",
    ] {
        let path = root.join(rel);
        let file = file_json(&path);
        let got = inspect_json(&[path.to_str().unwrap()]);
        let fmats = file["materials"].as_array().unwrap();
        assert_eq!(got["materials"].as_array().unwrap().len(), fmats.len());
        for (i, fm) in fmats.iter().enumerate() {
            let g = &got["materials"][i];
            assert_eq!(g["index"], i);
            assert_eq!(g["name"], fm["name"], "{rel} material {i}");
            let mut expected = serde_json::Map::new();
            for (slot, p) in slot_paths {
                if let Some(t) = fm.pointer(p) {
                    expected.insert(slot.to_owned(), t.clone());
                    checked_slots += 1;
                }
            }
            assert_eq!(g["textures"], Value::Object(expected), "{rel} material {i}");
        }
    }
    assert!(checked_slots >= 11, "{checked_slots} slots checked");
}

#[test]
fn textures_have_the_image_headers_resolution_format_and_sizes() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    let png = root.join("glTF-Sample-Models/BoxTextured/glTF/CesiumLogoFlat.png");
    let (w, h) = image::image_dimensions(&png).unwrap();
    let png_len = std::fs::metadata(&png).unwrap().len();
    let channels = image::open(&png).unwrap().color().channel_count();
    // The same image three ways: a file, a buffer view in the .glb, a data: URI.
    for (rel, uri) in [
        ("glTF/BoxTextured.gltf", json!("CesiumLogoFlat.png")),
        ("glTF-Binary/BoxTextured.glb", Value::Null),
        ("glTF-Embedded/BoxTextured.gltf", Value::Null),
    ] {
        let f = root.join("glTF-Sample-Models/BoxTextured").join(rel);
        let t = &inspect_json(&[f.to_str().unwrap()])["textures"];
        assert_eq!(t.as_array().unwrap().len(), 1, "{rel}");
        let t = &t[0];
        assert_eq!((&t["width"], &t["height"]), (&json!(w), &json!(h)), "{rel}");
        assert_eq!(t["format"], "PNG", "{rel}");
        assert_eq!(t["channels"], channels, "{rel}");
        assert_eq!(t["bit_depth"], 8, "{rel}");
        assert_eq!(t["encoded_bytes"], png_len, "{rel}");
        assert_eq!(t["decoded_bytes"], u64::from(w) * u64::from(h) * 4, "{rel}");
        assert_eq!(t["loaded"], true, "{rel}");
        assert_eq!(t["image"], 0, "{rel}");
        assert_eq!(
            t["used_by"],
            json!([{"material": 0, "slot": "baseColor"}]),
            "{rel}"
        );
        assert_eq!(t["uri"], uri, "{rel}");
    }
    // A JPEG.
    let dir = root.join("glTF-Sample-Models/MorphPrimitivesTest/glTF");
    let jpg = dir.join("uv_texture.jpg");
    let (w, h) = image::image_dimensions(&jpg).unwrap();
    let v = inspect_json(&[dir.join("MorphPrimitivesTest.gltf").to_str().unwrap()]);
    let t = &v["textures"][0];
    assert_eq!((&t["width"], &t["height"]), (&json!(w), &json!(h)));
    assert_eq!(t["format"], "JPEG");
    assert_eq!(
        t["channels"],
        image::open(&jpg).unwrap().color().channel_count()
    );
    assert_eq!(t["encoded_bytes"], std::fs::metadata(&jpg).unwrap().len());
    // A missing image: known from the file, not loaded, no size.
    let f = root.join("glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_00.gltf");
    let v = inspect_json(&[f.to_str().unwrap()]);
    let missing = v["textures"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| {
            t["uri"]
                .as_str()
                .is_some_and(|u| u.ends_with("MetallicRoughness_Nodes.png"))
        })
        .expect("the missing texture is listed");
    assert_eq!(missing["loaded"], false);
    assert_eq!(missing["width"], Value::Null);
    assert_eq!(missing["encoded_bytes"], Value::Null);
    // The tree.
    let f = root.join("glTF-Sample-Models/BoxTextured/glTF/BoxTextured.gltf");
    let text = String::from_utf8(armature(&["inspect", f.to_str().unwrap()]).stdout).unwrap();
    let (w, h) = image::image_dimensions(&png).unwrap();
    let line = format!(
        "textures:\n  [0] (unnamed)  image 0 (CesiumLogoFlat.png), PNG, {w}×{h}, {channels} channels of 8 bits, 2.38 KiB encoded, 173.91 KiB decoded, used by material 0 baseColor\n"
    );
    assert!(text.contains(&line), "{text}\nshould contain\n{line}");
}

/// The box around `(min, max)` transformed by the column-major `world`.
fn world_box(world: &[f64], min: &[f64], max: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut lo = vec![f64::INFINITY; 3];
    let mut hi = vec![f64::NEG_INFINITY; 3];
    for corner in 0..8 {
        let p = [
            if corner & 1 == 0 { min[0] } else { max[0] },
            if corner & 2 == 0 { min[1] } else { max[1] },
            if corner & 4 == 0 { min[2] } else { max[2] },
        ];
        for r in 0..3 {
            let x = world[r] * p[0] + world[4 + r] * p[1] + world[8 + r] * p[2] + world[12 + r];
            lo[r] = lo[r].min(x);
            hi[r] = hi[r].max(x);
        }
    }
    (lo, hi)
}

/// The bytes of buffer `i`: its file, or a `.glb`'s BIN chunk; `None` for a `data:` URI.
fn buffer(path: &Path, file: &Value, i: usize) -> Option<Vec<u8>> {
    match file["buffers"][i]["uri"].as_str() {
        Some(uri) if uri.starts_with("data:") => None,
        Some(uri) => std::fs::read(path.parent()?.join(uri)).ok(),
        None => {
            let bytes = std::fs::read(path).ok()?;
            let json_len = u32::from_le_bytes(bytes[12..16].try_into().ok()?) as usize;
            let at = 20 + json_len;
            let len = u32::from_le_bytes(bytes[at..at + 4].try_into().ok()?) as usize;
            Some(bytes[at + 8..at + 8 + len].to_vec())
        }
    }
}

/// The elements of a (non-sparse) accessor of floats or unsigned integers.
fn read_accessor(path: &Path, file: &Value, index: u64) -> Option<Vec<Vec<f64>>> {
    let a = &file["accessors"][index as usize];
    if a.get("sparse").is_some() {
        return None;
    }
    let view = &file["bufferViews"][a["bufferView"].as_u64()? as usize];
    let data = buffer(path, file, view["buffer"].as_u64()? as usize)?;
    let comps = match a["type"].as_str()? {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" => 4,
        _ => return None,
    };
    let size = match a["componentType"].as_u64()? {
        5121 => 1,
        5123 => 2,
        5125 | 5126 => 4,
        _ => return None,
    };
    let stride = view["byteStride"].as_u64().unwrap_or(comps * size) as usize;
    let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
        + a["byteOffset"].as_u64().unwrap_or(0) as usize;
    let kind = a["componentType"].as_u64()?;
    (0..a["count"].as_u64()? as usize)
        .map(|e| {
            (0..comps as usize)
                .map(|c| {
                    let at = start + e * stride + c * size as usize;
                    let b = data.get(at..at + size as usize)?;
                    Some(match kind {
                        5121 => f64::from(b[0]),
                        5123 => f64::from(u16::from_le_bytes([b[0], b[1]])),
                        5125 => f64::from(u32::from_le_bytes(b.try_into().ok()?)),
                        _ => f64::from(f32::from_le_bytes(b.try_into().ok()?)),
                    })
                })
                .collect()
        })
        .collect()
}

/// A mesh's box in its own space, over the vertices the loader keeps: POSITION's min/max,
/// except for an indexed triangle list without NORMAL, which the loader unwelds into the
/// vertices its indices name (read from the buffers). `None` when that cannot be read here
/// (strips and fans without normals, `data:` buffers, sparse accessors).
fn mesh_box(path: &Path, file: &Value, mesh: usize) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut lo = vec![f64::INFINITY; 3];
    let mut hi = vec![f64::NEG_INFINITY; 3];
    for p in file["meshes"][mesh]["primitives"].as_array()? {
        let pos = p["attributes"]["POSITION"].as_u64()?;
        let mode = p["mode"].as_u64().unwrap_or(4);
        let points: Vec<Vec<f64>> = if p["attributes"].get("NORMAL").is_none() && mode >= 4 {
            if mode != 4 {
                return None;
            }
            let all = read_accessor(path, file, pos)?;
            match p.get("indices") {
                Some(i) => read_accessor(path, file, i.as_u64()?)?
                    .iter()
                    .map(|i| all[i[0] as usize].clone())
                    .collect(),
                None => all,
            }
        } else {
            let a = &file["accessors"][pos as usize];
            vec![f64s(a.get("min")?), f64s(a.get("max")?)]
        };
        for q in points {
            for r in 0..3 {
                lo[r] = lo[r].min(q[r]);
                hi[r] = hi[r].max(q[r]);
            }
        }
    }
    Some((lo, hi))
}

/// Every `.gltf`/`.glb` of the corpus without skins or morph targets (nothing deforms,
/// so a node's box is its mesh's box under its world matrix), with the reference file.
fn undeformed_assets(root: &Path) -> Vec<(PathBuf, PathBuf)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|e| e == "json") {
                out.push(p);
            }
        }
    }
    let mut refs = Vec::new();
    walk(&root.join("expected"), &mut refs);
    refs.sort();
    refs.into_iter()
        .filter_map(|r| {
            let rel = r.strip_prefix(root.join("expected")).unwrap();
            let asset = root.join(rel.to_str().unwrap().trim_end_matches(".json"));
            let file = file_json(&asset);
            let morphs = file["meshes"].as_array().is_some_and(|ms| {
                ms.iter().any(|m| {
                    m["primitives"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .any(|p| p.get("targets").is_some())
                })
            });
            (file.get("skins").is_none() && !morphs).then_some((asset, r))
        })
        .collect()
}

#[test]
fn node_and_scene_bounds_lie_in_the_accessor_boxes_under_the_reference_world_matrices() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    let assets = undeformed_assets(&root);
    assert!(assets.len() >= 50, "{} assets", assets.len());
    let mut failures = Vec::new();
    let mut skipped = Vec::new();
    let mut boxes = 0;
    for (asset, reference) in &assets {
        let file = file_json(asset);
        let exp: Value =
            serde_json::from_str(&std::fs::read_to_string(reference).unwrap()).unwrap();
        let got = inspect_json(&[asset.to_str().unwrap()]);
        let name = asset.strip_prefix(&root).unwrap().display().to_string();
        let mut scene: Option<(Vec<f64>, Vec<f64>)> = None;
        let mut scene_known = true;
        for (g, e) in got["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .zip(exp["nodes"].as_array().unwrap())
        {
            let tag = format!("{name} node {}", e["index"]);
            let expected = match e["mesh"].as_u64() {
                Some(m) => match mesh_box(asset, &file, m as usize) {
                    Some((lo, hi)) => Some(world_box(&f64s(&e["world"]), &lo, &hi)),
                    None => {
                        skipped.push(tag);
                        scene_known = false;
                        continue;
                    }
                },
                None => None,
            };
            match (&g["bounds"], expected) {
                (Value::Null, None) => {}
                (b, Some((lo, hi))) if !b.is_null() => {
                    boxes += 1;
                    let scale = lo.iter().chain(&hi).fold(1.0f64, |m, x| m.max(x.abs()));
                    let (gl, gh) = (f64s(&b["min"]), f64s(&b["max"]));
                    // Exact bounds (every vertex) lie inside the accessor box's world box
                    // (equal for a box mesh; crates/loader/tests/exact_bounds.rs compares
                    // the exact values with gltf-transform's).
                    if !inside(&gl, &gh, &lo, &hi, 1e-5 * scale) {
                        failures.push(format!("{tag}: bounds {b}, outside {lo:?} {hi:?}"));
                    }
                    scene = Some(match scene {
                        None => (lo, hi),
                        Some((sl, sh)) => (
                            sl.iter().zip(&lo).map(|(a, b)| a.min(*b)).collect(),
                            sh.iter().zip(&hi).map(|(a, b)| a.max(*b)).collect(),
                        ),
                    });
                }
                (b, e) => failures.push(format!("{tag}: bounds {b}, expected {e:?}")),
            }
        }
        match (&got["bounds"], scene) {
            _ if !scene_known => {}
            (Value::Null, None) => {}
            (b, Some((lo, hi))) if !b.is_null() => {
                let scale = lo.iter().chain(&hi).fold(1.0f64, |m, x| m.max(x.abs()));
                if !inside(&f64s(&b["min"]), &f64s(&b["max"]), &lo, &hi, 1e-5 * scale) {
                    failures.push(format!("{name}: scene bounds {b}, outside {lo:?} {hi:?}"));
                }
            }
            (b, e) => failures.push(format!("{name}: scene bounds {b}, expected {e:?}")),
        }
    }
    assert!(
        boxes >= 100,
        "{boxes} node boxes checked; skipped: {skipped:?}"
    );
    assert!(skipped.len() <= 20, "skipped: {skipped:?}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn box_bounds_by_hand() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    // BoxTextured: the unit cube about the origin under a root matrix that turns it
    // (y, z) → (−z, y): still the cube [−0.5, 0.5]³; the root has no mesh.
    let f = root.join("glTF-Sample-Models/BoxTextured/glTF/BoxTextured.gltf");
    let v = inspect_json(&[f.to_str().unwrap()]);
    let cube = json!({"min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]});
    assert_eq!(v["bounds"], cube);
    assert_eq!(v["nodes"][0]["bounds"], Value::Null);
    assert_eq!(v["nodes"][1]["bounds"], cube);
    let text = String::from_utf8(armature(&["inspect", f.to_str().unwrap()]).stdout).unwrap();
    assert!(
        text.contains("scene bounds (-0.5, -0.5, -0.5)…(0.5, 0.5, 0.5)\n"),
        "{text}"
    );
    assert!(
        text.lines()
            .nth(2)
            .unwrap()
            .ends_with("bounds (-0.5, -0.5, -0.5)…(0.5, 0.5, 0.5)"),
        "{text}"
    );
}

#[test]
fn posed_bounds_follow_the_animation() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    // Animation_Node_00 animates a node's transform: its box at t is the mesh's box under
    // the posed world matrix, and differs from the rest pose's.
    let f = root.join("glTF-Asset-Generator/Animation_Node/Animation_Node_00.gltf");
    let file = file_json(&f);
    let rest = inspect_json(&[f.to_str().unwrap()]);
    let mut moved = 0;
    for t in ["0", "1.3"] {
        let posed = inspect_json(&[f.to_str().unwrap(), "--animation", "0", "--time", t]);
        for n in posed["nodes"].as_array().unwrap() {
            let Some(m) = n["mesh"].as_u64() else {
                assert_eq!(n["bounds"], Value::Null);
                continue;
            };
            let (lo, hi) = mesh_box(&f, &file, m as usize).unwrap();
            let (lo, hi) = world_box(&f64s(&n["world"]), &lo, &hi);
            assert!(close(&f64s(&n["bounds"]["min"]), &lo, 1e-5), "t {t}: {n}");
            assert!(close(&f64s(&n["bounds"]["max"]), &hi, 1e-5), "t {t}: {n}");
            let at_rest = rest["nodes"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["index"] == n["index"])
                .unwrap();
            moved += usize::from(at_rest["bounds"] != n["bounds"]);
        }
        assert_eq!(
            posed["bounds"], posed["nodes"][0]["bounds"],
            "one mesh node"
        );
    }
    assert!(moved >= 2, "the animation moves the box");
    // A skinned mesh: the posed box is that of the deformed vertices, not the bind pose's.
    let f = root.join("glTF-Asset-Generator/Animation_Skin/Animation_Skin_01.gltf");
    let a = inspect_json(&[f.to_str().unwrap(), "--animation", "0", "--time", "0"]);
    let b = inspect_json(&[f.to_str().unwrap(), "--animation", "0", "--time", "1"]);
    assert_ne!(a["bounds"], b["bounds"]);
}

#[test]
fn animations_list_name_duration_and_channel_targets() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    for rel in [
        "glTF-Asset-Generator/Animation_Node/Animation_Node_00.gltf",
        "glTF-Asset-Generator/Animation_Skin/Animation_Skin_01.gltf",
        "glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf",
    ] {
        let f = root.join(rel);
        let file = file_json(&f);
        let got = inspect_json(&[f.to_str().unwrap()]);
        let fa = file["animations"].as_array().unwrap();
        assert_eq!(
            got["animations"].as_array().unwrap().len(),
            fa.len(),
            "{rel}"
        );
        for (i, a) in fa.iter().enumerate() {
            let g = &got["animations"][i];
            assert_eq!(g["index"], i);
            assert_eq!(g["name"], a["name"], "{rel}");
            let channels = a["channels"].as_array().unwrap();
            assert_eq!(g["channel_count"], channels.len(), "{rel}");
            let samplers = a["samplers"].as_array().unwrap();
            let mut duration = 0.0f64;
            for (c, ch) in channels.iter().enumerate() {
                assert_eq!(g["channels"][c]["node"], ch["target"]["node"], "{rel}");
                assert_eq!(g["channels"][c]["path"], ch["target"]["path"], "{rel}");
                let input = samplers[ch["sampler"].as_u64().unwrap() as usize]["input"]
                    .as_u64()
                    .unwrap();
                duration = duration.max(f64s(&file["accessors"][input as usize]["max"])[0]);
            }
            let d = g["duration"].as_f64().unwrap();
            assert!((d - duration).abs() < 1e-6, "{rel}: {d} vs {duration}");
        }
    }
}

/// The tree prints a clip's duration rounded to 5 decimals, as it prints transforms
/// (issue 21: AnimatedMorphCube's last key, the `f32` 4.19999743, reads `4.2 s`, not
/// `4.1999974 s`); the JSON keeps the exact `f32`, in its shortest round-trip text.
#[test]
fn tree_durations_are_rounded_and_json_durations_exact() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    let f = root.join("glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf");
    let file = file_json(&f);
    let input = file["animations"][0]["samplers"][0]["input"]
        .as_u64()
        .unwrap();
    let max = f64s(&file["accessors"][input as usize]["max"])[0] as f32;
    let out = armature(&["inspect", f.to_str().unwrap()]);
    let text = String::from_utf8(out.stdout).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("  [0] \"Square\"  "))
        .unwrap_or_else(|| panic!("{text}"));
    let shown = line
        .strip_prefix("  [0] \"Square\"  ")
        .and_then(|l| l.split_once(" s, "))
        .map(|(d, _)| d)
        .unwrap_or_else(|| panic!("{line}"));
    assert_eq!(shown, "4.2", "{line}");
    assert_ne!(max, 4.2f32);
    let out = armature(&["inspect", f.to_str().unwrap(), "--json"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("\"duration\":4.1999974"), "{text}");
    let json: Value = serde_json::from_str(&text).unwrap();
    let duration = json["animations"][0]["duration"].as_f64().unwrap() as f32;
    assert_eq!(duration, max);
}

#[test]
fn extensions_used_and_required_with_support() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    let f = root.join("glTF-Sample-Models/TextureTransformTest/glTF/TextureTransformTest.gltf");
    let file = file_json(&f);
    let v = inspect_json(&[f.to_str().unwrap()]);
    let names: Vec<&Value> = v["extensions_used"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| &e["name"])
        .collect();
    let want: Vec<&Value> = file["extensionsUsed"].as_array().unwrap().iter().collect();
    assert_eq!(names, want);
    assert_eq!(
        v["extensions_used"][0],
        json!({"name": "KHR_texture_transform", "supported": true, "status": "read", "reason": null})
    );
    assert_eq!(v["extensions_required"], json!([]));
    let text = String::from_utf8(armature(&["inspect", f.to_str().unwrap()]).stdout).unwrap();
    assert!(
        text.contains("extensions used: KHR_texture_transform (read)\nextensions required: none\n"),
        "{text}"
    );
}

#[test]
fn an_unsupported_extension_is_listed_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("ext.gltf");
    std::fs::write(
        &f,
        r#"{"asset":{"version":"2.0"},"extensionsUsed":["EXT_made_up","KHR_materials_unlit"],
            "extensionsRequired":["KHR_materials_unlit"],"scenes":[{"nodes":[0]}],"nodes":[{}]}"#,
    )
    .unwrap();
    let v = inspect_json(&[f.to_str().unwrap()]);
    assert_eq!(
        v["extensions_used"],
        json!([{"name": "EXT_made_up", "supported": false, "status": "ignored",
                "reason": "it is not known to Armature"},
               {"name": "KHR_materials_unlit", "supported": true, "status": "read", "reason": null}])
    );
    assert_eq!(
        v["extensions_required"],
        json!([{"name": "KHR_materials_unlit", "supported": true, "status": "read", "reason": null}])
    );
    // No geometry at all.
    assert_eq!(v["bounds"], Value::Null);
    assert_eq!(v["nodes"][0]["bounds"], Value::Null);
    assert_eq!(v["meshes"], json!([]));
}

#[test]
fn mesh_files_urdf_and_ron_get_meshes_bounds_and_no_extensions() {
    let dir = tempfile::tempdir().unwrap();
    // One triangle with a normal per vertex: 3 vertices, indexed or not, bounds by hand.
    let obj = dir.path().join("tri.obj");
    std::fs::write(
        &obj,
        "v 0 0 0\nv 2 0 0\nv 0 3 -1\nvn 0 0 1\nf 1//1 2//1 3//1\n",
    )
    .unwrap();
    let v = inspect_json(&[obj.to_str().unwrap()]);
    assert_eq!(v["format"], "obj");
    assert_eq!(v["extensions_used"], json!([]));
    assert_eq!(v["extensions_required"], json!([]));
    assert_eq!(v["meshes"][0]["vertex_count"], 3, "{}", v["meshes"]);
    // Not glTF: the file's counts are the loaded ones, and there are no accessors.
    for m in [&v["meshes"][0], &v["meshes"][0]["primitives"][0]] {
        assert_eq!(m["drawn_vertex_count"], m["vertex_count"], "{m}");
        assert_eq!(m["drawn_index_count"], m["index_count"], "{m}");
        assert_eq!(m["size_bytes"], Value::Null, "{m}");
    }
    let attrs = &v["meshes"][0]["primitives"][0]["attributes"];
    assert!(
        attrs.as_array().unwrap().contains(&json!("POSITION")),
        "{attrs}"
    );
    assert!(
        attrs.as_array().unwrap().contains(&json!("NORMAL")),
        "{attrs}"
    );
    // OBJ is read as y-up metres, as written: the box is the vertices' box.
    let b = json!({"min": [0.0, 0.0, -1.0], "max": [2.0, 3.0, 0.0]});
    assert_eq!(v["bounds"], b);
    assert_eq!(v["nodes"][0]["bounds"], b);
    // An ASCII STL of the same triangle: the same box, no extensions.
    let stl = dir.path().join("tri.stl");
    std::fs::write(
        &stl,
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 2 0 0\nvertex 0 3 -1\nendloop\nendfacet\nendsolid t\n",
    )
    .unwrap();
    let v = inspect_json(&[stl.to_str().unwrap()]);
    assert_eq!(v["format"], "stl");
    assert_eq!(v["extensions_used"], json!([]));
    assert_eq!(v["meshes"][0]["vertex_count"], 3, "{}", v["meshes"]);
    assert_eq!(v["bounds"], b);
    // A RON scene and a URDF robot: meshes and bounds where they draw something.
    let ws = armature_testdata::workspace_root();
    let ron = ws.join("examples/scenes/robot.ron");
    let v = inspect_json(&[ron.to_str().unwrap()]);
    assert_eq!(v["extensions_used"], json!([]));
    assert!(!v["meshes"].as_array().unwrap().is_empty());
    assert!(v["bounds"].is_object());
    let drawn = v["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|n| n["bounds"].is_object())
        .count();
    let with_mesh = v["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|n| !n["mesh"].is_null())
        .count();
    assert_eq!(drawn, with_mesh);
    assert!(drawn > 0);
    if let Some(urdf_root) = armature_testdata::shared_dir("urdf-samples") {
        let mut found = None;
        for e in walk_files(&urdf_root) {
            if e.extension().is_some_and(|x| x == "urdf") {
                found = Some(e);
                break;
            }
        }
        let urdf = found.expect("a .urdf in urdf-samples");
        let out = armature(&["inspect", "--json", urdf.to_str().unwrap()]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["format"], "urdf");
        assert_eq!(v["extensions_used"], json!([]));
        assert!(v["meshes"].is_array() && v["materials"].is_array());
        assert_eq!(
            v["bounds"].is_null(),
            v["meshes"].as_array().unwrap().is_empty()
        );
    }
}

fn walk_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// `[gl, gh]` lies inside `[lo, hi]` (within `tol`) and is not empty.
fn inside(gl: &[f64], gh: &[f64], lo: &[f64], hi: &[f64], tol: f64) -> bool {
    (0..3).all(|k| gl[k] >= lo[k] - tol && gh[k] <= hi[k] + tol && gl[k] <= gh[k])
}
