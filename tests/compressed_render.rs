//! Renders of compressed glTF files (made by gltf-transform: `crates/loader/tests/compressed`)
//! match their uncompressed originals' silhouettes: Draco-compressed meshes (within the
//! quantisation step) and the textured box with its texture as KTX 2 and WebP. (The
//! facade builds the loader with its default features, the three decoders among them.)

use std::path::{Path, PathBuf};

use armature::loader::{LoadOptions, load};
use armature::render::RenderError;
use armature::still::{StillError, StillOptions, render_still};

const BACKGROUND: [u8; 3] = [255, 0, 255];

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("crates/loader/tests/compressed")
        .join(name)
}

/// Which pixels are not the background, or `None` (after saying why) without a GPU
/// adapter where none is required.
fn silhouette(path: &Path) -> Option<Vec<bool>> {
    let mut loaded = load(path, &LoadOptions::default()).unwrap();
    let options = StillOptions {
        width: 96,
        height: 72,
        samples: 1,
        software: true,
        background: Some(BACKGROUND),
        ..Default::default()
    };
    match render_still(&mut loaded, &options) {
        Ok(s) => Some(s.image.pixels().map(|p| p.0[..3] != BACKGROUND).collect()),
        Err(StillError::Render(e @ RenderError::NoAdapter { .. }))
            if !armature_testdata::adapter_required() =>
        {
            eprintln!("skipping: {e}");
            None
        }
        Err(e) => panic!("{}: {e}", path.display()),
    }
}

/// Pixels on which two silhouettes differ, and how many pixels the original covers.
fn compare(original: &Path, compressed: &str, most: usize) {
    let (Some(a), Some(b)) = (silhouette(original), silhouette(&fixture(compressed))) else {
        return;
    };
    let covered = a.iter().filter(|&&x| x).count();
    let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    assert!(
        covered > 500,
        "{compressed}: the original covers {covered} pixels"
    );
    assert!(
        differ <= most,
        "{compressed}: {differ} of {covered} pixels differ from the original's silhouette"
    );
}

#[test]
fn compressed_files_render_with_the_originals_silhouettes() {
    let Some(dir) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let dir = dir.join("glTF-Sample-Models");
    let engine = dir.join("2CylinderEngine/glTF-Binary/2CylinderEngine.glb");
    let bx = dir.join("BoxTextured/glTF-Binary/BoxTextured.glb");
    // Draco: 14-bit positions move edges by well under a pixel; a few edge pixels may
    // round the other way.
    compare(&engine, "engine_draco_edgebreaker.glb", 40);
    compare(&bx, "box_draco_sequential.glb", 8);
    // Texture codecs change colours, never the shape.
    for name in [
        "box_ktx2_etc1s.glb",
        "box_ktx2_uastc.glb",
        "box_webp_lossy.glb",
    ] {
        compare(&bx, name, 0);
    }
}
