//! Test-only helpers: locates the reference data folder `../shared/` beside the checkout,
//! says when a missing GPU adapter may be skipped ([`skip_without_adapter`]), runs the
//! built `armature` binary with an explicit environment ([`cli`]), checks the CLI's
//! error contract ([`one_line_error`]), and holds hand-made fixtures shared by several
//! crates' tests ([`rig`], [`stl_triangle`], [`glb`]).
//!
//! A user's fresh clone has no `../shared/`; there the tests that need it skip with a
//! message naming the folder. Under `ARMATURE_REQUIRE_SHARED=1` (set by `.ci/run`) a
//! missing folder fails the test instead.

pub mod cli;
pub mod glb;
pub mod rig;

pub use cli::Cli;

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

/// `true` when tests must have a GPU adapter (Mesa's software one will do): under
/// `ARMATURE_REQUIRE_SHARED=1` or in CI (`CI` set), where `.ci/run` installs lavapipe.
pub fn adapter_required() -> bool {
    std::env::var("ARMATURE_REQUIRE_SHARED").as_deref() == Ok("1")
        || std::env::var_os("CI").is_some()
}

/// For a run of the `armature` binary: `true` (after printing why) when it failed only
/// because the machine has no GPU adapter, so the test may skip.
///
/// # Panics
/// When the adapter is missing and [`adapter_required`].
pub fn skip_without_adapter(out: &std::process::Output) -> bool {
    let stderr = String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(1) && stderr.contains("no GPU adapter found") {
        assert!(!adapter_required(), "{stderr}");
        eprintln!("skipping: {stderr}");
        return true;
    }
    false
}

/// For a run of the `armature` binary that must succeed, such as a `render`: `false` when
/// it failed only for want of a GPU adapter ([`skip_without_adapter`]: the test skips);
/// otherwise `true` once it has succeeded.
///
/// # Panics
/// When it failed otherwise (its stderr is the message), or the adapter is missing and
/// [`adapter_required`].
pub fn succeeded_on_adapter(out: &std::process::Output) -> bool {
    if skip_without_adapter(out) {
        return false;
    }
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    true
}

/// `../shared/gltf-samples` ([`shared_dir`]).
pub fn gltf_samples() -> Option<PathBuf> {
    shared_dir("gltf-samples")
}

/// `../shared/urdf-samples` ([`shared_dir`]).
pub fn urdf_samples() -> Option<PathBuf> {
    shared_dir("urdf-samples")
}

/// `../shared/mjcf-samples` ([`shared_dir`]).
pub fn mjcf_samples() -> Option<PathBuf> {
    shared_dir("mjcf-samples")
}

/// `../shared/xacro-samples` ([`shared_dir`]), canonical: the xacro references spell
/// absolute paths through it.
pub fn xacro_samples() -> Option<PathBuf> {
    shared_dir("xacro-samples").map(|d| d.canonicalize().expect("the folder exists"))
}

/// A binary STL of one triangle with these corners (normal left zero, as many exporters
/// write it).
pub fn stl_triangle(corners: [[f32; 3]; 3]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&1u32.to_le_bytes());
    b.extend_from_slice(&[0u8; 12]);
    for c in corners.iter().flatten() {
        b.extend_from_slice(&c.to_le_bytes());
    }
    b.extend_from_slice(&[0, 0]);
    b
}

/// For a failed run of the `armature` binary: asserts the CLI's error contract — exit
/// status 1, no panic or backtrace, and exactly one `error: ` line on stderr besides any
/// `warning: ` lines — and returns that line.
///
/// # Panics
/// When the run breaks the contract.
pub fn one_line_error(out: &std::process::Output) -> String {
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !stderr.contains("panicked") && !stderr.contains("backtrace"),
        "{stderr}"
    );
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| !l.starts_with("warning: "))
        .collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    lines[0].to_owned()
}

/// [`one_line_error`], and the line mentions `needle`.
///
/// # Panics
/// When the run breaks the contract or the line does not mention `needle`.
pub fn error_line(out: &std::process::Output, needle: &str) -> String {
    let line = one_line_error(out);
    assert!(line.contains(needle), "{line:?} should mention {needle:?}");
    line
}

/// [`error_line`], and stderr holds nothing else: no warning either.
///
/// # Panics
/// When the run breaks the contract, the line does not mention `needle` or stderr has
/// other lines.
pub fn sole_error_line(out: &std::process::Output, needle: &str) -> String {
    let line = error_line(out, needle);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "only the error line: {stderr}");
    line
}
