//! Materials (metallic-roughness factors, base colour texture, alpha, double-sided,
//! emissive, KHR_texture_transform, KHR_materials_emissive_strength,
//! KHR_materials_unlit), textures with their samplers, and image decoding.
//!
//! A missing or undecodable image is a warning: the material keeps its factors and has
//! no texture. A refused URI (see the trust rules) is an error.

use std::io::Cursor;
use std::rc::Rc;

use armature_scenegraph::material::{Filter, Sampler, TextureTransform, Wrap};
use armature_scenegraph::{AlphaMode, Material, Scene, Texture, TextureId, TextureRef};
use glam::{Vec2, Vec3, Vec4};
use gltf::texture::{MagFilter, MinFilter, WrappingMode};

use crate::error::{LoadError, Result};
use crate::gltf::document::Buffers;
use crate::gltf::summary::ImageRead;
use crate::gltf::uri::{self, Resolver};
use crate::options::Limits;

/// Loads textures on first use, each once.
pub struct Textures<'r, 'o, 'b, 'a> {
    /// The resolver for image URIs.
    pub resolver: &'r Resolver<'o>,
    /// The buffers (for images in buffer views).
    pub buffers: &'b Buffers<'a>,
    /// `slots[i]`: `None` not tried yet, `Some(None)` failed, `Some(Some(id))` loaded.
    pub slots: Vec<Option<Option<TextureId>>>,
    /// Decoded images by image index (textures sharing an image decode it once), with
    /// the same three states.
    pub images: Vec<Option<Option<Rc<Decoded>>>>,
    /// By image index, the size and header of each image whose encoded bytes were read
    /// (also when they did not decode), for the file's
    /// [`GltfSummary`](crate::gltf::summary::GltfSummary), which then does not read the
    /// image again; `None` for an image not read.
    pub reads: Vec<Option<ImageRead>>,
}

/// A decoded image: width, height, RGBA8 pixels, the mip levels below the base the file
/// gave (KTX 2; empty for PNG, JPEG and WebP, whose levels the renderer makes), and a KTX 2
/// file's own bytes (`Texture::basis`).
pub type Decoded = (
    u32,
    u32,
    Vec<u8>,
    Vec<Vec<u8>>,
    Option<std::sync::Arc<[u8]>>,
);

impl Textures<'_, '_, '_, '_> {
    /// The texture asset for a glTF texture, decoding its image the first time.
    fn get(
        &mut self,
        tex: &gltf::Texture<'_>,
        scene: &mut Scene,
        warnings: &mut Vec<String>,
    ) -> Result<Option<TextureId>> {
        let i = tex.index();
        if let Some(done) = self.slots.get(i).copied().flatten() {
            return Ok(done);
        }
        let image = tex.source();
        let decoded = match self.images.get(image.index()).cloned().flatten() {
            Some(d) => d,
            None => {
                let d = self.decode(&image, warnings)?.map(Rc::new);
                if let Some(slot) = self.images.get_mut(image.index()) {
                    *slot = Some(d.clone());
                }
                d
            }
        };
        let loaded = decoded.map(|d| {
            scene.assets.textures.insert(Texture {
                name: tex.name().or(image.name()).map(str::to_owned),
                width: d.0,
                height: d.1,
                rgba8: d.2.clone(),
                mip_levels: d.3.clone(),
                sampler: sampler(&tex.sampler()),
                basis: d.4.clone(),
            })
        });
        if let Some(slot) = self.slots.get_mut(i) {
            *slot = Some(loaded);
        }
        Ok(loaded)
    }

