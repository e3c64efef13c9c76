//! `armature::still::render_still` (no binary is spawned): the background, a floor that
//! is drawn and removed again, an animation posed at its time, and the camera rule.

use armature::loader::Loaded;
use armature::render::{CameraSelector, RenderCamera, RenderError, scene_bounds};
use armature::still::{StillError, StillOptions, render_still};

fn robot() -> Loaded {
    armature::loader::ron::from_str(armature::builtin::ROBOT_RON, None, &Default::default())
        .unwrap()
}

/// The still, or `None` (after saying why) without a GPU adapter where none is required.
fn still(loaded: &mut Loaded, options: &StillOptions) -> Option<armature::still::Still> {
    match render_still(loaded, options) {
        Ok(s) => Some(s),
        Err(StillError::Render(e @ RenderError::NoAdapter { .. }))
            if !armature_testdata::adapter_required() =>
        {
            eprintln!("skipping: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn a_still_frames_the_model_on_the_background_and_leaves_the_scene_as_it_was() {
    let mut loaded = robot();
    let nodes = loaded.scene.node_count();
    let options = StillOptions {
        width: 64,
        height: 48,
        samples: 1,
        software: true,
        background: Some([255, 0, 0]),
        floor: true,
        ..Default::default()
    };
    let Some(s) = still(&mut loaded, &options) else {
        return;
    };
    assert_eq!(s.image.dimensions(), (64, 48));
    // A corner is the background (opaque sRGB red).
    assert_eq!(s.image.get_pixel(0, 0).0, [255, 0, 0, 255]);
    // The floor was drawn (the lower middle is not background) and is gone again.
    assert_ne!(s.image.get_pixel(32, 47).0, [255, 0, 0, 255]);
    assert_eq!(loaded.scene.node_count(), nodes);
    // The camera frames the model (not the floor) from 35°, 25°, as `armature render` does.
    let framed = RenderCamera::choose(
        &loaded.scene,
        None,
        None,
        64.0 / 48.0,
        scene_bounds(&loaded.scene),
    )
    .unwrap();
    assert_eq!(s.camera, framed);
    assert!(s.stats.draw_calls > 0);
}

#[test]
fn a_still_of_an_animation_is_posed_at_its_time_and_a_file_camera_can_be_asked_for() {
    let mut loaded = robot();
    let rest: Vec<_> = loaded
        .scene
        .iter::<armature::scenegraph::MeshRef>()
        .map(|(id, _)| loaded.scene.world(id).unwrap().translation)
        .collect();
    let options = StillOptions {
        width: 32,
        height: 32,
        samples: 1,
        software: true,
        animation: Some(0),
        time: 0.5,
        camera: Some(CameraSelector::Index(0)),
        ..Default::default()
    };
    let Some(s) = still(&mut loaded, &options) else {
        return;
    };
    let posed: Vec<_> = loaded
        .scene
        .iter::<armature::scenegraph::MeshRef>()
        .map(|(id, _)| loaded.scene.world(id).unwrap().translation)
        .collect();
    assert_ne!(rest, posed, "the clip \"wave\" moves the arm at 0.5 s");
    let own = RenderCamera::from_scene(&loaded.scene, &CameraSelector::Index(0)).unwrap();
    assert_eq!(s.camera, own);
    // A clip the file lacks and a time that is not finite are refused before drawing.
    let bad = StillOptions {
        animation: Some(7),
        ..options.clone()
    };
    assert!(matches!(
        render_still(&mut loaded, &bad),
        Err(StillError::Pose(_))
    ));
    let bad = StillOptions {
        time: f64::NAN,
        ..options
    };
    assert!(matches!(
        render_still(&mut loaded, &bad),
        Err(StillError::Pose(_))
    ));
}

/// Issue 21: a still of an animation frames the pose drawn; `frame_motion` frames the
/// whole clip (what the animated output frames).
#[test]
fn a_still_frames_its_pose_unless_the_whole_motion_is_asked_for() {
    use armature::loader::ClipPose;
    use armature::still::motion_bounds;
    let options = StillOptions {
        width: 32,
        height: 24,
        samples: 1,
        software: true,
        animation: Some(0),
        time: 0.5,
        ..Default::default()
    };
    let mut loaded = robot();
    let Some(posed) = still(&mut loaded, &options) else {
        return;
    };
    let pose_box = scene_bounds(&loaded.scene).unwrap();
    let want = RenderCamera::choose(&loaded.scene, None, None, 32.0 / 24.0, Some(pose_box));
    assert_eq!(posed.camera, want.unwrap());
    let mut clip = ClipPose::new(&loaded, 0, false).unwrap();
    let whole = motion_bounds(&mut clip, &mut loaded.scene, &mut loaded.skins)
        .unwrap()
        .unwrap();
    assert_ne!(
        whole, pose_box,
        "the clip moves the arm out of the pose's box"
    );
    let motion = StillOptions {
        frame_motion: true,
        ..options
    };
    let s = still(&mut loaded, &motion).unwrap();
    let want = RenderCamera::choose(&loaded.scene, None, None, 32.0 / 24.0, Some(whole));
    assert_eq!(s.camera, want.unwrap());
}

/// Issue 21: `--view`/`--ortho` through the library: the camera looks from the named
/// side of the model's frame, orthographically.
#[test]
fn a_named_orthographic_view_looks_from_that_side() {
    use armature::render::views::{ModelFrame, NamedView};
    use armature::scenegraph::Projection;
    let mut loaded = robot();
    let options = StillOptions {
        width: 32,
        height: 24,
        samples: 1,
        software: true,
        view: Some(NamedView::Left),
        ortho: true,
        ..Default::default()
    };
    let Some(s) = still(&mut loaded, &options) else {
        return;
    };
    assert!(matches!(
        s.camera.projection,
        Projection::Orthographic { .. }
    ));
    // The model's left is glTF's +X: the camera looks down −X.
    assert!(s.camera.forward().abs_diff_eq(glam::Vec3::NEG_X, 1e-6));
    assert_eq!(
        s.camera.rotation,
        NamedView::Left.rotation(&ModelFrame::Y_UP)
    );
    // A robot's frame: URDF and MJCF face their +x, drawn upright.
    use armature::loader::Format;
    assert_eq!(
        armature::still::model_frame(Format::Urdf),
        ModelFrame::UPRIGHT_ROBOT
    );
    assert_eq!(armature::still::model_frame(Format::Glb), ModelFrame::Y_UP);
}

/// Pixels that are the x axis's red (unlit linear (0.9, 0.05, 0.05): sRGB about
/// (243, 63, 63)).
fn axis_red(img: &armature::render::image::RgbaImage) -> usize {
    img.pixels()
        .filter(|p| p.0[0] > 200 && p.0[1] < 110 && p.0[2] < 110)
        .count()
}

/// Issue 21: axes and a grid are drawn, then taken out of the scene again.
#[test]
fn axes_and_a_grid_are_drawn_and_removed_again() {
    let mut loaded = robot();
    let nodes = loaded.scene.node_count();
    let meshes = loaded.scene.assets.meshes.len();
    let options = StillOptions {
        width: 160,
        height: 120,
        samples: 1,
        software: true,
        background: Some([255, 255, 255]),
        ..Default::default()
    };
    let Some(plain) = still(&mut loaded, &options) else {
        return;
    };
    let helped = StillOptions {
        axes: true,
        grid: true,
        ..options.clone()
    };
    let s = still(&mut loaded, &helped).unwrap();
    assert!(
        axis_red(&s.image) > axis_red(&plain.image) + 20,
        "{} red pixels with axes, {} without",
        axis_red(&s.image),
        axis_red(&plain.image)
    );
    // The framing is the model's, not the helpers'.
    assert_eq!(s.camera, plain.camera);
    assert_eq!(loaded.scene.node_count(), nodes);
    assert_eq!(loaded.scene.assets.meshes.len(), meshes);
}

/// Issue 21: a turntable is `frames` images, each from another side, the scene left as
/// it was.
#[test]
fn a_turntable_draws_every_frame_from_another_side() {
    use armature::still::render_turntable;
    let mut loaded = robot();
    let nodes = loaded.scene.node_count();
    let options = StillOptions {
        width: 48,
        height: 36,
        samples: 1,
        software: true,
        axes: true,
        ..Default::default()
    };
    let mut images = Vec::new();
    let result = render_turntable::<StillError>(
        &mut loaded.scene,
        &mut loaded.skins,
        None,
        &options,
        4,
        |i, image, stats| {
            assert_eq!(i, images.len());
            assert!(stats.draw_calls > 0);
            images.push(image);
            Ok(())
        },
    );
    match result {
        Err(StillError::Render(e @ RenderError::NoAdapter { .. }))
            if !armature_testdata::adapter_required() =>
        {
            eprintln!("skipping: {e}");
            return;
        }
        r => assert!(!r.unwrap().is_empty(), "the adapter's name"),
    }
    assert_eq!(images.len(), 4);
    for w in images.windows(2) {
        assert_ne!(
            w[0], w[1],
            "consecutive frames see the model from other sides"
        );
    }
    assert_eq!(loaded.scene.node_count(), nodes);
}
