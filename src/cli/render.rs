//! `armature render [FILE] -o out.png [--scene N|NAME] [--size 800x600]
//! [--camera NAME|INDEX] [--orbit YAW,PITCH] [--background #RRGGBB]
//! [--animation A | --trajectory CSV] [--time T] [--fps 30] [--duration S] [--loop]
//! [--json]`.
//!
//! A still image (`.png`, `.jpg`/`.jpeg` without alpha, a one-frame `.gif`), or with
//! `--animation`/`--trajectory` and no `--time` an animated GIF or APNG (`.png`). The
//! output format and the flags are checked before anything is loaded or drawn, and the
//! file appears only when it is complete ([`output`]); what moves and when is [`motion`].
//! On success one `wrote …` line on stderr says what was written, or with `--json` one
//! JSON object on stdout ([`super::report`] has the rule for warnings).

use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};

use armature_animation::TrajectoryInterpolation;
use armature_loader::Loaded;
use armature_render::{
    CameraSelector, FrameStats, Gpu, GpuOptions, HeadlessRenderer, RenderCamera, RenderError,
    RendererOptions, ShadingMode, scene_bounds, scene_cameras, srgb8_to_linear,
};
use armature_scenegraph::{Aabb, Scene};
use serde_json::{Map, Value, json};

use super::CliError;
use super::inspect as pose;
use super::load_args::{LoadArgs, SceneArg};
use super::report::{Report, file_size, input_summary};

pub mod floor;
pub mod motion;
pub mod output;

use motion::{Motion, Timeline};
use output::{AnimationWriter, Format, PendingFile, Playback};

/// Frames per second of an animation without `--fps`.
pub const DEFAULT_FPS: f32 = 30.0;

/// Arguments of `armature render`.
#[derive(clap::Args)]
pub struct Args {
    /// The scene file (.gltf, .glb, .ron, .urdf, or a mesh file: .stl, .obj, .dae); without one, the built-in robot scene.
    pub file: Option<PathBuf>,
    /// The image to write: .png, .jpg/.jpeg (no alpha) or .gif; an animation (without
    /// --time) is written as .gif or as APNG (.png).
    #[arg(short, long, default_value = "render.png")]
    pub output: PathBuf,
    /// Image size, WIDTHxHEIGHT, each side at most 16384 (software drivers draw the
    /// largest sizes with --samples 1 only).
    #[arg(long, default_value = "800x600", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Draw through the scene's camera with this name or index (hierarchy order). Default:
    /// a camera framing the whole model, even when the file has cameras (the file's first
    /// camera only when the scene has nothing to frame).
    #[arg(long, conflicts_with = "orbit")]
    pub camera: Option<CameraSelector>,
    /// Draw the model's shadow, cast by the key light of the default light rig (or the
    /// file's first directional light) onto the model itself and the scene's floor (add
    /// --floor when the file has none).
    #[arg(long, overrides_with = "no_shadow")]
    pub shadow: bool,
    /// Put a grey floor under the model (touching its lowest point, six times its size),
    /// to catch its shadow; the camera still frames the model.
    #[arg(long)]
    pub floor: bool,
    /// No shadow (the default).
    #[arg(long, overrides_with = "shadow")]
    pub no_shadow: bool,
    /// Frame the whole scene from these orbit angles in degrees, YAW,PITCH (default 35,25).
    #[arg(long, value_parser = parse_orbit, allow_hyphen_values = true)]
    pub orbit: Option<(f32, f32)>,
    /// Background colour, #RRGGBB (sRGB).
    #[arg(long, value_parser = parse_color)]
    pub background: Option<[u8; 3]>,
    /// Colour by world-space normals instead of lighting.
    #[arg(long)]
    pub normals: bool,
    /// Samples per pixel: 1 or 4.
    #[arg(long, default_value_t = 4, value_parser = clap::builder::ValueParser::new(parse_samples))]
    pub samples: u32,
    /// Use Mesa's software Vulkan driver (lavapipe) even when a GPU is present.
    #[arg(long)]
    pub software: bool,
    /// Animate with this clip of the file: a non-negative integer is an animation index,
    /// anything else the name of the first animation so named. Without --time the output
    /// is an animation (.gif, or APNG for .png) of the clip from 0 to its duration.
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub animation: Option<String>,
    /// Animate a robot (URDF, RON) by a joint trajectory: CSV with a header
    /// `time,<joint name>,...` and one row per sample (radians or metres).
    #[arg(long, value_name = "CSV", conflicts_with = "animation")]
    pub trajectory: Option<PathBuf>,
    /// Interpolate the trajectory by a cubic spline through the samples (default: linear).
    #[arg(long, requires = "trajectory")]
    pub cubic: bool,
    /// Draw one still image of the animation or trajectory at this time in seconds (may
    /// be negative: before the first keys the first pose is held, after the last the
    /// last).
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub time: Option<String>,
    /// Frames per second of an animation (default 30; at most 100).
    #[arg(long, value_parser = parse_fps)]
    pub fps: Option<f32>,
    /// Seconds of animation to show (default: the clip's duration).
    #[arg(long, value_name = "S", value_parser = parse_duration)]
    pub duration: Option<f32>,
    /// Repeat the animation forever; without it, it plays once and ends on the last pose.
    #[arg(long = "loop")]
    pub looping: bool,
    /// Joint positions to set first, as a JSON object of joint name → position (as for
    /// `inspect`); mimic joints follow.
    #[arg(long, value_name = "JSON")]
    pub joints: Option<String>,
    /// Print one JSON object on stdout that says what was written (path, format, size,
    /// frames, camera, counts, warnings) instead of the `wrote …` line and `warning:`
    /// lines on stderr.
    #[arg(long)]
    pub json: bool,
    /// `--scene N|NAME`.
    #[command(flatten)]
    pub scene: SceneArg,
    /// `--package NAME=DIR`, `--quiet`.
    #[command(flatten)]
    pub load: LoadArgs,
}

