//! # armature-loader
//!
//! **Skeleton.** This crate will load glTF 2.0 files (through the `gltf` crate) and
//! Armature's own RON scene files into an [`armature_scenegraph::Scene`], and write scenes
//! back out. It is filled by the glTF-loader and RON/robot issues; today it exports nothing.
