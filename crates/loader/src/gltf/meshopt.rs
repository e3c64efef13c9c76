//! EXT_meshopt_compression: buffer views whose data is stored compressed by
//! meshoptimizer's codecs, decoded through the `meshopt` crate (meshoptimizer 1.3, whose
//! decoders are documented safe on untrusted input: they never read past the bytes given
//! nor write past the destination, though garbage in decodes to garbage out).
//!
//! What this module adds around the decoders:
//!
//! - the extension object is checked first (mode, filter, `byteStride` and `count` against
//!   what each codec accepts), since meshoptimizer only `assert`s those;
//! - the decoded size (`count × byteStride`) must equal the view's `byteLength` and is
//!   checked against the load's limits and charged to its budget before anything is
//!   allocated;
//! - the decoder sees only the bytes of its compressed range
//!   (`buffer`/`byteOffset`/`byteLength` of the extension), bounds-checked;
//! - a fallback buffer (`"EXT_meshopt_compression": {"fallback": true}`, a `byteLength`
//!   and no data) is never read: [`is_fallback`] tells the document's `Buffers`
//!   to leave it empty.
//!
//! Index data decodes to the view's own index size; attribute data keeps the encoded
//! layout, then the filter (OCTAHEDRAL, QUATERNION, EXPONENTIAL, COLOR) turns it in place
//! into what the accessors describe.

use crate::error::{LoadError, Result};

/// The extension's name.
pub const NAME: &str = "EXT_meshopt_compression";

/// The codec of a compressed view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Vertex attributes (and animation data): meshoptimizer's vertex codec.
    Attributes,
    /// Triangle list indices: the index buffer codec.
    Triangles,
    /// Any other index sequence: the index sequence codec.
    Indices,
}

/// The filter applied after decoding attribute data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// The data as decoded.
    None,
    /// Unit vectors in octahedral encoding (8- or 16-bit).
    Octahedral,
    /// Unit quaternions, three 16-bit components and the index of the largest.
    Quaternion,
    /// Floats as a shared 8-bit exponent and a 24-bit mantissa.
    Exponential,
    /// RGBA colours in YCoCg (8- or 16-bit).
    Color,
}

/// A buffer view's `EXT_meshopt_compression` object.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Compressed {
    /// The buffer holding the compressed bytes.
    pub buffer: usize,
    /// Where they start in it.
    pub offset: u64,
    /// How many there are.
    pub length: u64,
    /// The decoded element size in bytes.
    pub stride: usize,
    /// The decoded element count.
    pub count: usize,
    /// The codec.
    pub mode: Mode,
    /// The filter (only with [`Mode::Attributes`]).
    pub filter: Filter,
}

impl Compressed {
    /// The decoded size, `count × byteStride` (saturating: a hostile count is refused by
    /// the size checks, not overflowed).
    pub fn decoded_len(&self) -> u64 {
        (self.count as u64).saturating_mul(self.stride as u64)
    }
}

fn bad(view: usize, reason: impl Into<String>) -> LoadError {
    LoadError::Meshopt {
        view,
        reason: reason.into(),
    }
}

/// `true` for a buffer marked `"EXT_meshopt_compression": {"fallback": true}`: its bytes
/// are never read (it may have no data at all).
pub fn is_fallback(buffer: &gltf::Buffer<'_>) -> bool {
    buffer
        .extension_value(NAME)
        .and_then(|e| e.get("fallback"))
        .and_then(serde_json::Value::as_bool)
        .unwrap_or(false)
}

