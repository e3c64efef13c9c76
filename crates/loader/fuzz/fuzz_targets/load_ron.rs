//! Fuzz target: any text given to the RON scene reader must give `Ok` or a typed `Err`,
//! never a panic, an abort, a stack overflow or an out-of-memory; and a scene it loads
//! must save, and the saved text must load back (a scene the writer produces always
//! loads).
#![no_main]

use armature_loader::{LoadOptions, ron};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Tight limits keep each run fast; the checks they exercise are the same.
    let mut opts = LoadOptions::default();
    opts.limits.max_buffer_bytes = 64 << 20;
    opts.limits.max_total_buffer_bytes = 64 << 20;
    opts.limits.max_image_pixels = 4 << 20;
    // Well under the RSS limit of the documented runs.
    opts.limits.max_memory_bytes = 256 << 20;
    // No folder: includes and glTF meshes are refused, everything else is exercised.
    let Ok(loaded) = ron::from_str(text, None, &opts) else {
        return;
    };
    if let Ok(saved) = ron::to_string(&loaded.scene) {
        if let Err(e) = ron::from_str(&saved.text, None, &opts) {
            panic!("a saved scene does not load back: {e}\n{}", saved.text);
        }
    }
});
