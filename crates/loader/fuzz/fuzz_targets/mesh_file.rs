//! Shared by the mesh-file targets: the input written as a mesh file in a private
//! folder (OBJ: with the material library its `#MTL` separator line starts), then loaded
//! through `armature_loader::load`, as the CLI loads it: trust root, limits and budget.

use std::path::PathBuf;
use std::sync::OnceLock;

use armature_loader::{LoadOptions, load};

/// The folder this process writes its inputs into (in memory where `/dev/shm` exists).
fn folder() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let base = if std::path::Path::new("/dev/shm").is_dir() {
            PathBuf::from("/dev/shm")
        } else {
            std::env::temp_dir()
        };
        let dir = base.join(format!("armature-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        dir
    })
}

/// Loads `data` as `mesh.<ext>`; for OBJ the text after a line `#MTL` is `mesh.mtl`.
/// A load must give `Ok` or a typed error whose message names the file.
pub fn run(data: &[u8], ext: &str) {
    let dir = folder();
    let (mesh, mtl) = match ext {
        "obj" => match find(data, b"\n#MTL\n") {
            Some(at) => (&data[..at], Some(&data[at + 6..])),
            None => (data, None),
        },
        _ => (data, None),
    };
    let path = dir.join(format!("mesh.{ext}"));
    std::fs::write(&path, mesh).expect("write the input");
    let mtl_path = dir.join("mesh.mtl");
    match mtl {
        Some(m) => std::fs::write(&mtl_path, m).expect("write the material library"),
        None => {
            let _ = std::fs::remove_file(&mtl_path);
        }
    }
    let mut opts = LoadOptions::default();
    // Well under the RSS limit of the documented runs.
    opts.limits.max_memory_bytes = 256 << 20;
    if let Err(e) = load(&path, &opts) {
        let message = e.to_string();
        assert!(
            message.contains(&*path.to_string_lossy()),
            "the error does not name the file: {message}"
        );
        assert!(!message.contains('\n'), "a multi-line error: {message}");
    }
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}
