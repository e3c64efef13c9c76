//! EXT_texture_webp and KHR_texture_basisu: the box of BoxTextured with a 60×44 RGBA test
//! image (an alpha ramp, not a power of two), written by gltf-transform 4.5.1 as WebP
//! (sharp: lossy at quality 90, and lossless) and as KTX 2 (ktx2-encoder 0.6: ETC1S and
//! UASTC with Zstandard, sRGB, full mip chains); `tests/compressed/make_fixtures.mjs` made
//! them. The textures are referenced only from the extension's `source` (no PNG fallback).
//! Decoded pixels are compared with the PNG original.

use armature_testdata::glb;
use std::path::{Path, PathBuf};

use armature_loader::gltf::load_from_slice;
use armature_loader::{LoadError, LoadOptions, Loaded, load};
use serde_json::Value;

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
    assert!(
        t.mip_levels.is_empty(),
        "WebP levels are the renderer's to make"
    );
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

fn image_range(json: &Value) -> std::ops::Range<usize> {
    let v = json["images"][0]["bufferView"].as_u64().unwrap() as usize;
    let view = &json["bufferViews"][v];
    let at = view["byteOffset"].as_u64().unwrap_or(0) as usize;
    at..at + view["byteLength"].as_u64().unwrap() as usize
}

#[cfg(feature = "ktx2")]
mod ktx2 {
    use super::*;
    use armature_loader::Limits;
    use armature_loader::gltf::material::DecodeFailure;
    use armature_loader::gltf::texture_codecs::{BasisCodec, decode_ktx2};

