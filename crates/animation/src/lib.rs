//! # armature-animation
#![warn(missing_docs)]

pub mod clip;
pub mod error;
pub mod sampler;

pub use clip::{Channel, Clip, Property};
pub use error::{AnimationError, Result};
pub use sampler::{Cursor, Interpolation, Sampler, ValueKind};
