//! What a glTF file says about itself that the loaded [`Scene`](armature_scenegraph::Scene)
//! does not keep, for tools that describe files (`armature inspect`): the extensions it
//! uses and requires, each image's encoding (format, resolution, channels, bit depth and
//! encoded size), which image each texture shows, which texture each material slot names,
//! and each primitive's attribute names as the file spells them.
//!
//! The summary is made once per load from the already parsed document: no second parse,
//! and no image is decoded for it. An image's encoding is read from its header, the first
//! [`HEADER_BYTES`] bytes at most: from its buffer view, from the start of its `data:`
//! URI, or from its file (opened through the load's trust policy; not at all under
//! [`LoadOptions::skip_images`](crate::LoadOptions::skip_images)). An image that cannot be
//! read or recognised gets `None` in the fields it could not fill; the load itself reports
//! missing images of the materials it converts.

use std::io::Read;

use base64::Engine;

use crate::gltf::document::{Buffers, SUPPORTED_EXTENSIONS};
use crate::gltf::uri::{self, Resolver, Uri};

/// At most this many bytes of an image are read for its header (PNG: the chunks before
/// the first `IDAT`; JPEG: the segments before the frame header, which EXIF data can push
/// tens of kilobytes in).
pub const HEADER_BYTES: usize = 64 * 1024;

/// What a glTF file says about its extensions, images, textures, material slots and
/// primitive attributes (see the [module docs](self)).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GltfSummary {
    /// The file's `extensionsUsed`, in its order.
    pub extensions_used: Vec<String>,
    /// The file's `extensionsRequired`, in its order.
    pub extensions_required: Vec<String>,
    /// Every image, by image index.
    pub images: Vec<ImageSummary>,
    /// For every texture (by texture index), the image it shows.
    pub texture_images: Vec<usize>,
    /// For every material (by material index), the texture each slot names.
    pub materials: Vec<MaterialSlots>,
    /// For every mesh (by mesh index), the attribute names of each primitive the loader
    /// keeps (those with a `POSITION`), in the order of the loaded mesh's primitives:
    /// `POSITION`, `NORMAL`, `TEXCOORD_0`, `JOINTS_0`, `_CUSTOM`, … as the file names them
    /// (including sets Armature does not read, such as `TEXCOORD_1`).
    pub attributes: Vec<Vec<Vec<String>>>,
}

/// The texture index each slot of a material names (`None`: the slot is not used).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MaterialSlots {
    /// `pbrMetallicRoughness.baseColorTexture`.
    pub base_color: Option<usize>,
    /// `pbrMetallicRoughness.metallicRoughnessTexture`.
    pub metallic_roughness: Option<usize>,
    /// `normalTexture`.
    pub normal: Option<usize>,
    /// `occlusionTexture`.
    pub occlusion: Option<usize>,
    /// `emissiveTexture`.
    pub emissive: Option<usize>,
}

impl MaterialSlots {
    /// The slots by their glTF names (`baseColor`, `metallicRoughness`, `normal`,
    /// `occlusion`, `emissive`), in that order.
    pub fn named(&self) -> [(&'static str, Option<usize>); 5] {
        [
            ("baseColor", self.base_color),
            ("metallicRoughness", self.metallic_roughness),
            ("normal", self.normal),
            ("occlusion", self.occlusion),
            ("emissive", self.emissive),
        ]
    }
}

/// An encoded image format, recognised by its first bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ImageFormat {
    /// PNG.
    Png,
    /// JPEG.
    Jpeg,
    /// WebP (`EXT_texture_webp`).
    Webp,
    /// KTX 2 (`KHR_texture_basisu`).
    Ktx2,
}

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

/// One image of the file, as far as its declaration and header tell.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImageSummary {
    /// The image's name.
    pub name: Option<String>,
    /// Its URI for messages when it is a file (`None` for a buffer view; a `data:` URI is
    /// cut after its header).
    pub uri: Option<String>,
    /// The declared `mimeType` (or the `data:` URI's media type).
    pub mime_type: Option<String>,
    /// The encoded size in bytes: the buffer view's length, the decoded length of the
    /// `data:` URI, or the file's size; `None` when the file could not be opened.
    pub encoded_bytes: Option<u64>,
    /// The header's description, `None` when the header was not read or not recognised.
    pub header: Option<ImageHeader>,
}

/// What an image header says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageHeader {
    /// The format, from the magic bytes.
    pub format: ImageFormat,
    /// Width and height in pixels (`None` for WebP and KTX 2, whose headers are not read).
    pub size: Option<(u32, u32)>,
    /// Channels: 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA (a PNG palette or colour key with
    /// `tRNS` counts its alpha; a JPEG has 1, 3 or 4 components).
    pub channels: Option<u8>,
    /// Bits per channel (PNG: 1–16; JPEG: 8 or 12).
    pub bit_depth: Option<u8>,
}

impl GltfSummary {
    /// Summarises `doc`; images are found through `buffers` and `resolver` as the load
    /// finds them.
    pub fn of(doc: &gltf::Document, buffers: &Buffers<'_>, resolver: &Resolver<'_>) -> Self {
        GltfSummary {
            extensions_used: doc.extensions_used().map(str::to_owned).collect(),
            extensions_required: doc.extensions_required().map(str::to_owned).collect(),
            images: doc
                .images()
                .map(|i| image_summary(&i, buffers, resolver))
                .collect(),
            texture_images: doc.textures().map(|t| t.source().index()).collect(),
            materials: doc.materials().map(|m| material_slots(&m)).collect(),
            attributes: doc
                .meshes()
                .map(|m| {
                    m.primitives()
                        .filter(|p| p.get(&gltf::Semantic::Positions).is_some())
                        .map(|p| p.attributes().map(|(s, _)| s.to_string()).collect())
                        .collect()
                })
                .collect(),
        }
    }

