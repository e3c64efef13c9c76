//! Materials and textures on the GPU: a uniform buffer and bind group per material, each
//! texture uploaded once (sRGB, with mipmaps), samplers shared by their settings.

use std::collections::HashMap;

use armature_scenegraph::material::{Filter, Sampler, Wrap};
use armature_scenegraph::{AlphaMode, Material, MaterialId, Scene, Texture, TextureId, TextureRef};
use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::error::{RenderError, Result};

/// The texture slots a material binds, in binding order.
pub const SLOTS: usize = 5;
/// Slot of the base colour texture (sRGB).
pub const BASE: usize = 0;
/// Slot of the metallic-roughness texture (linear; G roughness, B metallic).
pub const METALLIC_ROUGHNESS: usize = 1;
/// Slot of the occlusion texture (linear; R).
pub const OCCLUSION: usize = 2;
/// Slot of the emissive texture (sRGB).
pub const EMISSIVE: usize = 3;
/// Slot of the tangent-space normal map (linear; RGB the normal, `2 c − 1`).
pub const NORMAL: usize = 4;

/// A material as the shader reads it (256 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct MaterialUniform {
    /// Linear RGBA base colour factor.
    pub base_color: [f32; 4],
    /// rgb: emissive × strength.
    pub emissive: [f32; 4],
    /// metallic, roughness, alpha cutoff, unlit (0/1).
    pub params: [f32; 4],
    /// alpha mode (0 opaque, 1 mask, 2 blend), double-sided (0/1), occlusion strength.
    pub flags: [f32; 4],
    /// Per slot but the normal map's: 1 when its texture is bound.
    pub textured: [f32; 4],
    /// The normal map: 1 when bound, its `scale` (x and y of the sampled normal).
    pub normal: [f32; 4],
    /// Per slot: the texture transform's two rows acting on (u, v, 1).
    pub uv: [[[f32; 4]; 2]; SLOTS],
}

fn slot_refs(m: &Material) -> [Option<TextureRef>; SLOTS] {
    [
        m.base_color_texture,
        m.metallic_roughness_texture,
        m.occlusion_texture,
        m.emissive_texture,
        m.normal_texture,
    ]
}

/// Whether slot `i` holds colour (sRGB) data.
fn slot_srgb(i: usize) -> bool {
    i == BASE || i == EMISSIVE
}

impl MaterialUniform {
    /// Packs a material; `textured[i]` tells whether slot `i`'s texture is bound.
    pub fn new(m: &Material, textured: [bool; SLOTS]) -> Self {
        let (mode, cutoff) = match m.alpha_mode {
            AlphaMode::Opaque => (0.0, 0.0),
            AlphaMode::Mask { cutoff } => (1.0, cutoff),
            AlphaMode::Blend => (2.0, 0.0),
        };
        let refs = slot_refs(m);
        let uv = std::array::from_fn(|i| {
            let t = refs[i]
                .and_then(|t| t.transform)
                .map(|t| t.matrix())
                .unwrap_or(glam::Mat3::IDENTITY);
            [
                [t.x_axis.x, t.y_axis.x, t.z_axis.x, 0.0],
                [t.x_axis.y, t.y_axis.y, t.z_axis.y, 0.0],
            ]
        });
        let on = |b: bool| if b { 1.0 } else { 0.0 };
        MaterialUniform {
            base_color: m.base_color.to_array(),
            emissive: (m.emissive * m.emissive_strength).extend(0.0).to_array(),
            params: [m.metallic, m.roughness, cutoff, on(m.unlit)],
            flags: [mode, on(m.double_sided), m.occlusion_strength, 0.0],
            textured: [
                on(textured[BASE]),
                on(textured[METALLIC_ROUGHNESS]),
                on(textured[OCCLUSION]),
                on(textured[EMISSIVE]),
            ],
            normal: [on(textured[NORMAL]), m.normal_scale, 0.0, 0.0],
            uv,
        }
    }
}