/// Parses `--fps`: a frame rate in (0, 100].
pub fn parse_fps(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(f) if f > 0.0 && f <= 100.0 => Ok(f),
        _ => Err(format!(
            "fps must be a number of frames per second above 0 and at most 100, not {s:?}"
        )),
    }
}

/// Parses `--duration`: seconds in (0, 3600].
pub fn parse_duration(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(d) if d > 0.0 && d <= 3600.0 => Ok(d),
        _ => Err(format!(
            "duration must be a number of seconds above 0 and at most 3600, not {s:?}"
        )),
    }
}

/// Parses `WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("size must look like 800x600, not {s:?}");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h) = (
        w.trim().parse::<u32>().map_err(|_| bad())?,
        h.trim().parse::<u32>().map_err(|_| bad())?,
    );
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!(
            "size {w}x{h}: each side must be between 1 and 16384"
        ));
    }
    Ok((w, h))
}

/// Parses a sample count: 1 or 4.
pub fn parse_samples(s: &str) -> Result<u32, String> {
    match s {
        "1" => Ok(1),
        "4" => Ok(4),
        _ => Err(format!("samples must be 1 or 4, not {s:?}")),
    }
}

/// Parses `YAW,PITCH` in degrees.
pub fn parse_orbit(s: &str) -> Result<(f32, f32), String> {
    let bad = || format!("orbit must be YAW,PITCH in degrees (e.g. 35,25), not {s:?}");
    let (y, p) = s.split_once(',').ok_or_else(bad)?;
    let (y, p) = (
        y.trim().parse::<f32>().map_err(|_| bad())?,
        p.trim().parse::<f32>().map_err(|_| bad())?,
    );
    if !y.is_finite() || !p.is_finite() || p.abs() > 90.0 {
        return Err(format!(
            "orbit {s:?}: the pitch must be between -90 and 90 degrees"
        ));
    }
    Ok((y, p))
}

/// Parses `#RRGGBB` (the `#` is optional).
pub fn parse_color(s: &str) -> Result<[u8; 3], String> {
    let hex = s.strip_prefix('#').unwrap_or(s);
    let bad = || format!("colour must be #RRGGBB, not {s:?}");
    if hex.len() != 6 || !hex.chars().all(|c| c.is_ascii_hexdigit()) {
        return Err(bad());
    }
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).map_err(|_| bad());
    Ok([byte(0)?, byte(2)?, byte(4)?])
}

