//! Embedding Armature in a host application that owns everything: the winit window, the
//! wgpu instance, device, queue and surface, the depth buffer (in a format the host
//! chose, `Depth24Plus` here) and a render pass of its own (a clear and a ground grid).
//! The host loads a glTF file with Armature's loader; each frame it poses the file's
//! first animation (if any), draws its pass, and lets Armature draw the model into the
//! same surface texture and depth buffer with `Renderer::render_over`, so the grid and
//! the model hide each other correctly, the camera circling the model.
//!
//! Run: `cargo run --release --example embed -- [MODEL.gltf|.glb] [FRAMES]` (needs a
//! display; Esc closes). Without a model it loads 2CylinderEngine from the sample folder
//! beside the project (`../shared/gltf-samples`); FRAMES stops after that many frames.

use std::sync::Arc;
use std::time::Instant;

use armature::loader::{ClipPose, LoadOptions, Loaded};
use armature::render::camera::DEFAULT_YFOV;
use armature::render::wgpu;
use armature::render::{RenderCamera, Renderer, RendererOptions};
use armature::scenegraph::glam::Mat4;
use armature::scenegraph::{Aabb, Scene};
use winit::application::ApplicationHandler;
use winit::dpi::{LogicalSize, PhysicalSize};
use winit::event::{ElementState, KeyEvent, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

type Error = Box<dyn std::error::Error>;

/// The host's depth format, its own choice: Armature is made for it
/// (`RendererOptions::depth_format`) and depth-tests against the host's buffer.
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// The host's own pass: a grid of lines on the ground plane, in world space, drawn with
/// the same view-projection matrix as Armature's camera and writing depth.
const GRID_SHADER: &str = r"
@group(0) @binding(0) var<uniform> view_proj: mat4x4<f32>;
@vertex
fn vs(@location(0) p: vec3<f32>) -> @builtin(position) vec4<f32> {
    return view_proj * vec4<f32>(p, 1.0);
}
@fragment
fn fs() -> @location(0) vec4<f32> {
    return vec4<f32>(0.35, 0.38, 0.42, 1.0);
}
";

/// The host's grid: pipeline, uniform (view-projection) and line vertices.
struct Grid {
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    vertices: wgpu::Buffer,
    count: u32,
}

impl Grid {
    /// A grid of 21 × 21 lines under `model` (at its lowest point), a tenth of its
    /// largest side apart.
    fn new(device: &wgpu::Device, format: wgpu::TextureFormat, model: &Aabb) -> Grid {
        use wgpu::util::DeviceExt;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("host grid"),
            source: wgpu::ShaderSource::Wgsl(GRID_SHADER.into()),
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("host grid"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 12,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3],
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::LineList,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        let cell = (model.max - model.min).max_element().max(1e-3) / 10.0;
        let (c, y) = (model.center(), model.min.y);
        let mut lines: Vec<[f32; 3]> = Vec::new();
        for i in -10..=10 {
            let d = i as f32 * cell;
            let e = 10.0 * cell;
            lines.extend([
                [c.x + d, y, c.z - e],
                [c.x + d, y, c.z + e],
                [c.x - e, y, c.z + d],
                [c.x + e, y, c.z + d],
            ]);
        }
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("host grid lines"),
            contents: &lines
                .iter()
                .flatten()
                .flat_map(|f| f.to_le_bytes())
                .collect::<Vec<u8>>(),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("host grid view-projection"),
            size: 64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("host grid"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        Grid {
            pipeline,
            uniform,
            bind_group,
            vertices,
            count: lines.len() as u32,
        }
    }
}

/// Everything the host owns once the window exists.
struct Host {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    device: wgpu::Device,
    queue: wgpu::Queue,
    depth: wgpu::TextureView,
    grid: Grid,
    /// Armature's renderer, sharing the host's device and queue.
    armature: Renderer,
}

fn depth_buffer(device: &wgpu::Device, width: u32, height: u32) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("host depth"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        })
        .create_view(&Default::default())
}

