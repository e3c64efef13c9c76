//! What a glTF file says about itself that the loaded [`Scene`](armature_scenegraph::Scene)
//! does not keep, for tools that describe files (`armature inspect`): the extensions it
//! uses and requires, each image's encoding (format, resolution, channels, bit depth and
//! encoded size), which image each texture shows, which texture each material slot names,
//! and each primitive's attribute names as the file spells them, with its vertex and index
//! counts and the accessors it uses ([`PrimitiveCounts`]: the file's numbers, before the
//! loader converts strips and fans or unwelds for flat normals).
//!
//! The summary is made once per load from the already parsed document: no second parse,
//! and no image is decoded for it. An image's encoding is read from its header, the first
//! [`HEADER_BYTES`] bytes at most. An image the load read to decode it (a texture's
//! image, unless [`LoadOptions::skip_images`](crate::LoadOptions::skip_images)) is not
//! read again: the load hands over its size and header ([`ImageRead`], made from the
//! bytes it read). Any other image is read here: from its buffer view, from the start of
//! its `data:` URI, or from its file (opened through the load's trust policy; not at all
//! under `skip_images`). Either way the values are the same. An image that cannot be
//! read or recognised gets `None` in the fields it could not fill; the load itself reports
//! missing images of the materials it converts.

use std::io::Read;

use base64::Engine;

use crate::gltf::document::Buffers;
use crate::gltf::uri::{self, Resolver, Uri};

pub use super::image_header::{ImageFormat, ImageHeader, read_header};
pub use crate::gltf_summary::{
    AccessorSize, GltfSummary, ImageRead, ImageSummary, MaterialSlots, PrimitiveCounts,
};

/// At most this many bytes of an image are read for its header (PNG: the chunks before
/// the first `IDAT`; JPEG: the segments before the frame header, which EXIF data can push
/// tens of kilobytes in).
pub const HEADER_BYTES: usize = 64 * 1024;

impl AccessorSize {
    /// The size of `a`.
    pub fn of(a: &gltf::Accessor<'_>) -> Self {
        AccessorSize {
            index: a.index(),
            bytes: a.count() as u64
                * a.dimensions().multiplicity() as u64
                * a.data_type().size() as u64,
        }
    }
}

impl PrimitiveCounts {
    /// The counts of `p`.
    pub fn of(p: &gltf::Primitive<'_>) -> Self {
        let mut accessors: Vec<AccessorSize> = Vec::new();
        let mut add = |a: gltf::Accessor<'_>| {
            let a = AccessorSize::of(&a);
            if !accessors.iter().any(|x| x.index == a.index) {
                accessors.push(a);
            }
        };
        for (_, a) in p.attributes() {
            add(a);
        }
        for t in p.morph_targets() {
            for a in [t.positions(), t.normals(), t.tangents()]
                .into_iter()
                .flatten()
            {
                add(a);
            }
        }
        if let Some(a) = p.indices() {
            add(a);
        }
        PrimitiveCounts {
            vertices: p
                .get(&gltf::Semantic::Positions)
                .map_or(0, |a| a.count() as u64),
            indices: p.indices().map(|a| a.count() as u64),
            accessors,
        }
    }

    /// The bytes of the primitive's accessors (each counted once).
    pub fn bytes(&self) -> u64 {
        self.accessors.iter().map(|a| a.bytes).sum()
    }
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

impl ImageRead {
    /// The size and header of `image` from `bytes`, its encoded bytes as the load read
    /// them: the buffer view's bytes, the whole decoded `data:` payload, or the whole
    /// file. Only the head is looked at (nothing is decoded), and exactly the head the
    /// summary would read itself: the first [`HEADER_BYTES`] of a view or a file; of a
    /// `data:` URI what [`GltfSummary::of`] decodes of its start (whole base64 groups, the
    /// payload trimmed as there), so both ways give equal values.
    pub fn of_loaded(image: &gltf::Image<'_>, bytes: &[u8]) -> Self {
        let data = match image.source() {
            gltf::image::Source::Uri { uri, .. } => match uri::classify(uri, true) {
                Ok(Uri::Data {
                    payload, base64, ..
                }) => Some((payload, base64)),
                _ => None,
            },
            gltf::image::Source::View { .. } => None,
        };
        let (encoded_bytes, head) = match data {
            Some((payload, base64)) => data_uri_head_of_loaded(payload, base64, bytes),
            None => (bytes.len() as u64, &bytes[..bytes.len().min(HEADER_BYTES)]),
        };
        ImageRead {
            encoded_bytes,
            header: read_header(head),
        }
    }
}

