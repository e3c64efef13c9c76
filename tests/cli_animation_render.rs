//! `armature render --animation / --trajectory`: animated GIF and APNG output (frame counts,
//! delays, frames that move), stills at `--time` against a scene posed by hand, output
//! formats checked before any work, no file left behind on failure, and trajectory errors
//! that name their line. Rendering runs on the software adapter (lavapipe), small images.

use std::path::{Path, PathBuf};
use std::process::Output;

use armature_testdata::armature_cli;

use armature::loader::{LoadOptions, gltf::write};
use armature::scenegraph::{Camera, Projection, Transform};
use glam::{Quat, Vec3};
use image::codecs::gif::GifDecoder;
use image::codecs::png::PngDecoder;
use image::{AnimationDecoder, RgbaImage};

const SIZE: &str = "96x72";

use armature_testdata::skip_without_adapter;

fn armature(dir: &Path, args: &[&str]) -> Output {
    armature_cli!()
        .env("XDG_RUNTIME_DIR", dir)
        .env("RUST_BACKTRACE", "1")
        .run(args)
}

/// `armature render <args> --software --size 96x72`, which must succeed (`None`: no
/// software adapter here and that may be skipped).
fn render(dir: &Path, args: &[&str]) -> Option<Output> {
    let mut all = vec!["render"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--software", "--size", SIZE]);
    let out = armature(dir, &all);
    if skip_without_adapter(&out) {
        return None;
    }
    assert!(
        out.status.success(),
        "{all:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(out)
}

/// The Asset-Generator's Animation_Node_00: one textured mesh whose translation goes
/// x = −0.1 → 0.1 → −0.1 at t = 0, 1, 2 s (LINEAR).
fn node_00() -> Option<PathBuf> {
    let dir = armature_testdata::shared_dir("gltf-samples/glTF-Asset-Generator/Animation_Node")?;
    Some(dir.join("Animation_Node_00.gltf"))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn gif_frames(path: &Path) -> Vec<image::Frame> {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    GifDecoder::new(file)
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap()
}

fn apng_frames(path: &Path) -> Vec<image::Frame> {
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let decoder = PngDecoder::new(file).unwrap();
    assert!(
        decoder.is_apng().unwrap(),
        "{} is not an APNG",
        path.display()
    );
    decoder
        .apng()
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap()
}

/// Pixels whose colour differs by more than `tolerance` in some channel.
fn differing(a: &RgbaImage, b: &RgbaImage, tolerance: u8) -> usize {
    assert_eq!(a.dimensions(), b.dimensions());
    a.pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > tolerance))
        .count()
}

/// Files in `dir` other than the inputs the test wrote.
fn outputs(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".csv") && !n.ends_with(".gltf") && !n.ends_with(".bin"))
        .collect();
    names.sort();
    names
}

#[test]
fn an_animated_gif_has_fps_times_duration_frames_that_move() {
    let Some(file) = node_00() else { return };
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("clip.gif");
    let Some(out) = render(
        dir.path(),
        &[
            s(&file),
            "--animation",
            "0",
            "-o",
            s(&gif),
            "--fps",
            "10",
            "--loop",
        ],
    ) else {
        return;
    };
    // One summary line (stderr is not a terminal here: no progress bar).
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("20 frames at 10 fps"), "{stderr}");
    let frames = gif_frames(&gif);
    // 2 s at 10 fps, looping: 20 frames (the 21st would repeat the first).
    assert_eq!(frames.len(), 20);
    for f in &frames {
        assert_eq!(f.delay().numer_denom_ms(), (100, 1));
        assert_eq!(f.buffer().dimensions(), (96, 72));
    }
    // The mesh moves: t = 0 (x = −0.1) and t = 1 s (x = +0.1) look different, and the
    // pose comes back: t = 0.5 s and t = 1.5 s (both x = 0) look the same.
    let (a, b) = (frames[0].buffer(), frames[10].buffer());
    assert!(differing(a, b, 8) > 200, "{}", differing(a, b, 8));
    let (c, d) = (frames[5].buffer(), frames[15].buffer());
    assert!(differing(c, d, 8) < 10, "{}", differing(c, d, 8));
    assert_eq!(outputs(dir.path()), ["clip.gif"]);
}

