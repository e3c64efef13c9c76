//! `armature render`: the built binary draws the built-in robot and a glTF sample on the
//! software adapter, picks scene cameras, and keeps the error contract (exit code 1, one
//! `error:` line on stderr).

use std::process::{Command, Output};

fn armature(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armature"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the armature binary runs")
}

/// The one `error:` line of a failed run.
fn one_line_error(out: &Output) -> String {
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let errors: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("error: "))
        .collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("backtrace"),
        "{stderr}"
    );
    errors[0].to_owned()
}

/// `true` when a software Vulkan adapter is missing and its absence may be skipped.
fn skip_without_adapter(out: &Output) -> bool {
    let stderr = String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(1) && stderr.contains("no GPU adapter found") {
        let required = std::env::var("ARMATURE_REQUIRE_SHARED").as_deref() == Ok("1")
            || std::env::var_os("CI").is_some();
        assert!(!required, "{stderr}");
        eprintln!("skipping: {stderr}");
        return true;
    }
    false
}

#[test]
fn renders_the_builtin_robot_to_a_png_of_the_requested_size() {
    let dir = std::env::temp_dir().join(format!("armature-cli-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("robot.png");
    let out = armature(&[
        "render",
        "-o",
        png.to_str().unwrap(),
        "--size",
        "120x80",
        "--software",
        "--background",
        "#102030",
        "--orbit",
        "-20,30",
    ]);
    if skip_without_adapter(&out) {
        return;
    }
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = armature::render::image::open(&png).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (120, 80));
    // The corner shows the background colour; something else is drawn in the middle.
    assert_eq!(img.get_pixel(0, 0).0, [0x10, 0x20, 0x30, 255]);
    let drawn = img
        .pixels()
        .filter(|p| p.0 != [0x10, 0x20, 0x30, 255])
        .count();
    assert!(drawn > 500, "{drawn}");
    // The scene's own camera, by index.
    let out = armature(&[
        "render",
        "-o",
        png.to_str().unwrap(),
        "--size",
        "64x48",
        "--software",
        "--camera",
        "0",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_arguments_and_files_are_one_line_errors() {
    let e = one_line_error(&armature(&["render", "--size", "800", "-o", "/tmp/x.png"]));
    assert!(e.contains("800x600"), "{e}");
    let e = one_line_error(&armature(&[
        "render",
        "--background",
        "#12",
        "-o",
        "/tmp/x.png",
    ]));
    assert!(e.contains("#RRGGBB"), "{e}");
    let e = one_line_error(&armature(&["render", "--orbit", "10", "-o", "/tmp/x.png"]));
    assert!(e.contains("YAW,PITCH"), "{e}");
    let e = one_line_error(&armature(&[
        "render",
        "/nonexistent/scene.gltf",
        "-o",
        "/tmp/x.png",
    ]));
    assert!(e.contains("/nonexistent/scene.gltf"), "{e}");
    let out = armature(&[
        "render",
        "--camera",
        "nope",
        "--software",
        "--size",
        "8x8",
        "-o",
        "/tmp/armature-x.png",
    ]);
    if skip_without_adapter(&out) {
        return;
    }
    let e = one_line_error(&out);
    assert!(e.contains("no camera \"nope\""), "{e}");
}
