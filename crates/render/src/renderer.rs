//! [`Renderer`]: draws a propagated [`Scene`] into any wgpu texture view.

use std::collections::{HashMap, HashSet};
use std::sync::{Arc, Mutex};

use armature_scenegraph::{AlphaMode, MeshId, Scene, Topology};
use bytemuck::{Pod, Zeroable};
use glam::Vec4;

use crate::camera::RenderCamera;
use crate::deform::Deformation;
use crate::draw::DrawList;
use crate::embed::{self, Load};
use crate::error::{RenderError, Result};
use crate::gpu_mesh::{GpuMesh, GpuPrimitive};
use crate::instances::InstanceBuffer;
use crate::lights::{self, GpuLight, MAX_LIGHTS};
use crate::materials::Materials;
use crate::pipeline::{DEPTH_FORMAT, PipelineKey, Pipelines};
use crate::shadow::{ShadowTextures, ShadowView};

/// How surfaces are coloured.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ShadingMode {
    /// Materials lit by the scene's lights (or the default light rig, see
    /// [`crate::lights`]).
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
    /// Draw the shadow of the model cast by the key light (or the scene's first
    /// directional light) onto everything it lights, floor included ([`crate::shadow`]):
    /// one more depth-only pass per frame into a 2048² shadow map. Off by default.
    pub shadows: bool,
    /// The depth format the renderer draws and tests with (its own depth buffer, and a
    /// host's in [`Renderer::render_over`]): any format with a depth aspect —
    /// `Depth16Unorm`, `Depth24Plus`, `Depth24PlusStencil8`, `Depth32Float` (the default,
    /// [`DEPTH_FORMAT`]) or `Depth32FloatStencil8` (a device feature); a stencil aspect is
    /// left as the host wrote it.
    pub depth_format: wgpu::TextureFormat,
}

/// The default background: a dark blue-grey (sRGB #30343B).
pub const DEFAULT_BACKGROUND: [u8; 3] = [0x30, 0x34, 0x3b];