impl GltfSummary {
    /// Summarises `doc`; images are found through `buffers` and `resolver` as the load
    /// finds them, and their headers read from there.
    pub fn of(doc: &gltf::Document, buffers: &Buffers<'_>, resolver: &Resolver<'_>) -> Self {
        Self::with_reads(doc, buffers, resolver, &[])
    }

    /// Summarises `doc` as [`GltfSummary::of`] does, but takes the size and header of
    /// image `i` from `reads[i]` when that is `Some` (what the load read to decode it)
    /// instead of reading the image again; images without one are read as there.
    pub fn with_reads(
        doc: &gltf::Document,
        buffers: &Buffers<'_>,
        resolver: &Resolver<'_>,
        reads: &[Option<ImageRead>],
    ) -> Self {
        let stats = super::file_stats::FileStats::of(doc);
        Self::with_stats(doc, buffers, resolver, reads, stats)
    }

    /// [`GltfSummary::with_reads`] with the file's statistics already made (the load
    /// counts the mesh instances from its node table).
    pub(crate) fn with_stats(
        doc: &gltf::Document,
        buffers: &Buffers<'_>,
        resolver: &Resolver<'_>,
        reads: &[Option<ImageRead>],
        stats: super::file_stats::FileStats,
    ) -> Self {
        GltfSummary {
            extensions_used: doc.extensions_used().map(str::to_owned).collect(),
            extensions_required: doc.extensions_required().map(str::to_owned).collect(),
            images: doc
                .images()
                .map(|i| {
                    let read = reads.get(i.index()).copied().flatten();
                    image_summary(&i, buffers, resolver, read)
                })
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
            primitives: doc
                .meshes()
                .map(|m| {
                    m.primitives()
                        .filter(|p| p.get(&gltf::Semantic::Positions).is_some())
                        .map(|p| PrimitiveCounts::of(&p))
                        .collect()
                })
                .collect(),
            stats,
            mesh_compression: doc
                .meshes()
                .map(|m| super::extensions::mesh_compression(&m))
                .collect(),
            variants: None,
        }
    }

    /// The bytes of mesh `mesh`'s accessors as `gltf-transform inspect` counts a mesh's
    /// size: every accessor its kept primitives use, an accessor that several of them
    /// share counted once; `None` for a mesh index the file does not have.
    pub fn mesh_bytes(&self, mesh: usize) -> Option<u64> {
        let prims = self.primitives.get(mesh)?;
        let mut seen = std::collections::HashSet::new();
        Some(
            prims
                .iter()
                .flat_map(|p| &p.accessors)
                .filter(|a| seen.insert(a.index))
                .map(|a| a.bytes)
                .sum(),
        )
    }

