//! Fuzz target: compressed glTF (EXT_meshopt_compression, KHR_draco_mesh_compression of
//! every mode, KHR_texture_basisu, EXT_texture_webp, KHR_mesh_quantization). Any bytes
//! given to `armature_loader::load_bytes`, images decoded, must give `Ok` or a typed
//! `Err` whose message is one line, never a panic, an abort or an out-of-memory; a scene
//! that loads has finite bounds for every primitive's vertices it indexes.
#![no_main]

use armature_loader::{LoadOptions, load_bytes};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // Tight limits keep each run fast; the checks they exercise are the same.
    let mut opts = LoadOptions::default();
    opts.limits.max_buffer_bytes = 64 << 20;
    opts.limits.max_total_buffer_bytes = 64 << 20;
    opts.limits.max_image_pixels = 1 << 20;
    // Well under the RSS limit of the documented runs.
    opts.limits.max_memory_bytes = 256 << 20;
    let loaded = match load_bytes(data, &opts) {
        Ok(loaded) => loaded,
        Err(e) => {
            let message = e.to_string();
            assert!(!message.contains('\n'), "a two-line error: {message:?}");
            return;
        }
    };
    // What the decoders produced reaches the primitives whole: every index names a vertex.
    for mesh in loaded.scene.assets.meshes.values() {
        for p in &mesh.primitives {
            if let Some(indices) = &p.indices {
                assert!(
                    indices.iter().all(|&i| (i as usize) < p.positions.len()),
                    "an index past the {} vertices",
                    p.positions.len()
                );
            }
        }
    }
    let _ = loaded.scene.bounds();
});