    /// Decodes an image; `Ok(None)` (with a warning) when it is missing or undecodable.
    /// Once its bytes are read, their size and header go into `reads`.
    fn decode(
        &mut self,
        image: &gltf::Image<'_>,
        warnings: &mut Vec<String>,
    ) -> Result<Option<Decoded>> {
        let limits = &self.resolver.options.limits;
        let label = format!("images[{}]", image.index());
        // The image as the warnings name it: its index and where its bytes are.
        let named = match image.source() {
            gltf::image::Source::Uri { uri, .. } if uri.starts_with("data:") => {
                format!("{label} (a data: URI)")
            }
            gltf::image::Source::Uri { uri, .. } => format!("{label} ({})", uri::short(uri)),
            gltf::image::Source::View { view, .. } => {
                format!("{label} (in bufferViews[{}])", view.index())
            }
        };
        let (bytes, mime) = match image.source() {
            gltf::image::Source::View { view, mime_type } => (
                self.buffers.view(&view)?.to_vec(),
                Some(mime_type.to_owned()),
            ),
            gltf::image::Source::Uri { uri, mime_type } => {
                match self.resolver.read(uri, limits.max_file_bytes, &label) {
                    Ok(b) => (
                        b,
                        mime_type
                            .map(str::to_owned)
                            .or_else(|| Resolver::data_mime(uri).map(str::to_owned)),
                    ),
                    Err(LoadError::Io { path, source }) => {
                        warnings.push(format!(
                            "{named}: cannot read {}: {source}; materials using it fall back to their factors",
                            path.display()
                        ));
                        return Ok(None);
                    }
                    Err(e) => return Err(e),
                }
            }
        };
        if let Some(slot) = self.reads.get_mut(image.index()) {
            *slot = Some(ImageRead::of_loaded(image, &bytes));
        }
        #[cfg(feature = "ktx2")]
        let decoded = if super::texture_codecs::is_ktx2(&bytes, mime.as_deref()) {
            super::texture_codecs::decode_ktx2(&bytes, limits).map(|t| t.into_decoded(&bytes))
        } else {
            decode_image(&bytes, mime.as_deref(), limits)
                .map(|(w, h, p)| (w, h, p, Vec::new(), None))
        };
        #[cfg(not(feature = "ktx2"))]
        let decoded = decode_image(&bytes, mime.as_deref(), limits)
            .map(|(w, h, p)| (w, h, p, Vec::new(), None));
        match decoded {
            Ok(img) => Ok(Some(img)),
            Err(DecodeFailure::Limit(e)) => Err(e),
            Err(DecodeFailure::Undecodable(reason)) => {
                warnings.push(format!(
                    "{named}: {reason}; materials using it fall back to their factors"
                ));
                Ok(None)
            }
        }
    }
}

/// Why an image did not decode.
pub enum DecodeFailure {
    /// It is larger than the limits allow (an error).
    Limit(LoadError),
    /// It is not a readable PNG or JPEG (a warning): why, in words of our own (never
    /// the decoder's internal description).
    Undecodable(String),
}

/// The name of a format this loader decodes, for messages.
fn format_name(format: image::ImageFormat) -> &'static str {
    match format {
        image::ImageFormat::Png => "PNG",
        image::ImageFormat::Jpeg => "JPEG",
        image::ImageFormat::WebP => "WebP",
        _ => "image",
    }
}

/// Why `bytes`, read as `format`, did not decode: a sentence of our own from the error's
/// kind. The decoders' own messages are left out: they are their internal state
/// (`Format error decoding Png: ChunkType { type: garb, … }`), which a user cannot act
/// on.
fn undecodable_reason(e: &image::ImageError, format: image::ImageFormat, bytes: &[u8]) -> String {
    use image::ImageError as E;
    let name = format_name(format);
    // Bytes of another format than the declared media type.
    let other = image::guess_format(bytes).ok().filter(|&g| g != format);
    let why = match (e, other) {
        (E::Limits(_), _) => {
            format!("decoding this {name} image needs more memory than the image limits allow")
        }
        (E::Unsupported(_), _) => "this image format or feature is not supported".to_owned(),
        (_, Some(found)) => match format_name(found) {
            "image" => format!("the bytes are in another image format, not {name}"),
            found => format!("the bytes are {found}, not {name}"),
        },
        // Decoding errors, and I/O errors (reading past the end of the bytes).
        _ => format!("the {name} data is corrupt or truncated"),
    };
    format!("cannot decode the image: {why}")
}