/// Loads `file` (any format the loader knows) or the built-in robot scene, propagated,
/// with its animations, the scene `scene` selects (`--scene`; default: the file's default
/// scene), its warnings told to `report`. URDF robots are z-up (ROS) while the renderer's
/// cameras are y-up, so they are loaded turned upright (`UrdfOptions::y_up`). `flags` name
/// package folders and silence warnings; `joints` (`--joints` JSON) is applied when given.
///
/// # Errors
/// The file cannot be loaded, has no such scene (the message names those it has), has no
/// scenes but `--scene` was given, or `joints` is wrong.
pub fn load_with(
    file: Option<&Path>,
    flags: &LoadArgs,
    scene: &SceneArg,
    joints: Option<&str>,
    report: &mut Report,
) -> Result<Loaded, CliError> {
    if file.is_none() && scene.scene.is_some() {
        return Err("--scene applies to glTF files; the built-in robot scene has no scenes".into());
    }
    let opts = scene.apply(flags.apply(armature_loader::LoadOptions::default()));
    let is_urdf = file
        .and_then(|p| p.extension())
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"));
    let mut loaded = match file {
        Some(path) if is_urdf => {
            let options = armature_loader::urdf::UrdfOptions {
                y_up: true,
                ..armature_loader::urdf::UrdfOptions::for_load(&opts)
            };
            armature_loader::urdf::load(path, &options)
                .map_err(|e| format!("cannot load {}: {e}", path.display()))?
                .into_loaded()
        }
        Some(path) => armature_loader::load(path, &opts)
            .map_err(|e| format!("cannot load {}: {e}", path.display()))?,
        None => {
            armature_loader::ron::from_str(armature::builtin::ROBOT_RON, None, &Default::default())
                .map_err(|e| format!("the built-in robot scene: {e}"))?
        }
    };
    scene.check(file, &loaded)?;
    report.warn_all(&loaded.warnings);
    if let Some(j) = joints {
        super::joints::apply_json(&mut loaded.scene, j)?;
    }
    loaded.scene.update();
    Ok(loaded)
}

/// The camera for `args` (Armature's camera rule,
/// [`armature_render::camera::default_scene_camera`]): the scene camera `--camera`
/// selects; else a camera framing `framing` (default: the scene's bounds) from the orbit
/// angles (`--orbit`, default 35°, 25°), even when the file has cameras; the scene's first
/// camera only without `--orbit` when the scene has nothing to frame.
pub fn choose_camera(
    scene: &Scene,
    camera: Option<&CameraSelector>,
    orbit: Option<(f32, f32)>,
    aspect: f32,
    framing: Option<Aabb>,
) -> Result<RenderCamera, CliError> {
    if let Some(which) = camera {
        return Ok(RenderCamera::from_scene(scene, which)?);
    }
    if framing.is_none() && orbit.is_none() {
        if let Some(which) = armature_render::camera::default_scene_camera(scene) {
            return Ok(RenderCamera::from_scene(scene, &which)?);
        }
    }
    let (yaw, pitch) = orbit.unwrap_or(armature_render::camera::DEFAULT_ORBIT);
    let bounds = framing.or_else(|| scene_bounds(scene)).unwrap_or(Aabb {
        min: glam::Vec3::splat(-1.0),
        max: glam::Vec3::splat(1.0),
    });
    Ok(RenderCamera::framing(
        &bounds,
        yaw.to_radians(),
        pitch.to_radians(),
        armature_render::camera::DEFAULT_YFOV,
        aspect,
    ))
}

/// What a run draws: one image, or an animation.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Shot {
    /// One image; with a motion, posed at this time (0 without `--time`).
    Still(f32),
    /// Every frame of the motion.
    Animation,
}

/// Checks the output format and the flags against each other, before any work.
fn plan(args: &Args) -> Result<(Format, Shot), CliError> {
    let format = Format::from_path(&args.output)?;
    let moving = args.animation.is_some() || args.trajectory.is_some();
    let shot = match &args.time {
        Some(_) if !moving => {
            return Err("--time needs --animation or --trajectory (what to pose)".into());
        }
        Some(t) => Shot::Still(pose::parse_time(Some(t))? as f32),
        None if moving => Shot::Animation,
        None => Shot::Still(0.0),
    };
    if shot != Shot::Animation && (args.fps.is_some() || args.duration.is_some() || args.looping) {
        return Err(
            "--fps, --duration and --loop shape an animation: use them with --animation or --trajectory and without --time".into(),
        );
    }
    if shot == Shot::Animation && !format.animates() {
        return Err(format!(
            "cannot write {}: JPEG holds no animation; use .gif or .png (APNG), or --time for a still",
            args.output.display()
        )
        .into());
    }
    Ok((format, shot))
}

