//! What a scene gives out: its bounds, the `inspect --json` document, rendered images
//! and saved files.

use std::path::{Path, PathBuf};

use armature::loader::{Format, gltf, ron};
#[cfg(feature = "render")]
use armature::render::{
    self, CameraSelector, GpuOptions, HeadlessRenderer, RenderCamera, RenderError, RendererOptions,
    ShadingMode, scene_bounds, srgb8_to_linear,
};
use armature::scenegraph::{Aabb, NodeId, Transform};
use glam::Affine3A;
use numpy::PyArray1;
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;

use crate::errors::{runtime_error, value_error};
use crate::matrices::array;
use crate::scene::{PyScene, State};

/// `(min, max)` corners of a box, as numpy float32 arrays of shape (3,).
type MinMax<'py> = (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>);

#[pymethods]
impl PyScene {
    /// The scene's world-space bounds in the current pose, as `inspect --json` "bounds":
    /// `(min, max)`, two numpy float32 arrays of shape (3,), or None when nothing is
    /// drawn. Tight: the box of every vertex drawn, in world space (skinned and morphed
    /// meshes as posed).
    fn bounds<'py>(&self, py: Python<'py>) -> Option<MinMax<'py>> {
        let s = self.state.scene();
        let b: Option<Aabb> = py.detach(|| s.bounds());
        b.map(|b| {
            (
                PyArray1::from_slice(py, &b.min.to_array()),
                PyArray1::from_slice(py, &b.max.to_array()),
            )
        })
    }
}

/// `camera=`: a scene camera by index (hierarchy order) or name.
#[derive(FromPyObject)]
pub enum CameraArg {
    /// By position among the scene's camera nodes.
    Index(usize),
    /// By the camera's name, or else its node's name.
    Name(String),
}

/// `background=`: `"#RRGGBB"` or `(r, g, b)` (0..255, sRGB).
#[derive(FromPyObject)]
pub enum ColorArg {
    /// `"#RRGGBB"`.
    Hex(String),
    /// `(r, g, b)`.
    Rgb(u8, u8, u8),
}

impl ColorArg {
    fn rgb(&self) -> PyResult<[u8; 3]> {
        match self {
            ColorArg::Rgb(r, g, b) => Ok([*r, *g, *b]),
            ColorArg::Hex(s) => {
                let hex = s.strip_prefix('#').unwrap_or(s);
                let byte = |i: usize| {
                    hex.get(i..i + 2)
                        .and_then(|h| u8::from_str_radix(h, 16).ok())
                };
                match (hex.len(), byte(0), byte(2), byte(4)) {
                    (6, Some(r), Some(g), Some(b)) => Ok([r, g, b]),
                    _ => Err(value_error(format!(
                        "background {s:?}: expected #RRGGBB (e.g. \"#30343b\") or (r, g, b)"
                    ))),
                }
            }
        }
    }
}

#[cfg(feature = "render")]
/// The camera `armature render` uses: the scene camera `camera` selects; else a camera
/// framing the scene's bounds from the orbit angles (default 35°, 25°), even when the file
/// has cameras; the scene's first camera only without `orbit` when there is nothing to
/// frame.
fn choose_camera(
    scene: &armature::scenegraph::Scene,
    camera: Option<&CameraSelector>,
    orbit: Option<(f32, f32)>,
    aspect: f32,
) -> Result<RenderCamera, RenderError> {
    if let Some(which) = camera {
        return RenderCamera::from_scene(scene, which);
    }
    let framing = scene_bounds(scene);
    if framing.is_none()
        && orbit.is_none()
        && let Some(which) = render::camera::default_scene_camera(scene)
    {
        return RenderCamera::from_scene(scene, &which);
    }
    let (yaw, pitch) = orbit.unwrap_or(render::camera::DEFAULT_ORBIT);
    let bounds = framing.unwrap_or(Aabb {
        min: glam::Vec3::splat(-1.0),
        max: glam::Vec3::splat(1.0),
    });
    Ok(RenderCamera::framing(
        &bounds,
        yaw.to_radians(),
        pitch.to_radians(),
        render::camera::DEFAULT_YFOV,
        aspect,
    ))
}