#[test]
fn an_apng_plays_once_to_the_last_pose_and_its_frames_are_the_stills() {
    let Some(file) = node_00() else { return };
    let dir = tempfile::tempdir().unwrap();
    let apng = dir.path().join("clip.png");
    let args = [s(&file), "--animation", "0", "-o", s(&apng), "--fps", "5"];
    if render(dir.path(), &args).is_none() {
        return;
    }
    let frames = apng_frames(&apng);
    // 2 s at 5 fps, played once: 10 intervals, 11 frames ending on the pose at 2 s.
    assert_eq!(frames.len(), 11);
    assert_eq!(frames[0].delay().numer_denom_ms(), (200, 1));
    // A still at --time with --frame motion is the animation's frame at that time, pixel
    // for pixel (both frame the clip's whole motion the same way).
    let still = dir.path().join("still.png");
    let args = [
        s(&file),
        "--animation",
        "0",
        "--time",
        "0.6",
        "--frame",
        "motion",
        "-o",
        s(&still),
    ];
    render(dir.path(), &args).unwrap();
    let still = image::open(&still).unwrap().to_rgba8();
    assert_eq!(differing(&still, frames[3].buffer(), 0), 0);
    assert!(differing(&still, frames[0].buffer(), 8) > 100);
    // Negative times hold the first keys: --time -0.45 as a separate argument.
    let early = dir.path().join("early.png");
    let args = [
        s(&file),
        "--animation",
        "0",
        "--time",
        "-0.45",
        "--frame",
        "motion",
        "-o",
        s(&early),
    ];
    render(dir.path(), &args).unwrap();
    let early = image::open(&early).unwrap().to_rgba8();
    assert_eq!(differing(&early, frames[0].buffer(), 0), 0);
    assert_eq!(differing(frames[10].buffer(), frames[0].buffer(), 0), 0);
}

#[test]
fn a_still_at_time_t_equals_the_scene_posed_by_hand() {
    let Some(file) = node_00() else { return };
    let dir = tempfile::tempdir().unwrap();
    // The same scene with a camera, so both renders see it from the same place whatever
    // the framing rule: the animated copy, and a copy posed by hand at t = 0.25 s, where
    // LINEAR interpolation of x from −0.1 (t = 0) to 0.1 (t = 1) gives −0.05.
    let mut loaded = armature::loader::load(&file, &LoadOptions::default()).unwrap();
    let scene = &mut loaded.scene;
    let cam = scene
        .spawn_named(
            "camera",
            None,
            Transform::from_translation(Vec3::new(0.1, 0.2, 2.5)),
        )
        .unwrap();
    scene
        .insert(
            cam,
            Camera {
                name: Some("test".into()),
                projection: Projection::Perspective {
                    yfov: 0.6,
                    aspect_ratio: None,
                    znear: 0.05,
                    zfar: Some(50.0),
                },
            },
        )
        .unwrap();
    scene.update();
    let animated = dir.path().join("animated.gltf");
    write::write_with_animations(scene, &loaded.animations, &animated).unwrap();
    let node = loaded.nodes.node(0).expect("file node 0 is loaded");
    let scene = &mut loaded.scene;
    let rest = scene.local(node).unwrap();
    let pose = |scene: &mut armature::scenegraph::Scene, x: f32| {
        scene
            .set_local(
                node,
                Transform::from_trs(Vec3::new(x, 0.0, 0.0), Quat::IDENTITY, Vec3::ONE),
            )
            .unwrap();
        scene.update();
    };
    assert_eq!(
        rest.translation(),
        Vec3::ZERO,
        "the mesh node rests at the origin"
    );
    pose(scene, -0.05);
    let by_hand = dir.path().join("by_hand.gltf");
    write::write(scene, &by_hand).unwrap();
    pose(scene, 0.1);
    let at_one = dir.path().join("at_one.gltf");
    write::write(scene, &at_one).unwrap();

    let cli = dir.path().join("cli.png");
    let args = [
        s(&animated),
        "--animation",
        "0",
        "--time",
        "0.25",
        "--camera",
        "0",
        "-o",
        s(&cli),
    ];
    if render(dir.path(), &args).is_none() {
        return;
    }
    let hand = dir.path().join("hand.png");
    render(dir.path(), &[s(&by_hand), "--camera", "0", "-o", s(&hand)]).unwrap();
    let one = dir.path().join("one.png");
    render(dir.path(), &[s(&at_one), "--camera", "0", "-o", s(&one)]).unwrap();
    let (cli, hand, one) = (
        image::open(&cli).unwrap().to_rgba8(),
        image::open(&hand).unwrap().to_rgba8(),
        image::open(&one).unwrap().to_rgba8(),
    );
    // Equal up to the last bit of the interpolated translation (an edge pixel or two).
    assert!(
        differing(&cli, &hand, 2) <= 3,
        "{}",
        differing(&cli, &hand, 2)
    );
    // And the comparison can fail: the pose at t = 1 s is far from it.
    assert!(
        differing(&cli, &one, 8) > 200,
        "{}",
        differing(&cli, &one, 8)
    );
}

