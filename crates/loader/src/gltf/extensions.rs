//! The glTF extensions Armature knows, in one table ([`EXTENSIONS`]): for each, whether
//! this build reads its data and, when it does not, why. What a file's `extensionsUsed`
//! and `extensionsRequired` then mean follows from it ([`status`]):
//!
//! - an extension this build reads is [`Status::Read`];
//! - one it does not read is [`Status::Ignored`] when the file only uses it (the file loads
//!   as its base glTF describes it, the extension's data left aside, with a warning), and
//!   [`Status::Unreadable`] when the file requires it (the load fails with
//!   [`LoadError::UnsupportedExtension`](crate::LoadError::UnsupportedExtension) and the
//!   reason).
//!
//! An extension not in the table is not read, for the reason "not known to Armature".
//!
//! Adding one: a row in [`EXTENSIONS`] with its name, [`Support::Read`] (under the cargo
//! feature of its decoder, `Support::NotRead("… the `feature` cargo feature …")` in a build
//! without it) or [`Support::NotRead`] with the reason a person can act on.

use std::fmt;

/// Whether this build reads an extension's data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Support {
    /// Its data is read (or changes nothing Armature reads).
    Read,
    /// Its data is not read, for this reason (one clause, lower case: "… is not
    /// implemented", "built without the `meshopt` feature").
    NotRead(&'static str),
}

/// One row of [`EXTENSIONS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Extension {
    /// The extension's name, as glTF files spell it.
    pub name: &'static str,
    /// What this build does with it.
    pub support: Support,
}

/// What an extension of one file means for its load.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Its data is read.
    Read,
    /// Used but not required, and not read: the file loads without the extension's data.
    Ignored,
    /// Required and not read: the file cannot be loaded.
    Unreadable,
}

impl Status {
    /// `"read"`, `"ignored"` or `"unreadable"` (the inspect document's spelling).
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Read => "read",
            Status::Ignored => "ignored",
            Status::Unreadable => "unreadable",
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

const fn read(name: &'static str) -> Extension {
    Extension {
        name,
        support: Support::Read,
    }
}

const fn not_read(name: &'static str, reason: &'static str) -> Extension {
    Extension {
        name,
        support: Support::NotRead(reason),
    }
}

/// Every extension Armature knows, with what this build does with it.
pub const EXTENSIONS: &[Extension] = &[
    read("KHR_lights_punctual"),
    read("KHR_materials_emissive_strength"),
    read("KHR_materials_unlit"),
    read("KHR_texture_transform"),
    read("KHR_mesh_quantization"),
    #[cfg(feature = "meshopt")]
    read("EXT_meshopt_compression"),
    #[cfg(not(feature = "meshopt"))]
    not_read(
        "EXT_meshopt_compression",
        "this build has no meshopt decoder (the `meshopt` cargo feature is off)",
    ),
    #[cfg(feature = "draco")]
    read("KHR_draco_mesh_compression"),
    #[cfg(not(feature = "draco"))]
    not_read(
        "KHR_draco_mesh_compression",
        "this build has no Draco decoder (the `draco` cargo feature is off)",
    ),
    #[cfg(feature = "ktx2")]
    read("KHR_texture_basisu"),
    #[cfg(not(feature = "ktx2"))]
    not_read(
        "KHR_texture_basisu",
        "this build has no KTX2/Basis transcoder (the `ktx2` cargo feature is off)",
    ),
    #[cfg(feature = "webp")]
    read("EXT_texture_webp"),
    #[cfg(not(feature = "webp"))]
    not_read(
        "EXT_texture_webp",
        "this build has no WebP decoder (the `webp` cargo feature is off)",
    ),
    read("KHR_materials_variants"),
    not_read(
        "KHR_materials_pbrSpecularGlossiness",
        "the specular-glossiness workflow is not read; the metallic-roughness material is drawn",
    ),
    not_read(
        "KHR_materials_clearcoat",
        "clearcoat layers are not drawn by Armature's renderer",
    ),
    not_read(
        "KHR_materials_sheen",
        "sheen is not drawn by Armature's renderer",
    ),
    not_read(
        "KHR_materials_specular",
        "the specular extension is not drawn by Armature's renderer",
    ),
    not_read(
        "KHR_materials_transmission",
        "transmission is not drawn by Armature's renderer",
    ),
    not_read(
        "KHR_materials_volume",
        "volumes are not drawn by Armature's renderer",
    ),
    not_read("KHR_materials_ior", "the index of refraction is not used"),
    not_read(
        "KHR_materials_iridescence",
        "iridescence is not drawn by Armature's renderer",
    ),
    not_read(
        "KHR_materials_anisotropy",
        "anisotropy is not drawn by Armature's renderer",
    ),
    not_read(
        "KHR_materials_dispersion",
        "dispersion is not drawn by Armature's renderer",
    ),
    not_read("KHR_xmp_json_ld", "XMP metadata is not read"),
    not_read(
        "KHR_animation_pointer",
        "animation pointers are not read; only node and weight channels animate",
    ),
    not_read(
        "EXT_mesh_gpu_instancing",
        "GPU instancing is not read; each node draws its mesh once",
    ),
    not_read("MSFT_texture_dds", "DDS textures are not decoded"),
];

/// The table's row for `name`, if Armature knows the extension.
pub fn find(name: &str) -> Option<&'static Extension> {
    EXTENSIONS.iter().find(|e| e.name == name)
}

