//! Crowds: many players over one scene, updated in one pass.
//!
//! A game's crowd is many characters, each with its own skeleton, clips, times and
//! blends: one [`Player`] per character (a player owns its layers, crossfades and pose, so
//! characters never wait on each other's state). A [`Crowd`] holds them and runs a frame
//! for all of them at once ([`Crowd::update`]):
//!
//! 1. **sample**: every player's `advance` + `evaluate`, on rayon's pool by ranges of
//!    players when the crowd is large (each player writes only its own pose, so this is
//!    bit for bit the serial result; a player's own channels are not split further, a
//!    character is small);
//! 2. **check**: every player's targets and pose values against the scene (see
//!    [`apply`](crate::apply)), before anything is written;
//! 3. **write**: the players' poses in the scene's dense order (the crowd sorts its players
//!    by their first dense index whenever the order generation changes), so that the
//!    scene's pose writer streams from one player to the next: the writes and the
//!    propagation of the whole crowd are one pass over the dense arrays, as for one
//!    big player, and the following [`Scene::update`] has little or nothing left to do.
//!
//! Why not one player with a layer per character: a player's layers blend into *one*
//! pose over the union of their channels, so every character would pay for every other
//! character's slots at each blend, and per-character crossfades would be crossfades of
//! the whole crowd. Players are independent; the crowd only schedules them.
//!
//! ```
//! use armature_animation::{Channel, Clip, Crowd, Interpolation, Player, Property, Sampler};
//! use armature_scenegraph::{Scene, Transform};
//! use glam::{Quat, Vec3};
//!
//! let mut scene = Scene::new();
//! let mut crowd = Crowd::new();
//! for i in 0..3 {
//!     let hip = scene.spawn(None, Transform::from_translation(Vec3::X * i as f32))?;
//!     let turn = Sampler::quat(Interpolation::Linear, vec![0.0, 1.0], &[Quat::IDENTITY, Quat::from_rotation_y(1.0)])?;
//!     let clip = Clip::new("turn", vec![Channel::new(hip, Property::Rotation, turn)?])?;
//!     let mut player = Player::new(&scene, vec![clip])?;
//!     let layer = player.add_layer(0)?;
//!     player.set_speed(layer, 1.0 + i as f32)?; // each character at its own speed
//!     crowd.push(player);
//! }
//! scene.update();
//! crowd.update(&mut scene, 0.25)?;
//! scene.update();
//! assert_eq!(crowd.len(), 3);
//! let third = scene.roots().nth(2).unwrap();
//! let (_, rotation, _) = scene.local(third)?.to_trs();
//! assert!(rotation.abs_diff_eq(Quat::from_rotation_y(0.75), 1e-6));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use armature_scenegraph::Scene;
use rayon::prelude::*;

use crate::error::{AnimationError, Result};
use crate::parallel::{MIN_TASK_ITEMS, PARALLEL_MIN_ITEMS};
use crate::player::Player;

/// Many players over one scene. See the [module docs](self).
#[derive(Clone, Debug, Default)]
pub struct Crowd {
    players: Vec<Player>,
    /// The players in write order (by first dense index), for `generation`.
    order: Vec<usize>,
    /// The scene order generation `order` was sorted for (`None`: sort again).
    generation: Option<u64>,
    /// Per player, whether its bulk path applies this frame (reused, no allocation).
    bulk: Vec<bool>,
    channels: usize,
}

impl Crowd {
    /// An empty crowd.
    pub fn new() -> Crowd {
        Crowd::default()
    }

    /// Adds a character's player; returns its index.
    pub fn push(&mut self, player: Player) -> usize {
        self.channels += player.channel_count();
        self.players.push(player);
        self.bulk.push(false);
        self.generation = None;
        self.players.len() - 1
    }

    /// How many players.
    pub fn len(&self) -> usize {
        self.players.len()
    }

    /// `true` without players.
    pub fn is_empty(&self) -> bool {
        self.players.is_empty()
    }

    /// The players, in the order they were pushed.
    pub fn players(&self) -> &[Player] {
        &self.players
    }

    /// One player, to change its layers, weights, speeds or crossfades.
    pub fn player_mut(&mut self, index: usize) -> Option<&mut Player> {
        self.players.get_mut(index)
    }

    /// Samples every player (`advance(dt)` + `evaluate`), in parallel by ranges of
    /// players when the crowd has at least
    /// [`PARALLEL_MIN_ITEMS`](crate::parallel::PARALLEL_MIN_ITEMS) channels and the pool
    /// more than one thread.
    ///
    /// # Errors
    /// [`AnimationError::BadParameter`] for a non-finite `dt` (nothing changes).
    pub fn evaluate(&mut self, dt: f32) -> Result<()> {
        if !dt.is_finite() {
            return Err(AnimationError::BadParameter {
                what: "a time step",
                requirement: "finite",
                value: dt,
            });
        }
        let step = |p: &mut Player| {
            // `dt` is finite, so advancing cannot fail.
            if p.advance(dt).is_ok() {
                p.evaluate();
            }
        };
        let threads = rayon::current_num_threads();
        if self.channels < PARALLEL_MIN_ITEMS || threads <= 1 || self.players.len() < 2 {
            self.players.iter_mut().for_each(step);
        } else {
            // Ranges of about MIN_TASK_ITEMS channels, at least four per thread.
            let per_player = self.channels.div_ceil(self.players.len()).max(1);
            let target = self.channels.div_ceil(4 * threads).max(MIN_TASK_ITEMS);
            let min_len = (target / per_player).max(1);
            self.players
                .par_iter_mut()
                .with_min_len(min_len)
                .for_each(step);
        }
        Ok(())
    }

    /// Writes every player's last evaluated pose into the scene, in the scene's dense
    /// order (see the [module docs](self)); then call [`Scene::update`].
    ///
    /// # Errors
    /// As [`Player::apply`]; every player is checked before any writes, so a removed
    /// target or a non-finite pose value changes nothing.
    pub fn apply(&mut self, scene: &mut Scene) -> Result<()> {
        let generation = scene.frame().order_generation();
        for (p, bulk) in self.players.iter_mut().zip(&mut self.bulk) {
            *bulk = p.check_apply(scene)?;
        }
        if self.generation != Some(generation) || self.order.len() != self.players.len() {
            self.order.clear();
            self.order.extend(0..self.players.len());
            let players = &self.players;
            self.order
                .sort_by_key(|&i| players[i].first_dense().unwrap_or(u32::MAX));
            self.generation = Some(generation);
        }
        for &i in &self.order {
            self.players[i].apply_checked(scene, self.bulk[i])?;
        }
        Ok(())
    }

    /// [`Crowd::evaluate`] then [`Crowd::apply`]: one frame of the whole crowd.
    ///
    /// # Errors
    /// As those.
    pub fn update(&mut self, scene: &mut Scene, dt: f32) -> Result<()> {
        self.evaluate(dt)?;
        self.apply(scene)
    }
}