impl Default for RendererOptions {
    fn default() -> Self {
        RendererOptions {
            samples: 1,
            background: srgb8_to_linear(DEFAULT_BACKGROUND),
            shading: ShadingMode::Lit,
            shadows: false,
            depth_format: DEPTH_FORMAT,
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

/// Adds one instanced draw of `instances` copies of `prim` to `stats`.
fn count_draw(stats: &mut FrameStats, prim: &GpuPrimitive, instances: u32) {
    stats.draw_calls += 1;
    stats.instances += instances as usize;
    let n = prim.elements() as u64 * instances as u64;
    match prim.topology {
        Topology::Triangles => stats.triangles += n,
        Topology::Lines => stats.lines += n,
        Topology::Points => stats.points += n,
    }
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
    /// Draw calls of the shadow pass (0 without shadows).
    pub shadow_draw_calls: usize,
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
    /// Deformed (skinned or morphed) nodes drawn.
    pub deformed_nodes: usize,
    /// What is drawn otherwise than the scene means it (a skin whose joints mirror
    /// differently, joints that are gone, joint indices past the skin), one line each.
    pub warnings: Vec<String>,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct FrameUniform {
    view_proj: [[f32; 4]; 4],
    shadow_view_proj: [[f32; 4]; 4],
    camera_pos: [f32; 4],
    camera_dir: [f32; 4],
    ambient: [f32; 4],
    ground: [f32; 4],
    options: [f32; 4],
    shadow: [f32; 4],
    lights: [GpuLight; MAX_LIGHTS],
}

/// A mesh on the GPU and the revision of the scene's mesh it was uploaded from.
struct CachedMesh {
    revision: u64,
    gpu: GpuMesh,
}

/// The draws of a frame in submission order: (blended, group index, pipeline).
type DrawOrder = Vec<(bool, usize, PipelineKey)>;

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
/// Everything is followed automatically: transforms and mirror flags through the scene's
/// [`PropagatedFrame`](armature_scenegraph::PropagatedFrame), meshes and textures through
/// their revisions in [`Assets`](armature_scenegraph::Assets) (a mesh changed in place is
/// uploaded again on the next frame), materials by value, and the drawable set by one pass
/// over the `MeshRef`/`MaterialRef` components.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    format: wgpu::TextureFormat,
    options: RendererOptions,
    pipelines: Pipelines,
    materials: Materials,
    meshes: HashMap<MeshId, CachedMesh>,
    /// `scene.assets.meshes.last_revision()` when the groups were last built.
    seen_meshes: Option<u64>,
    /// `scene.assets.skins.last_revision()` when the groups were last built.
    seen_skins: Option<u64>,
    deform: Deformation,
    instances: InstanceBuffer,
    frame_buffer: wgpu::Buffer,
    frame_bind_group: wgpu::BindGroup,
    /// Group 0 of the shadow pass: the stand-in in place of the map it writes.
    shadow_pass_bind_group: wgpu::BindGroup,
    shadow: ShadowTextures,
    /// The shadow map holds this frame's shadow (set by `write_frame_uniform`).
    shadow_active: bool,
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
    // Running out of memory comes first: the validation errors that follow it (views of
    // textures that could not be made) are its consequences.
    if let Some(e) = o {
        return Err(RenderError::OutOfMemory {
            what,
            reason: one_line(&e.to_string()),
        });
    }
    if let Some(e) = v {
        return Err(RenderError::Gpu {
            what,
            reason: one_line(&e.to_string()),
        });
    }
    out
}

/// wgpu's multi-line error text ("Validation Error\n\nCaused by:\n  In …") on one line:
/// its non-empty lines joined by ": ", without the "Caused by:" headings.
fn one_line(text: &str) -> String {
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && *l != "Caused by:")
        .collect::<Vec<_>>()
        .join(": ")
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
        if !options.depth_format.has_depth_aspect() {
            return Err(RenderError::IncompatibleTarget(format!(
                "{:?} is not a depth format; use Depth32Float, Depth24Plus, Depth24PlusStencil8 or Depth16Unorm",
                options.depth_format
            )));
        }
        let samples = if options.samples > 1 { 4 } else { 1 };
        scoped(device, "the renderer's shader and layouts", || {
            let pipelines = Pipelines::with_depth(device, format, options.depth_format, samples);
            let materials = Materials::new(device, queue, &pipelines.material_layout);
            let instances = InstanceBuffer::new(device, 64);
            let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("armature frame"),
                size: std::mem::size_of::<FrameUniform>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let shadow = ShadowTextures::new(device);
            let frame_bind_group = Self::frame_bind_group(
                device,
                &pipelines,
                &frame_buffer,
                &instances,
                &shadow,
                false,
            );
            let shadow_pass_bind_group = Self::frame_bind_group(
                device,
                &pipelines,
                &frame_buffer,
                &instances,
                &shadow,
                true,
            );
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
                seen_meshes: None,
                seen_skins: None,
                deform: Deformation::new(device),
                instances,
                frame_buffer,
                frame_bind_group,
                shadow_pass_bind_group,
                shadow,
                shadow_active: false,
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

    /// Group 0: the frame uniforms, the node matrices and the shadow map (the stand-in
    /// for the shadow pass, which writes the map, or while there is no map).
    fn frame_bind_group(
        device: &wgpu::Device,
        pipelines: &Pipelines,
        frame: &wgpu::Buffer,
        instances: &InstanceBuffer,
        shadow: &ShadowTextures,
        shadow_pass: bool,
    ) -> wgpu::BindGroup {
        let map = match (&shadow.map, shadow_pass) {
            (Some(map), false) => map,
            _ => &shadow.stand_in,
        };
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(if shadow_pass {
                "armature shadow pass"
            } else {
                "armature frame"
            }),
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
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(map),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::Sampler(&shadow.sampler),
                },
            ],
        })
    }