/// The view's extension object, checked against what each codec accepts; `None` for a
/// view without the extension.
pub fn parse(view: &gltf::buffer::View<'_>, buffers: usize) -> Result<Option<Compressed>> {
    let Some(ext) = view.extension_value(NAME) else {
        return Ok(None);
    };
    let i = view.index();
    let uint = |key: &str, required: bool| -> Result<Option<u64>> {
        match ext.get(key) {
            None if !required => Ok(None),
            None => Err(bad(i, format!("\"{key}\" is missing"))),
            Some(v) => v.as_u64().map(Some).ok_or_else(|| {
                bad(
                    i,
                    format!("\"{key}\" must be a non-negative integer, found {v}"),
                )
            }),
        }
    };
    let buffer = uint("buffer", true)?.unwrap_or(0);
    if buffer >= buffers as u64 {
        return Err(LoadError::IndexOutOfRange {
            path: format!("bufferViews[{i}].extensions.{NAME}.buffer"),
        });
    }
    let offset = uint("byteOffset", false)?.unwrap_or(0);
    let length = uint("byteLength", true)?.unwrap_or(0);
    let stride = uint("byteStride", true)?.unwrap_or(0);
    let count = uint("count", true)?.unwrap_or(0);
    let text = |key: &str| ext.get(key).and_then(serde_json::Value::as_str);
    let mode = match text("mode") {
        Some("ATTRIBUTES") => Mode::Attributes,
        Some("TRIANGLES") => Mode::Triangles,
        Some("INDICES") => Mode::Indices,
        Some(other) => return Err(bad(i, format!("unknown mode {other:?}"))),
        None => return Err(bad(i, "\"mode\" is missing")),
    };
    let filter = match text("filter") {
        None | Some("NONE") => Filter::None,
        Some("OCTAHEDRAL") => Filter::Octahedral,
        Some("QUATERNION") => Filter::Quaternion,
        Some("EXPONENTIAL") => Filter::Exponential,
        Some("COLOR") => Filter::Color,
        Some(other) => return Err(bad(i, format!("unknown filter {other:?}"))),
    };
    let (Ok(stride), Ok(count)) = (usize::try_from(stride), usize::try_from(count)) else {
        return Err(bad(i, "byteStride or count is too large for this machine"));
    };
    let c = Compressed {
        buffer: buffer as usize,
        offset,
        length,
        stride,
        count,
        mode,
        filter,
    };
    check_layout(&c).map_err(|reason| bad(i, reason))?;
    Ok(Some(c))
}

/// What the codecs and filters accept (meshoptimizer `assert`s these; here they are
/// errors).
fn check_layout(c: &Compressed) -> std::result::Result<(), String> {
    let stride = c.stride;
    match c.mode {
        Mode::Attributes => {
            if stride == 0 || stride > 256 || !stride.is_multiple_of(4) {
                return Err(format!(
                    "ATTRIBUTES needs a byteStride that is a multiple of 4 from 4 to 256, found {stride}"
                ));
            }
        }
        Mode::Triangles | Mode::Indices => {
            if stride != 2 && stride != 4 {
                return Err(format!(
                    "{:?} needs a byteStride of 2 or 4, found {stride}",
                    c.mode
                ));
            }
            if c.mode == Mode::Triangles && !c.count.is_multiple_of(3) {
                return Err(format!(
                    "TRIANGLES needs a count that is a multiple of 3, found {}",
                    c.count
                ));
            }
            if c.filter != Filter::None {
                return Err(format!("a filter ({:?}) needs mode ATTRIBUTES", c.filter));
            }
        }
    }
    let ok = match c.filter {
        Filter::None => true,
        Filter::Octahedral | Filter::Color => stride == 4 || stride == 8,
        Filter::Quaternion => stride == 8,
        Filter::Exponential => stride.is_multiple_of(4),
    };
    if !ok {
        return Err(format!(
            "the {:?} filter does not accept byteStride {stride}",
            c.filter
        ));
    }
    Ok(())
}

/// The number of 4-byte words [`decode_into`] needs for `c`: `count × byteStride` bytes
/// rounded up (`None` when that overflows).
pub fn decoded_words(c: &Compressed) -> Option<usize> {
    c.count.checked_mul(c.stride).map(|len| len.div_ceil(4))
}

/// Decodes `source` (exactly the extension's compressed range) into `count × byteStride`
/// bytes, filtered. The caller has checked the decoded size against the limits and the
/// budget. The words are the storage (4-byte aligned for the filters); the decoded bytes
/// are their first `count × byteStride` bytes.
#[cfg(feature = "meshopt")]
pub fn decode(view: usize, c: &Compressed, source: &[u8]) -> Result<Vec<u32>> {
    check_layout(c).map_err(|reason| bad(view, reason))?;
    let words = decoded_words(c).ok_or_else(|| bad(view, "count × byteStride overflows"))?;
    let mut out = Vec::with_capacity(words);
    decode_into(view, c, source, &mut out.spare_capacity_mut()[..words])?;
    // SAFETY: `decode_into` succeeded, so it initialised all `words` words.
    unsafe { out.set_len(words) };
    Ok(out)
}

