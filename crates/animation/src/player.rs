//! The player: clips as layers, each with weight, speed, time and loop mode, blended into
//! one pose and written into the scene.
//!
//! A frame is [`Player::advance`] (move the layers' clocks and crossfades by `dt`),
//! [`Player::evaluate`] (sample every playing layer's channels and blend, see
//! [`blend`](crate::blend)) and [`Player::apply`] (write the pose into the scene), or
//! all three with [`Player::update`]; then [`Scene::update`] propagates. Sampling and
//! blending allocate nothing: every buffer is sized when the player is built.
//!
//! A single layer at weight 1 (the usual frame) is sampled straight into the pose, on
//! rayon's pool by ranges of channels when the clip is large (see
//! [`parallel`](crate::parallel); bit for bit the serial result; on a pool of one
//! thread, or below the threshold, on the calling thread). Blending several layers runs
//! on the pool too, by ranges of slots (each task samples every layer's channels of its
//! slots and blends them, in layer order: bit for bit the serial blend), for up to
//! eight layers of positive weight whose clips' channels follow the slot order (more
//! layers, or a later clip with channels in another order, blend on the calling thread).
//!
//! **One pass over the pose.** Every sampler's keys are finite (checked when it is
//! built) and every rotation it returns is unit (keys are normalised, LINEAR slerps unit
//! keys, STEP returns a key, CUBICSPLINE normalises its result), so a sampled pose is
//! finite with unit rotations by construction — unless a translation, scale or weight
//! overflows `f32` between two keys (keys near ±3e38). The single-layer path checks
//! finiteness as it samples, in the same task and while the values are in registers, so
//! [`Player::apply`] makes no pass of its own over the pose; the scene's pose write then
//! checks each value in the task that writes and propagates it
//! ([`PoseWriter::set_range_par_each`](armature_scenegraph::PoseWriter::set_range_par_each)),
//! and never refuses a finite pose. A pose that did overflow is refused by `apply` before
//! anything is written, as before. A blended pose is checked by `apply` (a blend of large
//! values with large weights can overflow).

use armature_scenegraph::{NodeId, Scene};

use crate::apply::{WritePath, check_pose, refresh_dense, write_checked, write_pose};
use crate::bind::Binding;
use crate::blend::{Accumulator, LayerPart, MAX_PARALLEL_LAYERS, accumulate, blend_split};
use crate::clip::{Clip, Property};
use crate::error::{AnimationError, Result};
use crate::parallel::{PARALLEL_MIN_ITEMS, for_each_range, task_limit};
use crate::sampler::Cursor;

/// What a layer's time does at the ends of its clip.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LoopMode {
    /// Play once and hold the last (or, backwards, the first) pose.
    Once,
    /// Start over: the time wraps to 0 at the duration.
    #[default]
    Repeat,
    /// Play forwards, then backwards, then forwards again.
    PingPong,
}

/// A layer's handle in its [`Player`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LayerId(usize);

impl LayerId {
    /// The layer's position among the player's layers (the blending order).
    pub fn index(self) -> usize {
        self.0
    }
}

/// One clip being played: weight, speed, clock, loop mode, and a cursor per channel.
#[derive(Clone, Debug)]
pub struct Layer {
    clip: usize,
    weight: f32,
    speed: f32,
    /// Unwrapped time: seconds of clip time travelled, mapped by the loop mode.
    clock: f64,
    mode: LoopMode,
    playing: bool,
    cursors: Vec<Cursor>,
}

impl Layer {
    /// The clip's index in [`Player::clips`].
    pub fn clip(&self) -> usize {
        self.clip
    }

    /// The blend weight (≥ 0).
    pub fn weight(&self) -> f32 {
        self.weight
    }

    /// Clip seconds per second of [`Player::advance`] (negative plays backwards).
    pub fn speed(&self) -> f32 {
        self.speed
    }

    /// The loop mode.
    pub fn loop_mode(&self) -> LoopMode {
        self.mode
    }

    /// `true` while [`Player::advance`] moves the layer's time.
    pub fn is_playing(&self) -> bool {
        self.playing
    }

