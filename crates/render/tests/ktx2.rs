//! KHR_texture_basisu on the GPU: the KTX 2 fixtures of the loader's tests (BoxTextured
//! with a 60×44 RGBA image as ETC1S and as UASTC, full mip chains) are drawn with their
//! texture transcoded to the device's block format (BC7 on lavapipe) and, as the
//! reference, with the same texture uploaded as the RGBA8 the loader transcoded; the two
//! pictures must agree within the codecs' error, near (base level) and far (the file's
//! small mip levels) alike, and must differ from the untextured box.

mod common;

use std::path::PathBuf;

use armature_render::{HeadlessRenderer, RenderCamera};
use armature_scenegraph::{Scene, TextureId};
use image::RgbaImage;

const W: u32 = 96;
const H: u32 = 96;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../loader/tests/compressed")
        .join(name)
}

/// The fixture's scene and its one texture.
fn load(name: &str) -> (Scene, TextureId) {
    let l = armature_loader::load(fixture(name), &armature_loader::LoadOptions::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    let (id, t) = l.scene.assets.textures.iter().next().expect("a texture");
    assert!(t.basis.is_some(), "{name}: the loader kept no KTX 2 bytes");
    (l.scene, id)
}

fn draw(r: &mut HeadlessRenderer, scene: &Scene, camera: &RenderCamera) -> RgbaImage {
    r.renderer().clear_cache();
    let (img, stats) = r.render_with_stats(scene, camera).unwrap();
    assert!(stats.warnings.is_empty(), "{:?}", stats.warnings);
    img
}

fn check(name: &str) {
    let Some(mut r) = common::software(W, H, common::exact()) else {
        return;
    };
    let features = r.gpu().device.features();
    let (compressed, id) = load(name);
    let codec = armature_render::basis::codec(&compressed.assets.textures[id]).expect("a codec");
    let expected = armature_render::basis::block_format(features, true, codec);
    eprintln!(
        "{} ({:?}): KTX 2 goes to {expected:?}",
        r.adapter_info().name,
        features & armature_render::basis::COMPRESSION_FEATURES
    );
    if common::adapter_required() {
        // lavapipe exposes BC: the compressed path must be the one tested.
        assert!(
            expected.is_some(),
            "no block format on {}",
            r.adapter_info().name
        );
    }
    let (mut rgba8, _) = load(name);
    rgba8.assets.textures[id].basis = None;
    let (mut untextured, _) = load(name);
    for (_, m) in untextured.assets.materials.iter_mut() {
        m.base_color_texture = None;
    }
    let camera = RenderCamera::default_for(&compressed, 1.0);
    // In a 12×12 image the box covers a few pixels a side: sampled from the small mip
    // levels.
    let Some(mut small) = common::software(12, 12, common::exact()) else {
        return;
    };
    for (view, r) in [("near", &mut r), ("far", &mut small)] {
        let camera = &camera;
        let a = draw(r, &compressed, camera);
        let format = r.renderer().texture_format(id, true);
        assert_eq!(
            format,
            Some(expected.unwrap_or(wgpu::TextureFormat::Rgba8UnormSrgb)),
            "{name}"
        );
        let b = draw(r, &rgba8, camera);
        assert_eq!(
            r.renderer().texture_format(id, true),
            Some(wgpu::TextureFormat::Rgba8UnormSrgb)
        );
        let c = draw(r, &untextured, camera);
        // Up to 2 % of the small image's 144 pixels: 2 edge pixels.
        let diff = common::differing_fraction(&a, &b, 10);
        eprintln!(
            "{name} {view}: {format:?} against RGBA8: {:.2} % differ",
            diff * 100.0
        );
        if diff > 0.02 {
            let out = std::env::temp_dir();
            a.save(out.join(format!("{name}_{view}_block.png"))).ok();
            b.save(out.join(format!("{name}_{view}_rgba8.png"))).ok();
        }
        assert!(
            diff <= 0.02,
            "{name} {view}: {:.2} % of the pixels differ between {format:?} and RGBA8",
            diff * 100.0
        );
        let covered = common::differing_fraction(&b, &c, 10);
        assert!(
            covered > 0.1,
            "{name} {view}: the texture does not show ({covered})"
        );
    }
}

#[test]
fn uastc_transcoded_to_a_block_format_renders_like_rgba8() {
    check("box_ktx2_uastc.glb");
}

#[test]
fn etc1s_transcoded_to_a_block_format_renders_like_rgba8() {
    check("box_ktx2_etc1s.glb");
}
