//! `armature view [FILE] [--animation A]`: a window with the scene, turned by a virtual
//! trackball, playing the file's animations.
//!
//! The keys and gestures are listed in [`AFTER_HELP`] (`view --help`); what
//! they do, the animation clock and the flick spin live in [`controls`], which needs no
//! window. This module feeds it winit's events and a clock, and draws.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use armature_loader::ClipSet;
use armature_loader::link_geometry::{self, GeometryToggle};
use armature_math::trackball::Trackball;
use armature_render::{Gpu, OrbitController, Renderer, RendererOptions, ShadingMode, scene_bounds};
use armature_scenegraph::{Aabb, Scene};
use glam::Vec2;
use winit::application::ApplicationHandler;
use winit::dpi::{LogicalSize, PhysicalSize};
use winit::event::{ElementState, KeyEvent, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key, ModifiersState, NamedKey};
use winit::window::{Window, WindowId};

use super::CliError;
use super::render::output::{Format, PendingFile, write_still};
use armature_kinematics::joint_control::{JointControl, JointKey};

pub mod controls;

use armature_math::flick::Flick;
use controls::{Action, Playback, Screenshots};

/// `armature view --help` after the options: every key (the window-free keys of
/// [`controls`], then the joint keys of [`JOINT_KEYS`] that line leaves out), then
/// examples.
pub const AFTER_HELP: &str = concat!(
    controls::keys_help!(),
    "
  =                      as + (the same key without shift)
  left click             print what is under the pointer (node, triangle, point)",
    "

Examples:
  armature view                                the built-in robot scene
  armature view model.glb --size 1600x900
  armature view Fox.glb --animation Walk       start with the clip named Walk
  armature view model.glb --screenshot shot.png  P: shot-1.png, shot-2.png, ...; close: shot.png
  armature view model.glb --camera 0           start from the file's first camera
  armature view robot.urdf --view front --ortho --axes --grid"
);

/// Arguments of `armature view`.
#[derive(clap::Args)]
pub struct Args {
    /// The scene file (.gltf, .glb, .ron, .urdf, or a mesh file: .stl, .obj, .dae); without one, the built-in robot scene.
    pub file: Option<PathBuf>,
    /// Initial window size, WIDTHxHEIGHT (logical pixels).
    #[arg(long, default_value = "1024x768", value_parser = super::render::parse_size)]
    pub size: (u32, u32),
    /// Close after this many frames (for scripted checks and screenshots).
    #[arg(long, hide = true)]
    pub frames: Option<u64>,
    /// Save the view to this PNG when the window closes; each P press saves a new
    /// numbered file beside it (shot.png: shot-1.png, shot-2.png, ...).
    #[arg(long, value_name = "FILE")]
    pub screenshot: Option<PathBuf>,
    /// Start from the scene's camera with this name or index (hierarchy order) instead of
    /// a view framing the whole scene (R returns to it).
    #[arg(long)]
    pub camera: Option<armature_render::CameraSelector>,
    /// Start from one side of the model, in its own frame: front, back, left, right,
    /// top, bottom or iso (robots: x forward, z up; glTF: front +Z, up +Y).
    #[arg(long, value_name = "SIDE", conflicts_with = "camera")]
    pub view: Option<armature_render::views::NamedView>,
    /// An orthographic projection (no perspective).
    #[arg(long)]
    pub ortho: bool,
    /// Draw each link's / node's frame as red (x), green (y) and blue (z) axes.
    #[arg(long)]
    pub axes: bool,
    /// Draw a ground grid under the model.
    #[arg(long)]
    pub grid: bool,
    /// Draw the model's shadow (cast by the key light, or the file's first directional
    /// light; add --floor when the file has no floor to catch it).
    #[arg(long)]
    pub shadow: bool,
    /// Put a grey floor under the model (touching its lowest point, six times its size).
    #[arg(long)]
    pub floor: bool,
    /// Start with this animation: a non-negative integer is an animation index, anything
    /// else the name of the first animation so named (default: the first).
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub animation: Option<String>,
    /// Joint positions to start from, as a JSON object of joint name → position (as for
    /// `inspect`). Tab / Shift-Tab select a joint, Up / Down (or + / -) move it within
    /// its limits; the title bar shows it. Mimic joints follow.
    #[arg(long, value_name = "JSON")]
    pub joints: Option<String>,
    /// `--package NAME=DIR`, `--allow-outside-root`, `--scene N|NAME`, `--quiet`.
    #[command(flatten)]
    pub load: super::load_args::LoadArgs,
}

