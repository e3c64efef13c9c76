//! The data of what a glTF file says about itself ([`Loaded::gltf`](crate::Loaded::gltf)):
//! the types only, so that [`Loaded`](crate::Loaded) can hold them without naming the
//! `gltf` folder (which builds a `Loaded`). The computation stays there:
//! [`gltf::summary`](crate::gltf::summary) makes a [`GltfSummary`],
//! [`gltf::file_stats`](crate::gltf::file_stats) its [`FileStats`],
//! [`gltf::variants`](crate::gltf::variants) its [`MaterialVariants`] and
//! [`gltf::image_header`](crate::gltf::image_header) each [`ImageHeader`]; each of those
//! modules re-exports its types from here, the public paths they always had.

use armature_scenegraph::{MaterialId, MeshId};

/// What a glTF file says about its extensions, images, textures, material slots and
/// primitive attributes (see the [module docs](crate::gltf::summary)).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GltfSummary {
    /// The file's `extensionsUsed`, in its order.
    pub extensions_used: Vec<String>,
    /// The file's `extensionsRequired`, in its order.
    pub extensions_required: Vec<String>,
    /// Every image, by image index.
    pub images: Vec<ImageSummary>,
    /// For every texture (by texture index), the image it shows.
    pub texture_images: Vec<usize>,
    /// For every material (by material index), the texture each slot names.
    pub materials: Vec<MaterialSlots>,
    /// For every mesh (by mesh index), the attribute names of each primitive the loader
    /// keeps (those with a `POSITION`), in the order of the loaded mesh's primitives:
    /// `POSITION`, `NORMAL`, `TEXCOORD_0`, `JOINTS_0`, `_CUSTOM`, … as the file names them
    /// (including sets Armature does not read, such as `TEXCOORD_1`).
    pub attributes: Vec<Vec<Vec<String>>>,
    /// For every mesh (by mesh index), the counts and accessors of each primitive the
    /// loader keeps, in the order of [`attributes`](Self::attributes).
    pub primitives: Vec<Vec<PrimitiveCounts>>,
    /// What `gltf-transform inspect` counts ([`FileStats`](crate::gltf::file_stats::FileStats)).
    pub stats: FileStats,
    /// For every mesh (by mesh index), the extension its data is stored compressed with
    /// ([`mesh_compression`](crate::gltf::extensions::mesh_compression)); `None`: uncompressed.
    pub mesh_compression: Vec<Option<&'static str>>,
    /// The file's KHR_materials_variants (`None` when it has none); the load fills it in.
    pub variants: Option<MaterialVariants>,
}

/// What a glTF primitive's accessors declare: counts and sizes from the document alone
/// (no buffer is read).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PrimitiveCounts {
    /// The `POSITION` accessor's `count`.
    pub vertices: u64,
    /// The index accessor's `count`; `None` when the primitive is not indexed.
    pub indices: Option<u64>,
    /// Every accessor the primitive uses, each once: its attributes (as `gltf` lists them),
    /// its morph targets' `POSITION`, `NORMAL` and `TANGENT`, then its indices.
    pub accessors: Vec<AccessorSize>,
}

/// One accessor and the bytes its elements take.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct AccessorSize {
    /// The accessor's index.
    pub index: usize,
    /// `count × components × component size`: the elements tightly packed, whatever the
    /// buffer view's stride (and for a sparse accessor, or one without a buffer view, the
    /// whole array it stands for). This is what `gltf-transform inspect` adds up as a
    /// mesh's size (the byte length of each accessor's array).
    pub bytes: u64,
}

/// The texture index each slot of a material names (`None`: the slot is not used).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MaterialSlots {
    /// `pbrMetallicRoughness.baseColorTexture`.
    pub base_color: Option<usize>,
    /// `pbrMetallicRoughness.metallicRoughnessTexture`.
    pub metallic_roughness: Option<usize>,
    /// `normalTexture`.
    pub normal: Option<usize>,
    /// `occlusionTexture`.
    pub occlusion: Option<usize>,
    /// `emissiveTexture`.
    pub emissive: Option<usize>,
}

/// One image of the file, as far as its declaration and header tell.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImageSummary {
    /// The image's name.
    pub name: Option<String>,
    /// Its URI for messages when it is a file (`None` for a buffer view; a `data:` URI is
    /// cut after its header).
    pub uri: Option<String>,
    /// The declared `mimeType` (or the `data:` URI's media type).
    pub mime_type: Option<String>,
    /// The encoded size in bytes: the buffer view's length, the decoded length of the
    /// `data:` URI, or the file's size; `None` when the file could not be opened.
    pub encoded_bytes: Option<u64>,
    /// The header's description, `None` when the header was not read or not recognised.
    pub header: Option<ImageHeader>,
}