    /// A box-filtered mip chain of the original in linear light (what the encoder's
    /// sRGB mip generation approximates), base excluded.
    fn reference_levels(w: u32, h: u32, base: &[u8]) -> Vec<(u32, u32, Vec<u8>)> {
        let to_lin = |v: u8| {
            let c = f64::from(v) / 255.0;
            if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        };
        let to_srgb = |l: f64| {
            let c = if l <= 0.0031308 {
                l * 12.92
            } else {
                1.055 * l.powf(1.0 / 2.4) - 0.055
            };
            (c * 255.0).round().clamp(0.0, 255.0) as u8
        };
        let mut out = Vec::new();
        let (mut cw, mut ch, mut cur) = (w, h, base.to_vec());
        while cw > 1 || ch > 1 {
            let (nw, nh) = ((cw / 2).max(1), (ch / 2).max(1));
            let mut next = vec![0u8; (nw * nh * 4) as usize];
            for y in 0..nh {
                for x in 0..nw {
                    for c in 0..4 {
                        let mut sum = 0.0;
                        let mut n = 0.0;
                        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            let (sx, sy) = ((2 * x + dx).min(cw - 1), (2 * y + dy).min(ch - 1));
                            let v = cur[((sy * cw + sx) * 4 + c) as usize];
                            sum += if c == 3 {
                                f64::from(v) / 255.0
                            } else {
                                to_lin(v)
                            };
                            n += 1.0;
                        }
                        let m = sum / n;
                        next[((y * nw + x) * 4 + c) as usize] = if c == 3 {
                            (m * 255.0).round() as u8
                        } else {
                            to_srgb(m)
                        };
                    }
                }
            }
            out.push((nw, nh, next.clone()));
            (cw, ch, cur) = (nw, nh, next);
        }
        out
    }

    /// The mean of channel `c` over an RGBA8 image, colour in linear light, alpha as is.
    fn linear_mean(img: &[u8], c: usize) -> f64 {
        let sum: f64 = img
            .chunks_exact(4)
            .map(|p| {
                let x = f64::from(p[c]) / 255.0;
                match c {
                    3 => x,
                    _ if x <= 0.04045 => x / 12.92,
                    _ => ((x + 0.055) / 1.055).powf(2.4),
                }
            })
            .sum();
        sum / (img.len() / 4) as f64
    }

    fn check(name: &str, codec: BasisCodec, base_db: f64) {
        let l = load(fixture(name), &LoadOptions::default()).unwrap();
        assert!(l.warnings.is_empty(), "{:?}", l.warnings);
        let t = texture(&l);
        let (w, h, png) = original();
        assert_eq!((t.width, t.height), (w, h));
        let (db, _) = psnr(&t.rgba8, &png, 0..4);
        assert!(
            db >= base_db && db < 80.0,
            "{name}: base level PSNR {db:.1} dB"
        );
        // The full chain the file holds: 60×44 → 30×22 → 15×11 → 7×5 → 3×2 → 1×1.
        let sizes: Vec<usize> = t.mip_levels.iter().map(Vec::len).collect();
        assert_eq!(sizes, [30 * 22, 15 * 11, 7 * 5, 3 * 2, 1].map(|n| n * 4));
        // Each level is the image at that size (the encoder's own downsampling, within
        // its codec's error): against a box filter of the original in linear light.
        for (i, ((_, _, want), got)) in reference_levels(w, h, &png)
            .iter()
            .zip(&t.mip_levels)
            .enumerate()
        {
            let level = i + 1;
            // The encoder filters with its own kernel, so only the first level is close
            // to a box filter texel by texel; every level keeps the image's mean (in linear
            // light, where the encoder filters sRGB data) as any normalised filter does.
            if level == 1 {
                let (db, _) = psnr(got, want, 0..4);
                assert!(db >= 22.0, "{name}: level 1 PSNR {db:.1} dB");
            }
            for c in 0..4 {
                let (m, o) = (linear_mean(got, c), linear_mean(&png, c));
                let tol = if c == 3 { 0.03 } else { 0.06 };
                assert!(
                    (m - o).abs() <= tol,
                    "{name}: level {level} channel {c} mean {m:.3}, original {o:.3}"
                );
            }
        }
        // The file says sRGB and which codec, as the transcoder read it.
        let bytes = std::fs::read(fixture(name)).unwrap();
        let (json, bin) = glb::split(&bytes);
        let img = &bin[image_range(&json)];
        let tr = decode_ktx2(img, &Limits::default()).unwrap_or_else(|_| panic!("{name}"));
        assert_eq!(tr.codec, codec);
        assert!(tr.srgb);
        assert_eq!(tr.levels.len(), 6);
        assert_eq!(tr.levels[0], t.rgba8);
    }

    #[test]
    fn etc1s_transcodes_to_the_image_with_its_mip_levels() {
        check("box_ktx2_etc1s.glb", BasisCodec::Etc1s, 26.0);
    }

    #[test]
    fn uastc_with_zstandard_transcodes_to_the_image_with_its_mip_levels() {
        check("box_ktx2_uastc.glb", BasisCodec::Uastc, 35.0);
    }

    /// The KTX 2 bytes of a fixture with `edit` applied to them, loaded.
    fn load_edited(name: &str, edit: impl Fn(&mut Vec<u8>)) -> Result<Loaded, LoadError> {
        let bytes = std::fs::read(fixture(name)).unwrap();
        let (mut json, bin) = glb::split(&bytes);
        let range = image_range(&json);
        let mut img = bin[range.clone()].to_vec();
        edit(&mut img);
        let mut out = bin[..range.start].to_vec();
        out.extend_from_slice(&img);
        let tail = &bin[range.end..];
        let v = json["images"][0]["bufferView"].as_u64().unwrap() as usize;
        json["bufferViews"][v]["byteLength"] = img.len().into();
        // Views after the image keep their place: pad the image back to its old length.
        if img.len() < range.len() {
            out.resize(range.start + range.len(), 0);
        }
        out.extend_from_slice(tail);
        json["buffers"][0]["byteLength"] = out.len().into();
        load_from_slice(&glb::join(&json, &out), None, &LoadOptions::default())
    }

    fn put32(b: &mut [u8], at: usize, v: u32) {
        b[at..at + 4].copy_from_slice(&v.to_le_bytes());
    }

    #[test]
    fn huge_dimensions_are_refused_before_transcoding() {
        for (at, what) in [(20, "width"), (24, "height")] {
            let e = load_edited("box_ktx2_uastc.glb", |b| put32(b, at, 1 << 30)).unwrap_err();
            assert!(
                matches!(e.cause(), LoadError::LimitExceeded { .. }),
                "{what}: {e}"
            );
            assert!(!e.to_string().contains('\n'));
        }
        // Straight to the decoder: the limits stop it at the header.
        let bytes = std::fs::read(fixture("box_ktx2_etc1s.glb")).unwrap();
        let (json, bin) = glb::split(&bytes);
        let mut img = bin[image_range(&json)].to_vec();
        put32(&mut img, 20, 100_000);
        put32(&mut img, 24, 100_000);
        assert!(matches!(
            decode_ktx2(&img, &Limits::default()),
            Err(DecodeFailure::Limit(_))
        ));
    }

    #[test]
    fn impossible_level_counts_and_shapes_are_undecodable_not_allocated() {
        // levelCount at byte 40, layerCount 32, faceCount 36, depth 28.
        // The 6 levels of a 60×44 image for a 4×4 one (which has 3).
        let l = load_edited("box_ktx2_etc1s.glb", |b| {
            put32(b, 20, 4);
            put32(b, 24, 4);
        })
        .unwrap();
        assert_eq!(l.textures[0], None);
        assert!(
            l.warnings
                .join("\n")
                .contains("declares 6 mip levels, but a 4×4 image has at most 3"),
            "{:?}",
            l.warnings
        );
        for (at, value, words) in [
            (40, 7, "malformed"),
            (40, 1 << 20, "malformed"),
            (40, u32::MAX, "malformed"),
            (32, 6, "not one 2-D image"),
            (36, 6, "not one 2-D image"),
            (28, 4, "not one 2-D image"),
        ] {
            let l = load_edited("box_ktx2_etc1s.glb", |b| put32(b, at, value)).unwrap();
            // The texture is left out with a warning naming why; the box still loads.
            assert_eq!(l.textures[0], None, "byte {at} = {value}");
            let w = l.warnings.join("\n");
            assert!(
                w.contains("KTX 2") && w.contains(words),
                "byte {at} = {value}: {w}"
            );
        }
    }

    #[test]
    fn truncated_and_corrupted_ktx2_never_panics() {
        for name in ["box_ktx2_uastc.glb", "box_ktx2_etc1s.glb"] {
            let bytes = std::fs::read(fixture(name)).unwrap();
            let (json, bin) = glb::split(&bytes);
            let img = bin[image_range(&json)].to_vec();
            let limits = Limits::default();
            for cut in [0, 11, 12, 79, 80, 100, img.len() / 2, img.len() - 1] {
                assert!(
                    decode_ktx2(&img[..cut], &limits).is_err(),
                    "{name}: cut at {cut}"
                );
            }
            // Every byte flipped in turn, and set to 0xFF (huge counts and lengths): an
            // error or an image, never a panic or an allocation the limits do not allow.
            let mut decoded = 0;
            for i in 0..img.len() {
                for value in [img[i] ^ 0xA5, 0xFF] {
                    let mut b = img.clone();
                    b[i] = value;
                    if decode_ktx2(&b, &limits).is_ok() {
                        decoded += 1;
                    }
                }
            }
            // Flipped texel bytes still transcode (to other colours); header bytes do not.
            assert!(decoded > 0 && decoded < 2 * img.len(), "{name}: {decoded}");
        }
    }

    /// Found by the `load_gltf_compressed` fuzz target (2026-12-25): an ETC1S image whose
    /// slice data drives basisu 0.1.0's index decoding (`etc1s.rs`, `decode_slice_indices`)
    /// past `u32` — a panic where overflow checks are on (these tests, the fuzz build),
    /// wrapped arithmetic otherwise. The panic is the transcoder's, inside the loader's
    /// `catch_unwind`: the texture is left out with a warning naming the Basis data, and
    /// the box loads.
    #[test]
    fn a_transcoder_overflow_is_a_texture_left_out() {
        let bytes = std::fs::read(fixture("fuzz_etc1s_index_overflow.glb")).unwrap();
        let l = load_from_slice(&bytes, None, &LoadOptions::default()).unwrap();
        assert_eq!(l.textures[0], None);
        let w = l.warnings.join("\n");
        assert!(
            w.contains("KTX 2") && w.contains("Basis data is corrupt"),
            "{w}"
        );
        assert_eq!(l.scene.assets.meshes.len(), 1);
    }
}
