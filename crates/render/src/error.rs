//! The renderer's error type.

use armature_scenegraph::SceneError;
use armature_scenegraph::mesh::MeshError;

/// Why a frame, an upload or a device could not be made.
///
/// Every variant's message says what to do about it.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter matched the requested backends (and, for the software path, device type).
    #[error(
        "no GPU adapter found (backends {backends}{found}): install Mesa's software drivers: \
         apt-get install mesa-vulkan-drivers (Vulkan), or libegl1 libgl1-mesa-dri (OpenGL)"
    )]
    NoAdapter {
        /// The backends that were searched, as text.
        backends: String,
        /// What was found instead (empty, or ", found only: …").
        found: String,
    },
    /// The adapter refused to create a device.
    #[error("could not open the GPU device {adapter}: {reason}")]
    RequestDevice {
        /// The adapter's name.
        adapter: String,
        /// wgpu's reason.
        reason: String,
    },
    /// The device was lost (driver reset, GPU removed, out of memory); create a new renderer.
    #[error("the GPU device was lost: {0}; create a new renderer (and device) to continue")]
    DeviceLost(String),
    /// The device ran out of memory for a frame or an upload.
    #[error(
        "the GPU ran out of memory for {what} ({reason}); a smaller image or fewer samples per pixel needs less"
    )]
    OutOfMemory {
        /// What was being done.
        what: &'static str,
        /// wgpu's message.
        reason: String,
    },
    /// An image larger than the device or the process's memory can hold, refused before
    /// anything is allocated ([`crate::budget::check_image_size`]).
    #[error(
        "cannot render a {width}x{height} image with {samples} sample(s) per pixel on {adapter}: {limit}"
    )]
    ImageTooBig {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
        /// Samples per pixel.
        samples: u32,
        /// The adapter's name.
        adapter: String,
        /// The limit exceeded.
        limit: SizeLimit,
    },
    /// wgpu reported a validation error for a frame or an upload.
    #[error("the GPU rejected {what}: {reason}")]
    Gpu {
        /// What was being done.
        what: &'static str,
        /// wgpu's message.
        reason: String,
    },
    /// A mesh primitive's vertex or index data does not fit one GPU buffer.
    #[error(
        "mesh {mesh} primitive {primitive} needs a {bytes}-byte buffer but this device allows at \
         most {limit} bytes: split the mesh into smaller primitives"
    )]
    MeshTooBig {
        /// The mesh's name (or `(unnamed)`).
        mesh: String,
        /// The primitive's index within the mesh.
        primitive: usize,
        /// The size needed.
        bytes: u64,
        /// The device's limit.
        limit: u64,
    },
    /// A mesh primitive's data is inconsistent.
    #[error("mesh {mesh} primitive {primitive} cannot be drawn: {source}")]
    InvalidMesh {
        /// The mesh's name (or `(unnamed)`).
        mesh: String,
        /// The primitive's index within the mesh.
        primitive: usize,
        /// What is wrong.
        source: MeshError,
    },
    /// A texture's pixel data does not match its size, or the size exceeds the device's limit.
    #[error("texture {texture} cannot be uploaded: {reason}")]
    InvalidTexture {
        /// The texture's name (or `(unnamed)`).
        texture: String,
        /// What is wrong.
        reason: String,
    },
    /// The scene has more nodes than one instance storage buffer can hold.
    #[error(
        "the scene has {nodes} nodes but this device's storage buffers hold at most {max} \
         instances: split the scene"
    )]
    TooManyInstances {
        /// Nodes in the scene.
        nodes: usize,
        /// The most this device can draw in one frame.
        max: u64,
    },
    /// The image size is zero or exceeds the device's texture limit.
    #[error("cannot render a {width}x{height} image: each side must be between 1 and {max} pixels")]
    InvalidSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The device's largest texture side.
        max: u32,
    },
    /// The render target has a format the renderer cannot draw into.
    #[error(
        "cannot render into a {0:?} target: use an 8-bit RGBA/BGRA or 16-bit float colour format"
    )]
    UnsupportedFormat(wgpu::TextureFormat),
    /// The scene was not propagated since nodes were added: call `scene.update()` first.
    #[error(
        "the scene has {nodes} nodes but no propagated transforms: call scene.update() before rendering"
    )]
    NotPropagated {
        /// Nodes in the scene.
        nodes: usize,
    },
    /// A camera named on the command line or in code is not in the scene.
    #[error("no camera {wanted} in the scene (it has {available})")]
    NoSuchCamera {
        /// The index or name asked for.
        wanted: String,
        /// The cameras there are, as text.
        available: String,
    },
    /// [`Renderer::render_over`](crate::Renderer::render_over) cannot draw into the
    /// host's target or depth buffer (the reason says which requirement fails).
    #[error("cannot draw over the host's target: {0}")]
    IncompatibleTarget(String),
    /// Reading the rendered image back failed.
    #[error("could not read the rendered image back: {0}")]
    Readback(String),
    /// A scene query failed (stale node id).
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A floor or a framing asked for around bounds that are not finite.
    #[error("the model's bounds are not finite")]
    NonFiniteBounds,
}

/// `Result` with [`RenderError`].
pub type Result<T, E = RenderError> = std::result::Result<T, E>;

/// Which limit an image exceeds ([`RenderError::ImageTooBig`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SizeLimit {
    /// A side past the device's largest texture.
    Side {
        /// The largest side, in pixels.
        max: u32,
    },
    /// The read-back buffer past the device's largest buffer.
    Buffer {
        /// Bytes needed.
        need: u64,
        /// The largest buffer, in bytes.
        max: u64,
    },
    /// More than the system's free memory (a software adapter draws in main memory).
    Memory {
        /// Bytes needed.
        need: u64,
        /// Bytes free.
        free: u64,
    },
    /// More than the process may still map under its address-space limit (`ulimit -v`).
    AddressSpace {
        /// Bytes needed.
        need: u64,
        /// Bytes left under the limit.
        left: u64,
    },
}

impl std::fmt::Display for SizeLimit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        const MIB: u64 = 1 << 20;
        match *self {
            SizeLimit::Side { max } => write!(f, "its images are at most {max} pixels a side"),
            SizeLimit::Buffer { need, max } => write!(
                f,
                "reading it back needs a {} MiB buffer and its buffers are at most {} MiB",
                need.div_ceil(MIB),
                max / MIB
            ),
            SizeLimit::Memory { need, free } => write!(
                f,
                "that needs about {} MiB of memory and {} MiB are free",
                need.div_ceil(MIB),
                free / MIB
            ),
            SizeLimit::AddressSpace { need, left } => write!(
                f,
                "that needs about {} MiB of memory and the process's address-space limit (ulimit -v) leaves {} MiB",
                need.div_ceil(MIB),
                left / MIB
            ),
        }
    }
}