struct GpuMaterial {
    source: Material,
    /// The revision of each slot's texture when the bind group was made (`None`: unbound).
    texture_revisions: [Option<u64>; SLOTS],
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// The GPU side of the scene's materials and textures.
pub struct Materials {
    default: GpuMaterial,
    materials: HashMap<MaterialId, GpuMaterial>,
    /// Uploaded textures by (id, sRGB), with the revision they were uploaded from.
    textures: HashMap<(TextureId, bool), (u64, wgpu::TextureView)>,
    /// The format each uploaded texture has on the GPU (RGBA8, or a block format for KTX 2:
    /// [`crate::basis`]).
    formats: HashMap<(TextureId, bool), wgpu::TextureFormat>,
    samplers: HashMap<Sampler, wgpu::Sampler>,
    white: wgpu::TextureView,
}

fn texture_label(_id: TextureId, t: &Texture) -> String {
    match &t.name {
        Some(n) => format!("\"{n}\""),
        None => "(unnamed)".to_owned(),
    }
}

fn address(w: Wrap) -> wgpu::AddressMode {
    match w {
        Wrap::Repeat => wgpu::AddressMode::Repeat,
        Wrap::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
        Wrap::ClampToEdge => wgpu::AddressMode::ClampToEdge,
    }
}

fn filter(f: Filter) -> wgpu::FilterMode {
    match f {
        Filter::Nearest => wgpu::FilterMode::Nearest,
        Filter::Linear => wgpu::FilterMode::Linear,
    }
}

fn mip_filter(f: Filter) -> wgpu::MipmapFilterMode {
    match f {
        Filter::Nearest => wgpu::MipmapFilterMode::Nearest,
        Filter::Linear => wgpu::MipmapFilterMode::Linear,
    }
}

/// Halves an RGBA8 image (each side rounded down, at least 1) with a 2×2 box filter;
/// colour channels of sRGB data are averaged in linear light, alpha always linearly.
pub fn downsample(src: &[u8], w: u32, h: u32, srgb: bool) -> Vec<u8> {
    let to_linear: [f32; 256] = std::array::from_fn(|i| {
        let c = i as f32 / 255.0;
        if !srgb {
            c
        } else if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    });
    const STEPS: usize = 4096;
    let from_linear: Vec<u8> = (0..=STEPS)
        .map(|i| {
            let c = i as f32 / STEPS as f32;
            let e = if !srgb {
                c
            } else if c <= 0.0031308 {
                c * 12.92
            } else {
                1.055 * c.powf(1.0 / 2.4) - 0.055
            };
            (e * 255.0 + 0.5) as u8
        })
        .collect();
    let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
    let (w, h) = (w as usize, h as usize);
    let mut out = Vec::with_capacity(nw as usize * nh as usize * 4);
    for y in 0..nh as usize {
        let (y0, y1) = ((2 * y).min(h - 1), (2 * y + 1).min(h - 1));
        for x in 0..nw as usize {
            let (x0, x1) = ((2 * x).min(w - 1), (2 * x + 1).min(w - 1));
            let px = |xx: usize, yy: usize| &src[(yy * w + xx) * 4..][..4];
            let q = [px(x0, y0), px(x1, y0), px(x0, y1), px(x1, y1)];
            for c in 0..3 {
                let sum: f32 = q.iter().map(|p| to_linear[p[c] as usize]).sum();
                out.push(from_linear[((sum * 0.25) * STEPS as f32 + 0.5) as usize]);
            }
            let a: u32 = q.iter().map(|p| p[3] as u32).sum();
            out.push(((a + 2) / 4) as u8);
        }
    }
    out
}

/// Make a sampler for glTF sampler settings.
fn make_sampler(device: &wgpu::Device, key: Sampler) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("armature sampler"),
        address_mode_u: address(key.wrap_u),
        address_mode_v: address(key.wrap_v),
        mag_filter: filter(key.mag_filter),
        min_filter: filter(key.min_filter),
        mipmap_filter: if key.mipmaps {
            mip_filter(key.min_filter)
        } else {
            wgpu::MipmapFilterMode::Nearest
        },
        lod_max_clamp: if key.mipmaps { 32.0 } else { 0.0 },
        ..Default::default()
    })
}

