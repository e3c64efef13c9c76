//! Taking a binary glTF (`.glb`) apart and putting it back together, for tests that make
//! hostile or edited variants of a fixture.

use serde_json::Value;

/// The JSON chunk (parsed) and the BIN chunk of a `.glb`.
///
/// # Panics
/// If `bytes` is not a well-formed `.glb` with a JSON and a BIN chunk: fixtures only.
pub fn split(bytes: &[u8]) -> (Value, Vec<u8>) {
    let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    let json_len = word(12);
    let json: Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    let bin_len = word(bin_at);
    (json, bytes[bin_at + 8..bin_at + 8 + bin_len].to_vec())
}

/// A `.glb` of `json` with `bin` as its BIN chunk; the JSON is padded with spaces and the
/// binary with zeros to 4 bytes, as the container asks.
pub fn join(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut j = serde_json::to_vec(json).unwrap();
    j.resize(j.len().div_ceil(4) * 4, b' ');
    let mut b = bin.to_vec();
    b.resize(b.len().div_ceil(4) * 4, 0);
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::with_capacity(total);
    for part in [
        &b"glTF"[..],
        &2u32.to_le_bytes(),
        &(total as u32).to_le_bytes(),
        &(j.len() as u32).to_le_bytes(),
        b"JSON",
        &j,
        &(b.len() as u32).to_le_bytes(),
        b"BIN\0",
        &b,
    ] {
        out.extend_from_slice(part);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn split_undoes_join_and_chunks_are_padded() {
        let j = json!({"asset": {"version": "2.0"}});
        let g = join(&j, &[1, 2, 3, 4, 5]);
        assert_eq!(&g[0..4], b"glTF");
        assert_eq!(g.len() % 4, 0);
        assert_eq!(
            u32::from_le_bytes(g[8..12].try_into().unwrap()) as usize,
            g.len()
        );
        let (j2, b2) = split(&g);
        assert_eq!(j2, j);
        assert_eq!(b2, [1, 2, 3, 4, 5, 0, 0, 0]);
    }
}