    /// The time in the clip, in `[0, duration]`, given the loop mode.
    pub fn time(&self, duration: f32) -> f32 {
        let d = f64::from(duration);
        if d <= 0.0 {
            return 0.0;
        }
        let t = match self.mode {
            LoopMode::Once => self.clock.clamp(0.0, d),
            LoopMode::Repeat => self.clock.rem_euclid(d),
            LoopMode::PingPong => {
                let p = self.clock.rem_euclid(2.0 * d);
                if p > d { 2.0 * d - p } else { p }
            }
        };
        t as f32
    }
}

/// A crossfade in progress.
#[derive(Clone, Copy, Debug)]
struct Fade {
    from: usize,
    to: usize,
    start: f32,
    seconds: f32,
    elapsed: f32,
}

/// Plays clips on a scene. See the [module docs](self) and [`blend`](crate::blend) for
/// the blending rule.
///
/// ```
/// use armature_animation::{Channel, Clip, Interpolation, Player, Property, Sampler};
/// use armature_scenegraph::{Scene, Transform};
/// use glam::Vec3;
/// let mut scene = Scene::new();
/// let node = scene.spawn(None, Transform::IDENTITY)?;
/// let slide = Sampler::vec3(Interpolation::Linear, vec![0.0, 2.0], &[Vec3::ZERO, Vec3::new(4.0, 0.0, 0.0)])?;
/// let clip = Clip::new("slide", vec![Channel::new(node, Property::Translation, slide)?])?;
/// let mut player = Player::new(&scene, vec![clip])?;
/// let layer = player.add_layer(0)?;
/// player.update(&mut scene, 0.5)?; // 0.5 s into the clip
/// scene.update();
/// assert_eq!(scene.local(node)?.translation(), Vec3::new(1.0, 0.0, 0.0));
/// // Half weight: half-way between the rest pose and the clip's.
/// player.set_weight(layer, 0.5)?;
/// player.update(&mut scene, 0.0)?;
/// assert_eq!(scene.local(node)?.translation(), Vec3::new(0.5, 0.0, 0.0));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct Player {
    clips: Vec<Clip>,
    binding: Binding,
    layers: Vec<Layer>,
    fades: Vec<Fade>,
    acc: Accumulator,
    pose: Vec<f32>,
    last_write: Option<WritePath>,
    rebinds: u64,
    /// Per clip: its channels' value offsets increase with the channel index, so that
    /// ranges of channels write disjoint ranges of the pose (what parallel sampling
    /// needs; true for the first clip of every player, whose channels made the slots).
    ordered: Vec<bool>,
    /// Every value of `pose` is known to be finite (checked while sampling it), so that
    /// `apply` skips its own check of the pose.
    finite: bool,
}

impl Player {
    /// A player for `clips`, bound to `scene` (see [`Binding`]); no layers yet.
    ///
    /// # Errors
    /// As [`Binding::new`].
    pub fn new(scene: &Scene, clips: Vec<Clip>) -> Result<Player> {
        let binding = Binding::new(scene, &clips)?;
        let ordered = (0..clips.len())
            .map(|c| binding.channel_offsets(c).windows(2).all(|w| w[0] < w[1]))
            .collect();
        Ok(Player {
            ordered,
            finite: false,
            pose: binding.rest().to_vec(),
            acc: Accumulator::default(),
            clips,
            binding,
            layers: Vec::new(),
            fades: Vec::new(),
            last_write: None,
            rebinds: 0,
        })
    }

    /// The clips.
    pub fn clips(&self) -> &[Clip] {
        &self.clips
    }

    /// The binding (slots, rest values).
    pub fn binding(&self) -> &Binding {
        &self.binding
    }

    /// Adds a layer playing clip `clip` from time 0: weight 1, speed 1, [`LoopMode::Repeat`].
    /// Layers blend in the order they were added.
    ///
    /// # Errors
    /// [`AnimationError::NoSuchClip`].
    pub fn add_layer(&mut self, clip: usize) -> Result<LayerId> {
        let c = self.clips.get(clip).ok_or(AnimationError::NoSuchClip {
            index: clip,
            len: self.clips.len(),
        })?;
        self.layers.push(Layer {
            clip,
            weight: 1.0,
            speed: 1.0,
            clock: 0.0,
            mode: LoopMode::default(),
            playing: true,
            cursors: vec![Cursor::new(); c.channels().len()],
        });
        Ok(LayerId(self.layers.len() - 1))
    }

