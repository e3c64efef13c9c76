//! `inspect` of compressed files: the same document as the uncompressed original (node
//! matrices; for Draco, which welds and may drop degenerate triangles, bounds within the
//! quantisation step), and each texture's `compression` and each mesh's compression as
//! gltf-transform reports them.

use std::path::{Path, PathBuf};

use armature_loader::inspect::Inspection;
use armature_loader::{LoadOptions, load};
use serde_json::Value;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/compressed")
        .join(name)
}

fn doc(path: &Path) -> Value {
    let loaded = load(path, &LoadOptions::default()).unwrap();
    Inspection::new(path.display().to_string(), &loaded).to_json()
}

#[cfg(feature = "ktx2")]
#[test]
fn ktx2_textures_report_their_basis_codec_and_size() {
    for (name, codec) in [
        ("box_ktx2_etc1s.glb", "ETC1S"),
        ("box_ktx2_uastc.glb", "UASTC"),
    ] {
        let d = doc(&fixture(name));
        let t = &d["textures"][0];
        assert_eq!(t["compression"], codec, "{name}");
        assert_eq!(t["mime_type"], "image/ktx2");
        assert_eq!(t["format"], "KTX2");
        assert_eq!(
            (t["width"].clone(), t["height"].clone()),
            (60.into(), 44.into())
        );
        assert_eq!(t["loaded"], true);
        assert_eq!(t["slots"], serde_json::json!(["baseColorTexture"]));
        // Plain meshes: no mesh compression.
        assert_eq!(d["meshes"][0]["compression"], Value::Null);
    }
}

#[cfg(feature = "webp")]
#[test]
fn webp_textures_have_no_compression_as_gltf_transform_says() {
    let d = doc(&fixture("box_webp_lossy.glb"));
    assert_eq!(d["textures"][0]["compression"], "");
    assert_eq!(d["textures"][0]["format"], "WebP");
    assert_eq!(d["textures"][0]["loaded"], true);
}

#[cfg(feature = "draco")]
#[test]
fn draco_meshes_report_their_compression_and_the_original_nodes() {
    let Some(dir) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let original =
        doc(&dir.join("glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb"));
    let draco = doc(&fixture("engine_draco_edgebreaker.glb"));
    let meshes = draco["meshes"].as_array().unwrap();
    assert_eq!(meshes.len(), original["meshes"].as_array().unwrap().len());
    for m in meshes {
        assert_eq!(m["compression"], "KHR_draco_mesh_compression");
    }
    for m in original["meshes"].as_array().unwrap() {
        assert_eq!(m["compression"], Value::Null);
    }
    // The same node rows: names, parents, and world matrices to f32 rounding
    // (gltf-transform writes matrices as translation/rotation/scale).
    let (a, b) = (
        draco["nodes"].as_array().unwrap(),
        original["nodes"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x["name"], y["name"]);
        assert_eq!(x["parent"], y["parent"]);
        let (wx, wy) = (
            x["world"].as_array().unwrap(),
            y["world"].as_array().unwrap(),
        );
        assert_eq!(wx.len(), 16);
        let scale = wy
            .iter()
            .fold(1f64, |s, v| s.max(v.as_f64().unwrap().abs()));
        for (p, q) in wx.iter().zip(wy) {
            let (p, q) = (p.as_f64().unwrap(), q.as_f64().unwrap());
            assert!(
                (p - q).abs() <= 1e-5 * scale,
                "{} world {p} against {q}",
                x["name"]
            );
        }
    }
}