/// Bytes of memory a headless render of `width`×`height` pixels with `samples` per pixel
/// needs at the least: the target, the read-back buffer and the image read back (4 bytes a
/// pixel each), the depth buffer (4 bytes a sample) and, with more than one sample, the
/// multisampled colour buffer (4 bytes a sample).
pub fn render_bytes(width: u32, height: u32, samples: u32) -> u64 {
    let pixels = u64::from(width) * u64::from(height);
    let samples = u64::from(samples.max(1));
    let msaa = if samples > 1 { 4 * samples } else { 0 };
    pixels * (3 * 4 + 4 * samples + msaa)
}

/// Checks that the device can draw a `width`×`height` image with `samples` per pixel:
/// each side within its largest texture, the read-back buffer within its largest buffer,
/// and, on a software adapter (which draws in main memory), [`render_bytes`] within
/// `available` bytes of free memory when that is known.
///
/// # Errors
/// One line saying which limit the size exceeds, and what to do.
pub fn check_size(
    (width, height): (u32, u32),
    samples: u32,
    limits: &wgpu::Limits,
    adapter: &wgpu::AdapterInfo,
    available: Option<u64>,
) -> Result<(), String> {
    const MIB: u64 = 1 << 20;
    let max = limits.max_texture_dimension_2d;
    if width > max || height > max {
        return Err(format!(
            "cannot render a {width}x{height} image on {}: its images are at most {max} pixels a side; use a smaller --size",
            adapter.name
        ));
    }
    let row = u64::from(width * 4).div_ceil(u64::from(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT))
        * u64::from(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
    let readback = row * u64::from(height);
    if readback > limits.max_buffer_size {
        return Err(format!(
            "cannot render a {width}x{height} image on {}: reading it back needs a {} MiB buffer and its buffers are at most {} MiB; use a smaller --size",
            adapter.name,
            readback.div_ceil(MIB),
            limits.max_buffer_size / MIB
        ));
    }
    let need = render_bytes(width, height, samples);
    let software = adapter.device_type == wgpu::DeviceType::Cpu;
    if let Some(free) = available.filter(|&free| software && need > free) {
        let fewer = if samples > 1 { " or --samples 1" } else { "" };
        return Err(format!(
            "cannot render a {width}x{height} image with {samples} sample(s) per pixel on {}: that needs about {} MiB of memory and {} MiB are free; use a smaller --size{fewer}",
            adapter.name,
            need.div_ceil(MIB),
            free / MIB
        ));
    }
    Ok(())
}

/// A render error as the CLI's one line: when the device ran out of memory for a
/// `width`×`height` image with `samples` per pixel, the flags that need less (one sample
/// per pixel needs a quarter of the multisampled buffers' memory; software drivers limit
/// each buffer's size, so a large multisampled image can fail where a single-sampled one
/// of the same size is drawn).
fn out_of_memory_advice(e: RenderError, (width, height): (u32, u32), samples: u32) -> CliError {
    let oom =
        matches!(&e, RenderError::Gpu { reason, .. } if reason.starts_with("out of GPU memory"));
    if !oom {
        return e.into();
    }
    let fewer = if samples > 1 {
        "--samples 1 (a quarter of the memory) or "
    } else {
        ""
    };
    format!(
        "cannot render a {width}x{height} image with {samples} sample(s) per pixel: the device ran out of memory; try {fewer}a smaller --size"
    )
    .into()
}

/// Free memory in bytes (`MemAvailable` of `/proc/meminfo`), where the system says.
fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// The renderer the flags ask for.
fn renderer(args: &Args) -> Result<HeadlessRenderer, CliError> {
    let mut options = RendererOptions {
        samples: args.samples,
        shading: if args.normals {
            ShadingMode::Normals
        } else {
            ShadingMode::Lit
        },
        shadows: args.shadow && !args.no_shadow,
        ..Default::default()
    };
    if let Some(bg) = args.background {
        options.background = srgb8_to_linear(bg);
    }
    let gpu = if args.software {
        GpuOptions::software_vulkan()
    } else {
        GpuOptions::any()
    };
    let gpu = Gpu::new(&gpu)?;
    check_size(
        args.size,
        args.samples,
        &gpu.device.limits(),
        &gpu.adapter.get_info(),
        available_memory(),
    )?;
    let (w, h) = args.size;
    Ok(HeadlessRenderer::from_gpu(gpu, w, h, options)?)
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    let (format, shot) = plan(&args)?;
    let mut report = Report::new(args.json, args.load.quiet);
    let file = PendingFile::create(&args.output)?;
    let mut loaded = load_with(
        args.file.as_deref(),
        &args.load,
        &args.scene,
        args.joints.as_deref(),
        &mut report,
    )?;
    let mut motion = motion(&args, &loaded)?;
    let animation = match &args.animation {
        Some(a) => Some(pose::choose(&loaded, a)?),
        None => None,
    };
    let mut summary = input_summary(args.file.as_deref(), &loaded);
    let scene = &mut loaded.scene;
    let mut framing = match motion.as_mut() {
        Some(m) => m.bounds(scene)?,
        None => None,
    };
    if args.floor {
        // The model's box (over the whole motion when there is one) is what the camera
        // frames; the floor is added after it is taken, and is not counted in the summary.
        framing = framing.or_else(|| scene_bounds(scene));
        if let Some(model) = &framing {
            floor::add_floor(scene, model)?;
        }
    }
    let mut studio = Studio {
        renderer: renderer(&args)?,
        args: &args,
        framing,
    };
    let written = match (shot, motion) {
        (Shot::Still(t), motion) => studio.still(scene, motion, t, format, file, &mut report)?,
        (Shot::Animation, Some(m)) => studio.animation(scene, m, format, file, &mut report)?,
        (Shot::Animation, None) => {
            return Err("an animation needs --animation or --trajectory".into());
        }
    };
    summary.insert("floor".into(), json!(args.floor));
    summary.insert("animation".into(), json!(animation));
    summary.insert(
        "trajectory".into(),
        json!(args.trajectory.as_ref().map(|p| p.display().to_string())),
    );
    summary.extend(written.fields);
    report.finish(&written.line, summary)
}

/// What a run wrote: the `wrote …` line, and the summary's fields about the output.
struct Written {
    line: String,
    fields: Map<String, Value>,
}

/// The JSON name of what was written: `png`, `jpeg`, `gif`, or `apng` for an animated PNG.
fn output_format_key(format: Format, animated: bool) -> &'static str {
    match (format, animated) {
        (Format::Png, true) => "apng",
        (Format::Png, false) => "png",
        (Format::Jpeg, _) => "jpeg",
        (Format::Gif, _) => "gif",
    }
}