#[cfg(feature = "render")]
/// Draws `scene` once with a fresh headless renderer (any adapter, Mesa's software ones
/// included): 4 samples per pixel, lit, as `armature render` draws a still.
fn draw(
    scene: &armature::scenegraph::Scene,
    size: (u32, u32),
    camera: Option<&CameraSelector>,
    orbit: Option<(f32, f32)>,
    background: Option<[u8; 3]>,
) -> Result<Vec<u8>, RenderError> {
    let mut options = RendererOptions {
        samples: 4,
        shading: ShadingMode::Lit,
        ..Default::default()
    };
    if let Some(bg) = background {
        options.background = srgb8_to_linear(bg);
    }
    let mut renderer = HeadlessRenderer::new(&GpuOptions::any(), size.0, size.1, options)?;
    let camera = choose_camera(scene, camera, orbit, size.0 as f32 / size.1 as f32)?;
    Ok(renderer.render(scene, &camera)?.into_raw())
}

/// The pixels of [`PyScene::render`] (RGBA rows, top to bottom).
#[cfg(feature = "render")]
fn render_pixels(
    state: &mut State,
    (width, height): (u32, u32),
    camera: Option<CameraArg>,
    orbit: Option<(f32, f32)>,
    background: Option<[u8; 3]>,
) -> Result<Vec<u8>, RenderError> {
    let camera = camera.map(|c| match c {
        CameraArg::Index(i) => CameraSelector::Index(i),
        CameraArg::Name(n) => CameraSelector::Name(n),
    });
    let draw_it = |s: &State| {
        draw(
            s.scene(),
            (width, height),
            camera.as_ref(),
            orbit,
            background,
        )
    };
    // URDF is z-up, the renderer's world y-up: the robot is drawn upright, as the CLI
    // loads a URDF to draw it.
    if state.loaded.format == Format::Urdf {
        upright(state, draw_it)
    } else {
        draw_it(state)
    }
}

/// Without the `render` feature there is no renderer.
#[cfg(not(feature = "render"))]
fn render_pixels(
    _: &mut State,
    _: (u32, u32),
    _: Option<CameraArg>,
    _: Option<(f32, f32)>,
    _: Option<[u8; 3]>,
) -> Result<Vec<u8>, String> {
    Err("this build of armature has no renderer (crate feature `render`)".to_owned())
}

#[pymethods]
impl PyScene {
    /// Renders the scene in its current pose as `armature render` draws a still: numpy
    /// uint8 of shape (height, width, 4), RGBA (sRGB), rows top to bottom.
    ///
    /// `camera`: a scene camera by index (hierarchy order) or name; default a camera
    /// framing the whole scene from `orbit` = (yaw, pitch) in degrees (default 35, 25).
    /// `background`: "#RRGGBB" or (r, g, b). A URDF robot is drawn upright (y-up), as the
    /// CLI draws it; the scene itself stays z-up. Uses any GPU adapter, Mesa's software
    /// ones (lavapipe, llvmpipe) included; RuntimeError when there is none. The GIL is
    /// released while drawing.
    #[pyo3(signature = (width = 800, height = 600, *, camera = None, orbit = None, background = None))]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        width: u32,
        height: u32,
        camera: Option<CameraArg>,
        orbit: Option<(f32, f32)>,
        background: Option<ColorArg>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if camera.is_some() && orbit.is_some() {
            return Err(value_error("render: camera and orbit exclude each other"));
        }
        if width == 0 || height == 0 || width > 16384 || height > 16384 {
            return Err(value_error(format!(
                "render: size {width}x{height}: each side must be 1..16384"
            )));
        }
        if let Some((yaw, pitch)) = orbit
            && !(yaw.is_finite() && pitch.is_finite())
        {
            return Err(value_error("render: orbit angles must be finite"));
        }
        let background = background.map(|c| c.rgb()).transpose()?;
        let state = &mut self.state;
        let pixels = py.detach(|| render_pixels(state, (width, height), camera, orbit, background));
        let pixels = pixels.map_err(runtime_error)?;
        array(py, pixels, &[height as usize, width as usize, 4])
    }
}

