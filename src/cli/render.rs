//! `armature render [FILE] -o out.png [--size 800x600] [--camera NAME|INDEX]
//! [--orbit YAW,PITCH] [--background #RRGGBB]`.

use std::path::{Path, PathBuf};

use armature_render::{
    CameraSelector, GpuOptions, HeadlessRenderer, RenderCamera, RendererOptions, ShadingMode,
    scene_bounds, srgb8_to_linear,
};
use armature_scenegraph::{Aabb, Scene};

use super::CliError;

/// Arguments of `armature render`.
#[derive(clap::Args)]
pub struct Args {
    /// The scene file (.gltf, .glb, .ron, .urdf); without one, the built-in robot scene.
    pub file: Option<PathBuf>,
    /// The PNG to write.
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

/// Loads `file` (any format the loader knows) or builds the built-in robot scene, then
/// propagates it. URDF robots are z-up (ROS) while the renderer's cameras are y-up, so
/// they are loaded turned upright (`UrdfOptions::y_up`).
pub fn load_scene(file: Option<&Path>) -> Result<Scene, CliError> {
    let is_urdf = file
        .and_then(|p| p.extension())
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"));
    let mut scene = match file {
        Some(path) if is_urdf => {
            let options = armature_loader::urdf::UrdfOptions {
                y_up: true,
                ..Default::default()
            };
            let loaded = armature_loader::urdf::load(path, &options)
                .map_err(|e| format!("cannot load {}: {e}", path.display()))?
                .into_loaded();
            print_warnings(&loaded.warnings);
            loaded.scene
        }
        Some(path) => {
            let loaded = armature_loader::load(path, &armature_loader::LoadOptions::default())
                .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
            print_warnings(&loaded.warnings);
            loaded.scene
        }
        None => builtin_robot()?,
    };
    scene.update();
    Ok(scene)
}

/// Problems that did not stop loading (a COLLADA mesh skipped, a missing texture), one
/// `warning:` line each on stderr.
fn print_warnings(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

fn builtin_robot() -> Result<Scene, CliError> {
    Ok(armature::builtin::robot_scene())
}

/// The camera for `args`: the selected scene camera; else, without `--orbit`, the scene's
/// first camera; else a camera framing the scene from the orbit angles.
pub fn choose_camera(
    scene: &Scene,
    camera: Option<&CameraSelector>,
    orbit: Option<(f32, f32)>,
    aspect: f32,
) -> Result<RenderCamera, CliError> {
    if let Some(which) = camera {
        return Ok(RenderCamera::from_scene(scene, which)?);
    }
    if orbit.is_none() && !armature_render::scene_cameras(scene).is_empty() {
        return Ok(RenderCamera::from_scene(scene, &CameraSelector::Index(0))?);
    }
    let (yaw, pitch) = orbit.unwrap_or(armature_render::camera::DEFAULT_ORBIT);
    let bounds = scene_bounds(scene).unwrap_or(Aabb {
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

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    let scene = load_scene(args.file.as_deref())?;
    let (w, h) = args.size;
    let camera = choose_camera(
        &scene,
        args.camera.as_ref(),
        args.orbit,
        w as f32 / h as f32,
    )?;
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
    let mut renderer = HeadlessRenderer::new(&gpu, w, h, options)?;
    let (image, stats) = renderer.render_with_stats(&scene, &camera)?;
    image
        .save(&args.output)
        .map_err(|e| format!("cannot write {}: {e}", args.output.display()))?;
    eprintln!(
        "wrote {} ({w}x{h}, {} draw calls, {} triangles, {})",
        args.output.display(),
        stats.draw_calls,
        stats.triangles,
        renderer.adapter_info().name
    );
    Ok(())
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