    /// The layers, in blending order.
    pub fn layers(&self) -> &[Layer] {
        &self.layers
    }

    /// One layer.
    ///
    /// # Errors
    /// [`AnimationError::NoSuchLayer`].
    pub fn layer(&self, id: LayerId) -> Result<&Layer> {
        self.layers.get(id.0).ok_or(AnimationError::NoSuchLayer {
            index: id.0,
            len: self.layers.len(),
        })
    }

    fn layer_mut(&mut self, id: LayerId) -> Result<&mut Layer> {
        let len = self.layers.len();
        self.layers
            .get_mut(id.0)
            .ok_or(AnimationError::NoSuchLayer { index: id.0, len })
    }

    /// The layer's time in its clip (see [`Layer::time`]).
    ///
    /// # Errors
    /// [`AnimationError::NoSuchLayer`].
    pub fn time(&self, id: LayerId) -> Result<f32> {
        let l = self.layer(id)?;
        Ok(l.time(self.clips[l.clip].duration()))
    }

    /// Sets a layer's weight (finite, ≥ 0). Ends a crossfade involving the layer.
    ///
    /// # Errors
    /// [`AnimationError::BadParameter`], [`AnimationError::NoSuchLayer`].
    pub fn set_weight(&mut self, id: LayerId, weight: f32) -> Result<()> {
        check(weight, "a layer weight", "finite and ≥ 0", weight >= 0.0)?;
        self.layer_mut(id)?.weight = weight;
        self.fades.retain(|f| f.from != id.0 && f.to != id.0);
        Ok(())
    }

    /// Sets a layer's speed (finite; negative plays backwards, 0 holds).
    ///
    /// # Errors
    /// [`AnimationError::BadParameter`], [`AnimationError::NoSuchLayer`].
    pub fn set_speed(&mut self, id: LayerId, speed: f32) -> Result<()> {
        check(speed, "a layer speed", "finite", true)?;
        self.layer_mut(id)?.speed = speed;
        Ok(())
    }

    /// Sets a layer's loop mode.
    ///
    /// # Errors
    /// [`AnimationError::NoSuchLayer`].
    pub fn set_loop_mode(&mut self, id: LayerId, mode: LoopMode) -> Result<()> {
        self.layer_mut(id)?.mode = mode;
        Ok(())
    }

    /// Resumes a layer.
    ///
    /// # Errors
    /// [`AnimationError::NoSuchLayer`].
    pub fn play(&mut self, id: LayerId) -> Result<()> {
        self.layer_mut(id)?.playing = true;
        Ok(())
    }

    /// Pauses a layer: it keeps its time and still contributes its pose.
    ///
    /// # Errors
    /// [`AnimationError::NoSuchLayer`].
    pub fn pause(&mut self, id: LayerId) -> Result<()> {
        self.layer_mut(id)?.playing = false;
        Ok(())
    }

    /// Jumps a layer to clip time `time` (finite seconds; mapped by the loop mode).
    ///
    /// # Errors
    /// [`AnimationError::BadParameter`], [`AnimationError::NoSuchLayer`].
    pub fn seek(&mut self, id: LayerId, time: f32) -> Result<()> {
        check(time, "a seek time", "finite", true)?;
        self.layer_mut(id)?.clock = f64::from(time);
        Ok(())
    }

