//! # Armature
//!
//! A scene-graph engine: this facade re-exports the workspace's crates.

pub mod builtin;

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
