//! Drawing a loaded file as `armature render` draws a still image, as one library call
//! ([`render_still`]), and the pieces `render` and `view` share: the renderer the
//! options ask for ([`headless`]) and the box a whole clip stays in ([`motion_bounds`]).
//!
//! The rule: the camera frames the model ([`RenderCamera::choose_view`]: the orbit angles,
//! default 35°, 25°, or a named view in the model's frame ([`model_frame`]), perspective
//! or orthographic, even when the file has cameras, unless a file camera is asked for);
//! with an animation it frames the pose at the still's time, or with
//! [`StillOptions::frame_motion`] the whole clip (the union of the scene's bounds at
//! [`FRAMING_SAMPLES`] + 1 evenly spaced times, what animated renders frame), so that
//! still is the animated render's frame at `t`; a floor ([`armature_render::floor`]),
//! axes and a grid ([`armature_render::overlay`]) are put in after the framing box is
//! taken ([`add_helpers`](armature_render::overlay::add_helpers)), and removed again afterwards. [`render_turntable`] draws the
//! frames of one orbit about the model.
//!
//! ```no_run
//! use armature::loader::{load, LoadOptions};
//! use armature::still::{render_still, StillOptions};
//! let mut loaded = load("Fox.glb", &LoadOptions::default())?;
//! let options = StillOptions { animation: Some(0), time: 0.5, floor: true, ..Default::default() };
//! let still = render_still(&mut loaded, &options)?;
//! still.image.save("fox.png")?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use armature_loader::{ClipPose, Format, Loaded, PoseError, Skin};
use armature_render::image::RgbaImage;
use armature_render::overlay::{Extras, add_helpers};
use armature_render::views::{ModelFrame, NamedView, ViewOptions, turntable_cameras};
use armature_render::{
    CameraSelector, FrameStats, Gpu, GpuOptions, HeadlessRenderer, RenderCamera, RenderError,
    RendererOptions, ShadingMode, scene_bounds, srgb8_to_linear,
};
use armature_scenegraph::{Aabb, Scene};

/// Intervals a clip is divided into to find the box the whole motion fits in.
pub const FRAMING_SAMPLES: usize = 64;

/// How to draw a still (the flags of `armature render`, same defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct StillOptions {
    /// Image width in pixels (default 800).
    pub width: u32,
    /// Image height in pixels (default 600).
    pub height: u32,
    /// Draw through the scene's camera with this name or index (`--camera`).
    pub camera: Option<CameraSelector>,
    /// Frame the model from these orbit angles in degrees, yaw and pitch (`--orbit`;
    /// default 35°, 25°).
    pub orbit: Option<(f32, f32)>,
    /// Background colour, sRGB (`--background`); default the renderer's.
    pub background: Option<[u8; 3]>,
    /// Colour by world-space normals instead of lighting (`--normals`).
    pub normals: bool,
    /// Samples per pixel, 1 or 4 (default 4).
    pub samples: u32,
    /// Use a software adapter (Mesa's Vulkan lavapipe, else its OpenGL llvmpipe) even when a GPU is present (`--software`).
    pub software: bool,
    /// Draw the model's shadow (`--shadow`).
    pub shadow: bool,
    /// Put a floor under the model (`--floor`).
    pub floor: bool,
    /// Pose with this animation of the file (`--animation`), at [`StillOptions::time`].
    pub animation: Option<usize>,
    /// Seconds into the animation (`--time`; default 0).
    pub time: f64,
    /// A named view in the model's frame instead of the orbit angles (`--view`).
    pub view: Option<NamedView>,
    /// An orthographic projection (`--ortho`).
    pub ortho: bool,
    /// The model's frame named views are taken in ([`model_frame`]; default glTF's).
    pub frame: ModelFrame,
    /// With an animation, frame the whole clip instead of the pose at `time`
    /// (`--frame motion`).
    pub frame_motion: bool,
    /// Draw each node's frame as red-green-blue axes (`--axes`).
    pub axes: bool,
    /// Draw a ground grid under the model (`--grid`).
    pub grid: bool,
}

impl Default for StillOptions {
    fn default() -> Self {
        StillOptions {
            width: 800,
            height: 600,
            camera: None,
            orbit: None,
            background: None,
            normals: false,
            samples: 4,
            software: false,
            shadow: false,
            floor: false,
            animation: None,
            time: 0.0,
            view: None,
            ortho: false,
            frame: ModelFrame::Y_UP,
            frame_motion: false,
            axes: false,
            grid: false,
        }
    }
}

