//! # Armature
//!
//! A scene-graph engine for articulated robots, glTF hierarchies and games: a node
//! hierarchy whose world matrices (and normal matrices) come from the matrix-stack
//! traversal, loaders for glTF 2.0, URDF and Armature's RON scenes, animation, kinematics
//! and a thin wgpu renderer. This package is the facade: it re-exports the workspace's
//! crates under one name and holds the `armature` command-line tool.
//!
//! | module | crate | what it is |
//! |---|---|---|
//! | [`math`] | `armature-math` | quaternions, axis-angle, Euler angles, slerp, trackball, normal matrices |
//! | [`scenegraph`] | `armature-scenegraph` | the `Scene` hierarchy, components, propagation, bulk pose writes, assets |
//! | [`kinematics`] | `armature-kinematics` | joints, mimic joints, forward and inverse kinematics |
//! | [`animation`] | `armature-animation` | clips, sampling, a blending player, trajectories |
//! | [`loader`] | `armature-loader` | glTF/GLB, URDF, RON, OBJ/STL/COLLADA meshes, and writing back out |
//! | `render` (feature `render`) | `armature-render` | headless or in-window drawing with wgpu |
//! | [`inspect`] | `armature-loader` | a loaded file described: `armature inspect`'s JSON and tree |
//! | `still` (feature `render`) | `armature-render` | a still image drawn as `armature render` draws it |
//!
//! ## Features
//!
//! * `render` (default): the renderer, re-exported as `armature::render`;
//! * `cli` (default): the `armature` binary (clap);
//! * `viewer` (default): `armature view`, the window viewer (winit).
//!
//! A robotics or server program that needs only the scene graph and the loaders depends
//! on the package without them, and builds neither wgpu, winit nor clap:
//!
//! ```toml
//! [dependencies]
//! armature-engine = { version = "0.1", default-features = false }
//! ```
//!
//! The library is imported as `armature` (the package is `armature-engine` because the
//! name `armature` is taken on crates.io).
//!
//! ```
//! use armature::scenegraph::{Scene, Transform};
//! use armature::scenegraph::glam::Vec3;
//!
//! let mut scene = Scene::new();
//! let base = scene.spawn(None, Transform::from_translation(Vec3::Y))?;
//! let arm = scene.spawn(Some(base), Transform::from_translation(Vec3::X))?;
//! scene.update();
//! assert_eq!(scene.world(arm)?.translation, armature::scenegraph::glam::Vec3A::new(1.0, 1.0, 0.0));
//! # Ok::<(), armature::scenegraph::SceneError>(())
//! ```

pub mod builtin;
pub mod inspect;
#[cfg(feature = "render")]
pub mod still;

pub use armature_animation as animation;
pub use armature_kinematics as kinematics;
pub use armature_loader as loader;
pub use armature_math as math;
#[cfg(feature = "render")]
pub use armature_render as render;
pub use armature_scenegraph as scenegraph;

/// The README's Rust examples, compiled and run as doctests.
#[doc = include_str!("../README.md")]
#[cfg(all(doctest, feature = "render"))]
pub struct ReadmeDoctests;