/// The file's clips ([`ClipSet`]); the playback says which is shown.
struct Animation {
    clips: ClipSet,
    playback: Playback,
}

impl Animation {
    /// Every clip of `loaded`, starting with the one `selector` names; `None` without clips.
    fn new(
        loaded: &armature_loader::Loaded,
        selector: Option<&str>,
    ) -> Result<Option<Self>, CliError> {
        let start = match selector {
            Some(s) => super::inspect::choose(loaded, s)?,
            None if loaded.animations.is_empty() => return Ok(None),
            None => 0,
        };
        // The clock is the Playback's: clips are sought, played once.
        let clips = ClipSet::new(loaded).map_err(super::inspect::flag_error)?;
        let playback = Playback::new(clips.durations(), start);
        Ok(Some(Animation { clips, playback }))
    }

    /// Poses `scene` at the playback's clip and time, and propagates it.
    fn pose(&mut self, scene: &mut Scene) -> Result<(), CliError> {
        match self.playback.current() {
            Some(current) => Ok(self.clips.pose(scene, current, self.playback.time())?),
            None => Ok(()),
        }
    }

    /// The window title's part: which clip, and whether it is paused.
    fn status(&self) -> String {
        let Some(current) = self.playback.current() else {
            return String::new();
        };
        let paused = self.playback.is_paused().then_some(" (paused)");
        format!(" — {}{}", self.clips.label(current), paused.unwrap_or(""))
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Drag {
    Orbit,
    Pan,
}

struct Surface {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    renderer: Renderer,
}

struct Viewer {
    scene: Scene,
    /// The robot's joints the keyboard moves (`None`: no movable joint).
    joints: Option<JointControl>,
    /// C's visual / collision / both switch (`None`: not a URDF robot).
    geometry: Option<GeometryToggle>,
    animation: Option<Animation>,
    flick: Flick,
    clock: Instant,
    last_frame: Option<f64>,
    title: String,
    size: (u32, u32),
    controller: Option<OrbitController>,
    bounds: Aabb,
    state: Option<Surface>,
    drag: Option<(Drag, Vec2)>,
    cursor: Vec2,
    modifiers: ModifiersState,
    frames: u64,
    max_frames: Option<u64>,
    screenshots: Screenshots,
    /// The scene camera to start from (`--camera`, or the camera rule's choice).
    start_camera: Option<armature_render::RenderCamera>,
    /// Else the rotation to frame the model from (`--view`, or the default orbit).
    start_rotation: glam::Quat,
    ortho: bool,
    /// Where the left button went down, to tell a click (a pick) from a drag.
    press: Option<Vec2>,
    shadows: bool,
    /// What the renderer said it cannot draw right, printed once each (empty with
    /// `--quiet`: nothing is collected).
    warned: Vec<String>,
    quiet: bool,
    error: Option<CliError>,
}

impl Viewer {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: impl Into<CliError>) {
        self.error = Some(e.into());
        event_loop.exit();
    }

    /// Closes the window, saving the view first when `--screenshot` asks.
    fn close(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(path) = self.screenshots.on_close().map(PathBuf::from)
            && let Err(e) = self.save(&path)
        {
            self.fail(event_loop, e);
            return;
        }
        event_loop.exit();
    }

    /// Draws the current view into an image of the window's size and writes it as PNG.
    fn save(&mut self, path: &std::path::Path) -> Result<(), CliError> {
        let (Some(s), Some(c)) = (self.state.as_mut(), self.controller.as_ref()) else {
            return Ok(());
        };
        let texture = s.gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("armature screenshot"),
            size: wgpu::Extent3d {
                width: s.config.width.max(1),
                height: s.config.height.max(1),
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: s.config.format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        s.renderer.render(&self.scene, &c.camera(), &view)?;
        save_frame(&s.gpu, &texture, path)
    }

    fn request_redraw(&self) {
        if let Some(s) = self.state.as_ref() {
            s.window.request_redraw();
        }
    }

    /// Seconds since the viewer started.
    fn now(&self) -> f64 {
        self.clock.elapsed().as_secs_f64()
    }

    fn window_title(&self) -> String {
        let status = self
            .animation
            .as_ref()
            .map(Animation::status)
            .unwrap_or_default();
        let joint = self
            .joints
            .as_ref()
            .map(|j| format!(" — {}", j.readout(&self.scene)))
            .unwrap_or_default();
        let shown = self.geometry.as_ref().map(GeometryToggle::status);
        format!("{}{status}{joint}{}", self.title, shown.unwrap_or_default())
    }

    /// Shows [`Viewer::window_title`] in the title bar.
    fn retitle(&self) {
        if let Some(s) = self.state.as_ref() {
            s.window.set_title(&self.window_title());
        }
    }

    /// Moves the animation clock and the flick spin to now and poses the scene; `true`
    /// when something keeps moving (the next frame should follow at once).
    fn step_time(&mut self) -> Result<bool, CliError> {
        let now = self.now();
        let dt = self.last_frame.map_or(0.0, |t| (now - t) as f32);
        self.last_frame = Some(now);
        if let (Some(q), Some(c)) = (self.flick.advance(dt), self.controller.as_mut()) {
            c.rotation = controls::turn(c.rotation, q);
        }
        let mut moving = self.flick.is_spinning();
        if let Some(g) = self.geometry.as_mut() {
            moving |= g.is_loading();
            if let Some(t) = g.poll(&mut self.scene) {
                println!("{t}");
                self.retitle();
            }
        }
        if let Some(a) = self.animation.as_mut() {
            a.playback.advance(dt);
            a.pose(&mut self.scene)?;
            moving |= a.playback.is_playing();
        }
        Ok(moving)
    }

    /// Does what a key press asks; `false` to close.
    fn act(&mut self, action: Action) -> bool {
        if let Some(a) = self.animation.as_mut()
            && a.playback.handle(action)
        {
            self.retitle();
            return true;
        }
        match action {
            Action::Quit => return false,
            Action::ResetView => {
                self.flick.stop();
                if let Some(c) = self.controller.as_mut() {
                    c.reset();
                }
            }
            Action::LockAxis(axis) => self.flick.hold_axis(axis),
            Action::Screenshot => match self.screenshots.on_press(|p| p.exists()) {
                Some(path) => {
                    if let Err(e) = self.save(&path) {
                        eprintln!("error: {e}");
                    }
                }
                None => eprintln!("start with --screenshot FILE to save screenshots with P"),
            },
            Action::ToggleGeometry => {
                let said = self.geometry.as_mut().map(|g| g.press(&mut self.scene));
                println!(
                    "{}",
                    said.map_or(link_geometry::NOT_A_ROBOT.into(), |t| t.to_string())
                );
                self.retitle();
            }
            Action::ToggleNormals | Action::ToggleWireframe => {
                if let Some(s) = self.state.as_mut() {
                    toggle_shading(&mut s.renderer, action == Action::ToggleWireframe);
                }
            }
            // Playback keys without an animation do nothing.
            _ => {}
        }
        true
    }

    /// Prints what is under the pointer ([`Scene::pick`]).
    fn pick(&self) {
        let (Some(s), Some(c)) = (self.state.as_ref(), self.controller.as_ref()) else {
            return;
        };
        let ray = c.camera().pixel_ray(
            self.cursor.x,
            self.cursor.y,
            s.config.width,
            s.config.height,
        );
        match ray.map(|r| self.scene.pick(&r)) {
            Some(Ok(Some(hit))) => println!("{}", describe_hit(&self.scene, &hit)),
            Some(Ok(None)) | None => println!("picked nothing"),
            Some(Err(e)) => eprintln!("error: cannot pick: {e}"),
        }
    }

    /// Orbits from `last` to `p` (window pixels), locked to the held axis if any.
    fn orbit(&mut self, last: Vec2, p: Vec2) {
        let Some(c) = self.controller.as_mut() else {
            return;
        };
        let Ok(ball) = Trackball::new(c.window.x, c.window.y) else {
            return;
        };
        if let Ok(drag) = ball.with_lock(self.flick.lock()).drag(last, p) {
            c.rotation = controls::turn(c.rotation, drag.rotation);
            let now = self.now();
            self.flick.drag(drag.rotation, now);
        }
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), CliError> {
        let attrs = Window::default_attributes()
            .with_title(self.window_title())
            .with_inner_size(LogicalSize::new(self.size.0, self.size.1));
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|e| format!("cannot open a window: {}", winit_reason(&e)))?,
        );
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle(
            Box::new(event_loop.owned_display_handle()),
        ));
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| format!("cannot draw into the window: {e}"))?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            compatible_surface: Some(&surface),
            ..Default::default()
        }))
        .map_err(|_| armature_render::RenderError::NoAdapter {
            backends: "all, able to present to this window".into(),
            found: String::new(),
        })?;
        let (device, queue) = armature_render::gpu::open_device(&adapter)?;
        let PhysicalSize { width, height } = window.inner_size();
        let caps = surface.get_capabilities(&adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or("the window's surface offers no formats")?;
        let mut config = surface
            .get_default_config(&adapter, width.max(1), height.max(1))
            .ok_or("the window's surface is not supported by the adapter")?;
        config.format = format;
        config.usage |= wgpu::TextureUsages::COPY_SRC;
        config.usage &= caps.usages;
        surface.configure(&device, &config);
        let renderer = Renderer::with_options(
            &device,
            &queue,
            format,
            RendererOptions {
                samples: 4,
                shadows: self.shadows,
                ..Default::default()
            },
        )?;
        if let (None, Some(cam)) = (self.controller.as_ref(), self.start_camera.as_ref()) {
            self.controller = Some(
                OrbitController::from_camera(cam, &self.bounds, width, height)
                    .with_ortho(self.ortho),
            );
        }
        if self.controller.is_none() {
            self.controller = Some(
                OrbitController::framing_rotation(
                    &self.bounds,
                    self.start_rotation,
                    armature_render::camera::DEFAULT_YFOV,
                    width,
                    height,
                )
                .with_ortho(self.ortho),
            );
        }
        eprintln!(
            "viewing on {} ({})",
            adapter.get_info().name,
            adapter.get_info().backend
        );
        self.state = Some(Surface {
            window,
            surface,
            config,
            gpu: Gpu {
                instance,
                adapter,
                device,
                queue,
            },
            renderer,
        });
        Ok(())
    }

    fn redraw(&mut self) -> Result<(), CliError> {
        let (Some(s), Some(c)) = (self.state.as_mut(), self.controller.as_ref()) else {
            return Ok(());
        };
        let frame = match s.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f)
            | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                s.surface.configure(&s.gpu.device, &s.config);
                s.window.request_redraw();
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                return Err(
                    "the window's surface refused the next frame (a validation error)".into(),
                );
            }
        };
        let view = frame
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let stats = s.renderer.render(&self.scene, &c.camera(), &view)?;
        if !self.quiet {
            for w in stats.warnings {
                if !self.warned.contains(&w) {
                    eprintln!("warning: {w}");
                    self.warned.push(w);
                }
            }
        }
        self.frames += 1;
        s.gpu.queue.present(frame);
        Ok(())
    }
}

