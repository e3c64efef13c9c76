//! `armature view` checks what it can before opening a window: a `--screenshot` name that
//! cannot be written is one line and exit 1 at once, with no file left behind (these run
//! without a display: the checks come before the window).

use std::process::Output;

use armature_testdata::armature_cli;

fn armature(args: &[&str]) -> Output {
    armature_cli!()
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .run(args)
}

#[test]
fn a_screenshot_format_that_cannot_be_written_is_refused_before_the_window() {
    let dir = tempfile::tempdir().unwrap();
    for (name, says) in [
        ("shot.bmp", "unknown image format .bmp"),
        ("shot", "no extension"),
    ] {
        let path = dir.path().join(name);
        let err = armature_testdata::one_line_error(&armature(&[
            "view",
            "--screenshot",
            path.to_str().unwrap(),
        ]));
        assert!(err.contains(says), "{name}: {err}");
        assert!(err.contains(".png"), "names what can be written: {err}");
        assert!(!err.contains("window"), "checked before any window: {err}");
        assert!(!path.exists(), "{name}: no file left behind");
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing written"
    );
}

#[test]
fn a_screenshot_in_a_missing_folder_is_refused_before_the_window() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nodir/shot.png");
    let err = armature_testdata::one_line_error(&armature(&[
        "view",
        "--screenshot",
        path.to_str().unwrap(),
    ]));
    assert!(err.contains("does not exist"), "{err}");
    assert!(!err.contains("window"), "{err}");
}

#[test]
fn no_display_is_one_line_without_source_locations() {
    // Only meaningful where no display is reachable (CI, a server); skipped otherwise.
    let out = armature(&["view", "--frames", "1"]);
    if out.status.success() {
        eprintln!("a display is available: skipping the no-display check");
        return;
    }
    let err = armature_testdata::one_line_error(&out);
    assert!(!err.contains(".rs:"), "no Rust source paths: {err}");
    assert!(!err.contains("registry"), "{err}");
}