    /// Makes both group-0 bind groups again (the instance buffer or the shadow map is new).
    fn rebind_frame(&mut self) {
        self.frame_bind_group = Self::frame_bind_group(
            &self.device,
            &self.pipelines,
            &self.frame_buffer,
            &self.instances,
            &self.shadow,
            false,
        );
        self.shadow_pass_bind_group = Self::frame_bind_group(
            &self.device,
            &self.pipelines,
            &self.frame_buffer,
            &self.instances,
            &self.shadow,
            true,
        );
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

    /// Turns the model's shadow on or off ([`RendererOptions::shadows`]).
    pub fn set_shadows(&mut self, on: bool) {
        self.options.shadows = on;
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

    /// The format texture `id` is on the GPU in, read as sRGB (`srgb`: base colour and
    /// emissive slots) or linear data: RGBA8, or a block format for a KTX 2 texture
    /// ([`crate::basis`]); `None` when no drawn material uploaded it that way.
    pub fn texture_format(
        &self,
        id: armature_scenegraph::TextureId,
        srgb: bool,
    ) -> Option<wgpu::TextureFormat> {
        self.materials.texture_format(id, srgb)
    }

    /// The draw groups of the last frame.
    pub fn draw_list(&self) -> &DrawList {
        &self.draw
    }

    /// Forgets every GPU copy (meshes, materials, textures, node matrices, groups), e.g.
    /// before drawing a different scene.
    pub fn clear_cache(&mut self) {
        self.meshes.clear();
        self.seen_meshes = None;
        self.seen_skins = None;
        self.deform.clear();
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
            depth: make(self.options.depth_format, "armature depth"),
            msaa: (samples > 1).then(|| make(self.format, "armature msaa")),
        });
    }

    /// Rebuilds the draw groups and uploads the meshes they need that are not on the GPU
    /// or changed since (by their revision).
    fn regroup(&mut self, scene: &Scene) -> Result<()> {
        let frame = scene.frame();
        let deformed = self.deform.assign(
            &self.device,
            &self.queue,
            &self.pipelines.deform_layout,
            scene,
        );
        self.draw = DrawList::build_deformed(scene, |d| frame.is_mirrored(d), &deformed);
        self.seen_skins = Some(scene.assets.skins.last_revision());
        let meshes = &scene.assets.meshes;
        self.meshes.retain(|id, _| meshes.contains_key(*id));
        self.materials.retain_present(scene);
        let needed: HashSet<MeshId> = self.draw.groups.iter().map(|g| g.key.mesh).collect();
        for id in needed {
            let (Some(mesh), Some(revision)) = (meshes.get(id), meshes.revision(id)) else {
                continue;
            };
            if self.meshes.get(&id).is_none_or(|c| c.revision != revision) {
                let gpu = GpuMesh::upload(
                    &self.device,
                    id,
                    mesh,
                    Some(&self.pipelines.primitive_deform_layout),
                )?;
                self.meshes.insert(id, CachedMesh { revision, gpu });
            }
        }
        self.seen_meshes = Some(meshes.last_revision());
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
    /// change ([`PropagatedFrame::is_complete`]). Node matrices are uploaded only where the
    /// scene's last update changed them; meshes and textures changed in place are uploaded
    /// again.
    ///
    /// [`PropagatedFrame::is_complete`]: armature_scenegraph::PropagatedFrame::is_complete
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
        self.frame(scene, camera, target, Load::Clear)
    }