/// A winit error's reason without the source location winit puts in front of OS errors
/// (`os error at /path/to/winit/src/…/mod.rs:765: <reason>`).
fn winit_reason(e: &dyn std::fmt::Display) -> String {
    let text = e.to_string();
    match text.find("os error at ") {
        Some(at) => {
            let rest = &text[at + "os error at ".len()..];
            // The location ends with `:<line>: `.
            match rest.find(": ") {
                Some(end) => format!("{}{}", &text[..at], &rest[end + 2..]),
                None => text,
            }
        }
        None => text,
    }
}

/// Copies a presented texture back (the render crate's readback) and writes it as PNG.
fn save_frame(gpu: &Gpu, texture: &wgpu::Texture, path: &std::path::Path) -> Result<(), CliError> {
    let mut img = armature_render::readback::read_texture(&gpu.device, &gpu.queue, texture)?;
    // A window is opaque whatever alpha the frame holds.
    for p in img.pixels_mut() {
        p.0[3] = 255;
    }
    // As `render` writes: the format by extension (JPEG without alpha), into a temporary
    // file renamed onto `path` when whole, so a failure leaves no file behind.
    let format = Format::from_path(path)?;
    let mut file = PendingFile::create(path)?;
    write_still(&mut file, format, &img)?;
    file.commit()?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

impl Viewer {
    /// A mouse button: starts or ends an orbit or pan drag (a flick on release), and a
    /// left click that did not move picks.
    fn mouse_input(&mut self, state: ElementState, button: MouseButton) {
        let mode = match button {
            MouseButton::Left if self.modifiers.shift_key() => Some(Drag::Pan),
            MouseButton::Left => Some(Drag::Orbit),
            MouseButton::Right | MouseButton::Middle => Some(Drag::Pan),
            _ => None,
        };
        let now = self.now();
        // A left press and release without moving (a click) picks.
        let left = button == MouseButton::Left;
        if left && state == ElementState::Pressed {
            self.press = Some(self.cursor);
        } else if left
            && self
                .press
                .take()
                .is_some_and(|p| p.distance(self.cursor) < 4.0)
        {
            self.pick();
        }
        if let (Some((Drag::Orbit, _)), ElementState::Released) = (self.drag, state) {
            self.flick.release(now);
            self.request_redraw();
        }
        self.drag = match (state, mode) {
            (ElementState::Pressed, Some(m)) => {
                if m == Drag::Orbit {
                    self.flick.press(now);
                }
                Some((m, self.cursor))
            }
            _ => None,
        };
    }
}

impl ApplicationHandler for Viewer {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_none()
            && let Err(e) = self.open(event_loop)
        {
            self.fail(event_loop, e);
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if self.state.is_none() {
            return;
        }
        match event {
            WindowEvent::CloseRequested => self.close(event_loop),
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                let Some(s) = self.state.as_mut() else { return };
                s.config.width = size.width;
                s.config.height = size.height;
                s.surface.configure(&s.gpu.device, &s.config);
                if let Some(c) = self.controller.as_mut() {
                    c.resize(size.width, size.height);
                }
                s.window.request_redraw();
            }
            WindowEvent::ModifiersChanged(m) => self.modifiers = m.state(),
            WindowEvent::CursorMoved { position, .. } => {
                let p = Vec2::new(position.x as f32, position.y as f32);
                self.cursor = p;
                if let Some((mode, last)) = self.drag {
                    match mode {
                        Drag::Orbit => self.orbit(last, p),
                        Drag::Pan => {
                            if let Some(c) = self.controller.as_mut() {
                                c.pan(last, p);
                            }
                        }
                    }
                    self.drag = Some((mode, p));
                    self.request_redraw();
                }
            }
            WindowEvent::MouseInput { state, button, .. } => self.mouse_input(state, button),
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                if let Some(c) = self.controller.as_mut() {
                    c.zoom(steps);
                }
                self.request_redraw();
            }
            WindowEvent::KeyboardInput {
                event: KeyEvent {
                    logical_key, state, ..
                },
                ..
            } => {
                if let (ElementState::Pressed, Some(j), Some(k)) = (
                    state,
                    self.joints.as_mut(),
                    joint_key_of(&logical_key, self.modifiers.shift_key()),
                ) {
                    if let Err(e) = j.press(&mut self.scene, k) {
                        self.fail(event_loop, e);
                        return;
                    }
                    self.retitle();
                    self.request_redraw();
                    return;
                }
                let Some(key) = key_of(&logical_key) else {
                    return;
                };
                let action = controls::action(key);
                match (state, action) {
                    (ElementState::Pressed, Some(a)) if !self.act(a) => {
                        self.close(event_loop);
                        return;
                    }
                    (ElementState::Released, Some(Action::LockAxis(axis))) => {
                        self.flick.release_axis(axis);
                    }
                    _ => {}
                }
                self.request_redraw();
            }
            WindowEvent::RedrawRequested => {
                let moving = match self.step_time().and_then(|m| self.redraw().map(|()| m)) {
                    Ok(m) => m,
                    Err(e) => {
                        self.fail(event_loop, e);
                        return;
                    }
                };
                if self.max_frames.is_some_and(|m| self.frames >= m) {
                    self.close(event_loop);
                } else if moving || self.max_frames.is_some() {
                    self.request_redraw();
                }
            }
            _ => {}
        }
    }
}