#[test]
fn formats_and_flags_are_checked_before_anything_is_loaded() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let missing = d.join("missing.gltf");
    let out = |name: &str| d.join(name).to_str().unwrap().to_owned();
    // The input does not exist, yet the output's format is what is reported: it was
    // checked first.
    let e = armature_testdata::one_line_error(&armature(
        d,
        &[
            "render",
            s(&missing),
            "--animation",
            "0",
            "-o",
            &out("clip.bmp"),
        ],
    ));
    assert!(e.contains("unknown image format .bmp"), "{e}");
    let e = armature_testdata::one_line_error(&armature(
        d,
        &["render", s(&missing), "-o", &out("clip")],
    ));
    assert!(e.contains("no extension"), "{e}");
    let e = armature_testdata::one_line_error(&armature(
        d,
        &[
            "render",
            s(&missing),
            "--animation",
            "walk",
            "-o",
            &out("clip.jpg"),
        ],
    ));
    assert!(e.contains("JPEG holds no animation"), "{e}");
    let e = armature_testdata::one_line_error(&armature(
        d,
        &["render", s(&missing), "--fps", "12", "-o", &out("x.png")],
    ));
    assert!(e.contains("--fps, --duration and --loop"), "{e}");
    let e = armature_testdata::one_line_error(&armature(
        d,
        &["render", s(&missing), "--time", "1", "-o", &out("x.png")],
    ));
    assert!(
        e.contains("--time needs --animation or --trajectory"),
        "{e}"
    );
    let e = armature_testdata::one_line_error(&armature(
        d,
        &[
            "render",
            "--animation",
            "0",
            "--time",
            "nan",
            "-o",
            &out("x.png"),
        ],
    ));
    assert!(e.contains("finite number of seconds"), "{e}");
    let e = armature_testdata::one_line_error(&armature(
        d,
        &[
            "render",
            "--trajectory",
            "t.csv",
            "--fps",
            "0",
            "-o",
            &out("x.gif"),
        ],
    ));
    assert!(e.contains("fps must be"), "{e}");
    let nowhere = d.join("no-such-folder").join("x.gif");
    let e = armature_testdata::one_line_error(&armature(
        d,
        &["render", "--trajectory", "t.csv", "-o", s(&nowhere)],
    ));
    assert!(e.contains("does not exist"), "{e}");
    assert!(outputs(d).is_empty(), "{:?}", outputs(d));
}

