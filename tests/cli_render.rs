//! `armature render`: the built binary draws the built-in robot and a glTF sample on the
//! software adapter, picks scene cameras, and keeps the error contract (exit code 1, one
//! `error:` line on stderr).

use std::process::Output;

use armature_testdata::armature_cli;

use armature_testdata::{skip_without_adapter, succeeded_on_adapter};

fn armature(args: &[&str]) -> Output {
    armature_cli!().env("RUST_BACKTRACE", "1").run(args)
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
    if !succeeded_on_adapter(&out) {
        return;
    }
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
    let e = armature_testdata::one_line_error(&armature(&[
        "render",
        "--size",
        "800",
        "-o",
        "/tmp/x.png",
    ]));
    assert!(e.contains("800x600"), "{e}");
    let e = armature_testdata::one_line_error(&armature(&[
        "render",
        "--background",
        "#12",
        "-o",
        "/tmp/x.png",
    ]));
    assert!(e.contains("#RRGGBB"), "{e}");
    let e = armature_testdata::one_line_error(&armature(&[
        "render",
        "--orbit",
        "10",
        "-o",
        "/tmp/x.png",
    ]));
    assert!(e.contains("YAW,PITCH"), "{e}");
    let e = armature_testdata::one_line_error(&armature(&[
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
    let e = armature_testdata::one_line_error(&out);
    assert!(e.contains("no camera \"nope\""), "{e}");
}

#[test]
fn floor_catches_the_shadow_and_framing_still_fits_the_model() {
    // A unit box floating at y = 2 (its bounds' bottom at 1.5), seen from above.
    let dir = tempfile::tempdir().unwrap();
    let ron = dir.path().join("box.ron");
    std::fs::write(
        &ron,
        "(version: 2, nodes: [(name: \"box\", translation: (0, 2, 0), mesh: Box(size: (1, 1, 1)))])",
    )
    .unwrap();
    let render = |name: &str, extra: &[&str]| {
        let png = dir.path().join(name);
        let mut args = vec![
            "render",
            ron.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
            "--size",
            "96x96",
            "--software",
            "--background",
            "#000000",
            "--orbit",
            "20,60",
            "--json",
        ];
        args.extend_from_slice(extra);
        let out = armature(&args);
        (out, png)
    };
    let (out, plain) = render("plain.png", &[]);
    if !succeeded_on_adapter(&out) {
        return;
    }
    let (out, floor) = render("floor.png", &["--floor"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The floor is not counted as the file's, and the summary says it was drawn.
    assert_eq!(
        (json["node_count"].as_u64(), json["floor"].as_bool()),
        (Some(1), Some(true))
    );
    let (out, shadow) = render("shadow.png", &["--floor", "--shadow"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let open = |p: &std::path::Path| armature::render::image::open(p).unwrap().to_rgba8();
    let (plain, floor, shadow) = (open(&plain), open(&floor), open(&shadow));
    let lum =
        |p: &armature::render::image::Rgba<u8>| p.0[..3].iter().map(|&c| u32::from(c)).sum::<u32>();
    // The camera frames the box alone in both: the pixels the box covers on the black
    // background are the same set with and without the floor under it (up to edge
    // pixels, which the floor behind them changes).
    let box_px = |img: &armature::render::image::RgbaImage,
                  other: &armature::render::image::RgbaImage| {
        img.pixels()
            .zip(other.pixels())
            .filter(|(a, b)| a == b && lum(a) > 0)
            .count()
    };
    let covered = plain.pixels().filter(|p| lum(p) > 0).count();
    assert!(covered > 96 * 96 / 20, "the box covers {covered} pixels");
    assert!(
        box_px(&plain, &floor) * 10 > covered * 9,
        "framing changed with --floor"
    );
    // The floor fills background pixels; the shadow darkens some of the floor and
    // nothing is brighter with it.
    let background =
        |img: &armature::render::image::RgbaImage| img.pixels().filter(|p| lum(p) == 0).count();
    assert!(background(&floor) < background(&plain) / 2);
    let darker = floor
        .pixels()
        .zip(shadow.pixels())
        .filter(|(a, b)| lum(b) + 30 < lum(a))
        .count();
    let brighter = floor
        .pixels()
        .zip(shadow.pixels())
        .filter(|(a, b)| lum(b) > lum(a) + 3)
        .count();
    assert!(darker > 50, "{darker} pixels darker with the shadow");
    assert_eq!(brighter, 0);
}

/// Issue 21's flags are parsed and reach the library: a turntable is a looping GIF of
/// `fps × seconds` frames, `--view`/`--ortho`/`--axes`/`--grid` draw a still, and the
/// combinations that make no sense are one-line errors.
#[test]
fn turntable_views_axes_and_grid_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("spin.gif");
    let small = ["--size", "40x30", "--samples", "1", "--software"];
    let mut args = vec![
        "render",
        "-o",
        gif.to_str().unwrap(),
        "--turntable",
        "1",
        "--fps",
        "4",
    ];
    args.extend(small);
    let out = armature(&args);
    if !succeeded_on_adapter(&out) {
        return;
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("4 frames at 4 fps, a 1 s turntable, looping"),
        "{stderr}"
    );
    use image::AnimationDecoder as _;
    let file = std::io::BufReader::new(std::fs::File::open(&gif).unwrap());
    let frames = image::codecs::gif::GifDecoder::new(file)
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), 4);
    assert_ne!(frames[0].buffer(), frames[1].buffer());
    let png = dir.path().join("front.png");
    let mut args = vec![
        "render",
        "-o",
        png.to_str().unwrap(),
        "--view",
        "front",
        "--ortho",
    ];
    args.extend(["--axes", "--grid", "--json"]);
    args.extend(small);
    let out = armature(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(image::open(&png).unwrap().width(), 40);
    for (bad, want) in [
        (vec!["--view", "side"], "unknown view \"side\""),
        (
            vec!["--view", "top", "--orbit", "1,2"],
            "cannot be used with",
        ),
        (vec!["--animation", "0", "--turntable"], "add --time T"),
        (vec!["--frame", "motion"], "--frame chooses"),
        (
            vec!["--turntable", "2", "--duration", "1"],
            "--fps, --duration and --loop",
        ),
    ] {
        let mut args = vec!["render", "-o", png.to_str().unwrap()];
        args.extend(bad);
        let out = armature(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(want), "{args:?}: {stderr}");
    }
}
