//! What several loader benches share: the generated many-node glTF, the `../shared`
//! folder, criterion's stored medians and quartiles of paired ratios.

// Each bench uses only some of these.
#![allow(dead_code)]

use std::path::PathBuf;

use serde_json::json;

/// A glTF of `n` nodes: a 4-ary tree of TRS and matrix nodes, every 10th drawing one
/// shared triangle mesh (about 120 bytes of JSON a node).
pub(crate) fn generated(n: usize) -> Vec<u8> {
    let mut nodes = Vec::with_capacity(n);
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 1..n {
        children[(i - 1) / 4].push(i);
    }
    for (i, c) in children.into_iter().enumerate() {
        let f = i as f32;
        let mut node = if i % 7 == 3 {
            json!({"matrix": [1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, f * 0.01, 0.5, 0, 1]})
        } else {
            let (s, c) = (f * 0.001).sin_cos();
            json!({"translation": [0.1, f * 0.001, 0.2], "rotation": [0, s, 0, c], "scale": [1, 1, 1]})
        };
        node["name"] = json!(format!("node{i}"));
        if !c.is_empty() {
            node["children"] = json!(c);
        }
        if i % 10 == 0 {
            node["mesh"] = json!(0);
        }
        nodes.push(node);
    }
    let doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]
    });
    serde_json::to_vec(&doc).unwrap()
}

/// `../shared` beside the project root.
pub(crate) fn shared() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared")
}

/// The bytes of a file under `../shared/gltf-samples`, `None` when it is missing.
pub(crate) fn gltf_sample(path: &str) -> Option<Vec<u8>> {
    std::fs::read(shared().join("gltf-samples").join(path)).ok()
}

/// The median of a finished benchmark, from criterion's estimates file.
pub(crate) fn median_ns(group: &str, id: &str) -> Option<f64> {
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target"));
    let text = std::fs::read_to_string(
        target
            .join("criterion")
            .join(group)
            .join(id)
            .join("new/estimates.json"),
    )
    .ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v["median"]["point_estimate"].as_f64()
}

/// The lower quartile, median and upper quartile of `ratios` (sorted in place; not empty).
pub(crate) fn quartiles(ratios: &mut [f64]) -> (f64, f64, f64) {
    ratios.sort_by(f64::total_cmp);
    let at = |p: f64| ratios[((ratios.len() - 1) as f64 * p).round() as usize];
    (at(0.25), at(0.5), at(0.75))
}