    /// Crossfades from layer `from` to layer `to` over `seconds` (of [`Player::advance`]
    /// time, not clip time). With `w` = `from`'s current weight clamped to `[0, 1]`,
    /// `from`'s weight moves linearly from `w` to 0 and `to`'s from `1 − w` to 1, so the
    /// two always sum to 1. `to` starts playing; at the end `from` is paused at weight 0.
    /// `seconds = 0` switches at once. A fade already running on either layer ends.
    ///
    /// # Errors
    /// [`AnimationError::BadParameter`] for a negative or non-finite `seconds` or
    /// `from == to`, [`AnimationError::NoSuchLayer`].
    pub fn crossfade(&mut self, from: LayerId, to: LayerId, seconds: f32) -> Result<()> {
        check(
            seconds,
            "a crossfade duration",
            "finite and ≥ 0 seconds",
            seconds >= 0.0,
        )?;
        self.layer(to)?;
        let w = self.layer(from)?.weight.clamp(0.0, 1.0);
        if from == to {
            return Err(AnimationError::BadParameter {
                what: "a crossfade's two layers",
                requirement: "different layers",
                value: from.0 as f32,
            });
        }
        self.fades
            .retain(|f| ![f.from, f.to].iter().any(|&l| l == from.0 || l == to.0));
        self.layers[to.0].playing = true;
        let fade = Fade {
            from: from.0,
            to: to.0,
            start: w,
            seconds,
            elapsed: 0.0,
        };
        self.fades.push(fade);
        self.step_fades(0.0);
        Ok(())
    }

    /// Moves every playing layer's time by `dt · speed` and every crossfade by `|dt|`
    /// (a fade runs in wall-clock time, whichever way the clips play).
    ///
    /// # Errors
    /// [`AnimationError::BadParameter`] for a non-finite `dt` (nothing changes).
    pub fn advance(&mut self, dt: f32) -> Result<()> {
        check(dt, "a time step", "finite", true)?;
        for l in self.layers.iter_mut().filter(|l| l.playing) {
            l.clock += f64::from(dt) * f64::from(l.speed);
        }
        self.step_fades(dt.abs());
        Ok(())
    }

    fn step_fades(&mut self, dt: f32) {
        let layers = &mut self.layers;
        self.fades.retain_mut(|f| {
            f.elapsed += dt;
            let s = if f.seconds > 0.0 {
                (f.elapsed / f.seconds).min(1.0)
            } else {
                1.0
            };
            let from_w = f.start * (1.0 - s);
            layers[f.from].weight = from_w;
            layers[f.to].weight = 1.0 - from_w;
            if s >= 1.0 {
                layers[f.from].playing = false;
                return false;
            }
            true
        });
    }

    /// Samples every layer of positive weight at its time and blends the pose.
    ///
    /// When exactly one layer has a positive weight and that weight is 1, its samples go
    /// straight into the pose (the blend would return them unchanged, up to the rounding
    /// of renormalising an already unit rotation); properties its clip does not animate
    /// keep their rest values either way.
    pub fn evaluate(&mut self) {
        let mut active = self
            .layers
            .iter()
            .enumerate()
            .filter(|(_, l)| l.weight > 0.0);
        match (active.next(), active.next()) {
            (Some((i, l)), None) if l.weight == 1.0 => self.evaluate_single(i),
            _ => self.evaluate_blended(),
        }
    }

    fn evaluate_single(&mut self, layer: usize) {
        let b = &self.binding;
        let layer = &mut self.layers[layer];
        let clip = &self.clips[layer.clip];
        // Channels are unique per (node, property), so a clip with as many channels as
        // there are slots animates every slot.
        if clip.channels().len() != b.slots().len() {
            self.pose.copy_from_slice(b.rest());
        }
        let t = layer.time(clip.duration());
        let offsets = b.channel_offsets(layer.clip);
        let channels = clip.channels();
        // Each range also checks that what it sampled is finite, in the same pass (the
        // values are still in registers): then `apply` needs no pass of its own over the
        // pose. Rest values are finite by construction (validated locals and joint
        // positions, sanitised weights).
        let sample = |first: usize, cursors: &mut [Cursor], out: &mut [f32], base: usize| {
            let mut bad = false;
            for (k, cursor) in cursors.iter_mut().enumerate() {
                let (Some(ch), Some(&o)) = (channels.get(first + k), offsets.get(first + k)) else {
                    continue;
                };
                let sampler = ch.sampler();
                let o = o as usize - base;
                // Widths were matched when binding.
                if let Some(out) = out.get_mut(o..o + sampler.width()) {
                    sampler.sample_bound(t, cursor, out);
                    bad |= out.iter().fold(false, |acc, v| acc | !v.is_finite());
                }
            }
            !bad
        };
        self.finite = if self.ordered[layer.clip] {
            // Ranges of channels write disjoint ranges of the pose: on rayon's pool when
            // the clip is large (bit for bit the serial result, see `parallel`).
            let start = |i: usize| offsets[i] as usize;
            for_each_range(&mut layer.cursors, &mut self.pose, &start, &sample)
        } else {
            sample(0, &mut layer.cursors, &mut self.pose, 0)
        };
    }