/// Which camera `camera` is: the file's camera it equals (`"source": "file"`, its index
/// in hierarchy order as `--camera` counts, and its name or else its node's name), or a
/// camera framing the scene (`"source": "framed"`).
fn camera_json(scene: &Scene, camera: &RenderCamera) -> Value {
    for (i, (id, c)) in scene_cameras(scene).into_iter().enumerate() {
        let same = RenderCamera::from_scene(scene, &CameraSelector::Index(i))
            .is_ok_and(|file_camera| file_camera == *camera);
        if same {
            let name = c
                .name
                .clone()
                .or_else(|| scene.name(id).ok().flatten().map(str::to_owned));
            return json!({"source": "file", "index": i, "name": name});
        }
    }
    json!({"source": "framed", "index": null, "name": null})
}

/// The clip or trajectory the flags name, if any.
fn motion(args: &Args, loaded: &Loaded) -> Result<Option<Motion>, CliError> {
    Ok(match (&args.animation, &args.trajectory) {
        (Some(a), _) => Some(Motion::from_file(loaded, a, args.looping)?),
        (None, Some(csv)) => {
            let interpolation = if args.cubic {
                TrajectoryInterpolation::Cubic
            } else {
                TrajectoryInterpolation::Linear
            };
            Some(Motion::from_trajectory(
                &loaded.scene,
                csv,
                interpolation,
                args.looping,
            )?)
        }
        (None, None) => None,
    })
}