/// A texture's full mip chain down to 1×1, base first: the file's own levels
/// (`Texture::mip_levels`, a KTX 2 texture's) as long as each has its size, the rest
/// box-filtered on the CPU from the last of them.
fn mip_chain(t: &Texture, srgb: bool) -> Vec<(u32, u32, Vec<u8>)> {
    let mut levels = vec![(t.width, t.height, t.rgba8.clone())];
    for (i, level) in t.mip_levels.iter().enumerate() {
        let (w, h) = ((t.width >> (i + 1)).max(1), (t.height >> (i + 1)).max(1));
        let (lw, lh) = levels.last().map_or((1, 1), |l| (l.0, l.1));
        if (lw == 1 && lh == 1) || level.len() != w as usize * h as usize * 4 {
            break;
        }
        levels.push((w, h, level.clone()));
    }
    while let Some(&(w, h, ref last)) = levels.last().filter(|l| l.0 > 1 || l.1 > 1) {
        let next = downsample(last, w, h, srgb);
        levels.push(((w / 2).max(1), (h / 2).max(1), next));
    }
    levels
}

/// Uploads a texture (sRGB or linear) with a full mip chain (see [`mip_chain`]), or a KTX 2
/// one block-compressed where the device allows ([`crate::basis::upload`]); the view and
/// the format on the GPU.
/// A sampled 2D texture of `t`'s size with `mip_levels` levels of `format`, filled from
/// `data` (the levels one after another, largest first).
pub(crate) fn create_2d(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    t: &Texture,
    mip_levels: u32,
    format: wgpu::TextureFormat,
    data: &[u8],
) -> wgpu::Texture {
    device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: t.name.as_deref(),
            size: wgpu::Extent3d {
                width: t.width,
                height: t.height,
                depth_or_array_layers: 1,
            },
            mip_level_count: mip_levels,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        data,
    )
}

fn upload_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    id: TextureId,
    t: &Texture,
    srgb: bool,
) -> Result<(wgpu::TextureView, wgpu::TextureFormat)> {
    let max = device.limits().max_texture_dimension_2d;
    let bad = |reason: String| RenderError::InvalidTexture {
        texture: texture_label(id, t),
        reason,
    };
    if t.width == 0 || t.height == 0 || t.width > max || t.height > max {
        return Err(bad(format!(
            "its size {}x{} is not between 1 and {max} pixels a side",
            t.width, t.height
        )));
    }
    let expected = t.width as usize * t.height as usize * 4;
    if t.rgba8.len() != expected {
        return Err(bad(format!(
            "it has {} bytes but {}x{} RGBA needs {expected}",
            t.rgba8.len(),
            t.width,
            t.height
        )));
    }
    if let Some((texture, format)) = crate::basis::upload(device, queue, t, srgb) {
        return Ok((
            texture.create_view(&wgpu::TextureViewDescriptor::default()),
            format,
        ));
    }
    let levels = mip_chain(t, srgb);
    let mut data = Vec::with_capacity(levels.iter().map(|l| l.2.len()).sum());
    for l in &levels {
        data.extend_from_slice(&l.2);
    }
    let format = if srgb {
        wgpu::TextureFormat::Rgba8UnormSrgb
    } else {
        wgpu::TextureFormat::Rgba8Unorm
    };
    let texture = create_2d(device, queue, t, levels.len() as u32, format, &data);
    Ok((
        texture.create_view(&wgpu::TextureViewDescriptor::default()),
        format,
    ))
}

