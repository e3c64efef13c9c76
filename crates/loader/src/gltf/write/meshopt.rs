//! `convert … --meshopt`: an [`Export`] rewritten with EXT_meshopt_compression, encoded
//! by the `meshopt` crate (meshoptimizer 1.3) in the versions the extension allows:
//! vertex codec version 0, index codec version 1.
//!
//! Every buffer view holding one accessor's tightly packed elements is compressed:
//! triangle-list indices with the TRIANGLES codec, other indices with INDICES, vertex
//! attributes, morph targets, inverse bind matrices and animation data with ATTRIBUTES
//! (no filter: the floats are kept exactly, so a round trip through Armature is lossless).
//! Views it cannot compress (images, elements whose size is not a multiple of 4) stay
//! uncompressed. The views then lie in a fallback buffer (buffer 1: a `byteLength`, no
//! data, `"EXT_meshopt_compression": {"fallback": true}`) and their compressed bytes in
//! buffer 0, each 4-byte aligned; the extension is used and required.

use serde_json::{Value, json};

use super::Export;
use crate::error::WriteError;
use crate::gltf::meshopt::NAME;

/// glTF component type → size in bytes.
fn component_size(ct: u64) -> Option<usize> {
    match ct {
        5120 | 5121 => Some(1),
        5122 | 5123 => Some(2),
        5125 | 5126 => Some(4),
        _ => None,
    }
}

fn components(ty: &str) -> Option<usize> {
    Some(match ty {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" | "MAT2" => 4,
        "MAT3" => 9,
        "MAT4" => 16,
        _ => return None,
    })
}

/// How a view is compressed.
enum Plan {
    Attributes {
        stride: usize,
        count: usize,
    },
    Indices {
        stride: usize,
        count: usize,
        triangles: bool,
    },
}

/// What each view holds: `Some` when exactly one accessor reads it, tightly packed from
/// offset 0, with an element size a codec accepts.
fn plans(doc: &Value) -> Vec<Option<Plan>> {
    let views = doc["bufferViews"].as_array().map_or(0, Vec::len);
    let mut readers: Vec<Vec<usize>> = vec![Vec::new(); views];
    let accessors = doc["accessors"].as_array().cloned().unwrap_or_default();
    for (i, a) in accessors.iter().enumerate() {
        if let Some(v) = a["bufferView"]
            .as_u64()
            .and_then(|v| readers.get_mut(v as usize))
        {
            v.push(i);
        }
    }
    // Accessors used as indices, and whether every primitive using each is a triangle list.
    let mut index_use: std::collections::HashMap<usize, bool> = std::collections::HashMap::new();
    for mesh in doc["meshes"].as_array().into_iter().flatten() {
        for p in mesh["primitives"].as_array().into_iter().flatten() {
            if let Some(i) = p["indices"].as_u64() {
                let triangles = p["mode"].as_u64().unwrap_or(4) == 4;
                let e = index_use.entry(i as usize).or_insert(true);
                *e &= triangles;
            }
        }
    }
    readers
        .iter()
        .enumerate()
        .map(|(v, r)| {
            let [a] = r.as_slice() else {
                return None;
            };
            let acc = &accessors[*a];
            let view = &doc["bufferViews"][v];
            if acc["byteOffset"].as_u64().unwrap_or(0) != 0 || acc.get("sparse").is_some() {
                return None;
            }
            let size = component_size(acc["componentType"].as_u64()?)?;
            let elem = size * components(acc["type"].as_str()?)?;
            let count = acc["count"].as_u64()? as usize;
            if count == 0 || view["byteLength"].as_u64()? as usize != elem * count {
                return None;
            }
            if view
                .get("byteStride")
                .is_some_and(|s| s.as_u64() != Some(elem as u64))
            {
                return None;
            }
            match index_use.get(a) {
                Some(&triangles) if elem == 2 || elem == 4 => Some(Plan::Indices {
                    stride: elem,
                    count,
                    triangles: triangles && count.is_multiple_of(3),
                }),
                Some(_) => None,
                None if elem % 4 == 0 && elem <= 256 => Some(Plan::Attributes {
                    stride: elem,
                    count,
                }),
                None => None,
            }
        })
        .collect()
}

