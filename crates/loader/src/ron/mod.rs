//! Armature's own scene format: human-writable RON (Rusty Object Notation) files.
//!
//! A file is `(version: 1, nodes: [ … ])`; each node has an optional name, a transform
//! (translation; rotation as `Quat(x, y, z, w)`, `Euler(order: XYZ, degrees: (…))` or
//! `AxisAngle(axis: (…), degrees: …)`; scale; or a `matrix`), components (a mesh — a
//! built-in shape, `Gltf(path:, mesh:)` or inline data —, a material, a camera, a light,
//! a joint) and children, and may `include` a glTF file as a subtree. Paths are relative
//! to the RON file. [The format reference](format_reference) describes every field with an annotated example.
//!
//! * [`load`] / [`from_str`] read a file into a [`Loaded`] (the scene already
//!   propagated). Errors carry the file, line and column ([`RonError`]).
//! * [`to_string`] / [`save`] write a scene: pretty, stable (the same scene gives the
//!   same bytes), and `load(save(s))` reproduces `s` exactly — transforms bit for bit,
//!   shapes as shapes, glTF references as references, other meshes as inline data.
//! * Version 2 files may have an `animations` section: clips of keyframed channels
//!   (translation, rotation, scale, morph weights, joint positions) that load into
//!   [`Loaded::animations`](crate::Loaded::animations), bound to the file's nodes;
//!   [`to_string_with_animations`] / [`save_with_animations`] write clips back, keys
//!   bit for bit.
//!
//! Nodes loaded from a file keep where their meshes came from in the [`Shape`],
//! [`GltfMesh`] and [`GltfInclude`] components; `save` writes those back.
//!
//! ```
//! use armature_loader::ron;
//! let text = r#"(
//!     version: 1,
//!     nodes: [(
//!         name: "base",
//!         mesh: Box(size: (4, 10, 4)),
//!         children: [(
//!             name: "upper_arm",
//!             translation: (0, 10, 0),
//!             joint: (type: Revolute, axis: (0, 1, 0), limits: (-3.14, 3.14), position: 0.5),
//!         )],
//!     )],
//! )"#;
//! let loaded = ron::from_str(text, None, &Default::default())?;
//! let arm = loaded.scene.find_by_name("upper_arm").unwrap();
//! assert!((loaded.scene.world(arm)?.translation.y - 10.0).abs() < 1e-6);
//! let again = ron::to_string(&loaded.scene)?.text;
//! assert_eq!(again, ron::to_string(&ron::from_str(&again, None, &Default::default())?.scene)?.text);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! [`Shape`]: armature_scenegraph::shapes::Shape
//! [`Loaded`]: crate::Loaded

mod error;
pub mod format;

/// The RON scene format, field by field, with an annotated example (also in the
/// repository as `crates/loader/docs/ron-format.md`).
#[doc = include_str!("../../docs/ron-format.md")]
pub mod format_reference {}

mod keys;
mod load;
mod save;
mod targets;

pub use error::{RonError, VersionFound};
pub use format::GltfMeshKey;
pub(crate) use load::from_bytes;
pub use load::{from_str, load};
#[cfg(feature = "mesh-files")]
pub use save::reference_mesh_files;
pub use save::{Saved, save, save_with_animations, to_string, to_string_with_animations};

use armature_scenegraph::NodeId;

/// How many names a node's path keeps in messages (the last ones, after `…`).
const MESSAGE_PATH_NAMES: usize = 8;

/// A node's path in messages: `parent/own`, keeping the last
/// [`MESSAGE_PATH_NAMES`] names so that building it costs the same at any depth (a
/// path rebuilt from the root for every node is quadratic in a deep chain).
pub(crate) fn message_path(parent: Option<&str>, own: &str) -> String {
    let full = match parent {
        Some(p) => format!("{p}/{own}"),
        None => return own.to_owned(),
    };
    match full.rmatch_indices('/').nth(MESSAGE_PATH_NAMES - 1) {
        Some((cut, _)) => format!("…{}", &full[cut..]),
        None => full,
    }
}

/// Component: the node's mesh is mesh `mesh` of the glTF file `path` (as written in the
/// RON file, relative to it). Set by the RON loader; `save` writes it back as
/// `Gltf(path:, mesh:)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GltfMesh {
    /// The glTF file, as written (relative to the RON file).
    pub path: String,
    /// The mesh's name or index in it.
    pub mesh: GltfMeshKey,
}

/// Component: the node includes the default scene of a glTF file; `roots` are the nodes
/// that came from it (the file's root nodes, children of this node). `save` writes
/// `include: path` and skips those subtrees.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GltfInclude {
    /// The glTF file, as written (relative to the RON file).
    pub path: String,
    /// The included root nodes.
    pub roots: Vec<NodeId>,
}
