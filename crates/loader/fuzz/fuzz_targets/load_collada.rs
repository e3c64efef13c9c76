//! Fuzz target: any bytes loaded as a `.dae` mesh file must give `Ok` or a one-line
//! typed error naming the file, never a panic, an abort or an out-of-memory.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "mesh_file.rs"]
mod mesh_file;

fuzz_target!(|data: &[u8]| {
    mesh_file::run(data, "dae");
});
