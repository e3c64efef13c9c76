//! The binary glTF container (`.glb`): a 12-byte header, a JSON chunk and an optional
//! BIN chunk, all little-endian and 4-byte aligned.
//!
//! Parsed by hand rather than with the `gltf` crate so that every inconsistency (cut-off
//! header, chunk lengths past the end, wrong chunk types, a declared total length that
//! disagrees with the data) is a precise [`LoadError::Glb`].

use crate::error::{LoadError, Result};

/// `glTF` as a little-endian u32.
pub(crate) const MAGIC: [u8; 4] = *b"glTF";
/// Chunk type of the JSON chunk.
pub(crate) const CHUNK_JSON: u32 = 0x4E4F_534A;
/// Chunk type of the binary chunk.
pub(crate) const CHUNK_BIN: u32 = 0x004E_4942;

/// The chunks of a `.glb`, borrowed from its bytes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Glb<'a> {
    /// The JSON chunk's bytes (may end with space padding).
    pub json: &'a [u8],
    /// The BIN chunk's bytes, if there is one.
    pub bin: Option<&'a [u8]>,
}

fn bad(reason: impl Into<String>) -> LoadError {
    LoadError::Glb {
        reason: reason.into(),
    }
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// `true` when the bytes start with the `.glb` magic.
pub fn is_glb(bytes: &[u8]) -> bool {
    bytes.starts_with(&MAGIC)
}

/// Splits a `.glb` into its chunks, checking the header and every length.
pub(crate) fn parse(bytes: &[u8]) -> Result<Glb<'_>> {
    if !is_glb(bytes) {
        return Err(bad("the file does not start with the magic \"glTF\""));
    }
    if bytes.len() < 12 {
        return Err(bad(format!(
            "the file is truncated: {} bytes, the header alone needs 12",
            bytes.len()
        )));
    }
    let version = u32_at(bytes, 4).unwrap_or(0);
    if version != 2 {
        return Err(LoadError::UnsupportedVersion {
            version: format!("binary container version {version}"),
        });
    }
    let declared = u32_at(bytes, 8).unwrap_or(0) as usize;
    if declared > bytes.len() {
        return Err(bad(format!(
            "the file is truncated: the header declares {declared} bytes but there are {}",
            bytes.len()
        )));
    }
    if declared < 12 {
        return Err(bad(format!(
            "the header declares a total length of {declared} bytes, less than the header itself"
        )));
    }
    // Trailing bytes after the declared length are ignored, as the spec's length rules.
    let bytes = &bytes[..declared];
    let mut at = 12;
    let mut json = None;
    let mut bin = None;
    let mut index = 0usize;
    while at < bytes.len() {
        let (Some(len), Some(kind)) = (u32_at(bytes, at), u32_at(bytes, at + 4)) else {
            return Err(bad(format!(
                "chunk {index} at byte {at} has a cut-off chunk header"
            )));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| {
                bad(format!(
                    "chunk {index} at byte {at} declares {len} bytes but only {} remain",
                    bytes.len().saturating_sub(start)
                ))
            })?;
        let data = &bytes[start..end];
        match (index, kind) {
            (0, CHUNK_JSON) => json = Some(data),
            (0, other) => {
                return Err(bad(format!(
                    "the first chunk must be JSON (type 0x{CHUNK_JSON:08X}), found type 0x{other:08X}"
                )));
            }
            (1, CHUNK_BIN) => bin = Some(data),
            (_, CHUNK_JSON) => return Err(bad(format!("chunk {index} is a second JSON chunk"))),
            (_, CHUNK_BIN) => {
                return Err(bad(format!(
                    "chunk {index} is a second BIN chunk (only chunk 1 may be BIN)"
                )));
            }
            // Unknown chunk types must be ignored.
            _ => {}
        }
        // Chunks are padded to 4 bytes; tolerate a missing final padding.
        at = end.checked_add(3).map_or(usize::MAX, |e| e & !3);
        index += 1;
    }
    let json = json.ok_or_else(|| bad("the file has no JSON chunk"))?;
    Ok(Glb { json, bin })
}

/// Builds a `.glb` from its JSON text and binary data, padding both chunks (JSON with
/// spaces, BIN with zeros) to 4 bytes.
pub fn build(json: &[u8], bin: Option<&[u8]>) -> Option<Vec<u8>> {
    let pad = |n: usize| (4 - n % 4) % 4;
    let json_len = json.len() + pad(json.len());
    let bin_len = bin.map(|b| b.len() + pad(b.len()));
    let total = 12 + 8 + json_len + bin_len.map_or(0, |l| 8 + l);
    let total32 = u32::try_from(total).ok()?;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total32.to_le_bytes());
    out.extend_from_slice(&(json_len as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(json);
    out.resize(out.len() + pad(json.len()), b' ');
    if let (Some(b), Some(l)) = (bin, bin_len) {
        out.extend_from_slice(&(l as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(b);
        out.resize(out.len() + pad(b.len()), 0);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn build_then_parse_round_trips_and_pads() {
        let glb = build(b"{\"a\":1}", Some(&[1, 2, 3, 4, 5])).unwrap();
        assert_eq!(glb.len() % 4, 0);
        assert_eq!(u32_at(&glb, 8).unwrap() as usize, glb.len());
        let p = parse(&glb).unwrap();
        assert_eq!(p.json, b"{\"a\":1} ");
        assert_eq!(p.bin.unwrap(), &[1, 2, 3, 4, 5, 0, 0, 0]);
    }

    #[test]
    fn every_truncation_is_a_typed_error() {
        let glb = build(b"{\"asset\":{}}", Some(&[9; 16])).unwrap();
        for n in 0..glb.len() {
            assert!(parse(&glb[..n]).is_err(), "truncated to {n} bytes");
        }
    }

    #[test]
    fn chunk_length_past_the_end_is_rejected() {
        let mut glb = build(b"{}", None).unwrap();
        glb[12..16].copy_from_slice(&1000u32.to_le_bytes());
        let e = parse(&glb).unwrap_err().to_string();
        assert!(e.contains("declares 1000 bytes"), "{e}");
    }

    #[test]
    fn first_chunk_must_be_json() {
        let mut glb = build(b"{}", None).unwrap();
        glb[16..20].copy_from_slice(&CHUNK_BIN.to_le_bytes());
        assert!(
            parse(&glb)
                .unwrap_err()
                .to_string()
                .contains("first chunk must be JSON")
        );
    }
}
