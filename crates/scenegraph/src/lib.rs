//! # armature-scenegraph
//!
//! The core of Armature: an ECS-style node hierarchy with fast transform propagation, on
//! top of rotation and transformation mathematics on glam ([`math`]).
//!
//! * [`Scene`] owns the nodes. A [`NodeId`] is a generational slotmap key: a stale or
//!   foreign id is an error ([`SceneError`]), never a panic or a wrong node.
//! * Each node has an optional name, a parent, ordered children and a local
//!   [`Transform`] (TRS, or a general affine matrix kept exactly).
//! * Components are any `Send + Sync + 'static` type, stored per type in slotmap
//!   secondary maps: [`Scene::insert`], [`Scene::get`], [`Scene::query`].
//! * Meshes, materials and textures live once in the scene's [`Assets`] and are
//!   referenced from nodes by the [`MeshRef`] and [`MaterialRef`] components; cameras
//!   and lights are components too.
//! * [`Scene::update`] propagates transforms over a dense parent-before-child order with
//!   dirty tracking ([`propagate`]); [`Scene::traverse`] is the matrix-stack
//!   traversal, the reference the fast path is tested against.
//! * What the last update produced in dense order (world and normal matrices, flags, ids,
//!   changed ranges, the order generation) is read through one door, [`Scene::frame`]
//!   ([`PropagatedFrame`]); per-node lookups go through [`Scene::world`] and friends.
//! * Tables that relate nodes to data of their own find a node by its slot with
//!   [`NodeTable`] (stale and foreign ids miss).
//!
//! ```
//! use armature_scenegraph::{Scene, Transform};
//! use glam::{Quat, Vec3};
//!
//! // A small robot: base, upper arm rotated by α about y, lower arm by β about x.
//! let mut scene = Scene::new();
//! let base = scene.spawn_named("base", None, Transform::IDENTITY)?;
//! let upper = scene.spawn_named("upper_arm", Some(base),
//!     Transform::from_translation(Vec3::new(0.0, 10.0, 0.0))
//!         .with_rotation(Quat::from_rotation_y(30f32.to_radians())))?;
//! let lower = scene.spawn_named("lower_arm", Some(upper),
//!     Transform::from_translation(Vec3::new(0.0, 5.0, 0.0))
//!         .with_rotation(Quat::from_rotation_x(90f32.to_radians())))?;
//! let hand = scene.spawn_named("hand", Some(lower), Transform::from_translation(Vec3::new(0.0, 4.0, 0.0)))?;
//! scene.update();
//! // The lower arm points along the rotated z axis after β = 90° about x.
//! let p = Vec3::from(scene.world(hand)?.translation);
//! let expected = Vec3::new(0.0, 15.0, 0.0) + Quat::from_rotation_y(30f32.to_radians()) * Vec3::new(0.0, 0.0, 4.0);
//! assert!(p.abs_diff_eq(expected, 1e-5));
//! # Ok::<(), armature_scenegraph::SceneError>(())
//! ```

#![warn(missing_docs)]

mod asset_id;
pub mod assets;
mod bake;
pub mod bounds;
pub mod build;
pub mod camera;
pub mod component;
pub mod deform;
mod display;
mod error;
pub mod frame;
mod hierarchy;
mod id;
pub mod light;
pub mod material;
pub mod mesh;
pub mod morph;
mod node;
pub mod node_table;
pub mod pick;
pub mod pose;
pub mod pose_writer;
pub mod propagate;
pub mod query;
mod scene;
pub mod shapes;
pub mod skin;
pub mod transform;
pub mod traverse;
mod trs;

pub use assets::{AssetMap, Assets, MaterialId, MeshId, SkinId, TextureId};
pub use build::{BatchParent, NodeBatch};
pub use camera::{Camera, Projection};
pub use component::{Component, Query};
pub use error::{Result, SceneError};
pub use frame::{FrameChanges, FrameStamp, PropagatedFrame};
pub use id::NodeId;
pub use light::{Light, LightKind};
pub use material::{AlphaMode, Material, MaterialRef, Texture, TextureRef};
pub use mesh::{Aabb, Mesh, MeshRef, Primitive, Topology};
pub use morph::MorphWeights;
pub use node_table::NodeTable;
pub use pose::Axes;
pub use pose_writer::PoseWriter;
pub use propagate::{ParallelPlan, UpdateStats};
pub use scene::Scene;
pub use skin::{Skin, SkinJoint, SkinPoses, SkinRef};
pub use transform::Transform;
pub use traverse::{Visitor, Walk};

pub use armature_math as math;
pub use glam;
