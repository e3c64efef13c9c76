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
//!    For a large crowd that pass is one
//!    [`PoseWriter::set_sparse_par`](armature_scenegraph::PoseWriter::set_sparse_par)
//!    over the dense span the characters cover, split by the scene's propagation plan
//!    into tasks of many whole characters (a character's subtree is contiguous, so each
//!    task writes its own disjoint dense range; the unanimated character roots between
//!    the runs are recomputed from their locals), run on rayon's pool (in turn on a pool
//!    of one thread), reading the poses from a staging buffer in dense order that is
//!    gathered from the players' poses first (40 bytes a node; by halves of the players
//!    on the pool). It is taken when every player writes only transforms by dense
//!    index, the players' dense ranges do not interleave and the span holds at least
//!    16 384 nodes; the results, stored bits and errors are those of the players' own
//!    serial writes (a proptest on pools of one and two threads).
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
use glam::{Quat, Vec3};
use rayon::prelude::*;

use crate::bind::FIXED;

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
    /// The one-pass write's staging buffer: per dense index from `span.0`, the
    /// translation, rotation and scale a player writes there this frame (gathered from
    /// the players' poses in one sequential pass: the parallel write then reads one
    /// contiguous buffer), and whether some player writes it (for `table_generation`).
    staging: Vec<[f32; 10]>,
    written: Vec<bool>,
    /// The dense span `lo..hi` the players' writes cover, and whether the one-pass
    /// write applies to this layout (no two players' ranges interleave).
    span: (usize, usize),
    one_pass: bool,
    table_generation: Option<u64>,
    /// The last successful [`Crowd::apply`] wrote in one parallel pass.
    wrote_one_pass: bool,
}

