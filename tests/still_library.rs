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
