//! `armature view [FILE]`: a window with the scene, turned by a virtual trackball.
//!
//! Left drag: orbit. Right drag, middle drag or shift + left drag: pan. Wheel: zoom.
//! `R`: reset the view. `N`: normals view. `W`: wireframe (where the GPU supports it).
//! `Esc` or `Q`: close.

use std::path::PathBuf;
use std::sync::Arc;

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

/// Arguments of `armature view`.
#[derive(clap::Args)]
pub struct Args {
    /// The scene file (.gltf, .glb, .ron, .urdf); without one, the built-in robot scene.
    pub file: Option<PathBuf>,
    /// Initial window size, WIDTHxHEIGHT (logical pixels).
    #[arg(long, default_value = "1024x768", value_parser = super::render::parse_size)]
    pub size: (u32, u32),
    /// Close after this many frames (for scripted checks and screenshots).
    #[arg(long, hide = true)]
    pub frames: Option<u64>,
    /// Save the last frame drawn to this PNG when the window closes.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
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
    screenshot: Option<PathBuf>,
    error: Option<CliError>,
}

impl Viewer {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: impl Into<CliError>) {
        self.error = Some(e.into());
        event_loop.exit();
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), CliError> {
        let attrs = Window::default_attributes()
            .with_title(&self.title)
            .with_inner_size(LogicalSize::new(self.size.0, self.size.1));
        let window = Arc::new(event_loop.create_window(attrs)?);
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
                ..Default::default()
            },
        )?;
        if self.controller.is_none() {
            let (yaw, pitch) = armature_render::camera::DEFAULT_ORBIT;
            self.controller = Some(OrbitController::framing(
                &self.bounds,
                yaw.to_radians(),
                pitch.to_radians(),
                armature_render::camera::DEFAULT_YFOV,
                width,
                height,
            ));
        }
        eprintln!(
            "viewing on {} ({:?})",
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
            other => return Err(format!("the window's surface failed: {other:?}").into()),
        };
        let view = frame
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        s.renderer.render(&self.scene, &c.camera(), &view)?;
        self.frames += 1;
        let last = self.max_frames.is_some_and(|m| self.frames >= m);
        if last {
            if let Some(path) = &self.screenshot {
                save_frame(&s.gpu, &frame.texture, path)?;
            }
        }
        s.gpu.queue.present(frame);
        Ok(())
    }
}

/// Copies a presented texture back (the render crate's readback) and writes it as PNG.
fn save_frame(gpu: &Gpu, texture: &wgpu::Texture, path: &std::path::Path) -> Result<(), CliError> {
    let mut img = armature_render::readback::read_texture(&gpu.device, &gpu.queue, texture)?;
    // A window is opaque whatever alpha the frame holds.
    for p in img.pixels_mut() {
        p.0[3] = 255;
    }
    img.save(path)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

impl ApplicationHandler for Viewer {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_none() {
            if let Err(e) = self.open(event_loop) {
                self.fail(event_loop, e);
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(s) = self.state.as_mut() else { return };
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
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
                if let (Some((mode, last)), Some(c)) = (self.drag, self.controller.as_mut()) {
                    match mode {
                        Drag::Orbit => c.orbit(last, p),
                        Drag::Pan => c.pan(last, p),
                    }
                    self.drag = Some((mode, p));
                    s.window.request_redraw();
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                let mode = match button {
                    MouseButton::Left if self.modifiers.shift_key() => Some(Drag::Pan),
                    MouseButton::Left => Some(Drag::Orbit),
                    MouseButton::Right | MouseButton::Middle => Some(Drag::Pan),
                    _ => None,
                };
                self.drag = match (state, mode) {
                    (ElementState::Pressed, Some(m)) => Some((m, self.cursor)),
                    _ => None,
                };
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                if let Some(c) = self.controller.as_mut() {
                    c.zoom(steps);
                }
                s.window.request_redraw();
            }
            WindowEvent::KeyboardInput {
                event:
                    KeyEvent {
                        logical_key,
                        state: ElementState::Pressed,
                        ..
                    },
                ..
            } => {
                match logical_key.as_ref() {
                    Key::Named(NamedKey::Escape) => event_loop.exit(),
                    Key::Character(c) => match c.to_ascii_lowercase().as_str() {
                        "q" => event_loop.exit(),
                        "r" => {
                            if let Some(c) = self.controller.as_mut() {
                                c.reset();
                            }
                        }
                        "n" => {
                            let next = match s.renderer.options().shading {
                                ShadingMode::Normals => ShadingMode::Lit,
                                _ => ShadingMode::Normals,
                            };
                            s.renderer.set_shading(next);
                        }
                        "w" => {
                            if !s.renderer.supports_wireframe() {
                                eprintln!(
                                    "wireframe needs the POLYGON_MODE_LINE feature, which this GPU lacks"
                                );
                            }
                            let next = match s.renderer.options().shading {
                                ShadingMode::Wireframe => ShadingMode::Lit,
                                _ => ShadingMode::Wireframe,
                            };
                            s.renderer.set_shading(next);
                        }
                        _ => {}
                    },
                    _ => {}
                }
                s.window.request_redraw();
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw() {
                    self.fail(event_loop, e);
                    return;
                }
                if self.max_frames.is_some_and(|m| self.frames >= m) {
                    event_loop.exit();
                } else if self.max_frames.is_some() {
                    if let Some(s) = self.state.as_ref() {
                        s.window.request_redraw();
                    }
                }
            }
            _ => {}
        }
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    let scene = super::render::load_scene(args.file.as_deref())?;
    let bounds = scene_bounds(&scene).unwrap_or(Aabb {
        min: glam::Vec3::splat(-1.0),
        max: glam::Vec3::splat(1.0),
    });
    let title = match &args.file {
        Some(f) => format!("armature view: {}", f.display()),
        None => "armature view: built-in robot".to_owned(),
    };
    let event_loop = EventLoop::new()
        .map_err(|e| format!("cannot open a window (is a display available?): {e}"))?;
    let mut viewer = Viewer {
        scene,
        title,
        size: args.size,
        controller: None,
        bounds,
        state: None,
        drag: None,
        cursor: Vec2::ZERO,
        modifiers: ModifiersState::default(),
        frames: 0,
        max_frames: args.frames.or(args.screenshot.as_ref().map(|_| 3)),
        screenshot: args.screenshot,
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
