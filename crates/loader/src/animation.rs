//! Animations as every loader returns them: [`Clip`]s of the animation crate, bound to
//! the loaded scene's nodes.
//!
//! There is one clip type in Armature, [`armature_animation::Clip`]: a loader builds it
//! (checked keyframes, one channel per animated node property) and the
//! [`Player`](armature_animation::Player) plays it, so nothing is converted twice and a
//! loaded file's animations are playable as they come. An unnamed glTF animation becomes
//! a clip named `""`. The glTF reader is `gltf::animation`.

pub use armature_animation::{Channel, Clip, Interpolation, Property, Sampler};
