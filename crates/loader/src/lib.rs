//! # armature-loader
//!
//! Loads scene files into an [`armature_scenegraph::Scene`] and writes scenes back out.
//!
//! * [`load`] reads a file, choosing the format by its extension; [`load_bytes`] reads
//!   bytes, choosing by content. Both return a [`Loaded`]: the scene (already
//!   propagated), the map between the file's node indices and [`NodeId`]s
//!   ([`SourceMap`]), the chosen scene, skins, animations, unreachable nodes and
//!   warnings.
//! * glTF 2.0 ([`gltf`]): `.gltf` with external or embedded (`data:`) buffers and
//!   images, and `.glb`. Meshes, materials and textures go into `scene.assets` once and
//!   nodes refer to them ([`MeshRef`](armature_scenegraph::MeshRef)); cameras and
//!   KHR_lights_punctual lights are node components; a node `matrix` stays a matrix.
//! * Loading is safe for untrusted files, in every format: every file a load opens must
//!   resolve, links followed, inside the trust root (the file's folder, for a URDF its
//!   package) or a folder the user named ([`LoadOptions::allow_outside_root`] lifts
//!   that), no network access ever, file sizes are checked before reading, declared
//!   sizes against the data present and against [`Limits`], and one memory budget per
//!   load is charged before anything is allocated. Whatever the bytes, the result is
//!   `Ok` or a typed [`LoadError`], never a panic.
//! * [`gltf::write`] writes a scene as `.gltf` or `.glb`.
//! * [`ron`]: Armature's own human-writable scene format (`.ron`): nodes, transforms,
//!   built-in shapes, glTF mesh references and includes, materials, cameras, lights and
//!   robot joints; [`ron::save`] writes it back exactly (see [the format reference](crate::ron::format_reference)).
//! * `urdf` (feature `urdf`, on by default): URDF robots (`.urdf`), one node per link with
//!   a [`Joint`](armature_kinematics::Joint) component per joint.
//! * `xacro` (feature `urdf`): `.xacro` robot descriptions, expanded natively as ROS
//!   xacro 2.x expands them (`xacro::expand`), then loaded as URDF.
//! * `mjcf` (feature `mjcf`, on by default): MuJoCo MJCF models (`<mujoco>` files, `.xml`
//!   or `.mjcf`), one node per body posed exactly as MuJoCo's `mj_kinematics`, set from
//!   MuJoCo's qpos vector or a keyframe (`mjcf::set_qpos`, `mjcf::set_keyframe`).
//!
//! ```
//! use armature_loader::{load_bytes, LoadOptions};
//!
//! let gltf = br#"{
//!     "asset": {"version": "2.0"},
//!     "scene": 0,
//!     "scenes": [{"nodes": [0]}],
//!     "nodes": [
//!         {"name": "base", "translation": [0, 10, 0], "children": [1]},
//!         {"name": "arm", "matrix": [0,1,0,0, -1,0,0,0, 0,0,1,0, 5,0,0,1]}
//!     ]
//! }"#;
//! let loaded = load_bytes(gltf, &LoadOptions::default())?;
//! let arm = loaded.nodes.node(1).expect("node 1 is in scene 0");
//! assert_eq!(loaded.scene.name(arm)?, Some("arm"));
//! assert!(loaded.scene.local(arm)?.is_matrix());
//! let p = loaded.scene.world(arm)?.translation;
//! assert_eq!(p, glam::Vec3A::new(5.0, 10.0, 0.0));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod animation;
mod asset_copy;
mod error;
pub mod gltf;
mod gltf_summary;
pub mod inspect;
pub mod joint_range;
pub mod json;
#[cfg(feature = "urdf")]
pub mod link_geometry;
mod load;
mod loaded;
#[cfg(feature = "mesh-files")]
pub mod meshes;
mod mimic;
#[cfg(feature = "mjcf")]
pub mod mjcf;
mod options;
mod paths;
pub mod pose;
pub mod ron;
pub mod save;
mod skin;
pub mod tangents;
pub mod trajectory;
mod trust;
#[cfg(feature = "urdf")]
pub mod urdf;
#[cfg(feature = "urdf")]
pub mod xacro;
pub mod xml_depth;

pub use animation::{Channel, Clip, Interpolation, Property, Sampler};
pub use armature_scenegraph::NodeId;
pub use error::{LoadError, Result, WriteError};
pub use gltf::morph::MorphWeights;
pub use load::{load, load_bytes, load_bytes_as, sniff};
pub use loaded::{Format, Loaded, NodeSource, SceneInfo, SourceMap};
pub use options::{ADDRESS_SPACE_SHARE, address_space_budget, address_space_limit};
pub use options::{ColladaUpAxis, Limits, LoadOptions, SceneSelection};
pub use paths::base_folder;
pub use pose::{ClipPose, ClipSet, PoseError, PoseInfo};
pub use save::{SaveError, SaveOptions, save};
pub use skin::{Skin, SkinRef};
pub use trust::{BudgetError, ReadError, TrustError};
