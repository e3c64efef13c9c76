//! Render pipelines: one per (topology, culling, winding, blending, polygon mode),
//! created when first needed and kept.

use std::collections::HashMap;

use armature_scenegraph::Topology;

use crate::gpu_mesh::{TANGENT_LAYOUT, Vertex};

/// The depth buffer's format (also the shadow map's).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// What distinguishes one pipeline from another.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PipelineKey {
    /// Points, lines or triangles.
    pub topology: Topology,
    /// Cull back faces (single-sided material).
    pub cull: bool,
    /// Front faces are clockwise: the nodes are mirrored.
    pub mirrored: bool,
    /// Alpha blending, without depth writes.
    pub blend: bool,
    /// Alpha masking: fragments below the material's cutoff are discarded.
    pub mask: bool,
    /// Draw triangle edges only.
    pub wireframe: bool,
    /// Deformed meshes (skinned and/or morphed in the vertex shader, `vs_deformed`, with
    /// bind groups 2 and 3); `mirrored` then means the joint matrices mirror.
    pub deformed: bool,
    /// The shadow pass: depth only (no fragment stage), single-sampled, into the shadow
    /// map from the shadow caster's view, both faces drawn.
    pub shadow: bool,
    /// The primitive has a tangent stream (vertex buffer 2,
    /// [`crate::gpu_mesh::tangent_stream`]): drawn by `vs_main_tangent` or
    /// `vs_deformed_tangent`, which pass the tangent frame on for normal maps.
    pub tangents: bool,
}

impl PipelineKey {
    /// The shadow pass's pipeline for what this one draws: triangles that are not
    /// blended cast (one pipeline for culled, mirrored and masked variants alike, since
    /// the shadow pass draws both faces and no fragments); `None` for the rest.
    pub fn shadow_caster(&self) -> Option<PipelineKey> {
        (self.topology == Topology::Triangles && !self.blend && !self.shadow).then_some(
            PipelineKey {
                topology: self.topology,
                cull: false,
                mirrored: false,
                blend: false,
                mask: false,
                wireframe: false,
                deformed: self.deformed,
                shadow: true,
                tangents: false,
            },
        )
    }

    /// The primitive state: the winding that counts as front flips for mirrored nodes, and
    /// the culled face stays the back one.
    pub fn primitive_state(&self) -> wgpu::PrimitiveState {
        let tris = self.topology == Topology::Triangles;
        wgpu::PrimitiveState {
            topology: match self.topology {
                Topology::Points => wgpu::PrimitiveTopology::PointList,
                Topology::Lines => wgpu::PrimitiveTopology::LineList,
                Topology::Triangles => wgpu::PrimitiveTopology::TriangleList,
            },
            strip_index_format: None,
            front_face: if self.mirrored {
                wgpu::FrontFace::Cw
            } else {
                wgpu::FrontFace::Ccw
            },
            cull_mode: (tris && self.cull && !self.wireframe && !self.shadow)
                .then_some(wgpu::Face::Back),
            unclipped_depth: false,
            polygon_mode: if tris && self.wireframe && !self.shadow {
                wgpu::PolygonMode::Line
            } else {
                wgpu::PolygonMode::Fill
            },
            conservative: false,
        }
    }
}

/// The bind group layouts, the shader and the pipelines made so far.
pub struct Pipelines {
    /// Group 0: frame uniforms, the instance storage buffer, the shadow map and its
    /// comparison sampler.
    pub frame_layout: wgpu::BindGroupLayout,
    /// Group 1: material uniforms and five (texture, sampler) pairs: base colour,
    /// metallic-roughness, occlusion, emissive, normal.
    pub material_layout: wgpu::BindGroupLayout,
    /// Group 2 of deformed pipelines: joint matrices, morph weights and the per-node
    /// deformation records (storage buffers, see [`crate::deform`]).
    pub deform_layout: wgpu::BindGroupLayout,
    /// Group 3 of deformed pipelines: one primitive's counts (uniform), skinning
    /// influences and morph deltas (storage buffers).
    pub primitive_deform_layout: wgpu::BindGroupLayout,
    layout: wgpu::PipelineLayout,
    deformed_layout: wgpu::PipelineLayout,
    shader: wgpu::ShaderModule,
    format: wgpu::TextureFormat,
    /// The depth format of the colour passes (the shadow pass keeps [`DEPTH_FORMAT`]).
    depth: wgpu::TextureFormat,
    samples: u32,
    cache: HashMap<PipelineKey, wgpu::RenderPipeline>,
}

/// A uniform buffer binding.
fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A read-only storage buffer binding of the vertex stage.
fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// Group 0: frame uniforms, the instance storage buffer, the shadow map and its
/// comparison sampler.
fn frame_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("armature frame"),
        entries: &[
            uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
            storage_entry(1),
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Depth,
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 3,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                count: None,
            },
        ],
    })
}

/// Group 1: material uniforms and a (texture, sampler) pair per material slot.
fn material_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let mut entries = vec![uniform_entry(0, wgpu::ShaderStages::FRAGMENT)];
    for slot in 0..crate::materials::SLOTS as u32 {
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: 1 + 2 * slot,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        });
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: 2 + 2 * slot,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        });
    }
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("armature material"),
        entries: &entries,
    })
}

