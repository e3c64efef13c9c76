//! `armature render [FILE] -o out.png [--scene N|NAME] [--size 800x600]
//! [--camera NAME|INDEX] [--orbit YAW,PITCH] [--background #RRGGBB]
//! [--animation A | --trajectory CSV] [--time T] [--fps 30] [--duration S] [--loop]
//! [--view SIDE] [--ortho] [--turntable [S]] [--frame pose|motion] [--axes] [--grid]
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

use armature::still::{
    StillError, StillOptions, headless, model_frame, motion_bounds, render_pose, render_turntable,
};
use armature_animation::TrajectoryInterpolation;
use armature_loader::Loaded;
use armature_render::{
    CameraSelector, HeadlessRenderer, RenderCamera, RenderError, SizeLimit, scene_bounds,
    scene_cameras,
};
use armature_scenegraph::{Aabb, Scene};
use serde_json::{Map, Value, json};

use super::CliError;
use super::inspect as pose;
use super::load_args::LoadArgs;
use super::report::{Report, file_size, input_summary};

pub mod motion;
/// Image files (formats, stills, GIF/APNG, files that appear when whole): the render crate's.
pub use armature_render::output;

use motion::Motion;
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
    /// Frame the model from one side, in its own frame: front, back, left, right, top,
    /// bottom or iso (robots, URDF/MJCF: x forward, y left, z up; glTF: front +Z, up +Y).
    #[arg(long, value_name = "SIDE", conflicts_with_all = ["orbit", "camera"])]
    pub view: Option<armature_render::views::NamedView>,
    /// An orthographic projection (no perspective), framed as the default camera.
    #[arg(long, conflicts_with = "camera")]
    pub ortho: bool,
    /// An animated .gif or .png (APNG) orbiting the model once about its up axis in
    /// SECONDS (default 6), from the --orbit/--view angle; with --animation or
    /// --trajectory, of the pose at --time.
    #[arg(long, value_name = "SECONDS", num_args = 0..=1, default_missing_value = "6",
          value_parser = parse_duration, conflicts_with = "camera")]
    pub turntable: Option<f32>,
    /// What a still of --animation/--trajectory frames: `pose` (the pose at --time, the
    /// default) or `motion` (the whole clip, as animated output does).
    #[arg(long, value_enum, value_name = "WHAT")]
    pub frame: Option<Framing>,
    /// Draw each link's / node's frame as red (x), green (y) and blue (z) axes.
    #[arg(long)]
    pub axes: bool,
    /// Draw a ground grid under the model (lines on round multiples of about a tenth of
    /// its size, through the origin).
    #[arg(long)]
    pub grid: bool,
    /// Background colour, #RRGGBB (sRGB).
    #[arg(long, value_parser = parse_color)]
    pub background: Option<[u8; 3]>,
    /// Colour by world-space normals instead of lighting.
    #[arg(long)]
    pub normals: bool,
    /// Samples per pixel: 1 or 4.
    #[arg(long, default_value_t = 4, value_parser = clap::builder::ValueParser::new(parse_samples))]
    pub samples: u32,
    /// Use a software driver (Mesa's Vulkan lavapipe, else its OpenGL llvmpipe) even when a GPU is present.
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
    /// `--package NAME=DIR`, `--allow-outside-root`, `--scene N|NAME`, `--quiet`.
    #[command(flatten)]
    pub load: LoadArgs,
}

/// What a still of a motion frames (`--frame`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Framing {
    /// The pose drawn.
    Pose,
    /// The whole clip.
    Motion,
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
/// with its animations, the scene `--scene` selects, its warnings told to `report`. URDF
/// robots are z-up (ROS) while the renderer's cameras are y-up, so they are loaded turned
/// upright ([`LoadOptions::y_up`](armature_loader::LoadOptions::y_up)); `joints`
/// (`--joints` JSON) is applied when given.
///
/// Joints whose zero lies outside their limits start mid-range
/// ([`armature_loader::joint_range`]); the second value names them.
///
/// # Errors
/// The file cannot be loaded, has no such scene (the message names those it has), has no
/// scenes but `--scene` was given, or `joints` is wrong.
pub fn load_with(
    file: Option<&Path>,
    flags: &LoadArgs,
    joints: Option<&str>,
    report: &mut Report,
) -> Result<(Loaded, Vec<String>), CliError> {
    // The loader's errors name the file.
    let mut loaded = flags.load(file, true)?;
    let centred = armature_loader::joint_range::start_mid_range(&mut loaded)?;
    report.warn_all(&loaded.warnings);
    armature::still::check_drawable(&loaded.scene)?;
    flags.mjcf.pose(file, &mut loaded)?;
    if let Some(j) = joints {
        super::joints::apply_json(&mut loaded.scene, j)?;
    }
    loaded.scene.update();
    Ok((loaded, centred))
}

