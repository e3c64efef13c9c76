//! The shadow of the model ([`RendererOptions::shadows`]): a shadow map drawn from the
//! shadow-casting directional light (the default rig's key light, or the scene's first
//! directional light, see [`crate::lights`]) before the frame, and sampled by the shader
//! with a 3×3 percentage-closer filter. Only that light's contribution is shadowed; the
//! other lights and the ambient term still reach shadowed surfaces, so a shadow darkens
//! without going black. Every opaque or alpha-masked triangle casts (both faces; masks are
//! not applied to the shadow); blended surfaces, points and lines cast none.
//!
//! The light's view is orthographic and encloses the bounding sphere of the scene's
//! conservative drawable bounds ([`Scene::culling_bounds`](armature_scenegraph::Scene::culling_bounds), cheap every frame), so every caster and receiver fits in the map;
//! a surface outside the map is lit. Acne is held off by a slope-scaled depth bias when
//! drawing the map, a depth bias of about one texel in the comparison and a normal offset
//! of one and a half texels, all in proportion to the scene's size.
//!
//! [`RendererOptions::shadows`]: crate::RendererOptions::shadows

use armature_scenegraph::{Aabb, Projection};
use glam::{Mat4, Vec3, Vec4};

use crate::camera::RenderCamera;
use crate::pipeline::DEPTH_FORMAT;

/// The shadow map's width and height in texels.
pub const SHADOW_MAP_SIZE: u32 = 2048;

/// The light's view of one frame: world to the shadow map's clip space, and the shader's
/// `shadow` field (texel size in uv, depth bias, normal offset in world units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowView {
    /// World to clip space of the shadow map (depth 0 nearest the light).
    pub view_projection: Mat4,
    /// x: texel size in uv; y: depth bias; z: normal offset (world units); w: unused.
    pub params: Vec4,
}

impl ShadowView {
    /// The orthographic view along `direction` (the light's travel direction) that
    /// encloses the bounding sphere of `bounds`; `None` for a direction that is not a
    /// finite non-zero vector or bounds that are not finite.
    pub fn enclosing(bounds: &Aabb, direction: Vec3) -> Option<Self> {
        let d = direction.try_normalize()?;
        if !bounds.min.is_finite() || !bounds.max.is_finite() {
            return None;
        }
        let center = bounds.center();
        let radius = ((bounds.max - bounds.min).length() * 0.5).max(1e-3);
        // The sphere spans depths [r, 3r] from the eye; a little slack either side.
        let eye = center - d * (2.0 * radius);
        let projection = Projection::Orthographic {
            xmag: radius,
            ymag: radius,
            znear: radius * 0.9,
            zfar: radius * 3.1,
        };
        let light = RenderCamera::look_at(eye, center, projection);
        let texel_world = 2.0 * radius / SHADOW_MAP_SIZE as f32;
        let depth_range = radius * 2.2;
        Some(ShadowView {
            view_projection: light.view_projection(1.0),
            params: Vec4::new(
                1.0 / SHADOW_MAP_SIZE as f32,
                texel_world / depth_range,
                1.5 * texel_world,
                0.0,
            ),
        })
    }
}

/// The shadow map's textures: the map itself (drawn only when shadows are on, made on
/// first use) and a 1×1 stand-in bound whenever the map cannot be (shadows off, or during
/// the shadow pass that writes the map), with the comparison sampler.
pub(crate) struct ShadowTextures {
    pub map: Option<wgpu::TextureView>,
    pub stand_in: wgpu::TextureView,
    pub sampler: wgpu::Sampler,
}

fn depth_texture(device: &wgpu::Device, size: u32, label: &str) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width: size,
                height: size,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        })
        .create_view(&wgpu::TextureViewDescriptor::default())
}

impl ShadowTextures {
    /// The stand-in and the sampler; no map yet.
    pub fn new(device: &wgpu::Device) -> Self {
        ShadowTextures {
            map: None,
            stand_in: depth_texture(device, 1, "armature shadow stand-in"),
            sampler: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("armature shadow"),
                address_mode_u: wgpu::AddressMode::ClampToEdge,
                address_mode_v: wgpu::AddressMode::ClampToEdge,
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                compare: Some(wgpu::CompareFunction::LessEqual),
                ..Default::default()
            }),
        }
    }

    /// Makes the map if it is not there yet; `true` when it was made now.
    pub fn ensure_map(&mut self, device: &wgpu::Device) -> bool {
        if self.map.is_some() {
            return false;
        }
        self.map = Some(depth_texture(
            device,
            SHADOW_MAP_SIZE,
            "armature shadow map",
        ));
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every corner of the bounds lands inside the map (x, y in [-1, 1], depth in [0, 1]),
    /// and points nearer the light have smaller depths.
    #[test]
    fn the_light_view_encloses_the_bounds() {
        let b = Aabb {
            min: Vec3::new(-20.0, 0.0, -20.0),
            max: Vec3::new(20.0, 17.0, 20.0),
        };
        for d in [
            Vec3::new(-0.3, -0.8, -0.5),
            Vec3::NEG_Y,
            Vec3::Y,
            Vec3::new(1.0, 0.0, 0.0),
        ] {
            let s = ShadowView::enclosing(&b, d).unwrap();
            for c in b.corners() {
                let p = s.view_projection.project_point3(c);
                assert!(p.x.abs() <= 1.0 && p.y.abs() <= 1.0, "{d} {c} -> {p}");
                assert!((0.0..=1.0).contains(&p.z), "{d} {c} -> {p}");
            }
            let near = s.view_projection.project_point3(b.center() - d.normalize());
            let far = s.view_projection.project_point3(b.center() + d.normalize());
            assert!(near.z < far.z);
        }
        assert_eq!(ShadowView::enclosing(&b, Vec3::ZERO), None);
        let s = ShadowView::enclosing(&b, Vec3::NEG_Y).unwrap();
        // One texel of a 2048 map over the sphere's diameter.
        let diameter = (b.max - b.min).length();
        assert!((s.params.z - 1.5 * diameter / 2048.0).abs() < 1e-5);
    }
}