    /// Draws `scene` over what the host already drew into `target`, in the same frame: the
    /// colour is kept (no clear, no background), and with `depth` Armature depth-tests its
    /// surfaces against the host's depth buffer and writes theirs into it, so the host's
    /// geometry and the scene hide each other correctly; without `depth` the scene is drawn
    /// on top, depth-tested only against itself.
    ///
    /// The host must have submitted its own work for this frame before the call (Armature
    /// submits one command buffer of its own on the shared queue), and provides:
    ///
    /// * `target`: a single-sample view of a 2D texture of this renderer's format (sRGB or
    ///   not) with `RENDER_ATTACHMENT` usage (a surface texture qualifies);
    /// * `depth`: a single-sample texture of [`RendererOptions::depth_format`] (default
    ///   [`DEPTH_FORMAT`], `Depth32Float`; the host chooses it) of the same size
    ///   with `RENDER_ATTACHMENT` usage, holding depths in wgpu's convention (0 near, 1 far,
    ///   cleared to 1, `Less`/`LessEqual` tests: Armature uses `LessEqual`);
    /// * a renderer made with `samples: 1` (multisampled drawing needs its own target:
    ///   use [`Renderer::render`]).
    ///
    /// Armature writes only the colour of the pixels its surfaces cover (blended ones
    /// without depth writes) and the depth of its opaque surfaces; it leaves the rest of
    /// both textures, the host's pipelines, bind groups, buffers and encoders untouched.
    ///
    /// [`DEPTH_FORMAT`]: crate::pipeline::DEPTH_FORMAT
    ///
    /// # Errors
    /// [`RenderError::IncompatibleTarget`] when the target, the depth buffer or the
    /// renderer's sample count do not fit (checked before anything is recorded); otherwise
    /// as [`Renderer::render`].
    pub fn render_over(
        &mut self,
        scene: &Scene,
        camera: &RenderCamera,
        target: &wgpu::TextureView,
        depth: Option<&wgpu::TextureView>,
    ) -> Result<FrameStats> {
        embed::check_over(&self.options, self.format, target, depth)?;
        self.frame(scene, camera, target, Load::Over { depth })
    }

    /// One frame into `target`, clearing it first or drawing over it.
    fn frame(
        &mut self,
        scene: &Scene,
        camera: &RenderCamera,
        target: &wgpu::TextureView,
        load: Load<'_>,
    ) -> Result<FrameStats> {
        if let Some(reason) = self
            .lost
            .as_ref()
            .and_then(|l| l.lock().ok().and_then(|g| g.clone()))
        {
            return Err(RenderError::DeviceLost(reason));
        }
        if !scene.frame().is_complete() && !scene.is_empty() {
            return Err(RenderError::NotPropagated {
                nodes: scene.node_count(),
            });
        }
        let size = target.texture().size();
        let size = (size.width, size.height);
        let device = self.device.clone();
        let stats = scoped(&device, "a frame", || {
            self.render_inner(scene, camera, target, size, load)
        })?;
        self.stats = stats.clone();
        Ok(stats)
    }

    /// One frame, in its steps.
    fn render_inner(
        &mut self,
        scene: &Scene,
        camera: &RenderCamera,
        target: &wgpu::TextureView,
        size: (u32, u32),
        load: Load<'_>,
    ) -> Result<FrameStats> {
        let mut stats = self.sync_scene(scene)?;
        self.prepare_materials(scene)?;
        self.write_frame_uniform(scene, camera, size);
        if self.shadow_active && self.shadow.ensure_map(&self.device) {
            self.rebind_frame();
        }
        let order = self.draw_order();
        self.ensure_targets(size);
        self.encode_and_submit(target, load, &order, &mut stats);
        Ok(stats)
    }

    /// Forgets the caches when handed another scene, uploads the node matrices that
    /// changed, and rebuilds the draw groups when the drawables, a mirror flag or a mesh
    /// changed.
    fn sync_scene(&mut self, scene: &Scene) -> Result<FrameStats> {
        let mut stats = FrameStats::default();
        if self.scene_id != Some(scene.instance_id()) {
            self.clear_cache();
            self.scene_id = Some(scene.instance_id());
        }
        let sync = self
            .instances
            .sync(&self.device, &self.queue, &scene.frame())?;
        stats.uploaded_bytes = sync.bytes;
        if sync.recreated {
            self.rebind_frame();
        }
        let meshes_changed = self.seen_meshes != Some(scene.assets.meshes.last_revision());
        let skins_changed = self.seen_skins != Some(scene.assets.skins.last_revision());
        let handedness_changed = self.deform.update_poses(scene);
        if sync.mirror_changed
            || meshes_changed
            || skins_changed
            || handedness_changed
            || !self.draw.is_current(scene)
        {
            self.regroup(scene)?;
            stats.regrouped = true;
        } else {
            stats.uploaded_bytes += self.deform.upload_changes(scene, &self.queue);
        }
        stats.missing_meshes = self.draw.missing_meshes;
        stats.warnings = self.deform.warnings().to_vec();
        Ok(stats)
    }

