//! What the compression extensions of this build need from the document before it is
//! validated: the `gltf` crate's validation not refusing those it reads (which ones, by
//! cargo feature, is the one extensions table's answer: [`extensions::is_read`]), and
//! textures drawing the image of their `KHR_texture_basisu`/`EXT_texture_webp` extension.
//!
//! Such a texture usually has no `source` of its own (gltf-transform writes none: the
//! extension is required and has no PNG fallback). A client that reads the extension must
//! use the extension's `source`, so `use_extension_sources` makes it the texture's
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

/// Removes the `gltf` crate's validation error that does not apply to the compression
/// extensions this build reads: an accessor with neither a buffer view nor sparse values
/// when a Draco primitive decodes its data (glTF lets an accessor go without a buffer view;
/// the `gltf` crate does not). (Its errors for required extensions it does not know
/// itself are dropped by the document's parse, which has already refused every required
/// extension this build does not read, from the extensions table.)
pub(crate) fn drop_inapplicable(
    root: &Root,
    errors: &mut Vec<(gltf::json::Path, gltf::json::validation::Error)>,
) {
    let decoded = decoded_accessors(root);
    errors.retain(|(path, error)| {
        let accessor = path
            .as_str()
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

    /// A document requiring `name` parses when this build reads the extension and is
    /// refused, naming it, when it does not: the `gltf` crate's own "not supported" for a
    /// required extension it does not know is dropped by the parse (no second check here).
    fn parses_requiring(name: &str) -> std::result::Result<(), LoadError> {
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["{name}"],"extensionsRequired":["{name}"]}}"#
        );
        crate::gltf::document::parse(json.as_bytes(), &mut Vec::new()).map(|_| ())
    }

    #[test]
    fn only_required_extensions_this_build_reads_are_let_through() {
        for (name, feature) in [
            ("KHR_draco_mesh_compression", cfg!(feature = "draco")),
            ("KHR_texture_basisu", cfg!(feature = "ktx2")),
            ("EXT_texture_webp", cfg!(feature = "webp")),
            ("EXT_meshopt_compression", cfg!(feature = "meshopt")),
            ("KHR_mesh_quantization", true),
        ] {
            assert_eq!(parses_requiring(name).is_ok(), feature, "{name}");
        }
        // Every extension the table reads, and only those.
        for e in extensions::EXTENSIONS {
            let result = parses_requiring(e.name);
            assert_eq!(
                result.is_ok(),
                e.support == extensions::Support::Read,
                "{}: {result:?}",
                e.name
            );
        }
        for name in ["KHR_materials_clearcoat_made_up", "EXT_made_up"] {
            match parses_requiring(name) {
                Err(LoadError::UnsupportedExtension { extension, .. }) => {
                    assert_eq!(extension, name)
                }
                other => panic!("{name}: {other:?}"),
            }
        }
    }
}
