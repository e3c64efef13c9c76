//! Materials (glTF metallic-roughness) and textures.

use glam::{Vec2, Vec3, Vec4};

use crate::asset_id::{MaterialId, TextureId};

/// Component: overrides the materials of the node's mesh primitives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MaterialRef(pub MaterialId);

/// How alpha is used.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AlphaMode {
    /// Alpha is ignored.
    #[default]
    Opaque,
    /// Fragments with alpha below the cutoff are discarded.
    Mask {
        /// The cutoff (glTF default 0.5).
        cutoff: f32,
    },
    /// Alpha blending.
    Blend,
}

/// KHR_texture_transform: `uv' = offset + R(rotation) · (scale ⊙ uv)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureTransform {
    /// UV offset.
    pub offset: Vec2,
    /// Counter-clockwise rotation in radians.
    pub rotation: f32,
    /// UV scale.
    pub scale: Vec2,
}

impl Default for TextureTransform {
    fn default() -> Self {
        TextureTransform {
            offset: Vec2::ZERO,
            rotation: 0.0,
            scale: Vec2::ONE,
        }
    }
}

impl TextureTransform {
    /// The transform as a 3×3 matrix acting on `(u, v, 1)`, as KHR_texture_transform
    /// defines it (translation · rotation · scale, with glTF's rotation sign).
    pub fn matrix(&self) -> glam::Mat3 {
        let (s, c) = self.rotation.sin_cos();
        let t = glam::Mat3::from_cols(Vec3::X, Vec3::Y, self.offset.extend(1.0));
        let r = glam::Mat3::from_cols(Vec3::new(c, -s, 0.0), Vec3::new(s, c, 0.0), Vec3::Z);
        let sc = glam::Mat3::from_diagonal(self.scale.extend(1.0));
        t * r * sc
    }
}

/// A material's use of a texture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRef {
    /// The texture.
    pub texture: TextureId,
    /// Which texture-coordinate set it reads (Armature draws set 0).
    pub tex_coord: u32,
    /// KHR_texture_transform, if given.
    pub transform: Option<TextureTransform>,
}

/// A physically based material (glTF metallic-roughness, with the common extensions).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The material's name.
    pub name: Option<String>,
    /// Linear RGBA base colour factor.
    pub base_color: Vec4,
    /// Base colour texture (sRGB), multiplied with the factor.
    pub base_color_texture: Option<TextureRef>,
    /// Metalness, 0 to 1.
    pub metallic: f32,
    /// Perceptual roughness, 0 to 1.
    pub roughness: f32,
    /// Linear emissive colour.
    pub emissive: Vec3,
    /// KHR_materials_emissive_strength multiplier.
    pub emissive_strength: f32,
    /// How alpha is used.
    pub alpha_mode: AlphaMode,
    /// Draw both faces (no back-face culling).
    pub double_sided: bool,
    /// KHR_materials_unlit: draw the base colour without lighting.
    pub unlit: bool,
    /// Metalness (blue channel) and roughness (green channel) texture, multiplied with
    /// the factors.
    pub metallic_roughness_texture: Option<TextureRef>,
    /// Tangent-space normal map.
    pub normal_texture: Option<TextureRef>,
    /// Scale of the normal map's x and y.
    pub normal_scale: f32,
    /// Ambient-occlusion texture (red channel).
    pub occlusion_texture: Option<TextureRef>,
    /// How strongly the occlusion texture applies, 0 to 1.
    pub occlusion_strength: f32,
    /// Emissive texture (sRGB), multiplied with the emissive colour.
    pub emissive_texture: Option<TextureRef>,
}

impl Default for Material {
    /// glTF's default material: white, fully metallic, fully rough.
    fn default() -> Self {
        Material {
            name: None,
            base_color: Vec4::ONE,
            base_color_texture: None,
            metallic: 1.0,
            roughness: 1.0,
            emissive: Vec3::ZERO,
            emissive_strength: 1.0,
            alpha_mode: AlphaMode::Opaque,
            double_sided: false,
            unlit: false,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            occlusion_texture: None,
            occlusion_strength: 1.0,
            emissive_texture: None,
        }
    }
}

impl Material {
    /// A plain dielectric material of a linear RGB colour.
    pub fn from_color(rgb: Vec3) -> Self {
        Material {
            base_color: rgb.extend(1.0),
            metallic: 0.0,
            roughness: 0.5,
            ..Default::default()
        }
    }
}

/// Texture filtering.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Filter {
    /// Nearest texel.
    Nearest,
    /// Linear interpolation.
    #[default]
    Linear,
}

/// Texture coordinate wrapping.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    /// Repeat.
    #[default]
    Repeat,
    /// Mirrored repeat.
    MirroredRepeat,
    /// Clamp to the edge.
    ClampToEdge,
}

/// Sampler settings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Sampler {
    /// Magnification filter.
    pub mag_filter: Filter,
    /// Minification filter.
    pub min_filter: Filter,
    /// Use mipmaps when minifying.
    pub mipmaps: bool,
    /// Wrapping along u.
    pub wrap_u: Wrap,
    /// Wrapping along v.
    pub wrap_v: Wrap,
}

/// A decoded image with its sampler: 8-bit RGBA, row-major, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// The texture's (or image's) name.
    pub name: Option<String>,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes.
    pub rgba8: Vec<u8>,
    /// The mip levels below the base that the file gave (a KTX 2 texture's), each
    /// `max(1, w >> i) × max(1, h >> i) × 4` bytes for level `i = 1, 2, …`; empty when the
    /// renderer is to make them (PNG, JPEG, WebP).
    pub mip_levels: Vec<Vec<u8>>,
    /// Sampler settings.
    pub sampler: Sampler,
    /// KHR_texture_basisu: the KTX 2 file (Basis Universal) that `rgba8` and `mip_levels`
    /// were transcoded from, kept so a renderer can transcode it to a GPU block format
    /// (BC7, ASTC, ETC2) instead of uploading RGBA8; `None` for other images.
    pub basis: Option<std::sync::Arc<[u8]>>,
}
