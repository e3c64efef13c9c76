//! # armature-scenegraph
//!
//! The core of Armature (work in progress).

pub mod math;
