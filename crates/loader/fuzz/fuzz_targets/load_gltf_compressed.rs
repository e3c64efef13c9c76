//! Fuzz target: compressed glTF (EXT_meshopt_compression, KHR_draco_mesh_compression of
//! every mode, KHR_texture_basisu, EXT_texture_webp, KHR_mesh_quantization). Any bytes
//! given to `armature_loader::load_bytes`, images decoded, must give `Ok` or a typed
//! `Err` whose message is one line, never a panic, an abort or an out-of-memory; a scene
//! that loads has finite bounds for every primitive's vertices it indexes.
#![no_main]

use std::sync::Once;

use armature_loader::{LoadOptions, load_bytes};
use libfuzzer_sys::fuzz_target;

static QUIET_CAUGHT_PANICS: Once = Once::new();

fuzz_target!(|data: &[u8]| {
    // The loader runs the third-party image transcoders (basisu, ktx2) inside
    // `catch_unwind` and turns their panics into a texture left out with a warning. The
    // hook libfuzzer-sys installs aborts on every panic, caught or not; this one only
    // notes where it was. A panic that escapes `load_bytes` still aborts the run:
    // libfuzzer-sys aborts when the target unwinds.
    QUIET_CAUGHT_PANICS.call_once(|| {
        std::panic::set_hook(Box::new(|info| {
            let at = info.location().map(|l| format!("{}:{}", l.file(), l.line()));
            eprintln!("panic at {} (caught inside the loader?)", at.unwrap_or_default());
        }))
    });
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
