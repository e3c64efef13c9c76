//! KHR_texture_basisu: KTX 2 images in Basis Universal (ETC1S with BasisLZ, or UASTC,
//! optionally Zstandard-supercompressed), transcoded to RGBA8 with every mip level the file
//! holds (see ARCHITECTURE.md, "Compressed glTF: the decoders").
//!
//! The container is validated by the `ktx2` crate (every section and level inside the
//! file) and its header checked against the loader's image limits (side, pixels, a
//! level count no longer than the mip chain of that size, a single 2-D image) before the
//! `basisu` transcoder sees it or anything is allocated; each level transcoded must come
//! back exactly `width × height × 4` bytes. The transcoded bytes are the texels as
//! encoded (sRGB-encoded for an sRGB file, as a PNG's are): the material slot says how
//! they are read, as glTF defines.

use crate::error::LoadError;
use crate::gltf::material::DecodeFailure;
use crate::options::Limits;

/// The 12 bytes every KTX 2 file starts with.
pub const KTX2_MAGIC: &[u8; 12] = b"\xABKTX 20\xBB\r\n\x1a\n";

/// The Basis Universal codec of a KTX 2 image, as its data format descriptor's colour
/// model says (what `gltf-transform inspect` reports as a texture's `compression`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BasisCodec {
    /// ETC1S, BasisLZ-supercompressed.
    Etc1s,
    /// UASTC (4×4 LDR), raw or Zstandard-supercompressed.
    Uastc,
}

impl BasisCodec {
    /// The name gltf-transform prints (`ETC1S`, `UASTC`).
    pub fn name(self) -> &'static str {
        match self {
            BasisCodec::Etc1s => "ETC1S",
            BasisCodec::Uastc => "UASTC",
        }
    }
}

/// `ktx2::Reader::new`, after the checks it lacks: `ktx2` 0.5.0 panics on a basic data
/// format descriptor whose texel block dimension byte is 255 (`NonZeroU8::new(dim + 1)`
/// overflows), so every descriptor block is walked here first; and a panic inside it all
/// the same is caught. `Err` says what is wrong, in words.
fn reader(bytes: &[u8]) -> Result<ktx2::Reader<&[u8]>, String> {
    let word = |at: usize| -> Option<u32> {
        Some(u32::from_le_bytes(
            bytes.get(at..at.checked_add(4)?)?.try_into().ok()?,
        ))
    };
    let malformed = || "the container is malformed (unexpected end of buffer)".to_owned();
    let (Some(dfd), Some(dfd_len)) = (word(48), word(52)) else {
        return Err(malformed());
    };
    let (start, end) = (dfd as usize, dfd as usize + dfd_len as usize);
    if dfd_len < 4 || end > bytes.len() {
        return Err(malformed());
    }
    // After the descriptor's total size: blocks of (vendor | type, version | size).
    let mut at = start + 4;
    while at + 8 <= end {
        let (Some(w0), Some(w1)) = (word(at), word(at + 4)) else {
            return Err(malformed());
        };
        let size = (w1 >> 16) as usize;
        if size < 8 || at + size > end {
            return Err(malformed());
        }
        // A basic block (vendor 0, type 0): texel block dimensions at bytes 12..16.
        if w0 == 0 && size >= 16 && bytes[at + 12..at + 16].contains(&255) {
            return Err("its data format descriptor is malformed (a texel block of 256)".into());
        }
        at += size;
    }
    match std::panic::catch_unwind(|| ktx2::Reader::new(bytes)) {
        Ok(Ok(r)) => Ok(r),
        Ok(Err(e)) => Err(format!("the container is malformed ({e})")),
        Err(_) => Err("the container is malformed (its reader stopped)".into()),
    }
}

/// The Basis codec of KTX 2 bytes, from the colour model of the descriptor; `None` when
/// the bytes are not a readable KTX 2 container or hold another format.
pub fn basis_codec(bytes: &[u8]) -> Option<BasisCodec> {
    let reader = reader(bytes).ok()?;
    match reader.color_model()? {
        ktx2::ColorModel::ETC1S => Some(BasisCodec::Etc1s),
        ktx2::ColorModel::UASTC => Some(BasisCodec::Uastc),
        _ => None,
    }
}

/// A transcoded KTX 2 image: RGBA8 levels, the base first, each half the size of the one
/// before (rounded down, at least 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Transcoded {
    /// Base width in pixels.
    pub width: u32,
    /// Base height in pixels.
    pub height: u32,
    /// The levels' RGBA8 texels, base first.
    pub levels: Vec<Vec<u8>>,
    /// The codec the file used.
    pub codec: BasisCodec,
    /// The descriptor's transfer function is sRGB.
    pub srgb: bool,
}

