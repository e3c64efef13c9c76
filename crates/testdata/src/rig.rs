//! A hand-made skinned glTF whose joint lies outside the loaded scene, shared by the
//! loader's and the command line's tests of out-of-scene joints.
//!
//! Scene 0 holds only the mesh node 0 ("body", skin 0). The skin's only joint, node 2
//! ("joint", translation (0, 2, 0)), and its parent node 1 ("hip", translation (1, 0, 0))
//! are the tree of scene 1, outside scene 0. Animation 0 "move" moves the hip:
//! translation (1, 0, 0) → (3, 0, 0) and rotation identity → 90° about z, LINEAR over
//! t ∈ [0, 1]. The inverse bind matrix is T(−1, −2, 0), the inverse of the joint's rest
//! world.

use serde_json::{Value, json};

fn floats(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|f| f.to_le_bytes()).collect()
}

/// The rig's binary buffer (224 bytes; the views of [`rig_json`] in this order).
pub fn rig_bin() -> Vec<u8> {
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let mut bin = Vec::new();
    bin.extend(floats(&[0., 0., 0., 1., 0., 0., 0., 1., 0.])); // 0: positions
    bin.extend([0u8; 12]); // 36: joints
    bin.extend(floats(&[1., 0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 0.])); // 48: weights
    #[rustfmt::skip]
    bin.extend(floats(&[ // 96: inverse bind matrix
        1., 0., 0., 0.,  0., 1., 0., 0.,  0., 0., 1., 0.,  -1., -2., 0., 1.,
    ]));
    bin.extend(floats(&[0., 1.])); // 160: times
    bin.extend(floats(&[1., 0., 0., 3., 0., 0.])); // 168: translations
    bin.extend(floats(&[0., 0., 0., 1., 0., 0., h, h])); // 192: rotations
    bin
}

/// The rig's glTF JSON; its one buffer has `uri` (`None`: no URI, the GLB BIN chunk).
pub fn rig_json(uri: Option<&str>) -> Value {
    let view =
        |offset: usize, len: usize| json!({"buffer": 0, "byteOffset": offset, "byteLength": len});
    let mut buffer = json!({"byteLength": rig_bin().len()});
    if let Some(uri) = uri {
        buffer["uri"] = json!(uri);
    }
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}, {"nodes": [1]}],
        "nodes": [
            {"name": "body", "mesh": 0, "skin": 0},
            {"name": "hip", "translation": [1, 0, 0], "children": [2]},
            {"name": "joint", "translation": [0, 2, 0]}
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}}]}],
        "skins": [{"joints": [2], "inverseBindMatrices": 3}],
        "animations": [{
            "name": "move",
            "channels": [
                {"sampler": 0, "target": {"node": 1, "path": "translation"}},
                {"sampler": 1, "target": {"node": 1, "path": "rotation"}}
            ],
            "samplers": [
                {"input": 4, "output": 5, "interpolation": "LINEAR"},
                {"input": 4, "output": 6, "interpolation": "LINEAR"}
            ]
        }],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5121, "count": 3, "type": "VEC4"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": 1, "type": "MAT4"},
            {"bufferView": 4, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
            {"bufferView": 5, "componentType": 5126, "count": 2, "type": "VEC3"},
            {"bufferView": 6, "componentType": 5126, "count": 2, "type": "VEC4"}
        ],
        "bufferViews": [view(0, 36), view(36, 12), view(48, 48), view(96, 64), view(160, 8), view(168, 24), view(192, 32)],
        "buffers": [buffer]
    })
}