    /// `true` when Armature reads (or may safely ignore) the extension's data.
    pub fn is_supported(extension: &str) -> bool {
        SUPPORTED_EXTENSIONS.contains(&extension)
    }
}

fn material_slots(m: &gltf::Material<'_>) -> MaterialSlots {
    let pbr = m.pbr_metallic_roughness();
    MaterialSlots {
        base_color: pbr.base_color_texture().map(|t| t.texture().index()),
        metallic_roughness: pbr
            .metallic_roughness_texture()
            .map(|t| t.texture().index()),
        normal: m.normal_texture().map(|t| t.texture().index()),
        occlusion: m.occlusion_texture().map(|t| t.texture().index()),
        emissive: m.emissive_texture().map(|t| t.texture().index()),
    }
}

fn image_summary(
    image: &gltf::Image<'_>,
    buffers: &Buffers<'_>,
    resolver: &Resolver<'_>,
) -> ImageSummary {
    let mut out = ImageSummary {
        name: image.name().map(str::to_owned),
        ..Default::default()
    };
    match image.source() {
        gltf::image::Source::View { view, mime_type } => {
            out.mime_type = Some(mime_type.to_owned());
            out.encoded_bytes = Some(view.length() as u64);
            if let Ok(bytes) = buffers.view(&view) {
                out.header = read_header(&bytes[..bytes.len().min(HEADER_BYTES)]);
            }
        }
        gltf::image::Source::Uri { uri, mime_type } => {
            out.mime_type = mime_type.map(str::to_owned);
            let allow = resolver.options.allow_outside_root;
            match uri::classify(uri, allow) {
                Ok(Uri::Data {
                    mime,
                    payload,
                    base64,
                }) => {
                    if out.mime_type.is_none() && !mime.is_empty() {
                        out.mime_type = Some(mime.to_owned());
                    }
                    let (len, head) = data_uri_head(payload, base64);
                    out.encoded_bytes = Some(len);
                    out.header = read_header(&head);
                }
                Ok(Uri::File(rel)) => {
                    out.uri = Some(uri::short(uri));
                    if !resolver.options.skip_images
                        && let Ok(path) = resolver.file_path(uri, &rel)
                        && let Ok(file) = std::fs::File::open(path)
                    {
                        out.encoded_bytes = file.metadata().ok().map(|m| m.len());
                        let mut head = Vec::new();
                        if file
                            .take(HEADER_BYTES as u64)
                            .read_to_end(&mut head)
                            .is_ok()
                        {
                            out.header = read_header(&head);
                        }
                    }
                }
                Err(_) => out.uri = Some(uri::short(uri)),
            }
        }
    }
    out
}

/// The decoded length of a `data:` payload and its first [`HEADER_BYTES`] bytes at most
/// (only that much of the base64 text is decoded).
fn data_uri_head(payload: &str, base64: bool) -> (u64, Vec<u8>) {
    let payload = payload.trim();
    if !base64 {
        let bytes: Vec<u8> = percent_encoding::percent_decode_str(payload).collect();
        let head = bytes[..bytes.len().min(HEADER_BYTES)].to_vec();
        return (bytes.len() as u64, head);
    }
    // Bytes, not characters: a malformed payload may hold non-ASCII text, which must not
    // be cut inside a character (it then fails to decode, and the header is unknown).
    let text = payload.trim_end_matches('=').as_bytes();
    let len = text.len() as u64 * 3 / 4;
    // Whole groups of four characters decode on their own.
    let prefix = &text[..text.len().min(HEADER_BYTES / 3 * 4)];
    let prefix = &prefix[..prefix.len() / 4 * 4];
    let engine = base64::engine::GeneralPurpose::new(
        &base64::alphabet::STANDARD,
        base64::engine::GeneralPurposeConfig::new()
            .with_decode_padding_mode(base64::engine::DecodePaddingMode::Indifferent),
    );
    let head = engine.decode(prefix).unwrap_or_default();
    (len, head)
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
    };
    if bytes.len() >= 12 && &bytes[..4] == b"RIFF" && &bytes[8..12] == b"WEBP" {
        return Some(bare(ImageFormat::Webp));
    }
    if bytes.starts_with(b"\xABKTX 20\xBB\r\n\x1a\n") {
        return Some(bare(ImageFormat::Ktx2));
    }
    None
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
mod tests {
    use super::*;

    fn png(color: u8, extra: &[u8]) -> Vec<u8> {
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

    #[test]
    fn data_uri_length_and_head_come_from_a_prefix() {
        let bytes: Vec<u8> = (0..200_000u32).map(|i| (i % 251) as u8).collect();
        let text = base64::engine::general_purpose::STANDARD.encode(&bytes);
        let (len, head) = data_uri_head(&text, true);
        assert_eq!(len, bytes.len() as u64);
        assert!(head.len() <= HEADER_BYTES && head.len() > HEADER_BYTES - 4);
        assert_eq!(head[..], bytes[..head.len()]);
        let (len, head) = data_uri_head("ab%20c", false);
        assert_eq!((len, head), (4, b"ab c".to_vec()));
        // Not base64 at all, with multi-byte characters where a prefix would be cut: no
        // header, no panic.
        let odd = "é".repeat(HEADER_BYTES);
        let (_, head) = data_uri_head(&odd, true);
        assert!(head.is_empty());
    }
}