/// A renderer, the flags, and the box the camera frames.
struct Studio<'a> {
    renderer: HeadlessRenderer,
    args: &'a Args,
    /// The motion's bounds; `None`: the scene's bounds when drawn.
    framing: Option<Aabb>,
}

impl Studio<'_> {
    fn camera(&self, scene: &Scene) -> Result<RenderCamera, CliError> {
        let (w, h) = self.args.size;
        choose_camera(
            scene,
            self.args.camera.as_ref(),
            self.args.orbit,
            w as f32 / h as f32,
            self.framing,
        )
    }

    /// One frame and its statistics; running out of memory says which flags need less.
    fn draw(
        &mut self,
        scene: &Scene,
        camera: &RenderCamera,
    ) -> Result<(armature_render::image::RgbaImage, FrameStats), CliError> {
        self.renderer
            .render_with_stats(scene, camera)
            .map_err(|e| out_of_memory_advice(e, self.args.size, self.args.samples))
    }

    /// The summary's fields every output has.
    fn output_fields(&self, format: Format, animated: bool) -> Map<String, Value> {
        let (w, h) = self.args.size;
        let mut m = Map::new();
        m.insert(
            "output".into(),
            json!(self.args.output.display().to_string()),
        );
        m.insert(
            "output_format".into(),
            json!(output_format_key(format, animated)),
        );
        m.insert("bytes".into(), json!(file_size(&self.args.output)));
        m.insert("width".into(), json!(w));
        m.insert("height".into(), json!(h));
        m
    }

    /// One image, posed at `t` when something moves.
    fn still(
        &mut self,
        scene: &mut Scene,
        motion: Option<Motion>,
        t: f32,
        format: Format,
        mut file: PendingFile,
        report: &mut Report,
    ) -> Result<Written, CliError> {
        let moving = motion.is_some();
        if let Some(mut m) = motion {
            m.pose(scene, t)?;
        }
        let camera = self.camera(scene)?;
        let (image, stats) = self.draw(scene, &camera)?;
        report.warn_all(&stats.warnings);
        output::write_still(&mut file, format, &image)?;
        file.commit()?;
        let (w, h) = self.args.size;
        let adapter = self.renderer.adapter_info().name;
        let line = format!(
            "wrote {} ({w}x{h}, {} draw calls, {} triangles, {adapter})",
            self.args.output.display(),
            stats.draw_calls,
            stats.triangles,
        );
        let mut fields = self.output_fields(format, false);
        fields.extend(json_map(json!({
            "frames": 1,
            "fps": null,
            "duration": null,
            "looping": false,
            "time": moving.then_some(t),
            "camera": camera_json(scene, &camera),
            "draw_calls": stats.draw_calls,
            "triangles": stats.triangles,
            "adapter": adapter,
        })));
        Ok(Written { line, fields })
    }

    /// Every frame of `m` into an animated GIF or APNG.
    fn animation(
        &mut self,
        scene: &mut Scene,
        mut m: Motion,
        format: Format,
        mut file: PendingFile,
        report: &mut Report,
    ) -> Result<Written, CliError> {
        let args = self.args;
        let fps = args.fps.unwrap_or(DEFAULT_FPS);
        let timeline = Timeline::new(fps, args.duration.unwrap_or(m.duration()), args.looping)?;
        let playback = Playback {
            frames: timeline.frames() as u32,
            frame_seconds: timeline.frame_seconds(),
            looping: args.looping,
        };
        // A progress bar on a terminal, but nothing on stderr with --json.
        let bar = if args.json {
            None
        } else {
            progress_bar(timeline.frames(), &args.output)
        };
        // What the renderer could not draw right, once each however many frames say it.
        let mut warned: Vec<String> = Vec::new();
        // The first frame's camera, and the most draw calls and triangles of any frame.
        let mut first_camera = None;
        let (mut draw_calls, mut triangles) = (0, 0);
        {
            let mut out = file.writer();
            let mut writer =
                AnimationWriter::new(&mut out, &args.output, format, args.size, playback)?;
            for i in 0..timeline.frames() {
                m.pose(scene, timeline.time(i))?;
                let camera = self.camera(scene)?;
                if first_camera.is_none() {
                    first_camera = Some(camera_json(scene, &camera));
                }
                let (image, stats) = self.draw(scene, &camera)?;
                draw_calls = draw_calls.max(stats.draw_calls);
                triangles = triangles.max(stats.triangles);
                for w in stats.warnings {
                    if !warned.contains(&w) {
                        warned.push(w);
                    }
                }
                writer.push(image)?;
                if let Some(b) = &bar {
                    b.inc(1);
                }
            }
            writer.finish()?;
            out.flush()
                .map_err(|e| format!("cannot write {}: {e}", args.output.display()))?;
        }
        file.commit()?;
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        report.warn_all(&warned);
        let (w, h) = args.size;
        let adapter = self.renderer.adapter_info().name;
        let line = format!(
            "wrote {} ({w}x{h}, {} frame{} at {fps} fps, {} s of {}{}, {adapter})",
            args.output.display(),
            timeline.frames(),
            if timeline.frames() == 1 { "" } else { "s" },
            timeline.duration,
            m.label,
            if args.looping { ", looping" } else { "" },
        );
        let mut fields = self.output_fields(format, true);
        fields.extend(json_map(json!({
            "frames": timeline.frames(),
            "fps": fps,
            "duration": timeline.duration,
            "looping": args.looping,
            "time": null,
            "camera": first_camera,
            "draw_calls": draw_calls,
            "triangles": triangles,
            "adapter": adapter,
        })));
        Ok(Written { line, fields })
    }
}

