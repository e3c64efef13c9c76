//! Fuzz target: any text given to the URDF importer must give `Ok` or a typed `Err`,
//! never a panic, an abort, a stack overflow (deep XML nesting) or an out-of-memory.
#![no_main]

use armature_loader::urdf::{self, UrdfOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut opts = UrdfOptions {
        // The fuzzer's environment must not decide what is read.
        use_ros_package_path: false,
        ..UrdfOptions::default()
    };
    // Well under the RSS limit of the documented runs.
    opts.load.limits.max_memory_bytes = 256 << 20;
    // No folder: mesh files are skipped with warnings; shapes, joints, mimic and the
    // tree checks are exercised.
    if let Ok(imported) = urdf::from_str(text, None, &opts) {
        let _ = imported.robot();
    }
});