/// Decodes `source` like [`decode`], straight into `dst`, which must be exactly
/// [`decoded_words`] long (uninitialised storage is fine: the decoder writes every decoded
/// byte and the padding of the last word is zeroed first). On success every word of `dst`
/// is initialised; on an error its contents are unspecified.
#[cfg(feature = "meshopt")]
pub fn decode_into(
    view: usize,
    c: &Compressed,
    source: &[u8],
    dst: &mut [std::mem::MaybeUninit<u32>],
) -> Result<()> {
    use meshopt::ffi;
    check_layout(c).map_err(|reason| bad(view, reason))?;
    let len = c
        .count
        .checked_mul(c.stride)
        .ok_or_else(|| bad(view, "count × byteStride overflows"))?;
    if dst.len() != len.div_ceil(4) {
        return Err(bad(
            view,
            format!(
                "internal: {} words of storage for {len} decoded bytes",
                dst.len()
            ),
        ));
    }
    if let Some(last) = dst.last_mut() {
        // The bytes past `count × stride` in the last word (index data of an odd count of
        // 16-bit indices), which the decoder does not write.
        last.write(0);
    }
    if c.count == 0 {
        return Ok(());
    }
    let dst = dst.as_mut_ptr().cast::<std::ffi::c_void>();
    // SAFETY: `dst` holds `count × stride` bytes rounded up to words (checked above),
    // `source` is a live slice of `source.len()` bytes, and the layout preconditions the
    // decoders `assert` were checked by `check_layout`. meshoptimizer's decoders read only
    // `source` and write only `count × stride` bytes of `dst` (all of them on success:
    // the vertex codec writes every byte of every vertex, the index codecs every index).
    let code = unsafe {
        match c.mode {
            Mode::Attributes => ffi::meshopt_decodeVertexBuffer(
                dst,
                c.count,
                c.stride,
                source.as_ptr(),
                source.len(),
            ),
            Mode::Triangles => ffi::meshopt_decodeIndexBuffer(
                dst,
                c.count,
                c.stride,
                source.as_ptr(),
                source.len(),
            ),
            Mode::Indices => ffi::meshopt_decodeIndexSequence(
                dst,
                c.count,
                c.stride,
                source.as_ptr(),
                source.len(),
            ),
        }
    };
    if code != 0 {
        let why = match code {
            -1 => "the data is not a meshopt stream of a version this decoder reads",
            -2 => "the compressed data is cut short or malformed",
            -3 => "the compressed data has bytes left over after decoding",
            _ => "the compressed data is malformed",
        };
        return Err(bad(view, format!("{why} (meshopt error {code})")));
    }
    // SAFETY: the filters rewrite `count` elements of `stride` bytes in place, all inside
    // `dst` and all initialised by the decoder; the strides were checked against each
    // filter's rule, and `dst` is 4-byte aligned for their 16- and 32-bit accesses. The
    // filter runs right after its view's decode, while the view is in cache.
    unsafe {
        match c.filter {
            Filter::None => {}
            Filter::Octahedral => ffi::meshopt_decodeFilterOct(dst, c.count, c.stride),
            Filter::Quaternion => ffi::meshopt_decodeFilterQuat(dst, c.count, c.stride),
            Filter::Exponential => ffi::meshopt_decodeFilterExp(dst, c.count, c.stride),
            Filter::Color => ffi::meshopt_decodeFilterColor(dst, c.count, c.stride),
        }
    }
    Ok(())
}

/// Where a decoded view lies in [`decode_all`]'s words: its first word and its length in
/// bytes.
pub type Place = (usize, usize);

/// Below this many decoded bytes in all (or with fewer than two views) the views are
/// decoded on the calling thread: a pool's hand-off costs more than it wins.
#[cfg(feature = "meshopt")]
const PARALLEL_MIN_BYTES: usize = 64 * 1024;