impl Transcoded {
    /// The base level, its size and the levels below it, as the loader's textures keep
    /// them, with the file's own bytes `ktx2` (kept for a renderer that transcodes them to
    /// a GPU block format: `Texture::basis`).
    pub fn into_decoded(mut self, ktx2: &[u8]) -> super::material::Decoded {
        let below = self.levels.split_off(1.min(self.levels.len()));
        let base = self.levels.pop().unwrap_or_default();
        (self.width, self.height, base, below, Some(ktx2.into()))
    }
}

/// `true` for KTX 2 bytes: by their media type `image/ktx2`, or by their magic.
pub fn is_ktx2(bytes: &[u8], mime: Option<&str>) -> bool {
    mime == Some("image/ktx2") || bytes.starts_with(KTX2_MAGIC)
}

fn undecodable(why: impl std::fmt::Display) -> DecodeFailure {
    DecodeFailure::Undecodable(format!("cannot decode the KTX 2 image: {why}"))
}

/// Transcodes a KTX 2 Basis Universal image to RGBA8, every level the file holds, after
/// checking its header against `limits` (an oversized image is an error, as for PNG; a
/// malformed or unsupported one is [`DecodeFailure::Undecodable`], a warning).
pub fn decode_ktx2(bytes: &[u8], limits: &Limits) -> Result<Transcoded, DecodeFailure> {
    let reader = reader(bytes).map_err(undecodable)?;
    let header = reader.header();
    let (w, h) = (header.pixel_width, header.pixel_height.max(1));
    let side = w.max(h);
    if side > limits.max_image_dimension {
        return Err(DecodeFailure::Limit(LoadError::limit(
            format!("a KTX 2 image side ({w}×{h})"),
            u64::from(side),
            u64::from(limits.max_image_dimension),
            "pixels",
        )));
    }
    let pixels = u64::from(w) * u64::from(h);
    if pixels > limits.max_image_pixels {
        return Err(DecodeFailure::Limit(LoadError::limit(
            format!("a KTX 2 image ({w}×{h})"),
            pixels,
            limits.max_image_pixels,
            "pixels",
        )));
    }
    if header.pixel_depth > 1 || header.layer_count > 1 || header.face_count != 1 {
        return Err(undecodable(format!(
            "it is not one 2-D image (depth {}, {} layers, {} faces)",
            header.pixel_depth, header.layer_count, header.face_count
        )));
    }
    let chain = 32 - side.leading_zeros();
    let levels = header.level_count.max(1);
    if levels > chain {
        return Err(undecodable(format!(
            "it declares {levels} mip levels, but a {w}×{h} image has at most {chain}"
        )));
    }
    if let Some(format) = header.format {
        return Err(undecodable(format!(
            "it holds {format:?} texels, not Basis Universal (KHR_texture_basisu)"
        )));
    }
    let codec = match reader.color_model() {
        Some(ktx2::ColorModel::ETC1S) => BasisCodec::Etc1s,
        Some(ktx2::ColorModel::UASTC) => BasisCodec::Uastc,
        other => {
            return Err(undecodable(format!(
                "its colour model {other:?} is neither ETC1S nor UASTC"
            )));
        }
    };
    // Each level's inflated size, which the transcoder allocates as the level index says:
    // at most the level's 4×4 blocks of 16 bytes (UASTC's size; ETC1S levels declare 0).
    for (i, level) in reader.levels().enumerate() {
        let (lw, lh) = ((w >> i).max(1), (h >> i).max(1));
        let blocks = u64::from(lw.div_ceil(4)) * u64::from(lh.div_ceil(4));
        if level.uncompressed_byte_length > blocks * 16 {
            return Err(undecodable(format!(
                "level {i} declares {} bytes, more than a {lw}×{lh} image's {blocks} blocks hold",
                level.uncompressed_byte_length
            )));
        }
    }
    let srgb = reader.transfer_function() == Some(ktx2::TransferFunction::SRGB);
    let transcode = || -> Result<Vec<Vec<u8>>, String> {
        let t = basisu::Transcoder::new(bytes).map_err(|e| format!("{e:?}"))?;
        let mut out = Vec::with_capacity(levels as usize);
        for level in 0..levels {
            let (lw, lh) = ((w >> level).max(1), (h >> level).max(1));
            let texels = t
                .transcode(
                    level,
                    basisu::TargetFormat::Rgba32,
                    basisu::DecodeFlags::NONE,
                )
                .map_err(|e| format!("level {level}: {e:?}"))?;
            if texels.len() as u64 != u64::from(lw) * u64::from(lh) * 4 {
                return Err(format!(
                    "level {level} came out {} bytes for {lw}×{lh}",
                    texels.len()
                ));
            }
            out.push(texels);
        }
        Ok(out)
    };
    let levels = match std::panic::catch_unwind(transcode) {
        Ok(Ok(levels)) => levels,
        Ok(Err(why)) => return Err(undecodable(format!("the Basis data is corrupt ({why})"))),
        Err(_) => {
            return Err(undecodable(
                "the Basis data is corrupt (the transcoder stopped)",
            ));
        }
    };
    Ok(Transcoded {
        width: w,
        height: h,
        levels,
        codec,
        srgb,
    })
}