impl Host {
    fn open(event_loop: &ActiveEventLoop, model: &Aabb) -> Result<Host, Error> {
        let attrs = Window::default_attributes()
            .with_title("Armature embedded in a host")
            .with_inner_size(LogicalSize::new(960, 640));
        let window = Arc::new(event_loop.create_window(attrs)?);
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle(
            Box::new(event_loop.owned_display_handle()),
        ));
        let surface = instance.create_surface(window.clone())?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            compatible_surface: Some(&surface),
            ..Default::default()
        }))?;
        // The host's own device: wgpu's default limits are enough for Armature.
        let (device, queue) =
            pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default()))?;
        let PhysicalSize { width, height } = window.inner_size();
        let mut config = surface
            .get_default_config(&adapter, width.max(1), height.max(1))
            .ok_or("the window's surface is not supported by the adapter")?;
        // An sRGB format if the surface has one (Armature accepts either).
        let caps = surface.get_capabilities(&adapter);
        if let Some(srgb) = caps.formats.iter().copied().find(|f| f.is_srgb()) {
            config.format = srgb;
        }
        surface.configure(&device, &config);
        let armature = Renderer::with_options(
            &device,
            &queue,
            config.format,
            RendererOptions {
                samples: 1, // drawing over the host's single-sample target
                depth_format: DEPTH_FORMAT,
                ..Default::default()
            },
        )?;
        Ok(Host {
            depth: depth_buffer(&device, config.width, config.height),
            grid: Grid::new(&device, config.format, model),
            window,
            surface,
            config,
            device,
            queue,
            armature,
        })
    }

    fn resize(&mut self, size: PhysicalSize<u32>) {
        self.config.width = size.width.max(1);
        self.config.height = size.height.max(1);
        self.surface.configure(&self.device, &self.config);
        self.depth = depth_buffer(&self.device, self.config.width, self.config.height);
    }

    /// One frame: the host's pass, then Armature's, into the same texture and depth.
    fn draw(&mut self, scene: &Scene, camera: &RenderCamera) -> Result<(), Error> {
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f)
            | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.device, &self.config);
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(());
            }
            other => return Err(format!("the window's surface failed: {other:?}").into()),
        };
        let view = frame.texture.create_view(&Default::default());
        let aspect = self.config.width as f32 / self.config.height as f32;
        let view_proj: Mat4 = camera.view_projection(aspect);
        self.queue.write_buffer(
            &self.grid.uniform,
            0,
            &view_proj
                .to_cols_array()
                .iter()
                .flat_map(|f| f.to_le_bytes())
                .collect::<Vec<u8>>(),
        );
        let mut encoder = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("host pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 0.02,
                            g: 0.02,
                            b: 0.03,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.grid.pipeline);
            pass.set_bind_group(0, &self.grid.bind_group, &[]);
            pass.set_vertex_buffer(0, self.grid.vertices.slice(..));
            pass.draw(0..self.grid.count, 0..1);
        }
        // The host submits its pass first; Armature's frame follows on the same queue.
        self.queue.submit([encoder.finish()]);
        self.armature
            .render_over(scene, camera, &view, Some(&self.depth))?;
        self.window.pre_present_notify();
        self.queue.present(frame);
        Ok(())
    }
}

/// The host's model: a glTF file as Armature loads it, its first animation looping.
struct Model {
    loaded: Loaded,
    clip: Option<ClipPose>,
    /// The box the camera frames and the grid lies under (the rest pose's).
    bounds: Aabb,
}

impl Model {
    fn load(path: &str) -> Result<Model, Error> {
        let loaded = armature::loader::load(path, &LoadOptions::default())?;
        for w in &loaded.warnings {
            eprintln!("warning: {w}");
        }
        let clip = match loaded.animations.is_empty() {
            true => None,
            false => Some(ClipPose::new(&loaded, 0, true)?),
        };
        let bounds = loaded
            .scene
            .bounds()
            .ok_or_else(|| format!("{path} draws nothing"))?;
        Ok(Model {
            loaded,
            clip,
            bounds,
        })
    }

    /// Poses the animation at time `t` (seconds) and propagates.
    fn pose(&mut self, t: f32) -> Result<(), Error> {
        if let Some(clip) = &mut self.clip {
            clip.pose(&mut self.loaded, t)?;
        }
        Ok(())
    }
}

struct App {
    model: Model,
    host: Option<Host>,
    start: Instant,
    frames: u64,
    max_frames: Option<u64>,
    error: Option<Error>,
}

impl App {
    fn frame(&mut self) -> Result<(), Error> {
        let Some(host) = self.host.as_mut() else {
            return Ok(());
        };
        let t = self.start.elapsed().as_secs_f32();
        self.model.pose(t)?;
        // The camera circles the model, 25° above it, framing its rest box.
        let aspect = host.config.width as f32 / host.config.height.max(1) as f32;
        let camera = RenderCamera::framing(&self.model.bounds, t * 0.4, 0.45, DEFAULT_YFOV, aspect);
        host.draw(&self.model.loaded.scene, &camera)?;
        host.window.request_redraw();
        self.frames += 1;
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.host.is_none() {
            match Host::open(event_loop, &self.model.bounds) {
                Ok(host) => {
                    host.window.request_redraw();
                    self.host = Some(host);
                }
                Err(e) => {
                    self.error = Some(e);
                    event_loop.exit();
                }
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested
            | WindowEvent::KeyboardInput {
                event:
                    KeyEvent {
                        logical_key: Key::Named(NamedKey::Escape),
                        state: ElementState::Pressed,
                        ..
                    },
                ..
            } => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(host) = self.host.as_mut() {
                    host.resize(size);
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.frame() {
                    self.error = Some(e);
                    event_loop.exit();
                } else if self.max_frames.is_some_and(|m| self.frames >= m) {
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }
}

fn main() -> Result<(), Error> {
    // A model, then a frame count, both optional.
    let mut model = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/gltf-samples/glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb"
    )
    .to_owned();
    let mut max_frames = None;
    for arg in std::env::args().skip(1) {
        match arg.parse::<u64>() {
            Ok(n) => max_frames = Some(n),
            Err(_) => model = arg,
        }
    }
    let model = Model::load(&model)?;
    let event_loop = EventLoop::new()?;
    let mut app = App {
        model,
        host: None,
        start: Instant::now(),
        frames: 0,
        max_frames,
        error: None,
    };
    event_loop.run_app(&mut app)?;
    // The surface goes before the window.
    app.host = None;
    match app.error {
        Some(e) => Err(e),
        None => {
            println!("{} frames drawn", app.frames);
            Ok(())
        }
    }
}
