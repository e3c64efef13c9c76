//! # armature-animation
//!
//! Animation for Armature scenes: keyframe samplers, clips, a blending player and robot
//! trajectories.
//!
//! * [`Sampler`] ([`sampler`]): strictly increasing keyframe times and values with glTF
//!   2.0's STEP, LINEAR (slerp for rotations) and CUBICSPLINE interpolation; key lookup by
//!   binary search or an O(1) forward [`Cursor`]; sampling never allocates.
//! * [`Clip`] ([`clip`]): a name, a duration and [`Channel`]s, each animating one
//!   [`Property`] of one node: translation, rotation, scale, morph weights, or the
//!   position of the node's [`Joint`](armature_kinematics::Joint).
//! * [`Player`] ([`player`]): clips as layers with weight, speed, time, [`LoopMode`],
//!   play/pause/seek and crossfades, blended by the rule of [`blend`] (weighted sums;
//!   rotations sign-corrected, summed and normalised) and written into the scene
//!   ([`apply`]) through a [`Binding`] made once ([`bind`]).
//! * [`Crowd`] ([`crowd`]): many players over one scene (one per character), sampled in
//!   parallel and written in the scene's dense order in one pass.
//! * [`DenseClip`] ([`dense`]): one clip sampled straight into the caller's dense pose
//!   buffer (one `(t, r, s)` row per animated node in the scene's dense order), written
//!   through the scene's bulk [`PoseWriter::set_range`](armature_scenegraph::PoseWriter::set_range).
//! * [`parallel`]: how sampling is split over rayon's pool (the library starts no threads).
//! * [`slerp`]: the trigonometry-free slerp LINEAR rotations use, with its error bound.
//! * [`trajectory`]: joint trajectories from CSV (`time,<joint>,...`) as clips of
//!   joint-position channels.
//!
//! ```
//! use armature_animation::{Channel, Clip, Interpolation, LoopMode, Player, Property, Sampler};
//! use armature_scenegraph::{Scene, Transform};
//! use glam::{Quat, Vec3};
//!
//! let mut scene = Scene::new();
//! let arm = scene.spawn_named("arm", None, Transform::IDENTITY)?;
//! // Swing a quarter turn about z over 2 s, then back.
//! let swing = Sampler::quat(
//!     Interpolation::Linear,
//!     vec![0.0, 2.0],
//!     &[Quat::IDENTITY, Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)],
//! )?;
//! let clip = Clip::new("swing", vec![Channel::new(arm, Property::Rotation, swing)?])?;
//! let mut player = Player::new(&scene, vec![clip])?;
//! let layer = player.add_layer(0)?;
//! player.set_loop_mode(layer, LoopMode::PingPong)?;
//! player.update(&mut scene, 3.0)?; // 3 s: 2 s forwards, 1 s back = clip time 1 s
//! scene.update();
//! assert_eq!(player.time(layer)?, 1.0);
//! let x = scene.world(arm)?.transform_vector3(Vec3::X);
//! let eighth = std::f32::consts::FRAC_PI_4;
//! assert!(x.abs_diff_eq(Vec3::new(eighth.cos(), eighth.sin(), 0.0), 1e-6));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod apply;
pub mod bind;
pub mod blend;
pub mod clip;
pub mod crowd;
pub mod dense;
pub mod error;
pub mod parallel;
pub mod player;
mod property;
pub mod sampler;
pub mod slerp;
pub mod timeline;
pub mod trajectory;

pub use apply::WritePath;
pub use bind::{Binding, Slot};
pub use clip::{Channel, Clip, Property};
pub use crowd::Crowd;
pub use dense::DenseClip;
pub use error::{AnimationError, Result};
pub use player::{Layer, LayerId, LoopMode, Player};
pub use sampler::{Cursor, Interpolation, Sampler, ValueKind};
pub use trajectory::{Trajectory, TrajectoryInterpolation};
