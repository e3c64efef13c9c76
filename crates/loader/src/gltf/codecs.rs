//! What the compression extensions of this build need from the document before it is
//! validated: the extensions themselves ([`READ`], by cargo feature: `draco`, `ktx2`,
//! `webp`), the `gltf` crate's validation not refusing them when they are required, and
//! textures drawing the image of their `KHR_texture_basisu`/`EXT_texture_webp` extension.
//!
//! Such a texture usually has no `source` of its own (gltf-transform writes none: the
//! extension is required and has no PNG fallback). A client that reads the extension must
//! use the extension's `source`, so [`use_extension_sources`] makes it the texture's
//! `source` before anything else reads the document; every later step (the material's
//! texture, the summary's image of each texture, inspect) then sees the KTX 2 or WebP
//! image, whose bytes the image decoder recognises by their media type and magic.

use gltf::json::{Index, Root};
use serde_json::Value;

use crate::error::{LoadError, Result};

/// The compression extensions this build reads.
pub const READ: &[&str] = &[
    #[cfg(feature = "draco")]
    "KHR_draco_mesh_compression",
    #[cfg(feature = "ktx2")]
    "KHR_texture_basisu",
    #[cfg(feature = "webp")]
    "EXT_texture_webp",
];

/// The texture extensions whose `source` replaces the texture's own, in order of
/// preference.
const TEXTURE_EXTENSIONS: &[&str] = &[
    #[cfg(feature = "ktx2")]
    "KHR_texture_basisu",
    #[cfg(feature = "webp")]
    "EXT_texture_webp",
];

/// Removes the `gltf` crate's validation errors that do not apply to the compression
/// extensions this build reads: a required extension it does not know itself
/// ([`is_required_error`]), and an accessor with neither a buffer view nor sparse values
/// when a Draco primitive decodes its data (glTF lets an accessor go without a buffer view;
/// the `gltf` crate does not).
pub(crate) fn drop_inapplicable(
    root: &Root,
    errors: &mut Vec<(gltf::json::Path, gltf::json::validation::Error)>,
) {
    let decoded = decoded_accessors(root);
    errors.retain(|(path, error)| {
        let path = path.as_str();
        if is_required_error(path) {
            return false;
        }
        let accessor = path
            .strip_prefix("accessors[")
            .and_then(|rest| rest.strip_suffix("].bufferView"))
            .and_then(|i| i.parse::<usize>().ok());
        !(*error == gltf::json::validation::Error::Missing
            && accessor.is_some_and(|a| decoded.contains(&a)))
    });
}

/// The accessors Draco primitives decode (their compressed attributes and their indices),
/// when this build reads KHR_draco_mesh_compression.
fn decoded_accessors(root: &Root) -> std::collections::BTreeSet<usize> {
    let mut out = std::collections::BTreeSet::new();
    if !cfg!(feature = "draco") {
        return out;
    }
    for prim in root.meshes.iter().flat_map(|m| &m.primitives) {
        let Some(ext) = prim
            .extensions
            .as_ref()
            .and_then(|e| e.others.get("KHR_draco_mesh_compression"))
        else {
            continue;
        };
        if let Some(names) = ext.get("attributes").and_then(Value::as_object) {
            for (semantic, accessor) in &prim.attributes {
                let name = match semantic {
                    gltf::json::validation::Checked::Valid(s) => s.to_string(),
                    gltf::json::validation::Checked::Invalid => continue,
                };
                if names.contains_key(&name) {
                    out.insert(accessor.value());
                }
            }
        }
        if let Some(indices) = &prim.indices {
            out.insert(indices.value());
        }
    }
    out
}

/// `true` for the `gltf` crate's validation error that a required extension is not among
/// its own (`extensionsRequired[i] = "NAME"`) when NAME is one of [`READ`]: this build
/// reads it, so the error does not apply.
pub(crate) fn is_required_error(path: &str) -> bool {
    path.strip_prefix("extensionsRequired[")
        .and_then(|rest| rest.split_once("] = \""))
        .and_then(|(_, name)| name.strip_suffix('"'))
        .is_some_and(|name| READ.contains(&name))
}

/// Makes every texture with a texture extension this build reads show that extension's
/// image (`extensions.NAME.source`). An extension `source` naming no image is an error.
pub(crate) fn use_extension_sources(root: &mut Root) -> Result<()> {
    let images = root.images.len();
    for (i, texture) in root.textures.iter_mut().enumerate() {
        let Some(ext) = texture.extensions.as_ref() else {
            continue;
        };
        let found = TEXTURE_EXTENSIONS
            .iter()
            .find_map(|&name| Some((name, ext.others.get(name)?)));
        let Some((name, value)) = found else {
            continue;
        };
        let path = || format!("textures[{i}].extensions.{name}.source");
        let Some(source) = value.get("source").and_then(Value::as_u64) else {
            return Err(LoadError::Invalid {
                path: path(),
                problem: "must be the index of an image".into(),
            });
        };
        if source >= images as u64 {
            return Err(LoadError::IndexOutOfRange { path: path() });
        }
        texture.source = Index::new(source as u32);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_required_extensions_this_build_reads_are_let_through() {
        for name in READ {
            assert!(is_required_error(&format!(
                "extensionsRequired[3] = \"{name}\""
            )));
        }
        assert!(!is_required_error(
            "extensionsRequired[0] = \"EXT_meshopt_compression\""
        ));
        assert!(!is_required_error("textures[0].source"));
        assert!(!is_required_error("extensionsRequired[0]"));
    }
}
