//! EXT_texture_webp and KHR_texture_basisu: the box of BoxTextured with a 60×44 RGBA test
//! image (an alpha ramp, not a power of two), written by gltf-transform 4.5.1 as WebP
//! (sharp: lossy at quality 90, and lossless); `tests/compressed/make_fixtures.mjs` made
//! them. The textures are referenced only from the extension's `source` (no PNG fallback).
//! Decoded pixels are compared with the PNG original.

use std::path::{Path, PathBuf};

use armature_loader::{LoadOptions, Loaded, load};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/compressed")
        .join(name)
}

/// The original image: 60×44 RGBA8.
fn original() -> (u32, u32, Vec<u8>) {
    let img = image::load_from_memory(&std::fs::read(fixture("rgba.png")).unwrap())
        .unwrap()
        .into_rgba8();
    (img.width(), img.height(), img.into_raw())
}

/// The one texture of a fixture, as the load decoded it.
fn texture(l: &Loaded) -> &armature_scenegraph::Texture {
    assert_eq!(l.textures.len(), 1);
    let id = l.textures[0].expect("the texture loaded");
    &l.scene.assets.textures[id]
}

/// Peak signal-to-noise ratio of channels `channels` of two RGBA8 images (dB), and the
/// largest difference.
fn psnr(a: &[u8], b: &[u8], channels: std::ops::Range<usize>) -> (f64, u8) {
    assert_eq!(a.len(), b.len());
    let (mut se, mut n, mut max) = (0f64, 0f64, 0u8);
    for (p, q) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        for c in channels.clone() {
            let d = p[c].abs_diff(q[c]);
            se += f64::from(d) * f64::from(d);
            n += 1.0;
            max = max.max(d);
        }
    }
    let mse = se / n;
    (10.0 * (255.0 * 255.0 / mse.max(1e-12)).log10(), max)
}

#[cfg(feature = "webp")]
#[test]
fn lossless_webp_is_the_png_exactly() {
    let l = load(fixture("box_webp_lossless.glb"), &LoadOptions::default()).unwrap();
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    let t = texture(&l);
    let (w, h, png) = original();
    assert_eq!((t.width, t.height), (w, h));
    // Exact wherever the pixel shows; libwebp's encoder (without `exact`) writes what it
    // likes under fully transparent pixels, whose colour glTF leaves undefined.
    let mut transparent = 0;
    for (i, (p, q)) in t.rgba8.chunks_exact(4).zip(png.chunks_exact(4)).enumerate() {
        assert_eq!(p[3], q[3], "alpha of pixel {i}");
        if q[3] > 0 {
            assert_eq!(p, q, "pixel {i}");
        } else {
            transparent += 1;
        }
    }
    assert_eq!(transparent, 1, "only the corner pixel is fully transparent");
}

#[cfg(feature = "webp")]
#[test]
fn lossy_webp_is_close_to_the_png_with_its_alpha() {
    let l = load(fixture("box_webp_lossy.glb"), &LoadOptions::default()).unwrap();
    let t = texture(&l);
    let (w, h, png) = original();
    assert_eq!((t.width, t.height), (w, h));
    // The same pixels as libwebp's own decoder gives (through sharp, made by the fixture
    // script): the decoders round YUV → RGB alike, up to a step.
    let libwebp =
        image::load_from_memory(&std::fs::read(fixture("webp_lossy_by_libwebp.png")).unwrap())
            .unwrap()
            .into_rgba8()
            .into_raw();
    let (db, max) = psnr(&t.rgba8, &libwebp, 0..4);
    assert!(
        max <= 3 && db >= 45.0,
        "against libwebp: {db:.1} dB, up to {max}"
    );
    // Against the original: quality 90 with 4:2:0 chroma over hard blue edges (the
    // checkerboard) is close, not equal (equal would mean the PNG was compared with
    // itself).
    let (rgb, _) = psnr(&t.rgba8, &png, 0..3);
    assert!((22.0..60.0).contains(&rgb), "RGB PSNR {rgb:.1} dB");
    // WebP keeps alpha in its own plane, lossless by default.
    let (_, alpha) = psnr(&t.rgba8, &png, 3..4);
    assert!(alpha <= 2, "alpha differs by up to {alpha}");
}