/// The frame named views are taken in for a file of `format` as `armature render` loads
/// it (z-up robots turned upright, `LoadOptions::y_up`): URDF and MJCF robots face their
/// +x with z up (ROS REP 103, [`ModelFrame::UPRIGHT_ROBOT`]), the rest glTF's (+Y up, the
/// front facing +Z, [`ModelFrame::Y_UP`]).
pub fn model_frame(format: Format) -> ModelFrame {
    match format {
        Format::Urdf | Format::Mjcf => ModelFrame::UPRIGHT_ROBOT,
        _ => ModelFrame::Y_UP,
    }
}

impl StillOptions {
    /// The renderer's options for these.
    pub fn renderer_options(&self) -> RendererOptions {
        let mut options = RendererOptions {
            samples: self.samples,
            shading: if self.normals {
                ShadingMode::Normals
            } else {
                ShadingMode::Lit
            },
            shadows: self.shadow,
            ..Default::default()
        };
        if let Some(bg) = self.background {
            options.background = srgb8_to_linear(bg);
        }
        options
    }

    /// Where the framing camera looks from (orbit, named view, projection).
    pub fn view_options(&self) -> ViewOptions {
        ViewOptions {
            orbit: self.orbit,
            view: self.view,
            frame: self.frame,
            ortho: self.ortho,
        }
    }

    /// The floor, axes and grid to add ([`add_helpers`]).
    pub fn helpers(&self) -> Extras {
        Extras {
            floor: self.floor,
            axes: self.axes,
            grid: self.grid,
        }
    }
}

/// A drawn still.
#[derive(Debug)]
pub struct Still {
    /// The RGBA pixels (sRGB).
    pub image: RgbaImage,
    /// Draw calls, triangles and what could not be drawn right.
    pub stats: FrameStats,
    /// The camera it was drawn through.
    pub camera: RenderCamera,
    /// The adapter's name (`llvmpipe`, a GPU's name).
    pub adapter: String,
}

/// Why a still could not be drawn.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StillError {
    /// The animation or the time was refused.
    #[error(transparent)]
    Pose(#[from] PoseError),
    /// The renderer refused (no adapter, a size too large, out of memory, …).
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The scene draws nothing (no mesh of it loaded: the warnings say why): no blank image.
    #[error("nothing to draw: the scene has no geometry (no mesh of it was loaded)")]
    NothingToDraw,
}

/// `Ok` when the scene draws something, else [`StillError::NothingToDraw`].
pub fn check_drawable(scene: &Scene) -> Result<(), StillError> {
    scene_bounds(scene)
        .map(drop)
        .ok_or(StillError::NothingToDraw)
}

/// A headless renderer of `options`' size, samples, shading and adapter; the size is
/// checked against the device and the memory the process may use first.
///
/// # Errors
/// No adapter, or a size the device or the memory cannot hold.
pub fn headless(options: &StillOptions) -> Result<HeadlessRenderer, RenderError> {
    let gpu = if options.software {
        GpuOptions::software()
    } else {
        GpuOptions::any()
    };
    HeadlessRenderer::from_gpu(
        Gpu::new(&gpu)?,
        options.width,
        options.height,
        options.renderer_options(),
    )
}

/// The box the scene's drawn meshes stay in over the whole of `clip` (see the
/// [module docs](self)). Leaves the scene posed at the clip's end.
///
/// # Errors
/// As [`ClipPose::pose_parts`].
pub fn motion_bounds(
    clip: &mut ClipPose,
    scene: &mut Scene,
    skins: &mut [Skin],
) -> Result<Option<Aabb>, PoseError> {
    let mut all: Option<Aabb> = None;
    for i in 0..=FRAMING_SAMPLES {
        let t = clip.duration() * i as f32 / FRAMING_SAMPLES as f32;
        clip.pose_parts(scene, skins, t)?;
        if let Some(b) = scene_bounds(scene) {
            all = Some(all.map_or(b, |a| a.union(b)));
        }
    }
    Ok(all)
}

/// Draws `loaded` as `armature render` draws a still with `options` (see the
/// [module docs](self)). With an animation the scene is left posed at the time; a floor
/// is removed again.
///
/// # Errors
/// An animation the file lacks, a time that is not finite, or a render error.
pub fn render_still(loaded: &mut Loaded, options: &StillOptions) -> Result<Still, StillError> {
    let mut clip = match options.animation {
        Some(a) => Some(ClipPose::new(loaded, a, false)?),
        None => None,
    };
    render_pose(&mut loaded.scene, &mut loaded.skins, clip.as_mut(), options)
}

