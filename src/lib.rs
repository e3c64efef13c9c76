//! # Armature
//!
//! A scene-graph engine: this facade re-exports the workspace's crates.

pub use armature_loader as loader;
pub use armature_render as render;
pub use armature_scenegraph as scenegraph;