/// What a load learnt of one image from the encoded bytes it read to decode it: the
/// values [`GltfSummary::of`] would otherwise read from the image's source itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageRead {
    /// The encoded size in bytes ([`ImageSummary::encoded_bytes`]).
    pub encoded_bytes: u64,
    /// The header ([`ImageSummary::header`]).
    pub header: Option<ImageHeader>,
}

/// The file's numbers beside what the loader keeps (see the [module docs](crate::gltf::file_stats)).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FileStats {
    /// `asset.generator`.
    pub generator: Option<String>,
    /// `asset.copyright`.
    pub copyright: Option<String>,
    /// For every mesh, its primitives (all of them, in file order).
    pub meshes: Vec<Vec<PrimitiveStats>>,
    /// For every mesh, how many nodes of the whole file use it.
    pub mesh_instances: Vec<usize>,
    /// For every material, how many distinct primitives use it.
    pub material_instances: Vec<usize>,
    /// For every image, the material slots that show it and how many materials.
    pub images: Vec<ImageUses>,
    /// For every animation, its counts.
    pub animations: Vec<AnimationStats>,
}

/// One primitive as `gltf-transform` counts it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PrimitiveStats {
    /// `POINTS`, `LINES`, `LINE_LOOP`, `LINE_STRIP`, `TRIANGLES`, `TRIANGLE_STRIP` or
    /// `TRIANGLE_FAN`.
    pub mode: &'static str,
    /// The `POSITION` accessor's index and count.
    pub position: Option<(usize, u64)>,
    /// The index accessor's count and type label (`u8`, `u16`, `u32`).
    pub indices: Option<(u64, String)>,
    /// `SEMANTIC:type` of each attribute (`NORMAL:f32`, `WEIGHTS_0:u8_norm`).
    pub attributes: Vec<String>,
}

/// Where an image is used (`gltf-transform`'s texture `slots` and `instances`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ImageUses {
    /// Distinct slot names in order of first use (`baseColorTexture`, `emissiveTexture`,
    /// `normalTexture`, `occlusionTexture`, `metallicRoughnessTexture`).
    pub slots: Vec<&'static str>,
    /// Distinct materials that use it.
    pub materials: usize,
}

/// One animation as `gltf-transform` counts it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AnimationStats {
    /// Channels in the file.
    pub channels: usize,
    /// Samplers in the file.
    pub samplers: usize,
    /// The samplers' input counts, summed.
    pub keyframes: u64,
    /// Bytes of the distinct input and output accessors.
    pub bytes: u64,
}

/// A file's material variants.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MaterialVariants {
    /// The variants' names, by variant index (an unnamed one is `variant N`).
    pub names: Vec<String>,
    /// Every loaded primitive with at least one mapping.
    pub primitives: Vec<PrimitiveVariants>,
    /// The variant applied now (`None`: the default materials).
    pub active: Option<usize>,
}

/// The materials one primitive takes.
#[derive(Clone, Debug, PartialEq)]
pub struct PrimitiveVariants {
    /// The mesh (scene asset).
    pub mesh: MeshId,
    /// The primitive's position in the loaded mesh.
    pub primitive: usize,
    /// Its material without a variant.
    pub default: Option<MaterialId>,
    /// By variant index, the material the variant gives it (`None`: the default).
    pub by_variant: Vec<Option<MaterialId>>,
}

/// An encoded image format, recognised by its first bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ImageFormat {
    /// PNG.
    Png,
    /// JPEG.
    Jpeg,
    /// WebP (`EXT_texture_webp`).
    Webp,
    /// KTX 2 (`KHR_texture_basisu`).
    Ktx2,
}

/// What an image header says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageHeader {
    /// The format, from the magic bytes.
    pub format: ImageFormat,
    /// Width and height in pixels (`None` for WebP, whose header is not read).
    pub size: Option<(u32, u32)>,
    /// Channels: 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA (a PNG palette or colour key with
    /// `tRNS` counts its alpha; a JPEG has 1, 3 or 4 components).
    pub channels: Option<u8>,
    /// Bits per channel (PNG: 1–16; JPEG: 8 or 12).
    pub bit_depth: Option<u8>,
    /// A KTX 2 image's Basis Universal codec as `gltf-transform inspect` names it (its
    /// texture's `compression`): `ETC1S` or `UASTC`, from the data format descriptor's
    /// colour model; `None` for other formats and other colour models.
    pub compression: Option<&'static str>,
}