/// What a run draws: one image, or an animation.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Shot {
    /// One image; with a motion, posed at this time (0 without `--time`).
    Still(f64),
    /// Every frame of the motion.
    Animation,
    /// One orbit of this many seconds about the model, posed at this time.
    Turntable(f64, f32),
}

/// Checks the output format and the flags against each other, before any work.
fn plan(args: &Args) -> Result<(Format, Shot), CliError> {
    let format = Format::from_path(&args.output)?;
    let moving = args.animation.is_some() || args.trajectory.is_some();
    let shot = match (&args.time, args.turntable) {
        (Some(_), _) if !moving => {
            return Err("--time needs --animation or --trajectory (what to pose)".into());
        }
        (Some(t), None) => Shot::Still(pose::parse_time(Some(t))?),
        (Some(t), Some(s)) => Shot::Turntable(pose::parse_time(Some(t))?, s),
        (None, Some(_)) if moving => {
            return Err("--turntable orbits one pose: add --time T to choose it".into());
        }
        (None, Some(s)) => Shot::Turntable(0.0, s),
        (None, None) if moving => Shot::Animation,
        (None, None) => Shot::Still(0.0),
    };
    let turntable = matches!(shot, Shot::Turntable(..));
    if args.frame.is_some() && !(moving && matches!(shot, Shot::Still(_))) {
        return Err(
            "--frame chooses what a still of --animation/--trajectory --time T frames".into(),
        );
    }
    if shot != Shot::Animation
        && (args.duration.is_some() || args.looping || (args.fps.is_some() && !turntable))
    {
        return Err(
            "--fps, --duration and --loop shape an animation: use them with --animation or --trajectory and without --time".into(),
        );
    }
    if (shot == Shot::Animation || turntable) && !format.animates() {
        return Err(format!(
            "cannot write {}: JPEG holds no animation; use .gif or .png (APNG), or --time for a still",
            args.output.display()
        )
        .into());
    }
    Ok((format, shot))
}

/// A render error as the CLI's one line: an image too large, or a device out of memory,
/// with the flags that need less (one sample per pixel needs a quarter of the
/// multisampled buffers' memory).
fn size_advice(e: RenderError, samples: u32) -> CliError {
    let fewer = if samples > 1 { " or --samples 1" } else { "" };
    match e {
        RenderError::ImageTooBig {
            limit: SizeLimit::Side { .. } | SizeLimit::Buffer { .. },
            ..
        } => format!("{e}; use a smaller --size").into(),
        RenderError::ImageTooBig { .. } => format!("{e}; use a smaller --size{fewer}").into(),
        RenderError::OutOfMemory { .. } => format!("{e}; try a smaller --size{fewer}").into(),
        e => e.into(),
    }
}

