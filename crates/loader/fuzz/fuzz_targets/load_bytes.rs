//! Fuzz target: any bytes given to `armature_loader::load_bytes` must give `Ok` or a
//! typed `Err`, never a panic, an abort or an out-of-memory.
#![no_main]

use armature_loader::{LoadOptions, load_bytes};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // Tight limits keep each run fast; the checks they exercise are the same.
    let mut opts = LoadOptions::default();
    opts.limits.max_buffer_bytes = 64 << 20;
    opts.limits.max_total_buffer_bytes = 64 << 20;
    opts.limits.max_image_pixels = 4 << 20;
    // Well under the RSS limit of the documented runs.
    opts.limits.max_memory_bytes = 256 << 20;
    let _ = load_bytes(data, &opts);
});