impl Materials {
    /// The default material and a 1×1 white texture for untextured materials.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, layout: &wgpu::BindGroupLayout) -> Self {
        let white = device
            .create_texture_with_data(
                queue,
                &wgpu::TextureDescriptor {
                    label: Some("armature white"),
                    size: wgpu::Extent3d {
                        width: 1,
                        height: 1,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::Rgba8UnormSrgb,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                &[255; 4],
            )
            .create_view(&wgpu::TextureViewDescriptor::default());
        let mut samplers = HashMap::new();
        let default = Self::make(
            device,
            layout,
            &mut samplers,
            &white,
            [None; SLOTS],
            &Material::default(),
        );
        Materials {
            default,
            materials: HashMap::new(),
            textures: HashMap::new(),
            formats: HashMap::new(),
            samplers,
            white,
        }
    }

    fn make(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        samplers: &mut HashMap<Sampler, wgpu::Sampler>,
        white: &wgpu::TextureView,
        textures: [Option<(&wgpu::TextureView, Sampler)>; SLOTS],
        m: &Material,
    ) -> GpuMaterial {
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: m.name.as_deref(),
            contents: bytemuck::bytes_of(&MaterialUniform::new(m, textures.map(|t| t.is_some()))),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        for t in &textures {
            let key = t.map(|t| t.1).unwrap_or_default();
            samplers
                .entry(key)
                .or_insert_with(|| make_sampler(device, key));
        }
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }];
        for (i, t) in textures.iter().enumerate() {
            let key = t.map(|t| t.1).unwrap_or_default();
            entries.push(wgpu::BindGroupEntry {
                binding: 1 + 2 * i as u32,
                resource: wgpu::BindingResource::TextureView(t.map_or(white, |t| t.0)),
            });
            entries.push(wgpu::BindGroupEntry {
                binding: 2 + 2 * i as u32,
                resource: wgpu::BindingResource::Sampler(&samplers[&key]),
            });
        }
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: m.name.as_deref(),
            layout,
            entries: &entries,
        });
        GpuMaterial {
            source: m.clone(),
            texture_revisions: [None; SLOTS],
            buffer,
            bind_group,
        }
    }

    /// Makes sure `id` (or the default material for `None` or a missing id) is on the GPU
    /// and matches the scene's copy: a changed material is rewritten, a new texture or one
    /// changed since its upload (by its revision in the scene's assets) uploaded.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layout: &wgpu::BindGroupLayout,
        scene: &Scene,
        id: Option<MaterialId>,
    ) -> Result<()> {
        let Some((id, m)) = id.and_then(|id| scene.assets.materials.get(id).map(|m| (id, m)))
        else {
            return Ok(());
        };
        let refs = slot_refs(m);
        let revisions = refs.map(|r| r.and_then(|r| scene.assets.textures.revision(r.texture)));
        if let Some(g) = self.materials.get(&id)
            && g.texture_revisions == revisions
        {
            if g.source == *m {
                return Ok(());
            }
            if slot_refs(&g.source) == refs {
                let bound = std::array::from_fn(|i| {
                    refs[i].is_some_and(|t| self.textures.contains_key(&(t.texture, slot_srgb(i))))
                });
                queue.write_buffer(
                    &g.buffer,
                    0,
                    bytemuck::bytes_of(&MaterialUniform::new(m, bound)),
                );
                self.materials.get_mut(&id).expect("checked above").source = m.clone();
                return Ok(());
            }
        }
        let mut samplers = [Sampler::default(); SLOTS];
        let mut present = [false; SLOTS];
        for (i, r) in refs.iter().enumerate() {
            let Some(tref) = r else { continue };
            let Some(t) = scene.assets.textures.get(tref.texture) else {
                continue;
            };
            let key = (tref.texture, slot_srgb(i));
            let revision = revisions[i].unwrap_or_default();
            if self.textures.get(&key).is_none_or(|(r, _)| *r != revision) {
                let (view, format) = upload_texture(device, queue, tref.texture, t, key.1)?;
                self.textures.insert(key, (revision, view));
                self.formats.insert(key, format);
            }
            samplers[i] = t.sampler;
            present[i] = true;
        }
        let textures: [Option<(&wgpu::TextureView, Sampler)>; SLOTS] = std::array::from_fn(|i| {
            let r = refs[i].filter(|_| present[i])?;
            Some((&self.textures[&(r.texture, slot_srgb(i))].1, samplers[i]))
        });
        let mut g = Self::make(device, layout, &mut self.samplers, &self.white, textures, m);
        g.texture_revisions = std::array::from_fn(|i| revisions[i].filter(|_| present[i]));
        self.materials.insert(id, g);
        Ok(())
    }

    /// The bind group of a prepared material (the default one for `None` or an unknown id).
    pub fn bind_group(&self, id: Option<MaterialId>) -> &wgpu::BindGroup {
        id.and_then(|id| self.materials.get(&id))
            .map_or(&self.default.bind_group, |g| &g.bind_group)
    }

    /// The material drawn for `id` (the default one for `None` or an unknown id).
    pub fn material(&self, id: Option<MaterialId>) -> &Material {
        id.and_then(|id| self.materials.get(&id))
            .map_or(&self.default.source, |g| &g.source)
    }

    /// The format texture `id` was uploaded in, as sRGB (colour slots) or linear data;
    /// `None` when it is not uploaded that way.
    pub fn texture_format(&self, id: TextureId, srgb: bool) -> Option<wgpu::TextureFormat> {
        self.formats.get(&(id, srgb)).copied()
    }

    /// Drops every uploaded material and texture.
    pub fn clear(&mut self) {
        self.materials.clear();
        self.textures.clear();
        self.formats.clear();
    }

    /// Drops materials and textures no longer in the scene's assets.
    pub fn retain_present(&mut self, scene: &Scene) {
        self.materials
            .retain(|id, _| scene.assets.materials.contains_key(*id));
        self.textures
            .retain(|(id, _), _| scene.assets.textures.contains_key(*id));
        self.formats
            .retain(|(id, _), _| scene.assets.textures.contains_key(*id));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_mips_average_in_linear_light() {
        // Black and white average to 50 % linear grey, which is sRGB 188, not 128.
        let src = [
            0, 0, 0, 255, 255, 255, 255, 255, 0, 0, 0, 255, 255, 255, 255, 255,
        ];
        assert_eq!(downsample(&src, 2, 2, true), vec![188, 188, 188, 255]);
        assert_eq!(downsample(&src, 2, 2, false), vec![128, 128, 128, 255]);
        // Odd sizes round down; a 1×3 column keeps its width.
        assert_eq!(downsample(&[10; 12], 1, 3, false).len(), 4);
    }

    #[test]
    fn a_files_own_mip_levels_are_kept_and_the_chain_completed() {
        let texture = |mip_levels: Vec<Vec<u8>>| Texture {
            name: None,
            width: 4,
            height: 2,
            rgba8: vec![255; 4 * 2 * 4],
            mip_levels,
            sampler: Default::default(),
            basis: None,
        };
        // 4×2 → 2×1 (the file's, unlike a filter of the base) → 1×1 (made from it).
        let chain = mip_chain(&texture(vec![vec![7; 2 * 4]]), false);
        let sizes: Vec<(u32, u32)> = chain.iter().map(|l| (l.0, l.1)).collect();
        assert_eq!(sizes, [(4, 2), (2, 1), (1, 1)]);
        assert_eq!(chain[1].2, vec![7; 8]);
        assert_eq!(chain[2].2, vec![7; 4]);
        // A level of the wrong size ends the file's levels there; none: all made.
        let made = mip_chain(&texture(vec![]), false);
        assert_eq!(mip_chain(&texture(vec![vec![7; 5]]), false), made);
        assert_eq!(made[1].2, vec![255; 8]);
    }
}
