//! `armature::inspect` as a library call (no binary is spawned): the document's nodes
//! against the shared reference world matrices of every sample, the streamed text against
//! the whole value, and the `"animation"` block of a posed file.

use std::path::{Path, PathBuf};

use armature::loader::{LoadOptions, load};
use serde_json::Value;

use armature_testdata::gltf_samples as samples;

/// Every `expected/**.json` with the sample it describes.
fn references(dir: &Path) -> Vec<(PathBuf, PathBuf)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.join("expected")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "json") {
                let rel = p.strip_prefix(dir.join("expected")).unwrap();
                let sample = dir.join(rel.with_extension(""));
                out.push((sample, p));
            }
        }
    }
    out.sort();
    out
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn the_documents_nodes_are_the_reference_world_matrices() {
    let Some(dir) = samples() else { return };
    let refs = references(&dir);
    assert!(refs.len() >= 10, "{} references", refs.len());
    for (sample, reference) in refs {
        let want: Value =
            serde_json::from_str(&std::fs::read_to_string(&reference).unwrap()).unwrap();
        let loaded = load(&sample, &LoadOptions::default()).unwrap();
        let doc = armature::inspect::inspection(sample.display().to_string(), &loaded).to_json();
        let name = sample.display();
        assert_eq!(doc["node_count"], want["node_count"], "{name}");
        assert_eq!(doc["scene"], want["scene"], "{name}");
        let (got, want) = (
            doc["nodes"].as_array().unwrap(),
            want["nodes"].as_array().unwrap(),
        );
        assert_eq!(got.len(), want.len(), "{name}");
        for (g, w) in got.iter().zip(want) {
            for key in ["index", "parent", "depth", "mesh", "skin", "camera"] {
                assert_eq!(g[key], w[key], "{name} node {}: {key}", w["index"]);
            }
            for (a, b) in floats(&g["world"]).iter().zip(floats(&w["world"])) {
                assert!(
                    (a - b).abs() <= 1e-4 * b.abs().max(1.0),
                    "{name}: {a} vs {b}"
                );
            }
        }
        // The streamed text is the whole value's.
        let inspection = armature::inspect::inspection(sample.display().to_string(), &loaded);
        let mut text = Vec::new();
        inspection.write_json(&mut text).unwrap();
        assert_eq!(
            String::from_utf8(text).unwrap(),
            format!("{doc}\n"),
            "{name}"
        );
    }
}

#[test]
fn a_posed_document_has_the_animation_block_and_the_posed_weights() {
    let Some(dir) = samples() else { return };
    let path = dir.join("glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf");
    let mut loaded = load(&path, &LoadOptions::default()).unwrap();
    let rest = armature::inspect::inspection("cube", &loaded).to_json();
    assert_eq!(rest.get("animation"), None);
    assert_eq!(rest["nodes"][0]["weights"], serde_json::json!([0.0, 0.0]));
    let (inspection, info) = armature::inspect::posed("cube", &mut loaded, 0, 0.05).unwrap();
    let doc = inspection.to_json();
    assert_eq!(doc["animation"]["index"], 0);
    assert_eq!(doc["animation"]["time"], 0.05);
    assert_eq!(
        info.duration,
        doc["animation"]["duration"].as_f64().unwrap() as f32
    );
    // Halfway between keys 1 and 2 of the weights sampler (0.001284 and 0.005064, 0).
    let w = floats(&doc["nodes"][0]["weights"]);
    assert!((w[0] - 0.003_174).abs() < 1e-5 && w[1] == 0.0, "{w:?}");
    assert!(inspection.to_tree().contains("posed by animation 0"));
    // GPU sizes with the render feature: 24 vertices · 48 + 36 indices · 4, the tangent
    // stream (24 · 16: the cube has TANGENT), plus the deformation buffers (16 + 64 +
    // 24 · 2 · 48: both targets move TANGENT too).
    assert_eq!(
        doc["meshes"][0]["gpu_bytes"],
        24 * 48 + 36 * 4 + 24 * 16 + 16 + 64 + 24 * 2 * 48
    );
}