/// Decodes the checked views `jobs` (view index, extension; [`Compressed::buffer`],
/// `offset` and `length` already checked against the buffers, whose compressed bytes
/// `source` gives) one after another into one allocation: the words of all views, and for
/// each job where its words start and its decoded byte length. Views decode straight into
/// their place (no zeroing, no copy), in parallel on rayon's current pool when there are
/// two or more and 64 KiB to decode; each view's bytes are the same either
/// way, and the error is the first failing view's in `jobs` order.
#[cfg(feature = "meshopt")]
pub fn decode_all<'s>(
    jobs: &[(usize, Compressed)],
    source: impl Fn(&Compressed) -> &'s [u8] + Sync,
) -> Result<(Vec<u32>, Vec<Place>)> {
    let mut places = Vec::with_capacity(jobs.len());
    let mut total = 0usize;
    for (view, c) in jobs {
        let words = decoded_words(c).ok_or_else(|| bad(*view, "count × byteStride overflows"))?;
        places.push((total, c.count * c.stride));
        total = total
            .checked_add(words)
            .ok_or_else(|| bad(*view, "the decoded views together overflow"))?;
    }
    let mut out: Vec<u32> = Vec::with_capacity(total);
    let mut slots = Vec::with_capacity(jobs.len());
    let mut rest = &mut out.spare_capacity_mut()[..total];
    for (_, c) in jobs {
        let (slot, tail) = std::mem::take(&mut rest).split_at_mut(decoded_words(c).unwrap_or(0));
        slots.push(slot);
        rest = tail;
    }
    let bytes = total.saturating_mul(4);
    let decode = |((view, c), slot): (&(usize, Compressed), &mut [std::mem::MaybeUninit<u32>])| {
        decode_into(*view, c, source(c), slot)
    };
    if jobs.len() >= 2 && bytes >= PARALLEL_MIN_BYTES && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        let results: Vec<Result<()>> = jobs.par_iter().zip(slots).map(decode).collect();
        results.into_iter().collect::<Result<()>>()?;
    } else {
        jobs.iter().zip(slots).try_for_each(decode)?;
    }
    // SAFETY: every job's `decode_into` succeeded, so each initialised all the words of its
    // slot, and the slots tile the first `total` words of the capacity.
    unsafe { out.set_len(total) };
    Ok((out, places))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(mode: Mode, filter: Filter, stride: usize, count: usize) -> bool {
        check_layout(&Compressed {
            buffer: 0,
            offset: 0,
            length: 0,
            stride,
            count,
            mode,
            filter,
        })
        .is_ok()
    }

    #[test]
    fn layouts_the_codecs_accept() {
        assert!(layout(Mode::Attributes, Filter::None, 12, 5));
        assert!(layout(Mode::Attributes, Filter::None, 256, 5));
        assert!(!layout(Mode::Attributes, Filter::None, 6, 5));
        assert!(!layout(Mode::Attributes, Filter::None, 260, 5));
        assert!(!layout(Mode::Attributes, Filter::None, 0, 5));
        assert!(layout(Mode::Triangles, Filter::None, 2, 36));
        assert!(!layout(Mode::Triangles, Filter::None, 2, 35));
        assert!(!layout(Mode::Triangles, Filter::None, 8, 36));
        assert!(layout(Mode::Indices, Filter::None, 4, 7));
        assert!(!layout(Mode::Indices, Filter::Octahedral, 4, 7));
        assert!(layout(Mode::Attributes, Filter::Octahedral, 4, 1));
        assert!(layout(Mode::Attributes, Filter::Octahedral, 8, 1));
        assert!(!layout(Mode::Attributes, Filter::Octahedral, 12, 1));
        assert!(layout(Mode::Attributes, Filter::Quaternion, 8, 1));
        assert!(!layout(Mode::Attributes, Filter::Quaternion, 4, 1));
        assert!(layout(Mode::Attributes, Filter::Exponential, 12, 1));
    }

    /// Round trips through the crate's encoders: every codec and filter decodes what
    /// meshoptimizer encoded, within the filters' quantisation.
    #[cfg(feature = "meshopt")]
    #[test]
    fn codecs_and_filters_decode_what_meshoptimizer_encodes() {
        let c = |mode, filter, stride, count| Compressed {
            buffer: 0,
            offset: 0,
            length: 0,
            stride,
            count,
            mode,
            filter,
        };
        // Indices: a triangle list and a line strip's sequence.
        let tris: Vec<u32> = vec![0, 1, 2, 2, 1, 3, 3, 1, 4, 4, 5, 3];
        // The codec may rotate a triangle's corners (keeping its winding): compare each
        // triangle from its smallest index.
        let canonical = |t: &[u32]| -> Vec<[u32; 3]> {
            t.chunks_exact(3)
                .map(|c| {
                    let k = (0..3).min_by_key(|&k| c[k]).unwrap_or(0);
                    [c[k], c[(k + 1) % 3], c[(k + 2) % 3]]
                })
                .collect()
        };
        let enc = meshopt::encode_index_buffer(&tris, 6).unwrap();
        let out = decode(0, &c(Mode::Triangles, Filter::None, 4, 12), &enc).unwrap();
        assert_eq!(canonical(&out), canonical(&tris));
        let out = decode(0, &c(Mode::Triangles, Filter::None, 2, 12), &enc).unwrap();
        let shorts: Vec<u32> = out.iter().flat_map(|w| [*w & 0xFFFF, *w >> 16]).collect();
        assert_eq!(canonical(&shorts), canonical(&tris));
        let seq: Vec<u32> = vec![5, 1, 9, 9, 2, 0, 7];
        let enc = meshopt::encode_index_sequence(&seq, 10).unwrap();
        let out = decode(0, &c(Mode::Indices, Filter::None, 4, 7), &enc).unwrap();
        assert_eq!(out, seq);
        // Attributes: 12-byte vertices as they are.
        let verts: Vec<[u32; 3]> = (0..100u32).map(|i| [i, i * 7, u32::MAX - i]).collect();
        let enc = meshopt::encode_vertex_buffer(&verts).unwrap();
        let out = decode(0, &c(Mode::Attributes, Filter::None, 12, 100), &enc).unwrap();
        assert_eq!(out, verts.concat());
        // OCTAHEDRAL (8-bit): unit normals within 8-bit quantisation.
        let normals: Vec<[f32; 4]> = (0..50)
            .map(|i| {
                let a = i as f32 * 0.37;
                let v = glam::Vec3::new(a.cos(), a.sin(), (a * 0.5).cos() - 0.3).normalize();
                [v.x, v.y, v.z, 1.0]
            })
            .collect();
        let filtered = meshopt::encode_filter_oct::<i8>(&normals, 8);
        let enc = meshopt::encode_vertex_buffer(&filtered).unwrap();
        let out = decode(0, &c(Mode::Attributes, Filter::Octahedral, 4, 50), &enc).unwrap();
        for (w, n) in out.iter().zip(&normals) {
            let b = w.to_le_bytes().map(|x| x as i8 as f32 / 127.0);
            for k in 0..3 {
                assert!((b[k] - n[k]).abs() < 0.02, "{b:?} against {n:?}");
            }
        }
        // QUATERNION (16-bit): unit quaternions up to sign.
        let quats: Vec<[f32; 4]> = (0..40)
            .map(|i| {
                let q = glam::Quat::from_euler(
                    glam::EulerRot::XYZ,
                    i as f32 * 0.3,
                    i as f32 * -0.2,
                    0.1 * i as f32,
                );
                q.to_array()
            })
            .collect();
        let filtered = meshopt::encode_filter_quat(&quats, 16);
        let enc = meshopt::encode_vertex_buffer(&filtered).unwrap();
        let out = decode(0, &c(Mode::Attributes, Filter::Quaternion, 8, 40), &enc).unwrap();
        for (pair, q) in out.chunks_exact(2).zip(&quats) {
            let s = [
                pair[0] as i16,
                (pair[0] >> 16) as i16,
                pair[1] as i16,
                (pair[1] >> 16) as i16,
            ]
            .map(|x| x as f32 / 32767.0);
            let dot: f32 = (0..4).map(|k| s[k] * q[k]).sum();
            assert!(dot.abs() > 0.9999, "{s:?} against {q:?}");
        }
        // EXPONENTIAL: floats within the 24-bit mantissa.
        let values: Vec<[f32; 3]> = (0..30)
            .map(|i| [i as f32 * 1.5 - 20.0, 1e-3 * i as f32, 12345.678])
            .collect();
        let filtered =
            meshopt::encode_filter_exp::<3>(&values, 24, meshopt::EncodeExpMode::Separate);
        let enc = meshopt::encode_vertex_buffer(&filtered).unwrap();
        let out = decode(0, &c(Mode::Attributes, Filter::Exponential, 12, 30), &enc).unwrap();
        for (got, want) in out.chunks_exact(3).zip(&values) {
            for k in 0..3 {
                let g = f32::from_bits(got[k]);
                assert!(
                    (g - want[k]).abs() <= want[k].abs() * 1e-6 + 1e-9,
                    "{g} against {}",
                    want[k]
                );
            }
        }
    }

    /// Hostile streams are typed errors: cut short, garbage, and a header for another
    /// codec.
    #[cfg(feature = "meshopt")]
    #[test]
    fn broken_streams_are_errors() {
        let verts: Vec<[u32; 2]> = (0..300u32).map(|i| [i * 3, i ^ 0x5555]).collect();
        let enc = meshopt::encode_vertex_buffer(&verts).unwrap();
        let c = Compressed {
            buffer: 0,
            offset: 0,
            length: enc.len() as u64,
            stride: 8,
            count: 300,
            mode: Mode::Attributes,
            filter: Filter::None,
        };
        for cut in [0, 1, 5, enc.len() / 2, enc.len() - 1] {
            let e = decode(3, &c, &enc[..cut]).unwrap_err();
            assert!(
                matches!(e, LoadError::Meshopt { view: 3, .. }),
                "cut at {cut}: {e}"
            );
        }
        let garbage: Vec<u8> = (0..200u32).map(|i| (i * 31 % 251) as u8).collect();
        assert!(decode(3, &c, &garbage).is_err());
        // More vertices declared than the stream holds.
        let more = Compressed { count: 3000, ..c };
        assert!(decode(3, &more, &enc).is_err());
    }
}