/// The one-pass parallel write is taken for spans of at least this many nodes (the
/// scene's own threshold for propagating in parallel).
const ONE_PASS_MIN: usize = 16 * 1024;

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
        self.table_generation = None;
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
    ///
    /// (A player's targets and dense indices are fixed when it is built and follow the
    /// scene's order on their own, so handing it out does not disturb the crowd's write.)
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
        let mut dense_only = true;
        for (p, bulk) in self.players.iter_mut().zip(&mut self.bulk) {
            *bulk = p.check_apply(scene)?;
            let b = p.binding();
            dense_only &= *bulk && !b.has_joints() && b.weight_slots().is_empty();
        }
        if self.generation != Some(generation) || self.order.len() != self.players.len() {
            self.order.clear();
            self.order.extend(0..self.players.len());
            let players = &self.players;
            self.order
                .sort_by_key(|&i| players[i].first_dense().unwrap_or(u32::MAX));
            self.generation = Some(generation);
        }
        if dense_only {
            if self.table_generation != Some(generation) {
                self.build_table();
                self.table_generation = Some(generation);
            }
            if self.one_pass && self.span.1 - self.span.0 >= ONE_PASS_MIN {
                self.write_one_pass(scene, generation)?;
                self.wrote_one_pass = true;
                return Ok(());
            }
        }
        for &i in &self.order {
            self.players[i].apply_checked(scene, self.bulk[i])?;
        }
        self.wrote_one_pass = false;
        Ok(())
    }

    /// Whether the last successful [`Crowd::apply`] wrote every player in one
    /// [`PoseWriter::set_sparse_par`](armature_scenegraph::PoseWriter::set_sparse_par)
    /// pass (see the [module docs](self)) rather than player by player (diagnostics, as
    /// [`Player::last_write`]). The pass itself still writes serially when the scene's
    /// writer finds it does not pay.
    pub fn wrote_one_pass(&self) -> bool {
        self.wrote_one_pass
    }

    /// Sizes the staging buffer to the players' span and marks the dense indices they
    /// write; `one_pass` is cleared when two players' ranges interleave (then the serial
    /// writes' order is not the dense order).
    fn build_table(&mut self) {
        let mut lo = usize::MAX;
        let mut hi = 0;
        for p in &self.players {
            if let (Some(a), Some(b)) = (
                p.binding().dense_writes().first(),
                p.binding().dense_writes().last(),
            ) {
                lo = lo.min(a.dense as usize);
                hi = hi.max(b.dense as usize + 1);
            }
        }
        self.staging.clear();
        self.written.clear();
        self.one_pass = lo < hi;
        if !self.one_pass {
            self.span = (0, 0);
            return;
        }
        self.span = (lo, hi);
        self.staging.resize(hi - lo, [0.0; 10]);
        self.written.resize(hi - lo, false);
        let mut end = lo;
        for &i in &self.order {
            let writes = self.players[i].binding().dense_writes();
            let Some(first) = writes.first() else {
                continue;
            };
            // Sorted by first dense index: the ranges interleave when one starts before
            // the previous one ended.
            self.one_pass &= first.dense as usize >= end;
            for write in writes {
                self.written[write.dense as usize - lo] = true;
                end = end.max(write.dense as usize + 1);
            }
        }
    }

    /// Every player's transforms by dense index through one writer, in one
    /// [`PoseWriter::set_sparse_par`](armature_scenegraph::PoseWriter::set_sparse_par)
    /// over the players' span, read from the staging buffer the poses are gathered into
    /// first (the caller checked every player and sized the buffer).
    fn write_one_pass(&mut self, scene: &mut Scene, generation: u64) -> Result<()> {
        let Some(mut writer) = scene.pose_writer(generation) else {
            // Not reached: every player's bulk path applied, so the order is this one.
            for &i in &self.order {
                self.players[i].apply_checked(scene, self.bulk[i])?;
            }
            return Ok(());
        };
        let lo = self.span.0;
        gather(&self.players, &self.order, &mut self.staging, lo);
        let (staging, written) = (&self.staging, &self.written);
        let value = |k: usize| {
            written[k].then(|| {
                let v = &staging[k];
                (
                    Vec3::new(v[0], v[1], v[2]),
                    Quat::from_xyzw(v[3], v[4], v[5], v[6]),
                    Vec3::new(v[7], v[8], v[9]),
                )
            })
        };
        let (lo, hi) = self.span;
        writer.set_sparse_par(lo, hi - lo, value)?;
        drop(writer);
        self.players.iter_mut().for_each(Player::wrote_dense);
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

/// Below this many players, [`gather`] copies on the calling thread.
const GATHER_MIN_PLAYERS: usize = 128;

/// Copies the transforms of the players `order` names (sorted by first dense index, their
/// dense ranges not interleaved) into `staging`, which starts at dense index `base`: by
/// halves of the players on rayon's pool for many players (each half writes only its own
/// part of `staging`, split at the first dense index of the right half's first player).
fn gather(players: &[Player], order: &[usize], staging: &mut [[f32; 10]], base: usize) {
    if order.len() >= GATHER_MIN_PLAYERS && rayon::current_num_threads() > 1 {
        let mid = order.len() / 2;
        let first = players[order[mid]].binding().dense_writes().first();
        let at = first
            .map_or(staging.len(), |w| (w.dense as usize).saturating_sub(base))
            .min(staging.len());
        let (left, right) = staging.split_at_mut(at);
        rayon::join(
            || gather(players, &order[..mid], left, base),
            || gather(players, &order[mid..], right, base + at),
        );
        return;
    }
    for &i in order {
        let player = &players[i];
        let binding = player.binding();
        let (pose, fixed) = (player.pose(), binding.fixed());
        let numbers = |at: u32| -> &[f32] {
            if at & FIXED == 0 {
                &pose[at as usize..]
            } else {
                &fixed[(at & !FIXED) as usize..]
            }
        };
        for w in binding.dense_writes() {
            let Some(out) = staging.get_mut((w.dense as usize).wrapping_sub(base)) else {
                continue;
            };
            out[..3].copy_from_slice(&numbers(w.translation)[..3]);
            out[3..7].copy_from_slice(&numbers(w.rotation)[..4]);
            out[7..].copy_from_slice(&numbers(w.scale)[..3]);
        }
    }
}