#[test]
fn a_failure_after_the_checks_leaves_no_file_and_keeps_an_existing_one() {
    let Some(file) = node_00() else { return };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let gif = d.join("clip.gif");
    // The file has one animation: index 3 fails once the file is loaded.
    let e = armature_testdata::one_line_error(&armature(
        d,
        &[
            "render",
            s(&file),
            "--animation",
            "3",
            "-o",
            s(&gif),
            "--software",
        ],
    ));
    assert!(
        e.contains("--animation 3: out of range; the file has 1 animation"),
        "{e}"
    );
    assert!(outputs(d).is_empty(), "{:?}", outputs(d));
    std::fs::write(&gif, b"old").unwrap();
    armature_testdata::one_line_error(&armature(
        d,
        &[
            "render",
            s(&file),
            "--animation",
            "nope",
            "-o",
            s(&gif),
            "--software",
        ],
    ));
    assert_eq!(std::fs::read(&gif).unwrap(), b"old");
    assert_eq!(outputs(d), ["clip.gif"]);
    // A still JPEG is written (without alpha) rather than refused.
    let jpg = d.join("pose.jpg");
    let args = [s(&file), "--animation", "0", "--time", "1", "-o", s(&jpg)];
    if render(d, &args).is_none() {
        return;
    }
    let img = image::open(&jpg).unwrap();
    assert_eq!(img.color(), image::ColorType::Rgb8);
    assert_eq!((img.width(), img.height()), (96, 72));
}

#[test]
fn a_trajectory_animates_the_builtin_robot_and_errors_name_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let csv = d.join("wave.csv");
    let gif = d.join("wave.gif");
    // alpha (about y) sweeps, beta (about x) bends; 1.5 s.
    std::fs::write(&csv, "time,alpha,beta\n0,0,0\n0.75,1.2,-1.0\n1.5,0,0\n").unwrap();
    let args = [s(&csv), "-o", s(&gif), "--fps", "4"];
    let mut all = vec!["--trajectory"];
    all.extend_from_slice(&args);
    let Some(out) = render(d, &all) else { return };
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("trajectory"), "{stderr}");
    let frames = gif_frames(&gif);
    // 1.5 s at 4 fps = 6 intervals, once: 7 frames.
    assert_eq!(frames.len(), 7);
    // Through the scene's camera the arm is small at 96×72 (about 40 pixels move between
    // the rest pose and the pose at 0.75 s); the last frame is the rest pose again.
    let (a, b) = (frames[0].buffer(), frames[3].buffer());
    assert!(differing(a, b, 8) > 20, "{}", differing(a, b, 8));
    assert!(differing(a, frames[1].buffer(), 8) > 0);
    assert_eq!(differing(a, frames[6].buffer(), 0), 0);

    for (text, needle) in [
        ("time,alpha\n0,0\n0,0.1\n", "line 3"),
        ("time,alpha,elbow\n0,0,0\n", "line 1"),
        ("time,beta\n0,0\n1,2.5\n", "line 3, column 2"),
        ("time,alpha\n0,x\n", "line 2"),
    ] {
        std::fs::write(&csv, text).unwrap();
        let bad = d.join("bad.gif");
        let out = armature(
            d,
            &[
                "render",
                "--trajectory",
                s(&csv),
                "-o",
                s(&bad),
                "--software",
            ],
        );
        let e = armature_testdata::one_line_error(&out);
        assert!(
            e.contains(needle) && e.contains("wave.csv"),
            "{text:?}: {e}"
        );
        assert!(!bad.exists());
    }
}

