//! KHR_texture_basisu on the GPU: a KTX 2 (Basis Universal ETC1S or UASTC) texture is
//! transcoded at upload to a block-compressed format the device supports, instead of the
//! RGBA8 texels the loader also keeps (`Texture::basis` holds the file).
//!
//! The format ([`block_format`]): with `TEXTURE_COMPRESSION_BC` (desktop GPUs, and Mesa's
//! lavapipe, which has no ETC2 or ASTC) BC7 for UASTC and BC3 (BC1 colour, BC4 alpha) for
//! ETC1S, whose blocks were designed to map onto BC1's (its BC7 transcode is visibly
//! worse: up to 44 levels off the RGBA8 decode in the render test, against BC3's), else ASTC 4×4 (`TEXTURE_COMPRESSION_ASTC`, most
//! mobile GPUs), else ETC2 RGBA8 (`TEXTURE_COMPRESSION_ETC2`), each in its sRGB form for
//! colour slots; a device with none of them, a base size that is not a whole number of
//! 4×4 blocks (which block formats require), a build without the `ktx2` feature, or a
//! file that does not transcode cleanly gets the RGBA8 upload as before. The file's own
//! mip levels are uploaded, all of them (a block-compressed chain cannot be completed by
//! filtering on the CPU, so a file with fewer levels than the full chain is sampled with
//! those). BC3 rather than BC1 for ETC1S: the same colour blocks, and alpha kept.
//!
//! The transcoder (`basisu` 0.1, pure Rust) is given only files whose header matches the
//! texture (size, a level count within the mip chain); its levels must come back exactly
//! the size of their blocks, and a panic inside it is caught and means RGBA8.

use armature_scenegraph::Texture;

/// Texel blocks of every format chosen here: 4×4.
pub const BLOCK: u32 = 4;

/// The Basis Universal codec of a KTX 2 file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Codec {
    /// ETC1S (BasisLZ): made to transcode to BC1/BC3 (and ETC) blocks directly.
    Etc1s,
    /// UASTC 4×4 LDR: transcodes to BC7 near-losslessly.
    Uastc,
}

/// The block-compressed format a KTX 2 texture of `codec` is transcoded to on a device
/// with `features`, in its sRGB form when `srgb`; `None`: none is supported (RGBA8 then).
pub fn block_format(
    features: wgpu::Features,
    srgb: bool,
    codec: Codec,
) -> Option<wgpu::TextureFormat> {
    use wgpu::TextureFormat as F;
    if features.contains(wgpu::Features::TEXTURE_COMPRESSION_BC) {
        Some(match (codec, srgb) {
            (Codec::Uastc, true) => F::Bc7RgbaUnormSrgb,
            (Codec::Uastc, false) => F::Bc7RgbaUnorm,
            (Codec::Etc1s, true) => F::Bc3RgbaUnormSrgb,
            (Codec::Etc1s, false) => F::Bc3RgbaUnorm,
        })
    } else if features.contains(wgpu::Features::TEXTURE_COMPRESSION_ASTC) {
        Some(F::Astc {
            block: wgpu::AstcBlock::B4x4,
            channel: if srgb {
                wgpu::AstcChannel::UnormSrgb
            } else {
                wgpu::AstcChannel::Unorm
            },
        })
    } else if features.contains(wgpu::Features::TEXTURE_COMPRESSION_ETC2) {
        Some(if srgb {
            F::Etc2Rgba8UnormSrgb
        } else {
            F::Etc2Rgba8Unorm
        })
    } else {
        None
    }
}

/// The device features the renderer asks for so that [`block_format`] finds one.
pub const COMPRESSION_FEATURES: wgpu::Features = wgpu::Features::TEXTURE_COMPRESSION_BC
    .union(wgpu::Features::TEXTURE_COMPRESSION_ASTC)
    .union(wgpu::Features::TEXTURE_COMPRESSION_ETC2);

/// Bytes of one 4×4 block of `format` (all chosen formats: 16).
#[cfg(feature = "ktx2")]
fn block_bytes(_format: wgpu::TextureFormat) -> u64 {
    16
}