/// Decodes PNG or JPEG bytes to RGBA8, checking the dimensions in the header against
/// the limits before decoding.
pub fn decode_image(
    bytes: &[u8],
    mime: Option<&str>,
    limits: &Limits,
) -> Result<(u32, u32, Vec<u8>), DecodeFailure> {
    let format = match mime {
        Some("image/png") => Some(image::ImageFormat::Png),
        Some("image/jpeg") => Some(image::ImageFormat::Jpeg),
        // EXT_texture_webp (image's image-webp decoder, lossy and lossless, with alpha).
        #[cfg(feature = "webp")]
        Some("image/webp") => Some(image::ImageFormat::WebP),
        _ => image::guess_format(bytes).ok(),
    };
    let Some(format) = format else {
        return Err(DecodeFailure::Undecodable(format!(
            "the image is neither PNG nor JPEG (media type {})",
            mime.unwrap_or("not given")
        )));
    };
    let undecodable =
        |e: image::ImageError| DecodeFailure::Undecodable(undecodable_reason(&e, format, bytes));
    let (w, h) = image::ImageReader::with_format(Cursor::new(bytes), format)
        .into_dimensions()
        .map_err(undecodable)?;
    let side = w.max(h);
    if side > limits.max_image_dimension {
        return Err(DecodeFailure::Limit(LoadError::limit(
            format!("an image side ({w}×{h})"),
            side as u64,
            limits.max_image_dimension as u64,
            "pixels",
        )));
    }
    let pixels = w as u64 * h as u64;
    if pixels > limits.max_image_pixels {
        return Err(DecodeFailure::Limit(LoadError::limit(
            format!("an image ({w}×{h})"),
            pixels,
            limits.max_image_pixels,
            "pixels",
        )));
    }
    let mut reader = image::ImageReader::with_format(Cursor::new(bytes), format);
    let mut l = image::Limits::default();
    l.max_image_width = Some(limits.max_image_dimension);
    l.max_image_height = Some(limits.max_image_dimension);
    l.max_alloc = Some(limits.max_image_pixels.saturating_mul(16));
    reader.limits(l);
    let img = reader.decode().map_err(undecodable)?.into_rgba8();
    Ok((img.width(), img.height(), img.into_raw()))
}

/// The sampler settings of a glTF sampler (undefined filters: linear with mipmaps).
pub fn sampler(s: &gltf::texture::Sampler<'_>) -> Sampler {
    let wrap = |m: WrappingMode| match m {
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::Repeat => Wrap::Repeat,
    };
    let (min_filter, mipmaps) = match s.min_filter() {
        None => (Filter::Linear, true),
        Some(MinFilter::Nearest) => (Filter::Nearest, false),
        Some(MinFilter::Linear) => (Filter::Linear, false),
        Some(MinFilter::NearestMipmapNearest | MinFilter::NearestMipmapLinear) => {
            (Filter::Nearest, true)
        }
        Some(MinFilter::LinearMipmapNearest | MinFilter::LinearMipmapLinear) => {
            (Filter::Linear, true)
        }
    };
    Sampler {
        mag_filter: match s.mag_filter() {
            Some(MagFilter::Nearest) => Filter::Nearest,
            _ => Filter::Linear,
        },
        min_filter,
        mipmaps,
        wrap_u: wrap(s.wrap_s()),
        wrap_v: wrap(s.wrap_t()),
    }
}

