//! The format-dispatching entry points: [`load`] (a path, by extension) and
//! [`load_bytes`] (bytes, by content).

use std::path::Path;

use crate::error::{LoadError, Result};
use crate::loaded::{Format, Loaded};
use crate::options::LoadOptions;

/// Loads a scene file, choosing the format by the file's extension (`.gltf`, `.glb`).
///
/// External files the scene names resolve relative to the file's folder, under the
/// trust rules of [`LoadOptions`].
pub fn load(path: impl AsRef<Path>, opts: &LoadOptions) -> Result<Loaded> {
    let path = path.as_ref();
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let format = Format::from_extension(ext).ok_or_else(|| LoadError::UnsupportedFormat {
        extension: ext.to_owned(),
    })?;
    match format {
        Format::Ron => return crate::ron::load(path, opts),
        #[cfg(feature = "urdf")]
        Format::Urdf => {
            return crate::urdf::load(path, &crate::urdf::UrdfOptions::default())
                .map(crate::urdf::Imported::into_loaded)
                .map_err(Into::into);
        }
        _ => {}
    }
    let bytes = crate::gltf::uri::read_file_limited(path, opts.limits.max_file_bytes, "the file")?;
    let base = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    load_bytes_as(&bytes, format, Some(base), opts)
}

/// Loads a scene from bytes, recognising the format by its content (binary glTF magic,
/// or a JSON object for glTF).
///
/// External files the scene names resolve against [`LoadOptions::root`]; without one,
/// a file naming external files fails with [`LoadError::NoBaseFolder`] (data URIs and
/// `.glb` chunks need no folder).
///
/// Never panics, whatever the bytes: every problem is a [`LoadError`].
pub fn load_bytes(bytes: &[u8], opts: &LoadOptions) -> Result<Loaded> {
    let format = sniff(bytes).ok_or_else(|| LoadError::NotGltf {
        reason: describe_start(bytes),
    })?;
    load_bytes_as(bytes, format, opts.root.as_deref(), opts)
}

/// Loads bytes of a known format. `base` is the folder relative URIs resolve against.
pub fn load_bytes_as(
    bytes: &[u8],
    format: Format,
    base: Option<&Path>,
    opts: &LoadOptions,
) -> Result<Loaded> {
    match format {
        Format::Gltf | Format::Glb => crate::gltf::load_from_slice(bytes, base, opts),
        Format::Ron => {
            let text = std::str::from_utf8(bytes).map_err(|e| LoadError::NotGltf {
                reason: format!("a RON file must be UTF-8 text: {e}"),
            })?;
            crate::ron::from_str(text, base, opts)
        }
        #[cfg(feature = "urdf")]
        Format::Urdf => {
            let text = std::str::from_utf8(bytes).map_err(|e| LoadError::NotGltf {
                reason: format!("a URDF file must be UTF-8 text: {e}"),
            })?;
            let options = crate::urdf::UrdfOptions::default();
            crate::urdf::from_str(text, base, &options)
                .map(crate::urdf::Imported::into_loaded)
                .map_err(Into::into)
        }
        #[cfg(not(feature = "urdf"))]
        Format::Urdf => Err(LoadError::UnsupportedFormat {
            extension: "urdf (built without the `urdf` feature)".to_owned(),
        }),
    }
}

/// The format of some bytes, judged by their start.
pub fn sniff(bytes: &[u8]) -> Option<Format> {
    if crate::gltf::glb::is_glb(bytes) {
        return Some(Format::Glb);
    }
    let body = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    match body.iter().find(|b| !b.is_ascii_whitespace()) {
        Some(b'{') => Some(Format::Gltf),
        _ => None,
    }
}

fn describe_start(bytes: &[u8]) -> String {
    if bytes.is_empty() {
        return "the data is empty".into();
    }
    let head = &bytes[..bytes.len().min(4)];
    format!(
        "it starts with the bytes {head:02X?}: neither the binary magic \"glTF\" nor a JSON object"
    )
}