    fn evaluate_blended(&mut self) {
        // A blend of finite values can overflow: `apply` checks the pose.
        self.finite = false;
        let b = &self.binding;
        let slots = b.slots();
        self.acc.size(slots.len(), b.value_len());
        let active = || self.layers.iter().filter(|l| l.weight > 0.0);
        let channels: usize = active().map(|l| self.clips[l.clip].channels().len()).sum();
        let threads = rayon::current_num_threads();
        let split = threads > 1
            && channels >= PARALLEL_MIN_ITEMS
            && slots.len() >= 2
            && active().count() <= MAX_PARALLEL_LAYERS
            && active().all(|l| self.ordered[l.clip]);
        let mut parts: [LayerPart<'_>; MAX_PARALLEL_LAYERS] = Default::default();
        let mut view = self.acc.view();
        if !split {
            view.clear();
        }
        let mut count = 0;
        for layer in self.layers.iter_mut().filter(|l| l.weight > 0.0) {
            let clip = &self.clips[layer.clip];
            let time = layer.time(clip.duration());
            let mut part = LayerPart {
                channels: clip.channels(),
                slots: b.channel_slots(layer.clip),
                cursors: &mut layer.cursors,
                weight: layer.weight,
                time,
            };
            if split {
                parts[count] = part;
                count += 1;
            } else {
                accumulate(&mut part, slots, &mut view, &mut self.pose);
            }
        }
        if split {
            // Ranges of slots, on rayon's pool (bit for bit the serial blend).
            let limit = task_limit(slots.len(), threads);
            blend_split(
                &mut parts[..count],
                slots,
                b.rest(),
                view,
                &mut self.pose,
                limit,
            );
        } else {
            view.finish(slots, b.rest(), &mut self.pose);
        }
    }

    /// Writes the last evaluated pose into the scene: local transforms of animated nodes,
    /// and joint positions (clamped into the joints' limits: a cubic trajectory may
    /// overshoot them between samples) with their nodes' locals. Call
    /// [`Scene::update`] afterwards.
    ///
    /// The transforms go through the scene's bulk path by dense index whenever the
    /// scene's dense order is built: when it was rebuilt since the player last looked
    /// (the player was made before the scene's first update, or a topology change was
    /// propagated since), the player first looks its nodes' dense indices up again (see
    /// [`apply`](crate::apply)). [`Player::last_write`] tells which path was taken.
    ///
    /// # Errors
    /// [`AnimationError::TargetGone`] when an animated node or its joint was removed
    /// since binding (checked first: the scene is unchanged).
    pub fn apply(&mut self, scene: &mut Scene) -> Result<()> {
        if refresh_dense(scene, &mut self.binding) {
            self.rebinds += 1;
        }
        self.last_write = Some(write_pose(scene, &self.binding, &self.pose, self.finite)?);
        Ok(())
    }

    /// The first half of [`Player::apply`]: refreshes the dense indices and checks the
    /// pose against the scene; returns whether the bulk path applies.
    pub(crate) fn check_apply(&mut self, scene: &Scene) -> Result<bool> {
        if refresh_dense(scene, &mut self.binding) {
            self.rebinds += 1;
        }
        check_pose(scene, &self.binding, &self.pose, self.finite)
    }

    /// The second half of [`Player::apply`], after [`Player::check_apply`] passed.
    pub(crate) fn apply_checked(&mut self, scene: &mut Scene, bulk: bool) -> Result<()> {
        self.last_write = Some(write_checked(scene, &self.binding, &self.pose, bulk)?);
        Ok(())
    }

    /// The dense index of the first node the bulk path writes (`None`: no transform
    /// written by dense index), for writing many players in dense order.
    pub(crate) fn first_dense(&self) -> Option<u32> {
        self.binding.dense_writes().first().map(|w| w.dense)
    }

    /// How many channels the player's clips have in all (what sampling costs).
    pub(crate) fn channel_count(&self) -> usize {
        self.clips.iter().map(|c| c.channels().len()).sum()
    }

    /// How the last successful [`Player::apply`] wrote the transforms (`None` before the
    /// first): [`WritePath::Dense`] is the fast path by dense index,
    /// [`WritePath::PerNode`] the `set_local` fallback of a frame whose topology change no
    /// update has propagated yet. A cheap check for tests and profiling.
    pub fn last_write(&self) -> Option<WritePath> {
        self.last_write
    }

    /// How many times [`Player::apply`] looked the dense indices up again because the
    /// scene's dense order had been rebuilt (diagnostics).
    pub fn rebind_count(&self) -> u64 {
        self.rebinds
    }

    /// [`Self::advance`], [`Self::evaluate`], [`Self::apply`].
    ///
    /// # Errors
    /// As those.
    pub fn update(&mut self, scene: &mut Scene, dt: f32) -> Result<()> {
        self.advance(dt)?;
        self.evaluate();
        self.apply(scene)
    }

    /// The last evaluated value of a (node, property), if some clip animates it: 3
    /// numbers for translation and scale, `x y z w` for a rotation, the weights, the joint
    /// position.
    pub fn value(&self, node: NodeId, property: Property) -> Option<&[f32]> {
        let s = self.binding.slot(node, property)?;
        Some(&self.pose[s.offset..s.offset + s.kind.width()])
    }

    /// The last evaluated morph weights of `node`, if a clip animates them. Applying the
    /// pose writes them into the node's [`MorphWeights`](armature_scenegraph::MorphWeights)
    /// component, where renderers read them; this is the player's own copy.
    pub fn weights(&self, node: NodeId) -> Option<&[f32]> {
        self.value(node, Property::Weights)
    }

    /// Takes the scene's current locals and joint positions as the new rest pose (see
    /// [`Binding::recapture_rest`]): the values that unanimated properties of animated
    /// nodes keep, and that layers weighing less than 1 in total blend towards.
    ///
    /// # Errors
    /// As [`Binding::recapture_rest`]; on error nothing changes.
    pub fn capture_rest(&mut self, scene: &Scene) -> Result<()> {
        self.binding.recapture_rest(scene)
    }

    /// Sets the rest weights of `node` (used where no layer animates them; by default
    /// the weights the node had when binding, see [`bind`](crate::bind)).
    ///
    /// # Errors
    /// [`AnimationError::BadParameter`] when no clip animates the node's weights, the
    /// length differs from the channels' or a value is not finite.
    pub fn set_rest_weights(&mut self, node: NodeId, weights: &[f32]) -> Result<()> {
        let slot = self.binding.slot_index(node, Property::Weights).ok_or(
            AnimationError::BadParameter {
                what: "rest weights",
                requirement: "for a node whose weights a clip animates",
                value: weights.len() as f32,
            },
        )?;
        let rest = self.binding.rest_mut(slot);
        if rest.len() != weights.len() {
            return Err(AnimationError::BadParameter {
                what: "the number of rest weights",
                requirement: "the number of morph targets the channels animate",
                value: weights.len() as f32,
            });
        }
        if let Some(&bad) = weights.iter().find(|w| !w.is_finite()) {
            return Err(AnimationError::BadParameter {
                what: "a rest weight",
                requirement: "finite",
                value: bad,
            });
        }
        rest.copy_from_slice(weights);
        Ok(())
    }
}

fn check(value: f32, what: &'static str, requirement: &'static str, ok: bool) -> Result<()> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(AnimationError::BadParameter {
            what,
            requirement,
            value,
        })
    }
}

/// For [`Crowd`](crate::Crowd)'s one-pass parallel write of many players.
impl Player {
    /// The last evaluated pose, laid out as [`Binding::rest`].
    pub(crate) fn pose(&self) -> &[f32] {
        &self.pose
    }

    /// Records that a crowd wrote this player's pose by dense index.
    pub(crate) fn wrote_dense(&mut self) {
        self.last_write = Some(WritePath::Dense);
    }
}

#[cfg(test)]
mod tests;
