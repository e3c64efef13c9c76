//! `armature render [FILE] -o out.png [--size 800x600] [--camera NAME|INDEX]
//! [--orbit YAW,PITCH] [--background #RRGGBB] [--animation A | --trajectory CSV]
//! [--time T] [--fps 30] [--duration S] [--loop]`.
//!
//! A still image (`.png`, `.jpg`/`.jpeg` without alpha, a one-frame `.gif`), or with
//! `--animation`/`--trajectory` and no `--time` an animated GIF or APNG (`.png`). The
//! output format and the flags are checked before anything is loaded or drawn, and the
//! file appears only when it is complete ([`output`]); what moves and when is [`motion`].

use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};

use armature_animation::TrajectoryInterpolation;
use armature_loader::Loaded;
use armature_render::{
    CameraSelector, GpuOptions, HeadlessRenderer, RenderCamera, RendererOptions, ShadingMode,
    scene_bounds, srgb8_to_linear,
};
use armature_scenegraph::{Aabb, Scene};

use super::CliError;
use super::inspect::pose;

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
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "800x600", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Draw through the scene's camera with this name or index (hierarchy order). Default:
    /// the scene's first camera, or a camera framing the whole scene when it has none.
    #[arg(long, conflicts_with = "orbit")]
    pub camera: Option<CameraSelector>,
    /// Frame the whole scene from these orbit angles in degrees, YAW,PITCH (35,25 when the
    /// scene has no camera).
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
    /// `--package NAME=DIR`, `--quiet`.
    #[command(flatten)]
    pub load: super::load_args::LoadArgs,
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
/// with its animations. URDF robots are z-up (ROS) while the renderer's cameras are y-up,
/// so they are loaded turned upright (`UrdfOptions::y_up`). `flags` name package
/// folders and silence warnings; `joints` (`--joints` JSON) is applied when given.
pub fn load(
    file: Option<&Path>,
    flags: &super::load_args::LoadArgs,
    joints: Option<&str>,
) -> Result<Loaded, CliError> {
    let opts = flags.apply(armature_loader::LoadOptions::default());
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
    flags.warn(&loaded.warnings);
    if let Some(j) = joints {
        super::joints::apply_json(&mut loaded.scene, j)?;
    }
    loaded.scene.update();
    Ok(loaded)
}

/// The camera for `args`: the selected scene camera; else, without `--orbit`, the scene's
/// first camera; else a camera framing `framing` (default: the scene's bounds) from the
/// orbit angles.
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
    if orbit.is_none() && !armature_render::scene_cameras(scene).is_empty() {
        return Ok(RenderCamera::from_scene(scene, &CameraSelector::Index(0))?);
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

/// The renderer the flags ask for.
fn renderer(args: &Args) -> Result<HeadlessRenderer, CliError> {
    let mut options = RendererOptions {
        samples: args.samples,
        shading: if args.normals {
            ShadingMode::Normals
        } else {
            ShadingMode::Lit
        },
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
    let (w, h) = args.size;
    Ok(HeadlessRenderer::new(&gpu, w, h, options)?)
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    let (format, shot) = plan(&args)?;
    let file = PendingFile::create(&args.output)?;
    let mut loaded = load(args.file.as_deref(), &args.load, args.joints.as_deref())?;
    let mut motion = motion(&args, &loaded)?;
    let scene = &mut loaded.scene;
    let framing = match motion.as_mut() {
        Some(m) => m.bounds(scene)?,
        None => None,
    };
    let mut studio = Studio {
        renderer: renderer(&args)?,
        args: &args,
        framing,
    };
    match (shot, motion) {
        (Shot::Still(t), motion) => studio.still(scene, motion, t, format, file),
        (Shot::Animation, Some(m)) => studio.animation(scene, m, format, file),
        (Shot::Animation, None) => Err("an animation needs --animation or --trajectory".into()),
    }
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

    /// One image, posed at `t` when something moves.
    fn still(
        &mut self,
        scene: &mut Scene,
        motion: Option<Motion>,
        t: f32,
        format: Format,
        mut file: PendingFile,
    ) -> Result<(), CliError> {
        if let Some(mut m) = motion {
            m.pose(scene, t)?;
        }
        let camera = self.camera(scene)?;
        let (image, stats) = self.renderer.render_with_stats(scene, &camera)?;
        self.args.load.warn(&stats.warnings);
        output::write_still(&mut file, format, &image)?;
        file.commit()?;
        let (w, h) = self.args.size;
        eprintln!(
            "wrote {} ({w}x{h}, {} draw calls, {} triangles, {})",
            self.args.output.display(),
            stats.draw_calls,
            stats.triangles,
            self.renderer.adapter_info().name
        );
        Ok(())
    }

    /// Every frame of `m` into an animated GIF or APNG.
    fn animation(
        &mut self,
        scene: &mut Scene,
        mut m: Motion,
        format: Format,
        mut file: PendingFile,
    ) -> Result<(), CliError> {
        let args = self.args;
        let fps = args.fps.unwrap_or(DEFAULT_FPS);
        let timeline = Timeline::new(fps, args.duration.unwrap_or(m.duration()), args.looping)?;
        let playback = Playback {
            frames: timeline.frames() as u32,
            frame_seconds: timeline.frame_seconds(),
            looping: args.looping,
        };
        let bar = progress_bar(timeline.frames(), &args.output);
        // What the renderer could not draw right, once each however many frames say it.
        let mut warned: Vec<String> = Vec::new();
        {
            let mut out = file.writer();
            let mut writer =
                AnimationWriter::new(&mut out, &args.output, format, args.size, playback)?;
            for i in 0..timeline.frames() {
                m.pose(scene, timeline.time(i))?;
                let camera = self.camera(scene)?;
                let (image, stats) = self.renderer.render_with_stats(scene, &camera)?;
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
        args.load.warn(&warned);
        let (w, h) = args.size;
        eprintln!(
            "wrote {} ({w}x{h}, {} frames at {fps} fps, {} s of {}{}, {})",
            args.output.display(),
            timeline.frames(),
            timeline.duration,
            m.label,
            if args.looping { ", looping" } else { "" },
            self.renderer.adapter_info().name
        );
        Ok(())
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
}