/// Converts a material; its textures are decoded through `textures` (each image once)
/// unless `skip_images`.
pub fn convert(
    m: &gltf::Material<'_>,
    scene: &mut Scene,
    textures: &mut Textures<'_, '_, '_, '_>,
    skip_images: bool,
    warnings: &mut Vec<String>,
) -> Result<Material> {
    let pbr = m.pbr_metallic_roughness();
    let mut slot = |texture: Option<gltf::Texture<'_>>,
                    tex_coord: u32,
                    tt: Option<gltf::texture::TextureTransform<'_>>|
     -> Result<Option<TextureRef>> {
        let Some(texture) = texture.filter(|_| !skip_images) else {
            return Ok(None);
        };
        Ok(textures
            .get(&texture, scene, warnings)?
            .map(|texture| TextureRef {
                texture,
                tex_coord: tt.as_ref().and_then(|t| t.tex_coord()).unwrap_or(tex_coord),
                transform: tt.map(|t| TextureTransform {
                    offset: Vec2::from_array(t.offset()),
                    rotation: t.rotation(),
                    scale: Vec2::from_array(t.scale()),
                }),
            }))
    };
    type Slot<'a> = (
        Option<gltf::Texture<'a>>,
        u32,
        Option<gltf::texture::TextureTransform<'a>>,
    );
    fn info(i: Option<gltf::texture::Info<'_>>) -> Slot<'_> {
        match i {
            Some(i) => (Some(i.texture()), i.tex_coord(), i.texture_transform()),
            None => (None, 0, None),
        }
    }
    let (t, c, x) = info(pbr.base_color_texture());
    let base_color_texture = slot(t, c, x)?;
    let (t, c, x) = info(pbr.metallic_roughness_texture());
    let metallic_roughness_texture = slot(t, c, x)?;
    let (t, c, x) = info(m.emissive_texture());
    let emissive_texture = slot(t, c, x)?;
    let normal = m.normal_texture();
    let normal_texture = match &normal {
        Some(n) => slot(Some(n.texture()), n.tex_coord(), None)?,
        None => None,
    };
    let occlusion = m.occlusion_texture();
    let occlusion_texture = match &occlusion {
        Some(o) => slot(Some(o.texture()), o.tex_coord(), None)?,
        None => None,
    };
    // JSON numbers past f32 (1e300) read as infinity: finite in, finite out.
    let factors = [
        (
            "pbrMetallicRoughness.baseColorFactor",
            pbr.base_color_factor().to_vec(),
        ),
        (
            "pbrMetallicRoughness.metallicFactor",
            vec![pbr.metallic_factor()],
        ),
        (
            "pbrMetallicRoughness.roughnessFactor",
            vec![pbr.roughness_factor()],
        ),
        ("emissiveFactor", m.emissive_factor().to_vec()),
        (
            "extensions.KHR_materials_emissive_strength.emissiveStrength",
            vec![m.emissive_strength().unwrap_or(1.0)],
        ),
        ("alphaCutoff", vec![m.alpha_cutoff().unwrap_or(0.5)]),
    ];
    for (field, values) in factors {
        if !values.iter().all(|v| v.is_finite()) {
            return Err(LoadError::Invalid {
                path: format!("materials[{}].{field}", m.index().unwrap_or(0)),
                problem: "the factor is not a finite number (too large for a 32-bit float?)"
                    .to_owned(),
            });
        }
    }
    Ok(Material {
        name: m.name().map(str::to_owned),
        base_color: Vec4::from_array(pbr.base_color_factor()),
        base_color_texture,
        metallic: pbr.metallic_factor(),
        roughness: pbr.roughness_factor(),
        emissive: Vec3::from_array(m.emissive_factor()),
        emissive_strength: m.emissive_strength().unwrap_or(1.0),
        alpha_mode: match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            gltf::material::AlphaMode::Mask => AlphaMode::Mask {
                cutoff: m.alpha_cutoff().unwrap_or(0.5),
            },
            gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        },
        double_sided: m.double_sided(),
        unlit: m.unlit(),
        metallic_roughness_texture,
        normal_texture,
        normal_scale: normal.as_ref().map_or(1.0, |n| n.scale()),
        occlusion_texture,
        occlusion_strength: occlusion.as_ref().map_or(1.0, |o| o.strength()),
        emissive_texture,
    })
}
