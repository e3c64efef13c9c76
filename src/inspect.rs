//! Describing a loaded file: what `armature inspect` prints, as library calls. The
//! loader's [`armature_loader::inspect`] with the renderer's GPU upload sizes filled in
//! (feature `render`; without it `gpu_bytes` is `null`).
//!
//! ```
//! use armature::loader::{load_bytes, LoadOptions};
//! let gltf = br#"{"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
//!   "nodes": [{"name": "root"}]}"#;
//! let loaded = load_bytes(gltf, &LoadOptions::default())?;
//! let json = armature::inspect::inspection("x.gltf", &loaded).to_json();
//! assert_eq!(json["nodes"][0]["name"], "root");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub use armature_loader::inspect::*;
use armature_loader::{Loaded, PoseInfo};

/// An [`Inspection`] of `loaded` named `file`: `to_json()` is exactly what
/// `armature inspect --json` prints for it, `to_tree()` what `armature inspect` prints.
/// With the `render` feature, GPU sizes are the renderer's
/// ([`armature_render::gpu_mesh::upload_bytes`]).
pub fn inspection(file: impl Into<String>, loaded: &Loaded) -> Inspection<'_> {
    #[cfg(feature = "render")]
    let upload: Option<assets::UploadBytes> = Some(armature_render::gpu_mesh::upload_bytes);
    #[cfg(not(feature = "render"))]
    let upload: Option<assets::UploadBytes> = None;
    Inspection::with_upload_bytes(file, loaded, upload)
}

/// [`inspection`] of `loaded` after posing it with animation `animation` at `time`
/// seconds ([`Loaded::pose`]): the document of `armature inspect --json --animation A
/// --time T`, with its `"animation"` block.
///
/// # Errors
/// The animation does not exist or the time is not finite (the scene is unchanged).
pub fn posed(
    file: impl Into<String>,
    loaded: &mut Loaded,
    animation: usize,
    time: f64,
) -> Result<(Inspection<'_>, PoseInfo), armature_loader::PoseError> {
    let info = loaded.pose(animation, time)?;
    Ok((inspection(file, loaded).posed(Some(info.clone())), info))
}