    /// Uploads (or rewrites) the material of every draw group.
    fn prepare_materials(&mut self, scene: &Scene) -> Result<()> {
        for g in &self.draw.groups {
            self.materials.prepare(
                &self.device,
                &self.queue,
                &self.pipelines.material_layout,
                scene,
                g.key.material,
            )?;
        }
        Ok(())
    }

    /// Writes the camera, lights, the shadow caster's view and the shading options into
    /// the frame uniform buffer; decides whether this frame draws a shadow.
    fn write_frame_uniform(&mut self, scene: &Scene, camera: &RenderCamera, size: (u32, u32)) {
        let aspect = size.0 as f32 / size.1.max(1) as f32;
        let lights = lights::collect(scene, camera);
        let lit = self.options.shading != ShadingMode::Normals;
        let shadow_view = match (self.options.shadows && lit, lights.shadow_direction()) {
            (true, Some(d)) => scene
                .culling_bounds()
                .and_then(|b| ShadowView::enclosing(&b, d)),
            _ => None,
        };
        self.shadow_active = shadow_view.is_some();
        let flag = |on: bool| if on { 1.0 } else { 0.0 };
        let perspective = matches!(
            camera.projection,
            armature_scenegraph::Projection::Perspective { .. }
        );
        let mut frame = FrameUniform {
            view_proj: camera.view_projection(aspect).to_cols_array_2d(),
            shadow_view_proj: shadow_view
                .map_or(glam::Mat4::IDENTITY, |s| s.view_projection)
                .to_cols_array_2d(),
            camera_pos: camera.position.extend(flag(perspective)).to_array(),
            camera_dir: camera.forward().extend(0.0).to_array(),
            ambient: lights::ambient_field(&lights).to_array(),
            ground: lights::ground_field(&lights).to_array(),
            options: [
                flag(self.options.shading == ShadingMode::Normals),
                flag(self.encode_srgb),
                flag(shadow_view.is_some()),
                0.0,
            ],
            shadow: shadow_view.map_or(Vec4::ZERO, |s| s.params).to_array(),
            lights: [GpuLight::default(); MAX_LIGHTS],
        };
        for (dst, src) in frame.lights.iter_mut().zip(&lights.lights) {
            *dst = *src;
        }
        self.queue
            .write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&frame));
    }

    /// The groups that can be drawn, opaque ones first, then blended ones, each with its
    /// pipeline (created here if new).
    fn draw_order(&mut self) -> DrawOrder {
        let wireframe = self.options.shading == ShadingMode::Wireframe && self.supports_wireframe();
        let mut order: DrawOrder = Vec::with_capacity(self.draw.groups.len());
        for (i, g) in self.draw.groups.iter().enumerate() {
            let Some(prim) = Self::primitive(&self.meshes, g.key.mesh, g.key.primitive) else {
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
                deformed: g.key.deformed,
                shadow: false,
                tangents: prim.tangents.is_some(),
            };
            order.push((blend, i, key));
        }
        order.sort_by_key(|&(blend, i, _)| (blend, i));
        for &(_, _, key) in &order {
            self.pipelines.get(&self.device, key);
            if self.shadow_active
                && let Some(k) = key.shadow_caster()
            {
                self.pipelines.get(&self.device, k);
            }
        }
        order
    }

    /// The uploaded primitive `primitive` of mesh `mesh`, if it has anything to draw.
    fn primitive(
        meshes: &HashMap<MeshId, CachedMesh>,
        mesh: MeshId,
        primitive: u32,
    ) -> Option<&GpuPrimitive> {
        meshes
            .get(&mesh)?
            .gpu
            .primitives
            .get(primitive as usize)?
            .as_ref()
    }

    /// The clear colour as the target stores it.
    fn clear_color(&self) -> wgpu::Color {
        let mut c = self.options.background;
        if self.encode_srgb {
            c = Vec4::new(
                linear_to_srgb(c.x),
                linear_to_srgb(c.y),
                linear_to_srgb(c.z),
                c.w,
            );
        }
        wgpu::Color {
            r: c.x as f64,
            g: c.y as f64,
            b: c.z as f64,
            a: c.w as f64,
        }
    }

    /// Records the render pass (clear, then every draw of `order`) and submits it,
    /// counting what was drawn into `stats`.
    fn encode_and_submit(
        &mut self,
        target: &wgpu::TextureView,
        load: Load<'_>,
        order: &DrawOrder,
        stats: &mut FrameStats,
    ) {
        let Some(targets) = self.targets.as_ref() else {
            return;
        };
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("armature frame"),
            });
        if let (true, Some(map)) = (self.shadow_active, self.shadow.map.as_ref()) {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("armature shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: map,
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
            pass.set_bind_group(0, &self.shadow_pass_bind_group, &[]);
            for &(_, i, key) in order {
                let Some(key) = key.shadow_caster() else {
                    continue;
                };
                let g = self.draw.groups[i];
                if Self::draw_group(
                    &mut pass,
                    &self.pipelines,
                    &self.meshes,
                    &self.deform,
                    &self.materials,
                    &self.draw_nodes,
                    g,
                    key,
                )
                .is_some()
                {
                    stats.shadow_draw_calls += 1;
                }
            }
        }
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
                        load: load.color(self.clear_color()),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(load.depth(&targets.depth)),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.frame_bind_group, &[]);
            for &(_, i, key) in order {
                let g = self.draw.groups[i];
                let Some(prim) = Self::draw_group(
                    &mut pass,
                    &self.pipelines,
                    &self.meshes,
                    &self.deform,
                    &self.materials,
                    &self.draw_nodes,
                    g,
                    key,
                ) else {
                    continue;
                };
                if g.key.deformed {
                    stats.deformed_nodes += g.count as usize;
                }
                count_draw(stats, prim, g.count);
            }
        }
        self.queue.submit([encoder.finish()]);
    }

    /// Records one group's draw with pipeline `key` (its bind groups 1–3, vertex and
    /// index buffers); the primitive drawn, or `None` when there is nothing to draw
    /// (`draw_order` kept only groups whose primitive is uploaded).
    #[allow(clippy::too_many_arguments)]
    fn draw_group<'m>(
        pass: &mut wgpu::RenderPass<'_>,
        pipelines: &Pipelines,
        meshes: &'m HashMap<MeshId, CachedMesh>,
        deform: &Deformation,
        materials: &Materials,
        draw_nodes: &wgpu::Buffer,
        g: crate::draw::DrawGroup,
        key: PipelineKey,
    ) -> Option<&'m GpuPrimitive> {
        let prim = Self::primitive(meshes, g.key.mesh, g.key.primitive)?;
        if g.key.deformed {
            let (Some(global), Some(own)) = (deform.bind_group(), &prim.deform) else {
                return None;
            };
            pass.set_bind_group(2, global, &[]);
            pass.set_bind_group(3, own, &[]);
        }
        pass.set_pipeline(pipelines.cached(key)?);
        pass.set_bind_group(1, materials.bind_group(g.key.material), &[]);
        pass.set_vertex_buffer(0, prim.vertices.slice(..));
        let start = g.first as u64 * 4;
        pass.set_vertex_buffer(1, draw_nodes.slice(start..start + g.count as u64 * 4));
        if key.tangents {
            pass.set_vertex_buffer(2, prim.tangents.as_ref()?.slice(..));
        }
        match &prim.indices {
            Some(ib) => {
                pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..prim.count, 0, 0..g.count);
            }
            None => pass.draw(0..prim.count, 0..g.count),
        }
        Some(prim)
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

#[cfg(test)]
mod one_line_tests {
    use super::one_line;

    #[test]
    fn wgpu_error_text_becomes_one_line() {
        let text = "Validation Error\n\nCaused by:\n  In Texture::create_view\n    Texture with 'armature depth' label is invalid\n";
        assert_eq!(
            one_line(text),
            "Validation Error: In Texture::create_view: Texture with 'armature depth' label is invalid"
        );
        assert_eq!(one_line("Out of Memory"), "Out of Memory");
    }
}