/// [`render_still`] with any clip (a robot trajectory's, one built by hand; `None`: the
/// scene as it stands), posed at [`StillOptions::time`] (`options.animation` is not
/// looked at); `skins` are the file's, whose joints outside the scene the clip poses.
///
/// # Errors
/// A time that is not finite, or a render error.
pub fn render_pose(
    scene: &mut Scene,
    skins: &mut [Skin],
    clip: Option<&mut ClipPose>,
    options: &StillOptions,
) -> Result<Still, StillError> {
    check_drawable(scene)?;
    let mut framing = pose_at(scene, skins, clip, options)?;
    let mut helpers = None;
    if options.helpers().any() {
        // The camera frames the model; the helpers come after its box is taken.
        framing = framing.or_else(|| scene_bounds(scene));
        if let Some(model) = &framing {
            helpers = Some(add_helpers(scene, model, options.helpers())?);
        }
    }
    let drawn = draw(scene, options, framing);
    if let Some(h) = helpers {
        h.remove(scene)?;
    }
    drawn
}

/// Poses `clip` (if any) at `options.time`; the whole motion's box when
/// [`StillOptions::frame_motion`] asks for it.
fn pose_at(
    scene: &mut Scene,
    skins: &mut [Skin],
    clip: Option<&mut ClipPose>,
    options: &StillOptions,
) -> Result<Option<Aabb>, PoseError> {
    let mut framing = None;
    if let Some(clip) = clip {
        let time = options.time as f32;
        if !options.time.is_finite() || !time.is_finite() {
            return Err(PoseError::NonFiniteTime(options.time));
        }
        if options.frame_motion {
            framing = motion_bounds(clip, scene, skins)?;
        }
        clip.pose_parts(scene, skins, time)?;
    }
    Ok(framing)
}

/// Draws `frames` images of one orbit about the model (see
/// [`armature_render::views::turntable_cameras`]: the view `options` asks for turned by
/// `360° · i / frames` about the model's up axis), the scene posed as [`render_pose`]
/// poses it, with the helpers `options` asks for; each image goes to `each` with its
/// index and statistics as soon as it is drawn. The scene is left posed, the helpers
/// removed. Returns the adapter's name.
///
/// # Errors
/// A time that is not finite, a render error, or the first error `each` returns.
pub fn render_turntable<E: From<StillError>>(
    scene: &mut Scene,
    skins: &mut [Skin],
    clip: Option<&mut ClipPose>,
    options: &StillOptions,
    frames: usize,
    mut each: impl FnMut(usize, RgbaImage, FrameStats) -> Result<(), E>,
) -> Result<String, E> {
    check_drawable(scene)?;
    let framing = pose_at(scene, skins, clip, options).map_err(StillError::from)?;
    let model = framing.or_else(|| scene_bounds(scene)).unwrap_or(Aabb {
        min: glam::Vec3::splat(-1.0),
        max: glam::Vec3::splat(1.0),
    });
    let mut renderer = headless(options).map_err(StillError::from)?;
    let aspect = options.width as f32 / options.height as f32;
    let cameras = turntable_cameras(&model, &options.view_options(), frames, aspect);
    let helpers = add_helpers(scene, &model, options.helpers()).map_err(StillError::from)?;
    let mut result = Ok(());
    for (i, camera) in cameras.iter().enumerate() {
        result = match renderer.render_with_stats(scene, camera) {
            Ok((image, stats)) => each(i, image, stats),
            Err(e) => Err(StillError::from(e).into()),
        };
        if result.is_err() {
            break;
        }
    }
    helpers.remove(scene).map_err(StillError::from)?;
    result.map(|()| renderer.adapter_info().name)
}

/// The still of `scene` as posed, the camera framing `framing` (or the scene).
fn draw(scene: &Scene, options: &StillOptions, framing: Option<Aabb>) -> Result<Still, StillError> {
    let mut renderer = headless(options)?;
    let aspect = options.width as f32 / options.height as f32;
    let camera = RenderCamera::choose_view(
        scene,
        options.camera.as_ref(),
        &options.view_options(),
        aspect,
        framing,
    )?;
    let (image, stats) = renderer.render_with_stats(scene, &camera)?;
    Ok(Still {
        image,
        stats,
        camera,
        adapter: renderer.adapter_info().name,
    })
}