/// The viewer's key for a winit key, if it is one the viewer knows.
fn key_of(key: &Key) -> Option<controls::Key> {
    match key.as_ref() {
        Key::Named(NamedKey::Escape) => Some(controls::Key::Escape),
        Key::Named(NamedKey::Space) => Some(controls::Key::Space),
        Key::Character(" ") => Some(controls::Key::Space),
        Key::Character(c) => {
            let mut chars = c.chars();
            match (chars.next(), chars.next()) {
                (Some(ch), None) => Some(controls::Key::Char(ch)),
                _ => None,
            }
        }
        _ => None,
    }
}

/// A key as winit reports it, in [`JOINT_KEYS`].
#[derive(Clone, Copy, Debug)]
enum Press {
    /// A named key (Tab, the arrows).
    Named(NamedKey),
    /// A key that types this text.
    Character(&'static str),
}

/// Every joint key: the key, whether Shift must be held (`Some(true)`), must not be
/// (`Some(false)`) or does not matter (`None`), what it does, and its name in
/// [`AFTER_HELP`] (a test checks that the help lists each).
const JOINT_KEYS: [(Press, Option<bool>, JointKey, &str); 7] = [
    (
        Press::Named(NamedKey::Tab),
        Some(true),
        JointKey::Previous,
        "shift + Tab",
    ),
    (
        Press::Named(NamedKey::Tab),
        Some(false),
        JointKey::Next,
        "Tab",
    ),
    (
        Press::Named(NamedKey::ArrowUp),
        None,
        JointKey::Increase,
        "Up",
    ),
    (Press::Character("+"), None, JointKey::Increase, "+"),
    // `+` without Shift on most layouts.
    (Press::Character("="), None, JointKey::Increase, "="),
    (
        Press::Named(NamedKey::ArrowDown),
        None,
        JointKey::Decrease,
        "Down",
    ),
    (Press::Character("-"), None, JointKey::Decrease, "-"),
];

/// The joint key for a winit key (see [`JOINT_KEYS`]).
fn joint_key_of(key: &Key, shift: bool) -> Option<JointKey> {
    let key = key.as_ref();
    JOINT_KEYS
        .iter()
        .find(|(press, needs_shift, _, _)| {
            let same = match (*press, &key) {
                (Press::Named(a), Key::Named(b)) => a == *b,
                (Press::Character(a), Key::Character(b)) => a == *b,
                _ => false,
            };
            same && needs_shift.is_none_or(|s| s == shift)
        })
        .map(|&(_, _, action, _)| action)
}

/// One line saying what a click hit: the node (by name, else its place in the
/// hierarchy), the primitive and triangle, the point, the normal and the distance.
fn describe_hit(scene: &Scene, hit: &armature_scenegraph::pick::Hit) -> String {
    let node = match scene.name(hit.node).ok().flatten() {
        Some(n) => format!("{n:?}"),
        None => format!("node {:?}", hit.node),
    };
    let [x, y, z] = hit.point.to_array();
    let [nx, ny, nz] = hit.normal.to_array();
    format!(
        "picked {node}: primitive {}, triangle {}, at ({x:.4}, {y:.4}, {z:.4}), normal ({nx:.3}, {ny:.3}, {nz:.3}), {:.4} from the eye",
        hit.primitive, hit.triangle, hit.distance
    )
}

/// Lit ↔ normals, or lit ↔ wireframe.
fn toggle_shading(renderer: &mut Renderer, wireframe: bool) {
    let mode = if wireframe {
        if !renderer.supports_wireframe() {
            eprintln!("wireframe needs the POLYGON_MODE_LINE feature, which this GPU lacks");
        }
        ShadingMode::Wireframe
    } else {
        ShadingMode::Normals
    };
    let next = if renderer.options().shading == mode {
        ShadingMode::Lit
    } else {
        mode
    };
    renderer.set_shading(next);
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    // The screenshot's format and folder are checked before anything is loaded or a
    // window opens, as `render` checks its output.
    if let Some(path) = &args.screenshot {
        Format::from_path(path)?;
        drop(PendingFile::create(path)?);
    }
    let mut report = super::report::Report::new(false, args.load.quiet);
    let (mut loaded, centred) = super::render::load_with(
        args.file.as_deref(),
        &args.load,
        args.joints.as_deref(),
        &mut report,
    )?;
    report.warn_all(
        centred
            .iter()
            .map(|j| format!("{j}: its limits exclude 0 (mid-range)")),
    );
    let mut animation = Animation::new(&loaded, args.animation.as_deref())?;
    if let Some(a) = animation.as_mut() {
        a.pose(&mut loaded.scene)?;
    }
    let view = armature_render::views::ViewOptions {
        view: args.view,
        frame: armature::still::model_frame(loaded.format),
        ..Default::default()
    };
    let geometry = (args.file.as_deref())
        .and_then(|f| GeometryToggle::new(&loaded, f, &args.load.options(true)));
    let mut scene = loaded.scene;
    let model_bounds = scene_bounds(&scene);
    if let Some(model) = &model_bounds {
        // After the camera's box is taken: the view frames the model, not the helpers.
        let extras = armature_render::overlay::Extras {
            floor: args.floor,
            axes: args.axes,
            grid: args.grid,
        };
        drop(armature_render::overlay::add_helpers(
            &mut scene, model, extras,
        )?);
    }
    let file_camera = args.camera.clone().or_else(|| {
        (args.view.is_none() && !args.ortho)
            .then(|| armature_render::camera::default_scene_camera(&scene))
            .flatten()
    });
    let start_camera = match file_camera {
        Some(which) => Some(armature_render::RenderCamera::from_scene(&scene, &which)?),
        None => None,
    };
    let bounds = model_bounds.unwrap_or(Aabb {
        min: glam::Vec3::splat(-1.0),
        max: glam::Vec3::splat(1.0),
    });
    let title = match &args.file {
        Some(f) => format!("armature view: {}", f.display()),
        None => "armature view: built-in robot".to_owned(),
    };
    let event_loop = EventLoop::new().map_err(|e| {
        format!(
            "cannot open a window (is a display available?): {}",
            winit_reason(&e)
        )
    })?;
    let mut viewer = Viewer {
        joints: JointControl::new(&scene),
        geometry,
        scene,
        animation,
        flick: Flick::default(),
        clock: Instant::now(),
        last_frame: None,
        title,
        size: args.size,
        controller: None,
        bounds,
        state: None,
        drag: None,
        cursor: Vec2::ZERO,
        modifiers: ModifiersState::default(),
        frames: 0,
        max_frames: args.frames,
        screenshots: Screenshots::new(args.screenshot),
        start_camera,
        start_rotation: view.rotation(),
        ortho: args.ortho,
        press: None,
        shadows: args.shadow,
        warned: Vec::new(),
        quiet: args.load.quiet,
        error: None,
    };
    event_loop
        .run_app(&mut viewer)
        .map_err(|e| format!("the window's event loop failed: {e}"))?;
    // Drop the surface before the window (and both before returning) for a clean close.
    viewer.state = None;
    match viewer.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn winit_reasons_lose_their_source_location() {
        let e = "os error at /root/.cargo/registry/src/x/winit-0.30.13/src/platform_impl/linux/mod.rs:765: neither WAYLAND_DISPLAY nor DISPLAY is set";
        assert_eq!(
            super::winit_reason(&e),
            "neither WAYLAND_DISPLAY nor DISPLAY is set"
        );
        assert_eq!(super::winit_reason(&"no location"), "no location");
    }

    use super::*;
    use armature_animation::{Channel, Clip, Interpolation, Property, Sampler};
    use glam::Vec3;

    /// The built-in robot with two clips moving its hand: "up" to (0, 2, 0) and "side"
    /// to (3, 0, 0) over 1 s from where it rests.
    fn robot_with_clips() -> (armature_loader::Loaded, armature_scenegraph::NodeId, Vec3) {
        let mut loaded = super::super::render::load_with(
            None,
            &super::super::load_args::LoadArgs::default(),
            None,
            &mut super::super::report::Report::new(false, true),
        )
        .unwrap()
        .0;
        let hand = loaded.scene.find_by_name("hand").unwrap();
        let rest = loaded.scene.local(hand).unwrap().translation();
        let clip = |name: &str, to: Vec3| {
            let s =
                Sampler::vec3(Interpolation::Linear, vec![0.0, 1.0], &[rest, rest + to]).unwrap();
            Clip::new(
                name,
                vec![Channel::new(hand, Property::Translation, s).unwrap()],
            )
            .unwrap()
        };
        loaded.animations = vec![
            clip("up", Vec3::new(0.0, 2.0, 0.0)),
            clip("side", Vec3::new(3.0, 0.0, 0.0)),
        ];
        (loaded, hand, rest)
    }

    /// The keys named in the keys column of a help line: `Up or +, Down or -` names
    /// `Up`, `+`, `Down` and `-`; `Tab and shift + Tab` names `Tab` and `shift + Tab`;
    /// `hold X, Y or Z` names `X`, `Y` and `Z`.
    fn help_keys(help: &str) -> Vec<String> {
        let mut keys = Vec::new();
        for line in help.lines() {
            let column = line.trim_start().split("  ").next().unwrap_or("");
            for a in column.split(" and ") {
                for b in a.split(", ") {
                    for c in b.split(" or ") {
                        keys.push(c.trim_start_matches("hold ").to_owned());
                    }
                }
            }
        }
        keys
    }

    #[test]
    fn the_help_lists_every_key_the_viewer_handles() {
        let listed = help_keys(AFTER_HELP);
        let mut count = 0;
        for (press, shift, action, label) in JOINT_KEYS {
            assert!(
                listed.iter().any(|k| k == label),
                "{label} is not in the help"
            );
            // The table is what the viewer reads.
            let key = match press {
                Press::Named(n) => Key::Named(n),
                Press::Character(c) => Key::Character(c.into()),
            };
            assert_eq!(
                joint_key_of(&key, shift.unwrap_or(false)),
                Some(action),
                "{label}"
            );
            count += 1;
        }
        assert_eq!(count, 7);
        assert_eq!(
            joint_key_of(&Key::Character("=".into()), false),
            Some(JointKey::Increase)
        );
        assert_eq!(joint_key_of(&Key::Character("a".into()), false), None);
        // And the keys of `controls::action`, through `key_of`, as a window delivers them.
        let window_keys = (' '..='~')
            .map(|c| Key::Character(c.to_string().into()))
            .chain([Key::Named(NamedKey::Escape), Key::Named(NamedKey::Space)]);
        for key in window_keys {
            let Some(k) = key_of(&key) else { continue };
            if controls::action(k).is_none() {
                continue;
            }
            let label = match k {
                controls::Key::Space => "space".to_owned(),
                controls::Key::Escape => "Esc".to_owned(),
                controls::Key::Char(c) => c.to_ascii_uppercase().to_string(),
            };
            assert!(
                listed.contains(&label),
                "{key:?} ({label}) is not in the help"
            );
            count += 1;
        }
        // q r n w p c [ ] , . x y z and their upper case, space twice (" " and Space), Esc.
        assert_eq!(count, 7 + 13 + 9 + 2 + 1);
    }

    #[test]
    fn a_click_through_the_middle_of_the_view_names_what_it_hits() {
        let scene = armature::builtin::robot_scene();
        let bounds = scene_bounds(&scene).unwrap();
        let c = OrbitController::framing(&bounds, 0.0, 0.0, 0.8, 200, 100);
        let ray = c.camera().pixel_ray(100.0, 50.0, 200, 100).unwrap();
        let hit = scene.pick(&ray).unwrap().unwrap();
        let line = describe_hit(&scene, &hit);
        let name = scene.name(hit.node).unwrap().unwrap();
        assert!(
            line.starts_with(&format!("picked {name:?}: primitive 0, triangle ")),
            "{line}"
        );
        assert!(line.ends_with("from the eye"), "{line}");
    }

    #[test]
    fn the_viewer_poses_only_the_current_clip_and_follows_switches() {
        let (mut loaded, hand, rest) = robot_with_clips();
        let mut a = Animation::new(&loaded, Some("side")).unwrap().unwrap();
        assert_eq!(a.playback.current(), Some(1));
        a.playback.advance(0.5);
        a.pose(&mut loaded.scene).unwrap();
        let at = |scene: &Scene| scene.local(hand).unwrap().translation();
        assert!(at(&loaded.scene).abs_diff_eq(rest + Vec3::new(1.5, 0.0, 0.0), 1e-5));
        assert_eq!(a.status(), " — animation 1 \"side\"");
        // Back to "up" from its start, then half a second on: only "up" moves the hand.
        a.playback.handle(Action::PreviousClip);
        a.playback.advance(0.5);
        a.pose(&mut loaded.scene).unwrap();
        assert!(at(&loaded.scene).abs_diff_eq(rest + Vec3::new(0.0, 1.0, 0.0), 1e-5));
        a.playback.handle(Action::TogglePause);
        a.playback.advance(0.25);
        a.playback.handle(Action::StepForward);
        a.pose(&mut loaded.scene).unwrap();
        let t = 0.5 + controls::FRAME_STEP;
        assert!(at(&loaded.scene).abs_diff_eq(rest + Vec3::new(0.0, 2.0 * t, 0.0), 1e-5));
        assert_eq!(a.status(), " — animation 0 \"up\" (paused)");
        // An unknown clip is the one-line error of `inspect --animation`; no clips, no
        // animation.
        let e = Animation::new(&loaded, Some("wave"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("no animation has that name"), "{e}");
        loaded.animations.clear();
        assert!(Animation::new(&loaded, None).unwrap().is_none());
    }
}
