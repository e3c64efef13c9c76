//! Reading what an encoded image's header says without decoding it: the format by its
//! magic bytes (PNG, JPEG, WebP, KTX 2), and for PNG (`IHDR`, `tRNS` before the first
//! `IDAT`) and JPEG (the frame header, after any segments) the size, channels and bit
//! depth. Every read is bounds-checked: a truncated or hostile header gives `None` fields,
//! never a panic.

pub use crate::gltf_summary::{ImageFormat, ImageHeader};

impl std::fmt::Display for ImageFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ImageFormat::Png => "PNG",
            ImageFormat::Jpeg => "JPEG",
            ImageFormat::Webp => "WebP",
            ImageFormat::Ktx2 => "KTX2",
        })
    }
}

/// Recognises an image by its magic bytes and reads what its header says (PNG `IHDR` and
/// `tRNS`, JPEG frame header); `None` for bytes that are none of the known formats.
pub fn read_header(bytes: &[u8]) -> Option<ImageHeader> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        return Some(png_header(bytes));
    }
    if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        return Some(jpeg_header(bytes));
    }
    let bare = |format| ImageHeader {
        format,
        size: None,
        channels: None,
        bit_depth: None,
        compression: None,
    };
    if bytes.len() >= 12 && &bytes[..4] == b"RIFF" && &bytes[8..12] == b"WEBP" {
        return Some(bare(ImageFormat::Webp));
    }
    if bytes.starts_with(b"\xABKTX 20\xBB\r\n\x1a\n") {
        return Some(ktx2_header(bytes));
    }
    None
}

fn le32(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(
        b.get(at..at.checked_add(4)?)?.try_into().ok()?,
    ))
}

/// KTX 2: `pixelWidth` and `pixelHeight` (bytes 20 and 24; a 1-D image's height of 0
/// counts as one row) and the colour model of the first descriptor block (at
/// `dfdByteOffset` + 12: the descriptor's total size, the block's two header words, then
/// the model byte): 163 is ETC1S, 166 UASTC.
fn ktx2_header(b: &[u8]) -> ImageHeader {
    let size = le32(b, 20)
        .zip(le32(b, 24))
        .filter(|&(w, _)| w > 0)
        .map(|(w, h)| (w, h.max(1)));
    let model = le32(b, 48)
        .and_then(|dfd| (dfd as usize).checked_add(12))
        .and_then(|at| b.get(at).copied());
    ImageHeader {
        format: ImageFormat::Ktx2,
        size,
        channels: None,
        bit_depth: None,
        compression: match model {
            Some(163) => Some("ETC1S"),
            Some(166) => Some("UASTC"),
            _ => None,
        },
    }
}

fn be32(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_be_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

fn be16(b: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_be_bytes(b.get(at..at + 2)?.try_into().ok()?))
}

/// PNG: `IHDR` (width, height, bit depth, colour type) is the first chunk; a `tRNS`
/// chunk before the first `IDAT` adds alpha to grey, RGB and palette images.
fn png_header(b: &[u8]) -> ImageHeader {
    let mut h = ImageHeader {
        format: ImageFormat::Png,
        size: None,
        channels: None,
        bit_depth: None,
        compression: None,
    };
    if b.get(12..16) != Some(b"IHDR") {
        return h;
    }
    let (Some(w), Some(ht), Some(&depth), Some(&color)) =
        (be32(b, 16), be32(b, 20), b.get(24), b.get(25))
    else {
        return h;
    };
    h.size = Some((w, ht));
    h.bit_depth = Some(depth);
    let base = match color {
        0 => 1,
        2 | 3 => 3,
        4 => 2,
        6 => 4,
        _ => return h,
    };
    let mut at = 8usize;
    let mut trns = false;
    while let (Some(len), Some(kind)) = (be32(b, at), b.get(at + 4..at + 8)) {
        match kind {
            b"tRNS" => trns = true,
            b"IDAT" | b"IEND" => break,
            _ => {}
        }
        at = match at.checked_add(12 + len as usize) {
            Some(next) => next,
            None => break,
        };
    }
    h.channels = Some(if trns && matches!(color, 0 | 2 | 3) {
        base + 1
    } else {
        base
    });
    h
}

