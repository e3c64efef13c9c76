//! # armature-render
//!
//! **Skeleton.** This crate will hold a thin wgpu backend that draws what transform
//! propagation produced (world matrix, normal matrix, determinant sign, mesh and material
//! per drawable node), headless into an image or into a window. It is filled by the
//! renderer issue; today it exports nothing.