/// What this build does with `name` (an unknown extension is not read).
pub fn support(name: &str) -> Support {
    find(name).map_or(Support::NotRead("it is not known to Armature"), |e| {
        e.support
    })
}

/// `true` when this build reads `name`'s data.
pub fn is_read(name: &str) -> bool {
    support(name) == Support::Read
}

/// What `name` means for a file that uses it (`required`: it is also in the file's
/// `extensionsRequired`), with the reason when it is not read.
pub fn status(name: &str, required: bool) -> (Status, Option<&'static str>) {
    match support(name) {
        Support::Read => (Status::Read, None),
        Support::NotRead(why) if required => (Status::Unreadable, Some(why)),
        Support::NotRead(why) => (Status::Ignored, Some(why)),
    }
}

/// The compression extension a mesh's data is stored with, as `inspect` reports it:
/// `KHR_draco_mesh_compression` when a primitive has a Draco stream,
/// `EXT_meshopt_compression` when an accessor of its primitives (attributes, morph
/// targets, indices) lies in a meshopt-compressed buffer view, `None` otherwise. (From the
/// document alone: nothing is decoded for it.)
pub fn mesh_compression(mesh: &gltf::Mesh<'_>) -> Option<&'static str> {
    const DRACO: &str = "KHR_draco_mesh_compression";
    let meshopt = |a: gltf::Accessor<'_>| {
        a.view()
            .is_some_and(|v| v.extension_value(super::meshopt::NAME).is_some())
    };
    let mut found = None;
    for p in mesh.primitives() {
        if p.extension_value(DRACO).is_some() {
            return Some(DRACO);
        }
        let targets = p.morph_targets().flat_map(|t| {
            [t.positions(), t.normals(), t.tangents()]
                .into_iter()
                .flatten()
        });
        if p.attributes()
            .map(|(_, a)| a)
            .chain(targets)
            .chain(p.indices())
            .any(meshopt)
        {
            found = Some(super::meshopt::NAME);
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_reasons_are_clauses() {
        for (i, e) in EXTENSIONS.iter().enumerate() {
            assert!(
                EXTENSIONS[..i].iter().all(|o| o.name != e.name),
                "{} twice",
                e.name
            );
            assert!(
                e.name.starts_with("KHR_")
                    || e.name.starts_with("EXT_")
                    || e.name.starts_with("MSFT_"),
                "{}",
                e.name
            );
            if let Support::NotRead(why) = e.support {
                assert!(
                    !why.is_empty() && !why.ends_with('.'),
                    "{}: {why:?}",
                    e.name
                );
            }
        }
    }

    #[test]
    fn status_follows_from_the_table_and_the_file() {
        assert_eq!(status("KHR_mesh_quantization", true), (Status::Read, None));
        assert_eq!(status("KHR_texture_transform", false), (Status::Read, None));
        let (s, why) = status("KHR_materials_clearcoat", false);
        assert_eq!(s, Status::Ignored);
        assert!(why.unwrap().contains("clearcoat"));
        assert_eq!(
            status("KHR_materials_clearcoat", true).0,
            Status::Unreadable
        );
        assert_eq!(
            status("EXT_made_up", true),
            (Status::Unreadable, Some("it is not known to Armature"))
        );
        assert_eq!(status("EXT_made_up", false).0, Status::Ignored);
        assert_eq!(
            is_read("EXT_meshopt_compression"),
            cfg!(feature = "meshopt")
        );
    }
}
