//! [`Renderer`]: draws a propagated [`Scene`] into any wgpu texture view.

use std::collections::{HashMap, HashSet};
use std::sync::{Arc, Mutex};

use armature_scenegraph::{AlphaMode, MeshId, Scene, Topology};
use bytemuck::{Pod, Zeroable};
use glam::Vec4;

use crate::camera::RenderCamera;
use crate::draw::DrawList;
use crate::error::{RenderError, Result};
use crate::gpu_mesh::GpuMesh;
use crate::instances::InstanceBuffer;
use crate::lights::{self, GpuLight, MAX_LIGHTS};
use crate::materials::Materials;
use crate::pipeline::{DEPTH_FORMAT, PipelineKey, Pipelines};

/// How surfaces are coloured.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ShadingMode {
    /// Materials lit by the scene's lights (or the headlight).
    #[default]
    Lit,
    /// The world-space normal as colour (`n * 0.5 + 0.5`), for checking normals.
    Normals,
    /// Lit triangle edges only; needs the device feature `POLYGON_MODE_LINE`, drawn
    /// [`ShadingMode::Lit`] without it (see [`Renderer::supports_wireframe`]).
    Wireframe,
}

/// Settings of a [`Renderer`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RendererOptions {
    /// Samples per pixel: 1 (no multisampling) or 4.
    pub samples: u32,
    /// The clear colour, linear RGBA.
    pub background: Vec4,
    /// How surfaces are coloured.
    pub shading: ShadingMode,
}

/// The default background: a dark blue-grey (sRGB #30343B).
pub const DEFAULT_BACKGROUND: [u8; 3] = [0x30, 0x34, 0x3b];

impl Default for RendererOptions {
    fn default() -> Self {
        RendererOptions {
            samples: 1,
            background: srgb8_to_linear(DEFAULT_BACKGROUND),
            shading: ShadingMode::Lit,
        }
    }
}

/// An 8-bit sRGB colour as linear RGBA (alpha 1).
pub fn srgb8_to_linear(rgb: [u8; 3]) -> Vec4 {
    let f = |c: u8| {
        let c = c as f32 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    Vec4::new(f(rgb[0]), f(rgb[1]), f(rgb[2]), 1.0)
}

fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// What one frame drew.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Draw calls issued: one per distinct (mesh primitive, material, mirrored) group.
    pub draw_calls: usize,
    /// Instances drawn (a node drawing a mesh of two primitives counts twice).
    pub instances: usize,
    /// Triangles drawn.
    pub triangles: u64,
    /// Line segments drawn.
    pub lines: u64,
    /// Points drawn.
    pub points: u64,
    /// Bytes of node matrices uploaded this frame.
    pub uploaded_bytes: u64,
    /// The draw groups were rebuilt this frame.
    pub regrouped: bool,
    /// Drawable nodes whose mesh id is not in the scene's assets (skipped).
    pub missing_meshes: usize,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FrameUniform {
    view_proj: [[f32; 4]; 4],
    camera_pos: [f32; 4],
    camera_dir: [f32; 4],
    ambient: [f32; 4],
    options: [f32; 4],
    lights: [GpuLight; MAX_LIGHTS],
}

struct Targets {
    size: (u32, u32),
    depth: wgpu::TextureView,
    msaa: Option<wgpu::TextureView>,
}

/// Draws scenes with a device and queue it shares with its embedder.
///
/// The renderer keeps GPU copies of what it drew: each mesh once (by [`MeshId`]), each
/// material and texture once, one storage buffer of node matrices in the scene's dense
/// order, and the draw groups. Handed a different scene than last frame (see
/// [`Scene::instance_id`]) it forgets them all, since asset ids of different scenes may
/// coincide; alternating between two scenes therefore re-uploads everything each frame
/// (use one renderer per scene for that).
///
/// Meshes and textures are assumed immutable once uploaded: after changing one in place
/// call [`Renderer::invalidate_mesh`] (or [`Renderer::clear_cache`]). Materials, the
/// drawable set and transforms are followed automatically.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    format: wgpu::TextureFormat,
    options: RendererOptions,
    pipelines: Pipelines,
    materials: Materials,
    meshes: HashMap<MeshId, GpuMesh>,
    instances: InstanceBuffer,
    frame_buffer: wgpu::Buffer,
    frame_bind_group: wgpu::BindGroup,
    draw: DrawList,
    draw_nodes: wgpu::Buffer,
    draw_nodes_capacity: u64,
    targets: Option<Targets>,
    lost: Option<Arc<Mutex<Option<String>>>>,
    encode_srgb: bool,
    stats: FrameStats,
    scene_id: Option<u32>,
}