/// The fields of a JSON object (`v` is one).
fn json_map(v: Value) -> Map<String, Value> {
    match v {
        Value::Object(m) => m,
        _ => Map::new(),
    }
}

/// A progress bar on stderr when it is a terminal (else nothing: the summary line says
/// what was written).
fn progress_bar(frames: usize, output: &Path) -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(frames as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} frames, {eta} left")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(format!("rendering {}", output.display()));
    Some(bar)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The camera rule: the built-in robot has a camera, yet without --camera the view
    /// frames the whole scene from 35°, 25°; --camera 0 is the robot's own camera; a scene
    /// with nothing to frame but a camera is drawn through it.
    #[test]
    fn choose_camera_frames_the_model_unless_a_file_camera_is_asked_for() {
        let robot = load_with(
            None,
            &super::super::load_args::LoadArgs::default(),
            &SceneArg::default(),
            None,
            &mut Report::new(false, true),
        )
        .unwrap()
        .scene;
        let own = RenderCamera::from_scene(&robot, &CameraSelector::Index(0)).unwrap();
        let framed = choose_camera(&robot, None, None, 4.0 / 3.0, None).unwrap();
        let (yaw, pitch) = armature_render::camera::DEFAULT_ORBIT;
        let expected = RenderCamera::framing(
            &scene_bounds(&robot).unwrap(),
            yaw.to_radians(),
            pitch.to_radians(),
            armature_render::camera::DEFAULT_YFOV,
            4.0 / 3.0,
        );
        assert_eq!(framed, expected);
        assert_ne!(framed, own);
        let asked = choose_camera(&robot, Some(&CameraSelector::Index(0)), None, 1.0, None);
        assert_eq!(asked.unwrap(), own);
        let mut empty = Scene::new();
        let n = empty
            .spawn(None, armature_scenegraph::Transform::IDENTITY)
            .unwrap();
        let camera = armature_scenegraph::Camera {
            name: Some("only".into()),
            projection: own.projection,
        };
        empty.insert(n, camera).unwrap();
        empty.update();
        let only = choose_camera(&empty, None, None, 1.0, None).unwrap();
        assert_eq!(
            only,
            RenderCamera::from_scene(&empty, &CameraSelector::Index(0)).unwrap()
        );
    }

    fn adapter(device_type: wgpu::DeviceType) -> wgpu::AdapterInfo {
        wgpu::AdapterInfo {
            name: "llvmpipe".into(),
            ..wgpu::AdapterInfo::new(device_type, wgpu::Backend::Vulkan)
        }
    }

    #[test]
    fn out_of_memory_names_the_flags_that_need_less() {
        let oom = || RenderError::Gpu {
            what: "a frame",
            reason: "out of GPU memory (Out of Memory); a smaller image needs less".into(),
        };
        let e = out_of_memory_advice(oom(), (12000, 12000), 4).to_string();
        assert_eq!(
            e,
            "cannot render a 12000x12000 image with 4 sample(s) per pixel: the device ran out of memory; try --samples 1 (a quarter of the memory) or a smaller --size"
        );
        let e = out_of_memory_advice(oom(), (16384, 16384), 1).to_string();
        assert!(
            e.ends_with("ran out of memory; try a smaller --size"),
            "{e}"
        );
        // Other errors pass through unchanged.
        let other = RenderError::Gpu {
            what: "a frame",
            reason: "a validation error".into(),
        };
        let text = other.to_string();
        assert_eq!(out_of_memory_advice(other, (8, 8), 4).to_string(), text);
    }

    #[test]
    fn render_bytes_counts_every_buffer() {
        // 10x10 with 4 samples: target, read-back, image (3 x 4 bytes), depth (4 x 4) and
        // the multisampled colour (4 x 4): 44 bytes a pixel.
        assert_eq!(render_bytes(10, 10, 4), 100 * 44);
        // One sample: no multisampled colour, depth of one sample: 16 bytes a pixel.
        assert_eq!(render_bytes(10, 10, 1), 100 * 16);
        // 16384x16384 x 44 bytes does not overflow: 11 GiB.
        assert_eq!(render_bytes(16384, 16384, 4), 16384 * 16384 * 44);
    }

    #[test]
    fn sizes_past_the_device_limits_are_one_line_refusals() {
        let limits = wgpu::Limits {
            max_texture_dimension_2d: 16384,
            max_buffer_size: 256 << 20,
            ..wgpu::Limits::default()
        };
        let gpu = adapter(wgpu::DeviceType::DiscreteGpu);
        let cpu = adapter(wgpu::DeviceType::Cpu);
        // Within the side limit, the read-back of 8192 x 8192 x 4 bytes = 256 MiB fits
        // exactly; one more row does not.
        assert_eq!(check_size((8192, 8192), 4, &limits, &gpu, Some(0)), Ok(()));
        let e = check_size((8192, 8193), 4, &limits, &gpu, None).unwrap_err();
        assert!(
            e.contains("257 MiB buffer") && e.contains("at most 256 MiB"),
            "{e}"
        );
        let e = check_size((16385, 10), 1, &limits, &gpu, None).unwrap_err();
        assert!(
            e.contains("16385x10") && e.contains("at most 16384 pixels a side"),
            "{e}"
        );
        // A software adapter draws in main memory: 1000 x 1000 x 44 bytes = 42 MiB.
        let need = render_bytes(1000, 1000, 4);
        assert_eq!(
            check_size((1000, 1000), 4, &limits, &cpu, Some(need)),
            Ok(())
        );
        let e = check_size((1000, 1000), 4, &limits, &cpu, Some(need - 1)).unwrap_err();
        assert!(
            e.contains("about 42 MiB") && e.contains("--samples 1") && !e.contains('\n'),
            "{e}"
        );
        // Free memory unknown, or a GPU (its own memory): not refused up front.
        assert_eq!(check_size((1000, 1000), 4, &limits, &cpu, None), Ok(()));
        assert_eq!(check_size((1000, 1000), 4, &limits, &gpu, Some(1)), Ok(()));
    }

    #[test]
    fn argument_parsers() {
        assert_eq!(parse_size("800x600"), Ok((800, 600)));
        assert!(parse_size("800").is_err() && parse_size("0x5").is_err());
        assert_eq!(parse_orbit("-30, 10"), Ok((-30.0, 10.0)));
        assert!(parse_orbit("10,100").is_err() && parse_orbit("x,1").is_err());
        assert_eq!(parse_color("#30343b"), Ok([0x30, 0x34, 0x3b]));
        assert_eq!(parse_color("FF0000"), Ok([255, 0, 0]));
        assert!(parse_color("#12345").is_err() && parse_color("#gg0000").is_err());
    }
}