impl Args {
    /// The library's options for these flags; `animation` and `time` as chosen, named
    /// views in the frame of a file of `format`.
    fn still_options(
        &self,
        animation: Option<usize>,
        time: f64,
        format: armature_loader::Format,
    ) -> StillOptions {
        StillOptions {
            width: self.size.0,
            height: self.size.1,
            camera: self.camera.clone(),
            orbit: self.orbit,
            background: self.background,
            normals: self.normals,
            samples: self.samples,
            software: self.software,
            shadow: self.shadow && !self.no_shadow,
            floor: self.floor,
            animation,
            time,
            view: self.view,
            ortho: self.ortho,
            frame: model_frame(format),
            frame_motion: self.frame == Some(Framing::Motion),
            axes: self.axes,
            grid: self.grid,
        }
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    let (format, shot) = plan(&args)?;
    let mut report = Report::new(args.json, args.load.quiet);
    let file = PendingFile::create(&args.output)?;
    let (mut loaded, centred) = load_with(
        args.file.as_deref(),
        &args.load,
        args.joints.as_deref(),
        &mut report,
    )?;
    let motion = motion(&args, &loaded)?;
    let animation = match &args.animation {
        Some(a) => Some(pose::choose(&loaded, a)?),
        None => None,
    };
    let mut summary = input_summary(args.file.as_deref(), &loaded);
    let written = match (shot, motion) {
        (Shot::Still(t), motion) => {
            still(&args, &mut loaded, motion, t, format, file, &mut report)?
        }
        (Shot::Animation, Some(mut m)) => {
            let options = args.still_options(None, 0.0, loaded.format);
            let (scene, skins) = (&mut loaded.scene, &mut loaded.skins[..]);
            let mut framing = motion_bounds(&mut m.clip, scene, skins)?;
            if args.floor || args.axes || args.grid {
                // The camera frames the model; the floor, axes and grid are added after
                // its box is taken, and are not counted in the summary.
                framing = framing.or_else(|| scene_bounds(scene));
                if let Some(model) = &framing {
                    drop(armature_render::overlay::add_helpers(
                        scene,
                        model,
                        options.helpers(),
                    )?);
                }
            }
            let renderer = headless(&options).map_err(|e| size_advice(e, args.samples))?;
            let mut studio = Studio {
                renderer,
                args: &args,
                options,
                framing,
            };
            studio.animation(&mut loaded, m, format, file, &mut report)?
        }
        (Shot::Turntable(t, seconds), motion) => {
            let options = args.still_options(None, t, loaded.format);
            turntable(&args, &options, &mut loaded, motion, seconds, format, file)?
        }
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
    summary.insert("joints_started_mid_range".into(), json!(centred));
    let mid = armature_loader::joint_range::summary_note(&centred);
    report.finish(&format!("{}{mid}", written.line), summary)
}

/// The summary's fields every output has.
fn output_fields(args: &Args, format: Format, animated: bool) -> Map<String, Value> {
    let (w, h) = args.size;
    let mut m = Map::new();
    m.insert("output".into(), json!(args.output.display().to_string()));
    m.insert(
        "output_format".into(),
        json!(output_format_key(format, animated)),
    );
    m.insert("bytes".into(), json!(file_size(&args.output)));
    m.insert("width".into(), json!(w));
    m.insert("height".into(), json!(h));
    m
}

/// One image ([`armature::still::render_pose`]), posed at `t` when something moves.
fn still(
    args: &Args,
    loaded: &mut Loaded,
    motion: Option<Motion>,
    t: f64,
    format: Format,
    mut file: PendingFile,
    report: &mut Report,
) -> Result<Written, CliError> {
    let moving = motion.is_some();
    let mut clip = motion.map(|m| m.clip);
    let options = args.still_options(None, t, loaded.format);
    let shot = render_pose(
        &mut loaded.scene,
        &mut loaded.skins,
        clip.as_mut(),
        &options,
    )
    .map_err(|e| match e {
        StillError::Render(e) => size_advice(e, args.samples),
        e => e.into(),
    })?;
    report.warn_all(&shot.stats.warnings);
    output::write_still(&mut file, format, &shot.image)?;
    file.commit()?;
    let (w, h) = args.size;
    let line = format!(
        "wrote {} ({w}x{h}, {}, {}, {})",
        args.output.display(),
        armature_loader::inspect::count(shot.stats.draw_calls, "draw call", "draw calls"),
        armature_loader::inspect::count(shot.stats.triangles as usize, "triangle", "triangles"),
        shot.adapter,
    );
    let mut fields = output_fields(args, format, false);
    fields.extend(json_map(json!({
        "frames": 1,
        "fps": null,
        "duration": null,
        "looping": false,
        "time": moving.then_some(t as f32),
        "camera": camera_json(&loaded.scene, &shot.camera),
        "draw_calls": shot.stats.draw_calls,
        "triangles": shot.stats.triangles,
        "adapter": shot.adapter,
    })));
    Ok(Written { line, fields })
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
    options: StillOptions,
    /// The motion's bounds; `None`: the scene's bounds when drawn.
    framing: Option<Aabb>,
}

impl Studio<'_> {
    fn camera(&self, scene: &Scene) -> Result<RenderCamera, CliError> {
        let (w, h) = self.args.size;
        Ok(RenderCamera::choose_view(
            scene,
            self.args.camera.as_ref(),
            &self.options.view_options(),
            w as f32 / h as f32,
            self.framing,
        )?)
    }

    /// Every frame of `m` into an animated GIF or APNG.
    fn animation(
        &mut self,
        loaded: &mut Loaded,
        mut m: Motion,
        format: Format,
        mut file: PendingFile,
        report: &mut Report,
    ) -> Result<Written, CliError> {
        let args = self.args;
        let fps = args.fps.unwrap_or(DEFAULT_FPS);
        let timeline = motion::timeline(fps, args.duration.unwrap_or(m.duration()), args.looping)?;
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
                m.clip
                    .pose_parts(&mut loaded.scene, &mut loaded.skins, timeline.time(i))?;
                let scene = &loaded.scene;
                let camera = self.camera(scene)?;
                if first_camera.is_none() {
                    first_camera = Some(camera_json(scene, &camera));
                }
                let (image, stats) = self
                    .renderer
                    .render_with_stats(scene, &camera)
                    .map_err(|e| size_advice(e, self.args.samples))?;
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
        let mut fields = output_fields(args, format, true);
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

/// One orbit about the model ([`render_turntable`]) into a looping GIF or APNG.
fn turntable(
    args: &Args,
    options: &StillOptions,
    loaded: &mut Loaded,
    motion: Option<Motion>,
    seconds: f32,
    format: Format,
    mut file: PendingFile,
) -> Result<Written, CliError> {
    let fps = args.fps.unwrap_or(DEFAULT_FPS);
    let timeline = motion::timeline(fps, seconds, true)?;
    let frames = timeline.frames();
    let playback = Playback {
        frames: frames as u32,
        frame_seconds: timeline.frame_seconds(),
        looping: true,
    };
    let bar = if args.json {
        None
    } else {
        progress_bar(frames, &args.output)
    };
    let (mut draw_calls, mut triangles) = (0, 0);
    let mut clip = motion.map(|m| m.clip);
    let adapter = {
        let mut out = file.writer();
        let mut writer = AnimationWriter::new(&mut out, &args.output, format, args.size, playback)?;
        let (scene, skins) = (&mut loaded.scene, &mut loaded.skins[..]);
        let adapter = render_turntable(
            scene,
            skins,
            clip.as_mut(),
            options,
            frames,
            |_, image, stats| {
                draw_calls = draw_calls.max(stats.draw_calls);
                triangles = triangles.max(stats.triangles);
                if let Some(b) = &bar {
                    b.inc(1);
                }
                writer.push(image).map_err(CliError::from)
            },
        )
        .map_err(|e| match e.downcast::<StillError>() {
            Ok(e) => match *e {
                StillError::Render(e) => size_advice(e, args.samples),
                e => e.into(),
            },
            Err(e) => e,
        })?;
        writer.finish()?;
        out.flush()
            .map_err(|e| format!("cannot write {}: {e}", args.output.display()))?;
        adapter
    };
    file.commit()?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let (w, h) = args.size;
    let line = format!(
        "wrote {} ({w}x{h}, {frames} frames at {fps} fps, a {seconds} s turntable, looping, {adapter})",
        args.output.display(),
    );
    let mut fields = output_fields(args, format, true);
    fields.extend(json_map(json!({
        "frames": frames, "fps": fps, "duration": seconds, "looping": true,
        "time": clip.is_some().then_some(options.time as f32), "turntable": seconds,
        "camera": {"source": "turntable", "index": null, "name": null},
        "draw_calls": draw_calls, "triangles": triangles, "adapter": adapter,
    })));
    Ok(Written { line, fields })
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

    #[test]
    fn out_of_memory_names_the_flags_that_need_less() {
        let oom = || RenderError::OutOfMemory {
            what: "a frame",
            reason: "Out of Memory".into(),
        };
        let e = size_advice(oom(), 4).to_string();
        assert!(
            e.ends_with("needs less; try a smaller --size or --samples 1"),
            "{e}"
        );
        let e = size_advice(oom(), 1).to_string();
        assert!(e.ends_with("try a smaller --size"), "{e}");
        // Other errors pass through unchanged.
        let other = RenderError::NonFiniteBounds;
        let text = other.to_string();
        assert_eq!(size_advice(other, 4).to_string(), text);
    }
}