impl Pipelines {
    /// Compiles the shader and makes the layouts for targets of `format` with `samples`
    /// samples per pixel.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, samples: u32) -> Self {
        Pipelines::with_depth(device, format, DEPTH_FORMAT, samples)
    }

    /// [`Pipelines::new`] testing depth in `depth` (a format with a depth aspect) instead
    /// of [`DEPTH_FORMAT`].
    pub fn with_depth(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        depth: wgpu::TextureFormat,
        samples: u32,
    ) -> Self {
        let frame_layout = frame_layout(device);
        let material_layout = material_layout(device);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("armature"),
            bind_group_layouts: &[Some(&frame_layout), Some(&material_layout)],
            immediate_size: 0,
        });
        let deform_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("armature deform"),
            entries: &[storage_entry(0), storage_entry(1), storage_entry(2)],
        });
        let primitive_deform_layout =
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("armature primitive deform"),
                entries: &[
                    uniform_entry(0, wgpu::ShaderStages::VERTEX),
                    storage_entry(1),
                    storage_entry(2),
                ],
            });
        let deformed_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("armature deformed"),
            bind_group_layouts: &[
                Some(&frame_layout),
                Some(&material_layout),
                Some(&deform_layout),
                Some(&primitive_deform_layout),
            ],
            immediate_size: 0,
        });
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("armature shader"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shader.wgsl").into()),
        });
        Pipelines {
            frame_layout,
            material_layout,
            deform_layout,
            primitive_deform_layout,
            layout,
            deformed_layout,
            shader,
            format,
            depth,
            samples,
            cache: HashMap::new(),
        }
    }

    /// The number of pipelines created so far.
    pub fn len(&self) -> usize {
        self.cache.len()
    }

    /// `true` before the first pipeline is made.
    pub fn is_empty(&self) -> bool {
        self.cache.is_empty()
    }

    /// The pipeline for `key` if it was made already.
    pub fn cached(&self, key: PipelineKey) -> Option<&wgpu::RenderPipeline> {
        self.cache.get(&key)
    }

    /// The pipeline for `key`, made on first use.
    pub fn get(&mut self, device: &wgpu::Device, key: PipelineKey) -> &wgpu::RenderPipeline {
        let layout = if key.deformed {
            &self.deformed_layout
        } else {
            &self.layout
        };
        let (shader, format, samples) = (&self.shader, self.format, self.samples);
        let depth = if key.shadow { DEPTH_FORMAT } else { self.depth };
        self.cache.entry(key).or_insert_with(|| {
            let flag = |b: bool| if b { 1.0 } else { 0.0 };
            let constants = [
                ("TRIANGLES", flag(key.topology == Topology::Triangles)),
                ("ALPHA_MASK", flag(key.mask)),
            ];
            let vertex_constants = [("SHADOW_PASS", flag(key.shadow))];
            let instance_layout = wgpu::VertexBufferLayout {
                array_stride: 4,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![4 => Uint32],
            };
            let buffers = [
                Some(Vertex::LAYOUT),
                Some(instance_layout),
                Some(TANGENT_LAYOUT),
            ];
            let color_targets = [Some(wgpu::ColorTargetState {
                format,
                blend: key.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })];
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(if key.shadow {
                    "armature shadow pipeline"
                } else {
                    "armature pipeline"
                }),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: shader,
                    entry_point: Some(match (key.deformed, key.tangents) {
                        (false, false) => "vs_main",
                        (false, true) => "vs_main_tangent",
                        (true, false) => "vs_deformed",
                        (true, true) => "vs_deformed_tangent",
                    }),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &vertex_constants,
                        ..Default::default()
                    },
                    buffers: &buffers[..if key.tangents { 3 } else { 2 }],
                },
                primitive: key.primitive_state(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: depth,
                    depth_write_enabled: Some(!key.blend),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: wgpu::StencilState::default(),
                    bias: if key.shadow {
                        // Slope-scaled: steep faces (as the caster sees them) move back most.
                        wgpu::DepthBiasState {
                            constant: 0,
                            slope_scale: 1.5,
                            clamp: 0.0,
                        }
                    } else {
                        wgpu::DepthBiasState::default()
                    },
                }),
                multisample: wgpu::MultisampleState {
                    count: if key.shadow { 1 } else { samples },
                    mask: !0,
                    alpha_to_coverage_enabled: false,
                },
                fragment: (!key.shadow).then(|| wgpu::FragmentState {
                    module: shader,
                    entry_point: Some("fs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        ..Default::default()
                    },
                    targets: &color_targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirrored_nodes_flip_the_front_face_not_the_culled_face() {
        let key = PipelineKey {
            topology: Topology::Triangles,
            cull: true,
            mirrored: false,
            blend: false,
            mask: false,
            wireframe: false,
            deformed: false,
            shadow: false,
            tangents: false,
        };
        let plain = key.primitive_state();
        let mirrored = PipelineKey {
            mirrored: true,
            ..key
        }
        .primitive_state();
        assert_eq!(plain.front_face, wgpu::FrontFace::Ccw);
        assert_eq!(mirrored.front_face, wgpu::FrontFace::Cw);
        assert_eq!(plain.cull_mode, Some(wgpu::Face::Back));
        assert_eq!(mirrored.cull_mode, Some(wgpu::Face::Back));
        let lines = PipelineKey {
            topology: Topology::Lines,
            ..key
        }
        .primitive_state();
        assert_eq!(lines.topology, wgpu::PrimitiveTopology::LineList);
        assert_eq!(lines.cull_mode, None);
        // The shadow pass draws both faces filled, whatever the material says.
        let shadow = PipelineKey {
            shadow: true,
            wireframe: true,
            ..key
        }
        .primitive_state();
        assert_eq!(shadow.cull_mode, None);
        assert_eq!(shadow.polygon_mode, wgpu::PolygonMode::Fill);
    }
}
