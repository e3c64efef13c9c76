//! # armature-render
//!
//! A thin wgpu (30.x) backend for Armature scenes. The scene graph owns the hierarchy and
//! propagation; the renderer consumes what [`Scene::update`] produced (the dense world
//! matrices, normal matrices and mirror signs) and draws it:
//!
//! * every mesh is uploaded once ([`gpu_mesh`]) and drawn instanced;
//! * all node matrices live in one storage buffer in the scene's dense order
//!   ([`instances`]), written once per frame and only where the scene's
//!   [`frame`](armature_scenegraph::Scene::frame)'s
//!   [`changed_ranges`](armature_scenegraph::PropagatedFrame::changed_ranges) say something
//!   moved;
//! * draw calls are one per distinct (mesh primitive, material, mirrored) group
//!   ([`draw`]), whatever the number of nodes, and [`FrameStats`] counts them;
//! * shading (one WGSL shader, `src/shader.wgsl`): base colour factor × sRGB
//!   texture × vertex colour, Lambert diffuse + GGX specular (metallic-roughness, with
//!   its texture, occlusion and emissive textures; normal maps are not drawn), the
//!   scene's KHR_lights_punctual lights or, without any, a key/fill/rim rig placed
//!   relative to the camera with a hemisphere ambient term ([`lights`]), optionally the
//!   model's shadow from the key light ([`shadow`], [`RendererOptions::shadows`]), normals
//!   by the normal matrix, sRGB output, depth test, back-face culling unless double-sided,
//!   mirrored nodes drawn by pipelines whose front face is clockwise ([`pipeline`]), and
//!   points and lines as such;
//! * cameras ([`camera`]): the scene's cameras by index or name, or one framing the
//!   scene's bounds; [`OrbitController`] turns one with a virtual trackball; named views,
//!   orthographic framing and turntables ([`views`]);
//! * image files: PNG, JPEG, animated GIF and APNG ([`output`]);
//! * helpers over the model: each node's axes and a ground grid ([`overlay`]).
//!
//! Embed it with your own device ([`Renderer::new`], [`Renderer::render`] into any
//! texture view), or let [`HeadlessRenderer`] own a device and hand back images.
//!
//! ## Embedding in a host's frame
//!
//! A game or tool that owns the window, the surface and its own passes shares its
//! `wgpu::Device` and `wgpu::Queue` with [`Renderer::new`] (any device with wgpu's
//! default limits; `POLYGON_MODE_LINE` enables [`ShadingMode::Wireframe`]), draws and
//! submits its own passes, then calls [`Renderer::render_over`] with the frame's colour
//! view and its depth buffer. The host provides single-sample targets: colour in the
//! renderer's format (`Rgba8`/`Bgra8`, sRGB or not, or `Rgba16Float`, `Rgba32Float`,
//! `Rgb10a2Unorm`), depth in the host's format ([`RendererOptions::depth_format`]: `Depth32Float`
//! by default, or `Depth24Plus`, `Depth24PlusStencil8`, `Depth16Unorm`, …) of the same size,
//! cleared to 1 with the usual 0-near convention; the renderer is made with
//! `samples: 1`. Armature keeps the host's pixels, depth-tests against the host's depth and
//! writes its own; it touches nothing else of the host's (pipelines, bind groups, buffers,
//! encoders), and everything it uploads lives in buffers and textures of its own.
//! `examples/embed.rs` of the `armature-engine` package is a winit program doing this
//! every frame.
//! Every failure is a [`RenderError`] with advice (no adapter: install Mesa's
//! `mesa-vulkan-drivers` or its OpenGL drivers; [`GpuOptions::software`] takes either).
//!
//! Choosing the camera and predicting where a point lands needs no GPU:
//!
//! ```
//! use armature_render::RenderCamera;
//! use armature_scenegraph::{Mesh, MeshRef, Primitive, Scene, Transform};
//! use glam::Vec3;
//!
//! let mut scene = Scene::new();
//! let tri = scene.assets.meshes.insert(Mesh::from_primitive(
//!     None,
//!     Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]),
//! ));
//! let node = scene.spawn(None, Transform::from_translation(Vec3::new(5.0, 0.0, 0.0)))?;
//! scene.insert(node, MeshRef(tri))?;
//! scene.update();
//!
//! // The default camera frames the world bounding box: its centre lands mid-image.
//! let camera = RenderCamera::default_for(&scene, 4.0 / 3.0);
//! let (x, y, depth) = camera.project(Vec3::new(5.5, 0.5, 0.0), 640, 480).unwrap();
//! assert!((x - 320.0).abs() < 1e-2 && (y - 240.0).abs() < 1e-2);
//! assert!((0.0..1.0).contains(&depth));
//! # Ok::<(), armature_scenegraph::SceneError>(())
//! ```
//!
//! Drawing it (needs a GPU, or Mesa's software Vulkan driver):
//!
//! ```no_run
//! # use armature_render::{GpuOptions, HeadlessRenderer, RenderCamera, RendererOptions};
//! # let mut scene = armature_scenegraph::Scene::new();
//! # scene.update();
//! let mut renderer = HeadlessRenderer::new(&GpuOptions::any(), 640, 480, RendererOptions::default())?;
//! let camera = RenderCamera::default_for(&scene, 640.0 / 480.0);
//! let (image, stats) = renderer.render_with_stats(&scene, &camera)?;
//! image.save("scene.png").unwrap();
//! println!("{} draw calls, {} triangles", stats.draw_calls, stats.triangles);
//! # Ok::<(), armature_render::RenderError>(())
//! ```
//!
//! [`Scene::update`]: armature_scenegraph::Scene::update

pub mod basis;
pub mod budget;
pub mod camera;
pub mod controller;
pub mod deform;
pub mod draw;
mod embed;
mod error;
pub mod floor;
pub mod gpu;
pub mod gpu_mesh;
pub mod headless;
pub mod instances;
pub mod lights;
pub mod materials;
pub mod output;
pub mod overlay;
pub mod pipeline;
pub mod readback;
pub mod renderer;
pub mod shadow;
pub mod views;

pub use camera::{CameraSelector, RenderCamera, scene_bounds, scene_cameras};
pub use controller::OrbitController;
pub use error::{RenderError, Result, SizeLimit};
pub use gpu::{Gpu, GpuOptions};
pub use headless::HeadlessRenderer;
pub use renderer::{FrameStats, Renderer, RendererOptions, ShadingMode, srgb8_to_linear};

pub use image;
pub use wgpu;