/// Transcodes `t`'s KTX 2 file to `format` (one of [`block_format`]'s), every level the
/// file holds, base first; `Err` (why) when it has none, does not match the texture or
/// does not transcode cleanly.
#[cfg(feature = "ktx2")]
pub fn transcode(t: &Texture, format: wgpu::TextureFormat) -> Result<Vec<Vec<u8>>, String> {
    let bytes = t.basis.as_deref().ok_or("not a KTX 2 texture")?;
    if !t.width.is_multiple_of(BLOCK) || !t.height.is_multiple_of(BLOCK) {
        return Err(format!(
            "its size {}x{} is not a whole number of 4x4 blocks",
            t.width, t.height
        ));
    }
    let target = match format {
        wgpu::TextureFormat::Bc7RgbaUnorm | wgpu::TextureFormat::Bc7RgbaUnormSrgb => {
            basisu::TargetFormat::Bc7Rgba
        }
        wgpu::TextureFormat::Bc3RgbaUnorm | wgpu::TextureFormat::Bc3RgbaUnormSrgb => {
            basisu::TargetFormat::Bc3Rgba
        }
        wgpu::TextureFormat::Astc {
            block: wgpu::AstcBlock::B4x4,
            ..
        } => basisu::TargetFormat::Astc4x4Rgba,
        wgpu::TextureFormat::Etc2Rgba8Unorm | wgpu::TextureFormat::Etc2Rgba8UnormSrgb => {
            basisu::TargetFormat::Etc2Rgba
        }
        other => return Err(format!("{other:?} is not a Basis Universal target")),
    };
    let run = || -> Result<Vec<Vec<u8>>, String> {
        let tr = basisu::Transcoder::new(bytes).map_err(|e| format!("{e:?}"))?;
        if tr.base_dimensions() != (t.width, t.height) {
            return Err(format!(
                "the file is {:?}, the texture {}x{}",
                tr.base_dimensions(),
                t.width,
                t.height
            ));
        }
        let chain = 32 - t.width.max(t.height).leading_zeros();
        let levels = tr.level_count().max(1);
        if levels > chain || tr.layer_count() > 1 || tr.face_count() > 1 {
            return Err("it is not one 2-D image with a valid mip chain".into());
        }
        let mut out = Vec::with_capacity(levels as usize);
        for level in 0..levels {
            let (w, h) = ((t.width >> level).max(1), (t.height >> level).max(1));
            let blocks = u64::from(w.div_ceil(BLOCK)) * u64::from(h.div_ceil(BLOCK));
            let want = blocks * block_bytes(format);
            if tr
                .output_size(level, target)
                .map_err(|e| format!("{e:?}"))? as u64
                != want
            {
                return Err(format!("level {level} has the wrong size"));
            }
            let data = tr
                .transcode(level, target, basisu::DecodeFlags::NONE)
                .map_err(|e| format!("level {level}: {e:?}"))?;
            if data.len() as u64 != want {
                return Err(format!("level {level} came out {} bytes", data.len()));
            }
            out.push(data);
        }
        Ok(out)
    };
    std::panic::catch_unwind(run).unwrap_or_else(|_| Err("the transcoder stopped".into()))
}

/// The codec of `t`'s KTX 2 file; `None` when it has none, or it is neither (or does not
/// open).
#[cfg(feature = "ktx2")]
pub fn codec(t: &Texture) -> Option<Codec> {
    let bytes = t.basis.as_deref()?;
    let source = std::panic::catch_unwind(|| {
        basisu::Transcoder::new(bytes)
            .ok()
            .map(|tr| tr.source_format())
    })
    .ok()
    .flatten()?;
    match source {
        basisu::SourceFormat::Etc1s => Some(Codec::Etc1s),
        basisu::SourceFormat::UastcLdr => Some(Codec::Uastc),
        _ => None,
    }
}

/// Without the `ktx2` feature nothing is transcoded.
#[cfg(not(feature = "ktx2"))]
pub fn codec(_t: &Texture) -> Option<Codec> {
    None
}

