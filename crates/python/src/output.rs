//! What a scene gives out: its bounds, the `inspect --json` document, rendered images
//! and saved files.

use std::path::{Path, PathBuf};

use armature::loader::{self, Format, SaveError, SaveOptions};
#[cfg(feature = "render")]
use armature::render::CameraSelector;
use armature::scenegraph::{Aabb, NodeId, Transform};
#[cfg(feature = "render")]
use armature::still::{StillError, StillOptions, render_still};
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

/// The pixels of [`PyScene::render`] (RGBA rows, top to bottom): the library's
/// [`render_still`](armature::still::render_still), as `armature render` draws a still
/// (of the posed clip at its time, framing the whole clip, when `pose()` was called).
#[cfg(feature = "render")]
fn render_pixels(
    state: &mut State,
    (width, height): (u32, u32),
    camera: Option<CameraArg>,
    orbit: Option<(f32, f32)>,
    background: Option<[u8; 3]>,
) -> Result<Vec<u8>, StillError> {
    let options = StillOptions {
        width,
        height,
        camera: camera.map(|c| match c {
            CameraArg::Index(i) => CameraSelector::Index(i),
            CameraArg::Name(n) => CameraSelector::Name(n),
        }),
        orbit,
        background,
        animation: state.posed.as_ref().map(|p| p.index),
        time: state.posed.as_ref().map_or(0.0, |p| p.time),
        ..StillOptions::default()
    };
    let draw_it = |s: &mut State| {
        let still = render_still(&mut s.loaded, &options)?;
        s.update();
        Ok(still.image.into_raw())
    };
    // URDF and MJCF are z-up, the renderer's world y-up: the robot is drawn upright, as the CLI
    // loads a URDF to draw it (`LoadOptions::y_up`).
    if matches!(state.loaded.format, Format::Urdf | Format::Mjcf) {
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
    /// Renders the scene as `armature render` draws a still (the library's
    /// `armature::still::render_still`): numpy uint8 of shape (height, width, 4), RGBA
    /// (sRGB), rows top to bottom. After `pose(A, T)` it is the still of
    /// `armature render --animation A --time T` (the camera frames the whole clip).
    ///
    /// `camera`: a scene camera by index (hierarchy order) or name; default a camera
    /// framing the whole scene from `orbit` = (yaw, pitch) in degrees (default 35, 25).
    /// `background`: "#RRGGBB" or (r, g, b). A URDF robot or MJCF model is drawn upright (y-up), as the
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
fn upright<T>(state: &mut State, f: impl FnOnce(&mut State) -> T) -> T {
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

/// Writes the scene (current pose, animations) to `path` as `armature convert` writes
/// (the loader's [`save`](armature::loader::save())): glTF (`.gltf` + `.bin`, `.glb`; a URDF
/// robot turned upright, as glTF is y-up) or RON (`.ron`; mesh files referred to by
/// relative path or copied beside it, a glTF input's meshes referred to in it).
fn save_to(state: &mut State, path: &Path) -> Result<Vec<String>, SaveError> {
    let format = loader::save::output_format(path)?;
    let input = PathBuf::from(&state.file);
    let write = |s: &mut State| {
        let out = loader::save(&mut s.loaded, Some(&input), path, &SaveOptions::default());
        s.update();
        out
    };
    if matches!(state.loaded.format, Format::Urdf | Format::Mjcf)
        && matches!(format, Format::Gltf | Format::Glb)
    {
        upright(state, write)
    } else {
        write(state)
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
        let state = &mut self.state;
        py.detach(|| save_to(state, &path)).map_err(|e| match e {
            SaveError::NoExtension(_) | SaveError::Urdf | SaveError::Unsupported(_) => {
                value_error(e)
            }
            e => PyOSError::new_err(e.to_string()),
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