#[test]
fn a_trajectory_poses_a_urdf_robot_at_a_still_time() {
    let Some(dir) = armature_testdata::shared_dir("urdf-samples/ur5") else {
        return;
    };
    let urdf = dir.join("robots/ur_description/urdf/ur5_robot.urdf");
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let csv = d.join("lift.csv");
    std::fs::write(
        &csv,
        "time,shoulder_pan_joint,shoulder_lift_joint,elbow_joint\n0,0,0,0\n1,1.0,-1.2,1.5\n",
    )
    .unwrap();
    let (rest, lifted) = (d.join("rest.png"), d.join("lifted.png"));
    let common = [s(&urdf), "--trajectory", s(&csv), "--orbit", "30,20"];
    let mut args = common.to_vec();
    args.extend_from_slice(&["--time", "0", "-o", s(&rest)]);
    if render(d, &args).is_none() {
        return;
    }
    let mut args = common.to_vec();
    args.extend_from_slice(&["--time", "1", "-o", s(&lifted)]);
    render(d, &args).unwrap();
    let (a, b) = (
        image::open(&rest).unwrap().to_rgba8(),
        image::open(&lifted).unwrap().to_rgba8(),
    );
    assert!(differing(&a, &b, 8) > 100, "{}", differing(&a, &b, 8));
    // A value outside the joint's limits names its line and column.
    std::fs::write(&csv, "time,elbow_joint\n0,0\n1,9\n").unwrap();
    let out = armature(
        d,
        &[
            "render",
            s(&urdf),
            "--trajectory",
            s(&csv),
            "-o",
            s(&d.join("x.gif")),
        ],
    );
    let e = armature_testdata::one_line_error(&out);
    assert!(e.contains("line 3, column 2"), "{e}");
}

/// A skinned mesh is drawn at the animation time asked for: Animation_Skin_01's plane
/// bends as its joint turns, so the stills at two times differ from each other, and the
/// bent pose differs from the file drawn without `--animation` (its bind pose).
#[test]
fn a_skinned_mesh_is_drawn_at_the_time_asked_for() {
    let Some(dir) =
        armature_testdata::shared_dir("gltf-samples/glTF-Asset-Generator/Animation_Skin")
    else {
        return;
    };
    let file = dir.join("Animation_Skin_01.gltf");
    let out = tempfile::tempdir().unwrap();
    let still = |name: &str, extra: &[&str]| -> Option<RgbaImage> {
        let path = out.path().join(name);
        let mut args = vec![s(&file), "-o", s(&path)];
        args.extend_from_slice(extra);
        render(out.path(), &args)?;
        Some(image::open(&path).unwrap().to_rgba8())
    };
    let Some(rest) = still("rest.png", &[]) else {
        return;
    };
    let t0 = still("t0.png", &["--animation", "0", "--time", "0"]).unwrap();
    let t1 = still("t1.png", &["--animation", "0", "--time", "1"]).unwrap();
    let differing = |a: &RgbaImage, b: &RgbaImage| {
        a.pixels()
            .zip(b.pixels())
            .filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > 24))
            .count()
    };
    assert!(
        differing(&t0, &t1) > 20,
        "the plane does not bend between t = 0 and t = 1"
    );
    assert!(
        differing(&rest, &t1) > 20,
        "the animated pose looks like the bind pose"
    );
}

#[test]
fn a_clip_of_no_length_is_one_frame_looping_or_not() {
    // The Asset-Generator's Animation_NodeMisc_03: one translation key, a clip of 0 s.
    let Some(src) =
        armature_testdata::shared_dir("gltf-samples/glTF-Asset-Generator/Animation_NodeMisc")
    else {
        return;
    };
    let file = src.join("Animation_NodeMisc_03.gltf");
    let dir = tempfile::tempdir().unwrap();
    for (name, looping) in [("once.gif", false), ("loop.gif", true), ("once.png", false)] {
        let out_path = dir.path().join(name);
        let mut args = vec![s(&file), "--animation", "0", "-o", s(&out_path)];
        if looping {
            args.push("--loop");
        }
        let Some(out) = render(dir.path(), &args) else {
            return;
        };
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("1 frame at 30 fps, 0 s of"), "{stderr}");
        let frames = if name.ends_with(".gif") {
            gif_frames(&out_path)
        } else {
            apng_frames(&out_path)
        };
        assert_eq!(frames.len(), 1, "{name}");
        assert!(frames[0].delay().numer_denom_ms().0 > 0, "{name}");
    }
}
