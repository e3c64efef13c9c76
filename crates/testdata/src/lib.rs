//! Test-only helper: locates the reference data folder `../shared/` beside the checkout.
//!
//! A user's fresh clone has no `../shared/`; there the tests that need it skip with a
//! message naming the folder. Under `ARMATURE_REQUIRE_SHARED=1` (set by `.ci/run`) a
//! missing folder fails the test instead.

use std::path::{Path, PathBuf};

/// The workspace root (the folder holding the root `Cargo.toml`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("the testdata crate lives in crates/testdata of the workspace")
}

/// `../shared/<sub>` beside the workspace, or `None` (after printing why) when it is
/// missing and `ARMATURE_REQUIRE_SHARED` is not `1`.
///
/// # Panics
/// When the folder is missing and `ARMATURE_REQUIRE_SHARED=1`.
pub fn shared_dir(sub: &str) -> Option<PathBuf> {
    let dir = workspace_root().join("..").join("shared").join(sub);
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var("ARMATURE_REQUIRE_SHARED").as_deref() == Ok("1") {
        panic!(
            "reference data folder {} is missing and ARMATURE_REQUIRE_SHARED=1",
            dir.display()
        );
    }
    eprintln!(
        "skipping: reference data folder {} not found (it sits beside the checkout as ../shared/{sub})",
        dir.display()
    );
    None
}