    /// `true` when this build of Armature reads the extension's data
    /// ([`extensions::is_read`](crate::gltf::extensions::is_read)).
    pub fn is_supported(extension: &str) -> bool {
        crate::gltf::extensions::is_read(extension)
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

/// One image's summary; its size and header come from `read` when the load read the
/// image, else from its source.
fn image_summary(
    image: &gltf::Image<'_>,
    buffers: &Buffers<'_>,
    resolver: &Resolver<'_>,
    read: Option<ImageRead>,
) -> ImageSummary {
    let mut out = ImageSummary {
        name: image.name().map(str::to_owned),
        ..Default::default()
    };
    let fill = |out: &mut ImageSummary, read: ImageRead| {
        out.encoded_bytes = Some(read.encoded_bytes);
        out.header = read.header;
    };
    match image.source() {
        gltf::image::Source::View { view, mime_type } => {
            out.mime_type = Some(mime_type.to_owned());
            if let Some(read) = read {
                fill(&mut out, read);
                return out;
            }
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
                    if let Some(read) = read {
                        fill(&mut out, read);
                        return out;
                    }
                    count_own_read();
                    let (len, head) = data_uri_head(payload, base64);
                    out.encoded_bytes = Some(len);
                    out.header = read_header(&head);
                }
                Ok(Uri::File(rel)) => {
                    out.uri = Some(uri::short(uri));
                    if let Some(read) = read {
                        fill(&mut out, read);
                        return out;
                    }
                    if !resolver.options.skip_images
                        && let Ok(path) = resolver.file_path(uri, &rel)
                        // Regular files only: opening a FIFO would block, and a directory's
                        // size is no image's.
                        && std::fs::metadata(&path).is_ok_and(|m| m.is_file())
                    {
                        count_own_read();
                        if let Ok(file) = std::fs::File::open(path) {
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
                }
                Err(_) => out.uri = Some(uri::short(uri)),
            }
        }
    }
    out
}

#[cfg(test)]
thread_local! {
    /// Test-only: how many times this thread's summaries read an image from its source
    /// themselves (a file opened, or the head of a `data:` URI decoded).
    static OWN_READS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Counts one read of an image by the summary itself (for the tests; nothing otherwise).
fn count_own_read() {
    #[cfg(test)]
    OWN_READS.with(|n| n.set(n.get() + 1));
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

/// What [`data_uri_head`] gives for a `data:` payload, taken from `decoded`, the whole
/// payload as the load decoded it (percent-decoded untrimmed, or base64-decoded):
/// nothing is decoded again.
///
/// Equal by construction: percent-decoding maps whitespace at the ends of the payload to
/// the same bytes at the ends of its output (whitespace is never part of an escape), so
/// trimming it there is cutting those bytes off; base64 decodes each group of four
/// characters to three bytes on its own, so the groups `data_uri_head` decodes are the
/// first bytes of the whole. A `decoded` that is not what the payload decodes to (it
/// cannot be, from the load) still gives some head and length, never a panic.
fn data_uri_head_of_loaded<'d>(payload: &str, base64: bool, decoded: &'d [u8]) -> (u64, &'d [u8]) {
    let trimmed = payload.trim();
    if !base64 {
        let lead = payload.len() - payload.trim_start().len();
        let trail = payload.trim_start().len() - trimmed.len();
        let end = decoded
            .len()
            .saturating_sub(trail)
            .max(lead.min(decoded.len()));
        let bytes = &decoded[lead.min(end)..end];
        return (bytes.len() as u64, &bytes[..bytes.len().min(HEADER_BYTES)]);
    }
    let text = trimmed.trim_end_matches('=').as_bytes();
    let len = text.len() as u64 * 3 / 4;
    let prefix = text.len().min(HEADER_BYTES / 3 * 4) / 4 * 3;
    (len, &decoded[..decoded.len().min(prefix)])
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn primitive_counts_are_the_accessors_counts_and_packed_sizes() {
        // Mesh 0: two primitives sharing POSITION (0) and NORMAL (1); the first indexed
        // by u16 (2), with a morph target (3); the second a strip, not indexed, with
        // u8×4 JOINTS (4) in a strided view and a sparse accessor without a view (5).
        // Mesh 1 reuses accessor 0.
        let json = r#"{
  "asset": {"version": "2.0"},
  "buffers": [{"byteLength": 2048, "uri": "data:application/octet-stream;base64,DATA"}],
  "bufferViews": [{"buffer": 0, "byteLength": 1024},
                  {"buffer": 0, "byteOffset": 1024, "byteLength": 1024, "byteStride": 16}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3",
     "min": [0, 0, 0], "max": [1, 1, 1]},
    {"bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3"},
    {"bufferView": 0, "componentType": 5123, "count": 12, "type": "SCALAR"},
    {"bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3"},
    {"bufferView": 1, "componentType": 5121, "count": 6, "type": "VEC4"},
    {"componentType": 5126, "count": 6, "type": "VEC2",
     "sparse": {"count": 1, "indices": {"bufferView": 0, "componentType": 5125},
                "values": {"bufferView": 0, "byteOffset": 4}}}
  ],
  "meshes": [
    {"primitives": [
      {"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2,
       "targets": [{"POSITION": 3}]},
      {"attributes": {"POSITION": 0, "NORMAL": 1, "JOINTS_0": 4, "TEXCOORD_0": 5},
       "mode": 5}
    ]},
    {"primitives": [{"attributes": {"POSITION": 0}}]}
  ]
}"#
        .replace(
            "DATA",
            &base64::engine::general_purpose::STANDARD.encode([0u8; 2048]),
        );
        let imported = document::parse(json.as_bytes(), &mut Vec::new()).unwrap();
        let doc = &imported.document;
        let opts = LoadOptions::default();
        let session = Session::new(None, &opts);
        let resolver = Resolver {
            base: None,
            session: &session,
            options: &opts,
        };
        let buffers = Buffers::resolve(doc, imported.bin, &resolver).unwrap();
        let counts: Vec<Vec<PrimitiveCounts>> = doc
            .meshes()
            .map(|m| {
                m.primitives()
                    .filter(|p| p.get(&gltf::Semantic::Positions).is_some())
                    .map(|p| PrimitiveCounts::of(&p))
                    .collect()
            })
            .collect();
        let size = |index, bytes| AccessorSize { index, bytes };
        let first = &counts[0][0];
        assert_eq!((first.vertices, first.indices), (6, Some(12)));
        assert_eq!(
            first.accessors,
            [size(0, 72), size(1, 72), size(3, 72), size(2, 24)]
        );
        assert_eq!(first.bytes(), 240);
        let strip = &counts[0][1];
        assert_eq!((strip.vertices, strip.indices), (6, None));
        // Packed, not strided: 6 × 4 × 1 bytes; sparse: the whole 6 × 2 × 4.
        let mut sizes = strip.accessors.clone();
        sizes.sort_by_key(|a| a.index);
        assert_eq!(sizes, [size(0, 72), size(1, 72), size(4, 24), size(5, 48)]);
        assert_eq!(
            counts[1],
            [PrimitiveCounts {
                vertices: 6,
                indices: None,
                accessors: vec![size(0, 72)],
            }]
        );
        // The summary holds the same, and a mesh counts a shared accessor once.
        let summary = GltfSummary::of(doc, &buffers, &resolver);
        assert_eq!(summary.primitives, counts);
        assert_eq!(summary.mesh_bytes(0), Some(72 + 72 + 72 + 24 + 24 + 48));
        assert_eq!(summary.mesh_bytes(1), Some(72));
        assert_eq!(summary.mesh_bytes(2), None);
    }

    use std::path::Path;

    use crate::gltf::document;
    use crate::options::LoadOptions;
    use crate::trust::Session;

    fn own_reads() -> usize {
        OWN_READS.with(|n| n.get())
    }

    fn encode(img: image::DynamicImage, format: image::ImageFormat) -> Vec<u8> {
        let mut out = std::io::Cursor::new(Vec::new());
        img.write_to(&mut out, format).unwrap();
        out.into_inner()
    }

    /// Pixels that do not compress (a linear congruential sequence).
    fn noise(n: usize) -> Vec<u8> {
        let mut x = 12345u32;
        (0..n)
            .map(|_| {
                x = x.wrapping_mul(1_103_515_245).wrapping_add(12345);
                (x >> 16) as u8
            })
            .collect()
    }

    /// The summary [`GltfSummary::of`] makes of the file on its own, reading every image
    /// from its source.
    fn own_summary(path: &Path, opts: &LoadOptions) -> GltfSummary {
        let bytes = std::fs::read(path).unwrap();
        let imported = document::parse(&bytes, &mut Vec::new()).unwrap();
        let base = path.parent().unwrap();
        let session = Session::new(Some(base), opts);
        let resolver = Resolver {
            base: Some(base.to_path_buf()),
            session: &session,
            options: opts,
        };
        let buffers = Buffers::resolve(&imported.document, imported.bin, &resolver).unwrap();
        GltfSummary::of(&imported.document, &buffers, &resolver)
    }

    /// The images: 0 `big.png` (over [`HEADER_BYTES`]), 1 `photo.jpg`, 2 a base64 `data:`
    /// PNG, 3 `unused.png` (no texture shows it), 4 a PNG in a buffer view, 5
    /// `missing.png` (no such file), 6 `broken.png` (a PNG header, then garbage). Every
    /// image but 3 is a material's texture.
    fn write_fixture(dir: &Path) -> std::path::PathBuf {
        let big = image::RgbaImage::from_raw(256, 256, noise(256 * 256 * 4)).unwrap();
        let big = encode(big.into(), image::ImageFormat::Png);
        assert!(big.len() > HEADER_BYTES, "{}", big.len());
        std::fs::write(dir.join("big.png"), &big).unwrap();
        let photo = image::RgbImage::from_raw(40, 30, noise(40 * 30 * 3)).unwrap();
        let photo = encode(photo.into(), image::ImageFormat::Jpeg);
        std::fs::write(dir.join("photo.jpg"), photo).unwrap();
        let grey = image::GrayImage::from_raw(5, 7, noise(35)).unwrap();
        std::fs::write(
            dir.join("unused.png"),
            encode(grey.into(), image::ImageFormat::Png),
        )
        .unwrap();
        let mut broken = crate::gltf::image_header::tests::png(2, &[]);
        broken.extend(b"not a zlib stream at all");
        std::fs::write(dir.join("broken.png"), broken).unwrap();
        let b64 = |b: &[u8]| base64::engine::general_purpose::STANDARD.encode(b);
        let small = image::RgbImage::from_raw(4, 4, noise(48)).unwrap();
        let small = encode(small.into(), image::ImageFormat::Png);
        let viewed = image::RgbaImage::from_raw(3, 9, noise(108)).unwrap();
        let viewed = encode(viewed.into(), image::ImageFormat::Png);
        let json = format!(
            r#"{{
  "asset": {{"version": "2.0"}},
  "scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": [{{"name": "n"}}],
  "buffers": [{{"byteLength": {len}, "uri": "data:application/octet-stream;base64,{view}"}}],
  "bufferViews": [{{"buffer": 0, "byteLength": {len}}}],
  "images": [
    {{"uri": "big.png"}},
    {{"uri": "photo.jpg", "mimeType": "image/jpeg"}},
    {{"uri": "data:image/png;base64,{small}"}},
    {{"uri": "unused.png"}},
    {{"bufferView": 0, "mimeType": "image/png"}},
    {{"uri": "missing.png"}},
    {{"uri": "broken.png"}}
  ],
  "textures": [
    {{"source": 0}}, {{"source": 1}}, {{"source": 2}},
    {{"source": 4}}, {{"source": 5}}, {{"source": 6}}, {{"source": 0}}
  ],
  "materials": [
    {{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}}},
      "normalTexture": {{"index": 1}}, "emissiveTexture": {{"index": 2}}}},
    {{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 3}},
                                "metallicRoughnessTexture": {{"index": 5}}}},
      "occlusionTexture": {{"index": 4}}, "emissiveTexture": {{"index": 6}}}}
  ]
}}"#,
            len = viewed.len(),
            view = b64(&viewed),
            small = b64(&small),
        );
        let path = dir.join("images.gltf");
        std::fs::write(&path, json).unwrap();
        path
    }

    #[test]
    fn a_load_hands_its_image_reads_to_the_summary() {
        let dir = tempfile::tempdir().unwrap();
        let path = write_fixture(dir.path());
        let opts = LoadOptions::default();

        let before = own_reads();
        let loaded = crate::gltf::load(&path, &opts).unwrap();
        // The summary read only what the load did not: the image no texture shows (3).
        // The missing file (5, which the load could not read either) is not a regular
        // file, so the summary does not try to open it.
        assert_eq!(own_reads() - before, 1);
        let summary = loaded.gltf.clone().unwrap();
        // Textures 4 and 5 (missing, broken) failed; the others decoded.
        let decoded: Vec<bool> = loaded.textures.iter().map(Option::is_some).collect();
        assert_eq!(decoded, [true, true, true, true, false, false, true]);
        assert_eq!(loaded.warnings.len(), 2, "{:?}", loaded.warnings);

        // Every value equals the summary's own reading of each image.
        let before = own_reads();
        let own = own_summary(&path, &opts);
        assert_eq!(
            own_reads() - before,
            5,
            "files 0, 1, 3, 6 and data URI 2 (5 is missing: not opened)"
        );
        assert_eq!(summary, own);

        // And the header is the file's own, computed on its bytes.
        for (i, file) in [(0, "big.png"), (1, "photo.jpg"), (6, "broken.png")] {
            let bytes = std::fs::read(dir.path().join(file)).unwrap();
            let image = &summary.images[i];
            assert_eq!(image.encoded_bytes, Some(bytes.len() as u64), "{file}");
            let head = &bytes[..bytes.len().min(HEADER_BYTES)];
            assert_eq!(image.header, read_header(head), "{file}");
            assert_eq!(image.uri.as_deref(), Some(file));
        }
        let header = |i: usize| {
            let h = summary.images[i].header.unwrap();
            (h.format, h.size, h.channels, h.bit_depth)
        };
        use ImageFormat::{Jpeg, Png};
        assert_eq!(header(0), (Png, Some((256, 256)), Some(4), Some(8)));
        assert_eq!(header(1), (Jpeg, Some((40, 30)), Some(3), Some(8)));
        assert_eq!(header(2), (Png, Some((4, 4)), Some(3), Some(8)));
        assert_eq!(header(3), (Png, Some((5, 7)), Some(1), Some(8)));
        assert_eq!(header(4), (Png, Some((3, 9)), Some(4), Some(8)));
        assert_eq!(header(6), (Png, Some((300, 200)), Some(3), Some(8)));
        assert_eq!(summary.images[5].header, None);
        assert_eq!(summary.images[5].encoded_bytes, None);
        assert_eq!(summary.images[2].mime_type.as_deref(), Some("image/png"));
    }

    #[test]
    fn skipping_images_the_summary_reads_them_as_before() {
        let dir = tempfile::tempdir().unwrap();
        let path = write_fixture(dir.path());
        let opts = LoadOptions {
            skip_images: true,
            ..Default::default()
        };
        let before = own_reads();
        let skipped = crate::gltf::load(&path, &opts).unwrap();
        // Only the data: URI's head is decoded; files are not opened at all.
        assert_eq!(own_reads() - before, 1);
        let skipped = skipped.gltf.unwrap();
        assert_eq!(skipped, own_summary(&path, &opts));
        let full = crate::gltf::load(&path, &LoadOptions::default()).unwrap();
        let full = full.gltf.unwrap();
        for (i, (s, f)) in skipped.images.iter().zip(&full.images).enumerate() {
            if [2, 4].contains(&i) {
                assert_eq!(s, f, "images[{i}]");
            } else {
                assert_eq!((s.encoded_bytes, s.header), (None, None), "images[{i}]");
                assert_eq!(
                    (&s.name, &s.uri, &s.mime_type),
                    (&f.name, &f.uri, &f.mime_type)
                );
            }
        }
        assert_eq!(
            (
                &skipped.texture_images,
                &skipped.materials,
                &skipped.attributes
            ),
            (&full.texture_images, &full.materials, &full.attributes)
        );
    }

    #[test]
    fn data_uri_heads_from_the_loads_bytes_equal_the_summarys_own() {
        let opts = LoadOptions::default();
        let session = Session::new(None, &opts);
        let resolver = Resolver {
            base: None,
            session: &session,
            options: &opts,
        };
        let b64 = &base64::engine::general_purpose::STANDARD;
        let lens = [
            0, 1, 2, 3, 4, 5, 6, 7, 100, 65_533, 65_534, 65_535, 65_536, 65_537,
        ];
        let mut payloads: Vec<(String, bool)> = Vec::new();
        for n in lens.into_iter().chain([65_538, 100_000]) {
            let text = b64.encode(noise(n));
            payloads.push((text.trim_end_matches('=').to_owned(), true));
            payloads.push((format!(" \n{text}\t "), true));
            payloads.push((text, true));
        }
        for p in [
            "",
            "   ",
            "abc",
            " ab%20c ",
            "%20x%20",
            "\u{2003}%C3%A9\u{2003}",
            "%2",
            "a %",
        ] {
            payloads.push((p.to_owned(), false));
        }
        let long: String = "%41b".repeat(HEADER_BYTES / 2 + 3);
        payloads.push((format!("  {long} "), false));
        for (payload, base64) in &payloads {
            let uri = if *base64 {
                format!("data:image/png;base64,{payload}")
            } else {
                format!("data:image/png,{payload}")
            };
            // What the load decodes: the whole payload.
            let decoded = resolver.read(&uri, u64::MAX, "test").unwrap();
            let (len, head) = data_uri_head(payload, *base64);
            let (loaded_len, loaded_head) = data_uri_head_of_loaded(payload, *base64, &decoded);
            let what = &payload[..payload.len().min(20)];
            assert_eq!(loaded_len, len, "{what:?} ({} chars)", payload.len());
            assert_eq!(loaded_head, &head[..], "{what:?} ({} chars)", payload.len());
        }
        // Bytes that are not the payload's (never from the load): no panic.
        for decoded in [&b""[..], b"x", &[7; 10]] {
            for payload in ["  abc  ", "QUJD", "     "] {
                data_uri_head_of_loaded(payload, false, decoded);
                data_uri_head_of_loaded(payload, true, decoded);
            }
        }
    }
}
