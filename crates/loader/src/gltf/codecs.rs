//! What the compression extensions of this build need from the document before it is
//! validated: the `gltf` crate's validation not refusing those it reads (which ones, by
//! cargo feature, is the one extensions table's answer: [`extensions::is_read`]), and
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
use crate::gltf::extensions;

/// The texture extensions whose `source` replaces the texture's own, in order of
/// preference, when this build reads them ([`extensions::is_read`]).
const TEXTURE_EXTENSIONS: &[&str] = &["KHR_texture_basisu", "EXT_texture_webp"];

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
/// its own (`extensionsRequired[i] = "NAME"`) when this build reads NAME
/// ([`extensions::is_read`]), so the error does not apply.
pub(crate) fn is_required_error(path: &str) -> bool {
    path.strip_prefix("extensionsRequired[")
        .and_then(|rest| rest.split_once("] = \""))
        .and_then(|(_, name)| name.strip_suffix('"'))
        .is_some_and(extensions::is_read)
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
            .filter(|&&name| extensions::is_read(name))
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
        let required =
            |name: &str| is_required_error(&format!("extensionsRequired[3] = \"{name}\""));
        for (name, feature) in [
            ("KHR_draco_mesh_compression", cfg!(feature = "draco")),
            ("KHR_texture_basisu", cfg!(feature = "ktx2")),
            ("EXT_texture_webp", cfg!(feature = "webp")),
            ("EXT_meshopt_compression", cfg!(feature = "meshopt")),
        ] {
            assert_eq!(required(name), feature, "{name}");
        }
        // Every extension the table reads, and only those.
        for e in extensions::EXTENSIONS {
            assert_eq!(
                required(e.name),
                e.support == extensions::Support::Read,
                "{}",
                e.name
            );
        }
        assert!(!required("KHR_materials_clearcoat"));
        assert!(!required("EXT_made_up"));
        assert!(!is_required_error("textures[0].source"));
        assert!(!is_required_error("extensionsRequired[0]"));
    }
}