/// Without the `ktx2` feature nothing is transcoded.
#[cfg(not(feature = "ktx2"))]
pub fn transcode(_t: &Texture, _format: wgpu::TextureFormat) -> Result<Vec<Vec<u8>>, String> {
    Err("this build has no Basis Universal transcoder (feature `ktx2`)".into())
}

/// Uploads `t` block-compressed when it holds a KTX 2 file and the device supports a
/// [`block_format`]: the texture and its format, or `None` for the RGBA8 upload.
pub fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    t: &Texture,
    srgb: bool,
) -> Option<(wgpu::Texture, wgpu::TextureFormat)> {
    let format = block_format(device.features(), srgb, codec(t)?)?;
    let levels = transcode(t, format).ok()?;
    let texture = crate::materials::create_2d(
        device,
        queue,
        t,
        levels.len() as u32,
        format,
        &levels.concat(),
    );
    Some((texture, format))
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::{Features as Fe, TextureFormat as F};

    #[test]
    fn bc_first_then_astc_then_etc2_then_none() {
        let all = COMPRESSION_FEATURES;
        let u = Codec::Uastc;
        assert_eq!(block_format(all, true, u), Some(F::Bc7RgbaUnormSrgb));
        assert_eq!(block_format(all, false, u), Some(F::Bc7RgbaUnorm));
        assert_eq!(
            block_format(Fe::TEXTURE_COMPRESSION_BC, true, Codec::Etc1s),
            Some(F::Bc3RgbaUnormSrgb)
        );
        assert_eq!(
            block_format(all, false, Codec::Etc1s),
            Some(F::Bc3RgbaUnorm)
        );
        let no_bc = Fe::TEXTURE_COMPRESSION_ASTC | Fe::TEXTURE_COMPRESSION_ETC2;
        assert_eq!(
            block_format(no_bc, true, Codec::Etc1s),
            Some(F::Astc {
                block: wgpu::AstcBlock::B4x4,
                channel: wgpu::AstcChannel::UnormSrgb
            })
        );
        assert_eq!(
            block_format(Fe::TEXTURE_COMPRESSION_ETC2, false, u),
            Some(F::Etc2Rgba8Unorm)
        );
        assert_eq!(
            block_format(Fe::TEXTURE_COMPRESSION_ETC2, true, Codec::Etc1s),
            Some(F::Etc2Rgba8UnormSrgb)
        );
        // Other features alone, or none: RGBA8.
        assert_eq!(block_format(Fe::POLYGON_MODE_LINE, true, u), None);
        assert_eq!(block_format(Fe::empty(), false, u), None);
        // Every chosen format has 4×4 blocks of 16 bytes, as the transcode assumes.
        for srgb in [false, true] {
            for codec in [Codec::Etc1s, Codec::Uastc] {
                for f in [all, no_bc, Fe::TEXTURE_COMPRESSION_ETC2] {
                    let format = block_format(f, srgb, codec).unwrap();
                    assert_eq!(format.block_dimensions(), (BLOCK, BLOCK));
                    assert_eq!(format.block_copy_size(None), Some(16));
                    assert_eq!(format.is_srgb(), srgb);
                }
            }
        }
    }

    #[cfg(feature = "ktx2")]
    #[test]
    fn textures_that_are_not_whole_blocks_or_not_ktx2_are_refused() {
        let mut t = Texture {
            name: None,
            width: 6,
            height: 4,
            rgba8: vec![0; 6 * 4 * 4],
            mip_levels: Vec::new(),
            sampler: Default::default(),
            basis: None,
        };
        assert!(transcode(&t, F::Bc7RgbaUnorm).is_err());
        t.basis = Some(vec![0u8; 64].into());
        let err = transcode(&t, F::Bc7RgbaUnorm).unwrap_err();
        assert!(err.contains("4x4 blocks"), "{err}");
        t.width = 8;
        // Not a KTX 2 file: an error, not a panic.
        assert!(transcode(&t, F::Bc7RgbaUnorm).is_err());
    }
}