fn check_format(format: wgpu::TextureFormat) -> Result<bool> {
    use wgpu::TextureFormat as F;
    match format {
        F::Rgba8UnormSrgb | F::Bgra8UnormSrgb => Ok(false),
        F::Rgba8Unorm | F::Bgra8Unorm => Ok(true),
        F::Rgba16Float | F::Rgba32Float | F::Rgb10a2Unorm => Ok(false),
        other => Err(RenderError::UnsupportedFormat(other)),
    }
}

/// Runs `f` inside validation and out-of-memory error scopes and turns a captured error
/// into [`RenderError::Gpu`].
pub(crate) fn scoped<T>(
    device: &wgpu::Device,
    what: &'static str,
    f: impl FnOnce() -> Result<T>,
) -> Result<T> {
    let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let out = f();
    let v = pollster::block_on(validation.pop());
    let o = pollster::block_on(oom.pop());
    if let Some(e) = v.or(o) {
        return Err(RenderError::Gpu {
            what,
            reason: e.to_string(),
        });
    }
    out
}

impl Renderer {
    /// A renderer with default options drawing into targets of `format` (8-bit RGBA/BGRA,
    /// sRGB or not: a non-sRGB target gets sRGB-encoded values from the shader).
    ///
    /// # Errors
    /// [`RenderError::UnsupportedFormat`] for other formats; [`RenderError::Gpu`] when the
    /// device rejects the shader or layouts.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
    ) -> Result<Self> {
        Self::with_options(device, queue, format, RendererOptions::default())
    }

    /// A renderer with `options`.
    ///
    /// # Errors
    /// As [`Renderer::new`]; [`RenderError::Gpu`] also for a sample count the device does
    /// not support.
    pub fn with_options(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
        options: RendererOptions,
    ) -> Result<Self> {
        let encode_srgb = check_format(format)?;
        let samples = if options.samples > 1 { 4 } else { 1 };
        scoped(device, "the renderer's shader and layouts", || {
            let pipelines = Pipelines::new(device, format, samples);
            let materials = Materials::new(device, queue, &pipelines.material_layout);
            let instances = InstanceBuffer::new(device, 64);
            let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("armature frame"),
                size: std::mem::size_of::<FrameUniform>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let frame_bind_group =
                Self::frame_bind_group(device, &pipelines, &frame_buffer, &instances);
            let draw_nodes_capacity = 64;
            let draw_nodes = Self::draw_nodes_buffer(device, draw_nodes_capacity);
            Ok(Renderer {
                device: device.clone(),
                queue: queue.clone(),
                format,
                options: RendererOptions { samples, ..options },
                pipelines,
                materials,
                meshes: HashMap::new(),
                instances,
                frame_buffer,
                frame_bind_group,
                draw: DrawList::default(),
                draw_nodes,
                draw_nodes_capacity,
                targets: None,
                lost: None,
                encode_srgb,
                stats: FrameStats::default(),
                scene_id: None,
            })
        })
    }

    fn frame_bind_group(
        device: &wgpu::Device,
        pipelines: &Pipelines,
        frame: &wgpu::Buffer,
        instances: &InstanceBuffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("armature frame"),
            layout: &pipelines.frame_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: instances.buffer().as_entire_binding(),
                },
            ],
        })
    }

    fn draw_nodes_buffer(device: &wgpu::Device, capacity: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("armature draw nodes"),
            size: capacity * 4,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Lets [`Renderer::render`] report [`RenderError::DeviceLost`] once `flag` holds a
    /// reason (set it from the device-lost callback of a device you own).
    pub fn watch_device_lost(&mut self, flag: Arc<Mutex<Option<String>>>) {
        self.lost = Some(flag);
    }

    /// The options in force.
    pub fn options(&self) -> &RendererOptions {
        &self.options
    }

    /// The target format this renderer draws into.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Sets the clear colour (linear RGBA).
    pub fn set_background(&mut self, linear_rgba: Vec4) {
        self.options.background = linear_rgba;
    }

    /// Sets the shading mode.
    pub fn set_shading(&mut self, mode: ShadingMode) {
        self.options.shading = mode;
    }

    /// `true` when the device can draw [`ShadingMode::Wireframe`].
    pub fn supports_wireframe(&self) -> bool {
        self.device
            .features()
            .contains(wgpu::Features::POLYGON_MODE_LINE)
    }

    /// What the last frame drew.
    pub fn last_stats(&self) -> &FrameStats {
        &self.stats
    }

    /// The draw groups of the last frame.
    pub fn draw_list(&self) -> &DrawList {
        &self.draw
    }

    /// Re-uploads mesh `id` on the next frame (after changing it in place).
    pub fn invalidate_mesh(&mut self, id: MeshId) {
        self.meshes.remove(&id);
    }

    /// Forgets every GPU copy (meshes, materials, textures, node matrices, groups), e.g.
    /// before drawing a different scene.
    pub fn clear_cache(&mut self) {
        self.meshes.clear();
        self.materials.clear();
        self.instances.invalidate();
        self.draw = DrawList::default();
    }

    fn ensure_targets(&mut self, size: (u32, u32)) {
        if self.targets.as_ref().is_some_and(|t| t.size == size) {
            return;
        }
        let samples = self.options.samples;
        let make = |format, label| {
            self.device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: size.0,
                        height: size.1,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        self.targets = Some(Targets {
            size,
            depth: make(DEPTH_FORMAT, "armature depth"),
            msaa: (samples > 1).then(|| make(self.format, "armature msaa")),
        });
    }

    /// Rebuilds the draw groups and uploads meshes they need.
    fn regroup(&mut self, scene: &Scene) -> Result<()> {
        let instances = &self.instances;
        self.draw = DrawList::build(scene, |d| instances.is_mirrored(d));
        self.meshes
            .retain(|id, _| scene.assets.meshes.contains_key(*id));
        self.materials.retain_present(scene);
        let needed: HashSet<MeshId> = self.draw.groups.iter().map(|g| g.key.mesh).collect();
        for id in needed {
            if !self.meshes.contains_key(&id) {
                let mesh = &scene.assets.meshes[id];
                self.meshes
                    .insert(id, GpuMesh::upload(&self.device, id, mesh)?);
            }
        }
        let n = self.draw.nodes.len() as u64;
        if n > self.draw_nodes_capacity {
            self.draw_nodes_capacity = n.next_power_of_two();
            self.draw_nodes = Self::draw_nodes_buffer(&self.device, self.draw_nodes_capacity);
        }
        if n > 0 {
            self.queue
                .write_buffer(&self.draw_nodes, 0, bytemuck::cast_slice(&self.draw.nodes));
        }
        Ok(())
    }

    /// Draws `scene` as seen by `camera` into `target` (a view of a 2D texture of this
    /// renderer's format, with `RENDER_ATTACHMENT` usage), clearing it first.
    ///
    /// The scene must have been propagated ([`Scene::update`]) since its last structural
    /// change. Node matrices are uploaded only where the scene's last update changed them.
    ///
    /// # Errors
    /// [`RenderError::NotPropagated`], [`RenderError::DeviceLost`], mesh and texture
    /// upload errors, and [`RenderError::Gpu`] for anything the device rejects.
    pub fn render(
        &mut self,
        scene: &Scene,
        camera: &RenderCamera,
        target: &wgpu::TextureView,
    ) -> Result<FrameStats> {
        if let Some(reason) = self
            .lost
            .as_ref()
            .and_then(|l| l.lock().ok().and_then(|g| g.clone()))
        {
            return Err(RenderError::DeviceLost(reason));
        }
        if scene.world_matrices().len() != scene.node_count() {
            return Err(RenderError::NotPropagated {
                nodes: scene.node_count(),
            });
        }
        let size = target.texture().size();
        let size = (size.width, size.height);
        let device = self.device.clone();
        let stats = scoped(&device, "a frame", || {
            self.render_inner(scene, camera, target, size)
        })?;
        self.stats = stats.clone();
        Ok(stats)
    }

    fn render_inner(
        &mut self,
        scene: &Scene,
        camera: &RenderCamera,
        target: &wgpu::TextureView,
        size: (u32, u32),
    ) -> Result<FrameStats> {
        let mut stats = FrameStats::default();
        if self.scene_id != Some(scene.instance_id()) {
            self.clear_cache();
            self.scene_id = Some(scene.instance_id());
        }
        let sync = self.instances.sync(&self.device, &self.queue, scene)?;
        stats.uploaded_bytes = sync.bytes;
        if sync.recreated {
            self.frame_bind_group = Self::frame_bind_group(
                &self.device,
                &self.pipelines,
                &self.frame_buffer,
                &self.instances,
            );
        }
        if sync.mirror_changed || !self.draw.is_current(scene) {
            self.regroup(scene)?;
            stats.regrouped = true;
        }
        stats.missing_meshes = self.draw.missing_meshes;
        for g in &self.draw.groups {
            self.materials.prepare(
                &self.device,
                &self.queue,
                &self.pipelines.material_layout,
                scene,
                g.key.material,
            )?;
        }

        // Frame uniforms.
        let aspect = size.0 as f32 / size.1.max(1) as f32;
        let lights = lights::collect(scene, camera);
        let mut frame = FrameUniform {
            view_proj: camera.view_projection(aspect).to_cols_array_2d(),
            camera_pos: camera
                .position
                .extend(match camera.projection {
                    armature_scenegraph::Projection::Perspective { .. } => 1.0,
                    armature_scenegraph::Projection::Orthographic { .. } => 0.0,
                })
                .to_array(),
            camera_dir: camera.forward().extend(0.0).to_array(),
            ambient: lights::ambient_field(&lights).to_array(),
            options: [
                if self.options.shading == ShadingMode::Normals {
                    1.0
                } else {
                    0.0
                },
                if self.encode_srgb { 1.0 } else { 0.0 },
                0.0,
                0.0,
            ],
            lights: [GpuLight::default(); MAX_LIGHTS],
        };
        for (dst, src) in frame.lights.iter_mut().zip(&lights.lights) {
            *dst = *src;
        }
        self.queue
            .write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&frame));

        // Draw order: opaque groups, then blended ones.
        let wireframe = self.options.shading == ShadingMode::Wireframe && self.supports_wireframe();
        let mut order: Vec<(bool, usize, PipelineKey)> = Vec::with_capacity(self.draw.groups.len());
        for (i, g) in self.draw.groups.iter().enumerate() {
            let Some(Some(prim)) = self
                .meshes
                .get(&g.key.mesh)
                .and_then(|m| m.primitives.get(g.key.primitive as usize))
            else {
                continue;
            };
            let m = self.materials.material(g.key.material);
            let blend = m.alpha_mode == AlphaMode::Blend;
            let key = PipelineKey {
                topology: prim.topology,
                cull: !m.double_sided,
                mirrored: g.key.mirrored,
                blend,
                mask: matches!(m.alpha_mode, AlphaMode::Mask { .. }),
                wireframe,
            };
            order.push((blend, i, key));
        }
        order.sort_by_key(|&(blend, i, _)| (blend, i));
        for &(_, _, key) in &order {
            self.pipelines.get(&self.device, key);
        }

        self.ensure_targets(size);
        let targets = self.targets.as_ref().expect("made above");
        let mut clear = self.options.background;
        if self.encode_srgb {
            clear = Vec4::new(
                linear_to_srgb(clear.x),
                linear_to_srgb(clear.y),
                linear_to_srgb(clear.z),
                clear.w,
            );
        }
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("armature frame"),
            });
        {
            let (view, resolve) = match &targets.msaa {
                Some(msaa) => (msaa, Some(target)),
                None => (target, None),
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("armature scene"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: resolve,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: clear.x as f64,
                            g: clear.y as f64,
                            b: clear.z as f64,
                            a: clear.w as f64,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &targets.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.frame_bind_group, &[]);
            for &(_, i, key) in &order {
                let g = self.draw.groups[i];
                let prim = self.meshes[&g.key.mesh].primitives[g.key.primitive as usize]
                    .as_ref()
                    .expect("filtered above");
                pass.set_pipeline(self.pipelines.get(&self.device, key));
                pass.set_bind_group(1, self.materials.bind_group(g.key.material), &[]);
                pass.set_vertex_buffer(0, prim.vertices.slice(..));
                let start = g.first as u64 * 4;
                pass.set_vertex_buffer(1, self.draw_nodes.slice(start..start + g.count as u64 * 4));
                match &prim.indices {
                    Some(ib) => {
                        pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
                        pass.draw_indexed(0..prim.count, 0, 0..g.count);
                    }
                    None => pass.draw(0..prim.count, 0..g.count),
                }
                stats.draw_calls += 1;
                stats.instances += g.count as usize;
                let n = prim.elements() as u64 * g.count as u64;
                match prim.topology {
                    Topology::Triangles => stats.triangles += n,
                    Topology::Lines => stats.lines += n,
                    Topology::Points => stats.points += n,
                }
            }
        }
        self.queue.submit([encoder.finish()]);
        Ok(stats)
    }

    /// The device this renderer draws with.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue this renderer submits to.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// The CPU copy of the node matrices as last uploaded, in the scene's dense order.
    pub fn instance_data(&self) -> &[crate::instances::InstanceData] {
        self.instances.data()
    }
}
