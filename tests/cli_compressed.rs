//! Issue 25 on the command line: `convert IN OUT.glb --meshopt` writes
//! EXT_meshopt_compression that inspect reads back with the original's counts, and
//! `--variant NAME` (KHR_materials_variants) changes what render draws and what inspect
//! reports; an unknown variant is one line and exit 1.
#![cfg(feature = "cli")]

use std::process::{Command, Output};

use armature_testdata::succeeded_on_adapter;
use serde_json::Value;

fn armature(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armature"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> Value {
    let out = armature(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn convert_meshopt_round_trips_through_inspect() {
    let Some(root) = armature_testdata::gltf_samples() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let input = root.join("glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb");
    let out = dir.path().join("engine.glb");
    let plain = dir.path().join("plain.glb");
    for (file, extra) in [(&out, Some("--meshopt")), (&plain, None)] {
        let mut args = vec!["convert", input.to_str().unwrap(), file.to_str().unwrap()];
        args.extend(extra);
        let r = armature(&args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    assert!(
        std::fs::metadata(&out).unwrap().len() * 2 < std::fs::metadata(&plain).unwrap().len(),
        "meshopt should at least halve the engine"
    );
    let a = json(&["inspect", plain.to_str().unwrap(), "--json"]);
    let b = json(&["inspect", out.to_str().unwrap(), "--json"]);
    assert_eq!(
        b["extensions_required"],
        serde_json::json!([{"name": "EXT_meshopt_compression", "supported": true,
                            "status": "read", "reason": null}])
    );
    for key in [
        "render_vertex_count",
        "upload_vertex_count",
        "bounds",
        "node_count",
    ] {
        assert_eq!(a[key], b[key], "{key}");
    }
    let meshes = b["meshes"].as_array().unwrap();
    assert_eq!(meshes.len(), a["meshes"].as_array().unwrap().len());
    for (m, n) in meshes.iter().zip(a["meshes"].as_array().unwrap()) {
        assert_eq!(m["compression"], "EXT_meshopt_compression");
        assert_eq!(n["compression"], Value::Null);
        assert_eq!(m["vertex_count"], n["vertex_count"]);
    }
}

/// One triangle facing the camera, material 0 white by default, variant "red" red.
const VARIANTS: &str = r#"{
  "asset": {"version": "2.0"},
  "extensionsUsed": ["KHR_materials_variants"],
  "extensions": {"KHR_materials_variants": {"variants": [{"name": "red"}]}},
  "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],
  "materials": [{"name": "white", "extensions": {"KHR_materials_unlit": {}}},
                {"name": "red", "pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]},
                 "extensions": {"KHR_materials_unlit": {}}}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0,
     "extensions": {"KHR_materials_variants": {"mappings": [{"material": 1, "variants": [0]}]}}}]}],
  "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]}]
}"#;

#[test]
fn variant_flag_on_inspect_and_render() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("v.gltf");
    std::fs::write(&file, VARIANTS).unwrap();
    let f = file.to_str().unwrap();
    let d = json(&["inspect", f, "--json", "--variant", "red"]);
    assert_eq!(
        d["variants"],
        serde_json::json!([{"name": "red", "active": true}])
    );
    assert_eq!(d["meshes"][0]["primitives"][0]["material"], 1);
    let d = json(&["inspect", f, "--json"]);
    assert_eq!(d["variants"][0]["active"], false);
    assert_eq!(d["meshes"][0]["primitives"][0]["material"], 0);
    let out = armature(&["inspect", f, "--variant", "green"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains(r#"no material variant "green": its variants are "red""#),
        "{err}"
    );
    // Rendered: the default draws white, the variant red, in the middle of the image.
    let mut centre = Vec::new();
    for variant in [None, Some("red")] {
        let png = dir
            .path()
            .join(format!("{}.png", variant.unwrap_or("default")));
        let mut args = vec![
            "render",
            f,
            "-o",
            png.to_str().unwrap(),
            "--size",
            "64x64",
            "--software",
            "--background",
            "#000000",
        ];
        if let Some(v) = variant {
            args.extend(["--variant", v]);
        }
        let out = armature(&args);
        if !succeeded_on_adapter(&out) {
            return;
        }
        let img = armature::render::image::open(&png).unwrap().to_rgba8();
        // The brightest pixel: the triangle (unlit), whatever the framing.
        let p = img
            .pixels()
            .max_by_key(|p| p.0[0] as u32 + p.0[1] as u32 + p.0[2] as u32)
            .unwrap()
            .0;
        centre.push(p);
    }
    let [white, red] = [centre[0], centre[1]];
    assert!(
        white[0] > 200 && white[1] > 200 && white[2] > 200,
        "{white:?}"
    );
    assert!(red[0] > 200 && red[1] < 40 && red[2] < 40, "{red:?}");
}