fn encode(plan: &Plan, data: &[u8]) -> Result<Vec<u8>, WriteError> {
    use meshopt::ffi;
    match *plan {
        Plan::Attributes { stride, count } => {
            // SAFETY: `data` holds `count × stride` bytes (checked by `plans`), `out` has
            // the bound meshoptimizer asks for, and the stride is a multiple of 4 up to
            // 256 as the encoder requires.
            let mut out = vec![0u8; unsafe { ffi::meshopt_encodeVertexBufferBound(count, stride) }];
            let n = unsafe {
                ffi::meshopt_encodeVertexBufferLevel(
                    out.as_mut_ptr(),
                    out.len(),
                    data.as_ptr().cast(),
                    count,
                    stride,
                    2,
                    0,
                )
            };
            out.truncate(n);
            Ok(out)
        }
        Plan::Indices {
            stride,
            count,
            triangles,
        } => {
            let indices: Vec<u32> = if stride == 2 {
                data.chunks_exact(2)
                    .map(|c| u32::from(u16::from_le_bytes([c[0], c[1]])))
                    .collect()
            } else {
                data.chunks_exact(4)
                    .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                    .collect()
            };
            debug_assert_eq!(indices.len(), count);
            let vertices = indices.iter().copied().max().map_or(0, |m| m as usize + 1);
            let encoded = if triangles {
                meshopt::encode_index_buffer(&indices, vertices)
            } else {
                meshopt::encode_index_sequence(&indices, vertices)
            };
            encoded.map_err(|e| WriteError::Meshopt(e.to_string()))
        }
    }
}

impl Export {
    /// Rewrites the export with EXT_meshopt_compression (meshoptimizer 1.3's encoders,
    /// vertex codec version 0, index codec version 1): every buffer view holding one
    /// accessor's tightly packed elements is compressed (triangle-list indices with the
    /// TRIANGLES codec, other indices with INDICES, everything else with ATTRIBUTES and no
    /// filter, so the floats are kept exactly); the views then lie in a fallback buffer
    /// without data, and the extension is used and required. A scene without buffer data
    /// is left as it is.
    ///
    /// # Errors
    /// [`WriteError::Meshopt`] when meshoptimizer refuses data (it does not for what
    /// [`export`](super::export) writes).
    pub fn compress_meshopt(&mut self) -> Result<(), WriteError> {
        if self.bin.is_empty() {
            return Ok(());
        }
        let plans = plans(&self.json);
        let mut packed: Vec<u8> = Vec::new();
        let mut any = false;
        let views = self.json["bufferViews"].as_array_mut();
        for (v, view) in views.into_iter().flatten().enumerate() {
            while !packed.len().is_multiple_of(4) {
                packed.push(0);
            }
            let offset = view["byteOffset"].as_u64().unwrap_or(0) as usize;
            let length = view["byteLength"].as_u64().unwrap_or(0) as usize;
            let Some(data) = self.bin.get(offset..offset + length) else {
                continue;
            };
            match plans.get(v).and_then(Option::as_ref) {
                Some(plan) => {
                    let encoded = encode(plan, data)?;
                    let (mode, stride, count) = match *plan {
                        Plan::Attributes { stride, count } => ("ATTRIBUTES", stride, count),
                        Plan::Indices {
                            stride,
                            count,
                            triangles,
                        } => (
                            if triangles { "TRIANGLES" } else { "INDICES" },
                            stride,
                            count,
                        ),
                    };
                    view["buffer"] = json!(1);
                    view["extensions"] = json!({NAME: {
                        "buffer": 0,
                        "byteOffset": packed.len(),
                        "byteLength": encoded.len(),
                        "byteStride": stride,
                        "count": count,
                        "mode": mode,
                    }});
                    packed.extend_from_slice(&encoded);
                    any = true;
                }
                None => {
                    view["buffer"] = json!(0);
                    view["byteOffset"] = json!(packed.len());
                    packed.extend_from_slice(data);
                }
            }
        }
        if !any {
            return Ok(());
        }
        while !packed.len().is_multiple_of(4) {
            packed.push(0);
        }
        self.json["buffers"] = json!([
            {"byteLength": packed.len()},
            {"byteLength": self.bin.len(), "extensions": {NAME: {"fallback": true}}},
        ]);
        for key in ["extensionsUsed", "extensionsRequired"] {
            let list = self.json[key].as_array().cloned().unwrap_or_default();
            let mut names: Vec<Value> = list;
            if !names.iter().any(|n| n == NAME) {
                names.push(json!(NAME));
            }
            self.json[key] = Value::Array(names);
        }
        self.bin = packed;
        Ok(())
    }
}