/// JPEG: the segments are walked (each names its length) to the first start-of-frame
/// marker (`SOF0`–`SOF15` except `DHT`, `JPG` and `DAC`), which holds the precision,
/// height, width and component count.
fn jpeg_header(b: &[u8]) -> ImageHeader {
    let mut h = ImageHeader {
        format: ImageFormat::Jpeg,
        size: None,
        channels: None,
        bit_depth: None,
        compression: None,
    };
    let mut at = 2usize;
    while at + 4 <= b.len() {
        if b[at] != 0xFF {
            break;
        }
        let marker = b[at + 1];
        if marker == 0xFF {
            at += 1; // fill byte
            continue;
        }
        if (0xD0..=0xD9).contains(&marker) || marker == 0x01 {
            at += 2; // markers without a length
            continue;
        }
        let Some(len) = be16(b, at + 2) else { break };
        if (0xC0..=0xCF).contains(&marker) && !matches!(marker, 0xC4 | 0xC8 | 0xCC) {
            if let (Some(&precision), Some(height), Some(width), Some(&components)) = (
                b.get(at + 4),
                be16(b, at + 5),
                be16(b, at + 7),
                b.get(at + 9),
            ) {
                h.size = Some((u32::from(width), u32::from(height)));
                h.bit_depth = Some(precision);
                h.channels = Some(components);
            }
            break;
        }
        at += 2 + len as usize;
    }
    h
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn png(color: u8, extra: &[u8]) -> Vec<u8> {
        let mut b = b"\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR".to_vec();
        b.extend(300u32.to_be_bytes());
        b.extend(200u32.to_be_bytes());
        b.extend([8, color, 0, 0, 0, 0, 0, 0, 0]); // depth, colour, 3 flags, crc
        b.extend(extra);
        b.extend(b"\0\0\0\0IDAT\0\0\0\0");
        b
    }

    #[test]
    fn png_headers_give_size_depth_and_channels() {
        let h = read_header(&png(6, &[])).unwrap();
        assert_eq!(h.format, ImageFormat::Png);
        assert_eq!(
            (h.size, h.bit_depth, h.channels),
            (Some((300, 200)), Some(8), Some(4))
        );
        for (color, channels) in [(0, 1), (2, 3), (3, 3), (4, 2)] {
            assert_eq!(
                read_header(&png(color, &[])).unwrap().channels,
                Some(channels)
            );
        }
        // A palette with tRNS has alpha; tRNS after IDAT does not count.
        let trns = b"\0\0\0\x01tRNS\0\0\0\0\0";
        assert_eq!(read_header(&png(3, trns)).unwrap().channels, Some(4));
        let mut late = png(3, &[]);
        late.extend(trns);
        assert_eq!(read_header(&late).unwrap().channels, Some(3));
        // Truncated: the format is known, the rest is not.
        let cut = read_header(&png(6, &[])[..14]).unwrap();
        assert_eq!((cut.format, cut.size), (ImageFormat::Png, None));
    }

    #[test]
    fn jpeg_header_skips_segments_to_the_frame() {
        let mut b = vec![0xFF, 0xD8];
        b.extend([0xFF, 0xE1, 0x00, 0x06, 1, 2, 3, 4]); // APP1 with 4 bytes
        b.extend([0xFF, 0xC4, 0x00, 0x03, 9]); // DHT: not a frame
        b.extend([0xFF, 0xC2, 0x00, 0x11, 8, 0x01, 0x2C, 0x02, 0x80, 3]);
        let h = read_header(&b).unwrap();
        assert_eq!(h.format, ImageFormat::Jpeg);
        assert_eq!(
            (h.size, h.bit_depth, h.channels),
            (Some((640, 300)), Some(8), Some(3))
        );
        assert_eq!(read_header(b"GIF89a"), None);
    }
}