/// Turns each root of a URDF scene upright (y-up, `Rx(−90°)` before its local) for `f`,
/// as the CLI does to draw or write a robot as glTF, then puts the roots back.
fn upright<T>(state: &mut State, f: impl FnOnce(&State) -> T) -> T {
    let roots: Vec<(NodeId, Transform)> = {
        let s = state.scene();
        s.roots()
            .map(|r| (r, s.local(r).unwrap_or_default()))
            .collect()
    };
    let turn = Affine3A::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    for (r, local) in &roots {
        let _ = state
            .loaded
            .scene
            .set_local(*r, Transform::Matrix(turn * local.to_affine()));
    }
    state.update();
    let out = f(state);
    for (r, local) in roots {
        let _ = state.loaded.scene.set_local(r, local);
    }
    state.update();
    out
}

/// Writes the scene (current pose, animations) to `path` as `armature convert` writes:
/// glTF (`.gltf` + `.bin`, `.glb`; a URDF robot turned upright, as glTF is y-up) or RON
/// (`.ron`; URDF mesh files referred to by relative path or copied beside it).
fn save_to(state: &mut State, path: &Path) -> Result<Vec<String>, String> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match Format::from_extension(&ext) {
        Some(Format::Gltf | Format::Glb) => {
            let write = |s: &State| {
                gltf::write::write_with_animations(s.scene(), &s.loaded.animations, path)
                    .map_err(|e| e.to_string())
            };
            if state.loaded.format == Format::Urdf {
                upright(state, write)
            } else {
                write(state)
            }
        }
        Some(Format::Ron) => {
            ron::reference_mesh_files(&mut state.loaded.scene, path).map_err(|e| e.to_string())?;
            let mut warnings: Vec<String> = state
                .loaded
                .skins
                .iter()
                .enumerate()
                .map(|(i, skin)| match &skin.name {
                    Some(n) => {
                        format!("skin {i} {n:?} is not written: the RON format has no skins")
                    }
                    None => format!("skin {i} is not written: the RON format has no skins"),
                })
                .collect();
            warnings.extend(
                ron::save_with_animations(state.scene(), &state.loaded.animations, path)
                    .map_err(|e| e.to_string())?,
            );
            Ok(warnings)
        }
        Some(Format::Urdf) => {
            Err("writing URDF is not supported: convert to .ron, .gltf or .glb".to_owned())
        }
        _ if ext.is_empty() => Err(format!(
            "cannot tell the output format of {:?}: give it an extension (.gltf, .glb or .ron)",
            path.display().to_string()
        )),
        _ => Err(format!(
            "cannot write {ext:?} files: the output must end in .ron, .gltf or .glb"
        )),
    }
}

#[pymethods]
impl PyScene {
    /// Writes the scene in its current pose, with its animations, to `path` (str or
    /// os.PathLike), the format from the extension as `armature convert` chooses it:
    /// `.gltf` (with a `.bin` beside it), `.glb`, `.ron`. A URDF robot written as glTF is
    /// turned upright (glTF is y-up); RON keeps its frame. Returns the warnings about what
    /// could not be written (list[str]). ValueError for an extension it cannot write
    /// (`.urdf` included), OSError when the file cannot be written. The GIL is released
    /// while writing.
    fn save(&mut self, py: Python<'_>, path: PathBuf) -> PyResult<Vec<String>> {
        let ext_ok = path
            .extension()
            .and_then(|e| Format::from_extension(&e.to_string_lossy()))
            .is_some_and(|f| matches!(f, Format::Gltf | Format::Glb | Format::Ron));
        let state = &mut self.state;
        py.detach(|| save_to(state, &path)).map_err(|e| {
            if ext_ok {
                PyOSError::new_err(e)
            } else {
                value_error(e)
            }
        })
    }
}

#[pymethods]
impl PyScene {
    /// The `armature inspect --json` document of the scene in its current state, as a
    /// dict with the same keys and values (the library's `armature::inspect`, written as
    /// the CLI writes it and read back with `json.loads`): `"file"` is the path as given
    /// to `load`; after `pose()` it has the `"animation"` block that `--animation A --time
    /// T` prints; joint positions set with `set_joints` are those shown.
    fn inspect<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let state = &self.state;
        let text = py
            .detach(|| {
                let doc = armature::inspect::inspection(state.file.clone(), &state.loaded)
                    .posed(state.posed.clone());
                let mut out = Vec::new();
                doc.write_json(&mut out).map(|()| out)
            })
            .map_err(runtime_error)?;
        let text = String::from_utf8(text).map_err(runtime_error)?;
        py.import("json")?.call_method1("loads", (text,))
    }
}
