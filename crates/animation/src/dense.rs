//! Sampling a clip straight into a dense pose buffer, for the scene's bulk write path.
//!
//! A [`DenseClip`] binds the translation, rotation and scale channels of one clip to the
//! dense propagation order of a propagated scene (see
//! [`PropagatedFrame`](armature_scenegraph::PropagatedFrame)): one *row* per animated
//! node, in dense order, holding `(translation, rotation, scale)`. Sampling
//! ([`DenseClip::sample`]) writes every animated part of every row, with a cursor per
//! channel (forward playback finds each key in O(1)) and the trigonometry-free
//! [`slerp`](crate::slerp); the rows' unanimated parts are left as they are (fill the
//! buffer once with [`DenseClip::rest_pose`]). The buffer is the caller's: read it, blend
//! it, change it, then hand it to the scene's [`PoseWriter`] with [`DenseClip::write`],
//! which writes each run of consecutive dense indices with one
//! [`PoseWriter::set_range_par`] call (the ideal kernel's loop: compose, multiply by the
//! parent's world, normal matrix, streamed as it writes; on rayon's pool by the scene's
//! propagation tasks for long runs).
//!
//! Large clips are sampled on rayon's pool by ranges of rows (see
//! [`parallel`](crate::parallel)): bit for bit the serial result.
//!
//! Compared with [`Player`](crate::Player): no layers, weights, joints or morph weights,
//! and the pose is the caller's dense buffer instead of the player's flat value buffer.
//!
//! ```
//! use armature_animation::{Channel, Clip, DenseClip, Interpolation, Property, Sampler};
//! use armature_scenegraph::{Scene, Transform};
//! use glam::{Quat, Vec3};
//!
//! let mut scene = Scene::new();
//! let root = scene.spawn(None, Transform::IDENTITY)?;
//! let arm = scene.spawn(Some(root), Transform::from_translation(Vec3::X))?;
//! scene.update(); // the dense order must exist
//! let lift = Sampler::vec3(Interpolation::Linear, vec![0.0, 2.0], &[Vec3::ZERO, Vec3::new(0.0, 4.0, 0.0)])?;
//! let turn = Sampler::quat(Interpolation::Linear, vec![0.0, 2.0], &[Quat::IDENTITY, Quat::from_rotation_z(1.0)])?;
//! let clip = Clip::new("lift", vec![
//!     Channel::new(root, Property::Translation, lift)?,
//!     Channel::new(arm, Property::Rotation, turn)?,
//! ])?;
//! let mut dense = DenseClip::new(&scene, clip)?;
//! let mut pose = dense.rest_pose(); // one (t, r, s) per animated node, in dense order
//! dense.sample(1.0, &mut pose)?;
//! assert_eq!(pose[0].0, Vec3::new(0.0, 2.0, 0.0)); // the root's translation at 1 s
//! pose[1].2 = Vec3::splat(2.0); // the buffer is ours: scale the arm too
//! let mut writer = scene.pose_writer(dense.order_generation()).expect("order unchanged");
//! dense.write(&mut writer, &pose)?;
//! drop(writer);
//! scene.update();
//! let hand = scene.world(arm)?.transform_point3(Vec3::X);
//! assert!(hand.abs_diff_eq(Vec3::new(1.0 + 2.0 * 0.5f32.cos(), 2.0 + 2.0 * 0.5f32.sin(), 0.0), 1e-5));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use armature_scenegraph::{PoseWriter, Scene, SceneError};
use glam::{Quat, Vec3};

use crate::clip::{Clip, Property};
use crate::error::{AnimationError, Result};
use crate::parallel::for_each_range;
use crate::sampler::Cursor;

/// One row of a dense pose: translation, rotation, scale (what
/// [`PoseWriter::set_range`] takes).
pub type Row = (Vec3, Quat, Vec3);

/// No channel for this part.
const NONE: u32 = u32::MAX;

/// A row's channels: its dense index and the channel index of each part (`NONE`: not
/// animated), with one cursor per part.
#[derive(Clone, Copy, Debug)]
struct Plan {
    channels: [u32; 3],
    cursors: [Cursor; 3],
}

/// A clip bound to a scene's dense order. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct DenseClip {
    clip: Clip,
    generation: u64,
    /// Per row, its dense index (strictly increasing).
    dense: Vec<u32>,
    plan: Vec<Plan>,
    rest: Vec<Row>,
    /// Runs of consecutive dense indices: (first dense index, first row, end row).
    runs: Vec<(usize, usize, usize)>,
}

impl DenseClip {
    /// Binds `clip` to the current dense order of `scene`.
    ///
    /// # Errors
    /// [`AnimationError::OrderOutOfDate`] when the scene's dense order is out of date
    /// (call [`Scene::update`] first);
    /// [`AnimationError::BadTarget`] for a channel whose node is not in the scene;
    /// [`AnimationError::BadParameter`] for a channel that is not a translation, rotation
    /// or scale (morph weights and joint positions go through the [`Player`](crate::Player)).
    pub fn new(scene: &Scene, clip: Clip) -> Result<DenseClip> {
        let mut dense = DenseClip {
            clip,
            generation: 0,
            dense: Vec::new(),
            plan: Vec::new(),
            rest: Vec::new(),
            runs: Vec::new(),
        };
        dense.rebind(scene)?;
        Ok(dense)
    }

    /// Binds the clip again to the scene's current dense order (after a topology change
    /// and an update; [`Self::order_generation`] then differs from the scene's). Rest
    /// values are read again from the scenes' locals; cursors start over. All or nothing.
    ///
    /// # Errors
    /// As [`DenseClip::new`].
    pub fn rebind(&mut self, scene: &Scene) -> Result<()> {
        let frame = scene.frame();
        if !frame.is_complete() {
            return Err(AnimationError::OrderOutOfDate);
        }
        let mut rows: Vec<(u32, usize, usize)> = Vec::with_capacity(self.clip.channels().len());
        for (c, ch) in self.clip.channels().iter().enumerate() {
            let part = match ch.property() {
                Property::Translation => 0,
                Property::Rotation => 1,
                Property::Scale => 2,
                _ => {
                    return Err(AnimationError::BadParameter {
                        what: "a dense clip's channel",
                        requirement: "a translation, rotation or scale (use a Player for morph weights and joints)",
                        value: c as f32,
                    });
                }
            };
            let bad = |source| AnimationError::BadTarget {
                clip: self.clip.name().to_owned(),
                channel: c,
                source,
            };
            scene.local(ch.target()).map_err(bad)?;
            let d = frame
                .index_of(ch.target())
                .ok_or_else(|| bad(SceneError::NotPropagated(ch.target())))?;
            rows.push((d as u32, part, c));
        }
        rows.sort_unstable();
        let (mut dense, mut plan, mut rest, mut runs) = (vec![], vec![], vec![], vec![]);
        for (d, part, c) in rows {
            if dense.last() != Some(&d) {
                let id = frame
                    .node_id(d as usize)
                    .ok_or(AnimationError::OrderOutOfDate)?;
                dense.push(d);
                plan.push(Plan {
                    channels: [NONE; 3],
                    cursors: [Cursor::new(); 3],
                });
                rest.push(scene.local(id)?.to_trs());
                match runs.last_mut() {
                    Some((first, start, end)) if *first + (*end - *start) == d as usize => {
                        *end += 1
                    }
                    _ => runs.push((d as usize, plan.len() - 1, plan.len())),
                }
            }
            if let Some(p) = plan.last_mut() {
                p.channels[part] = c as u32;
            }
        }
        (self.dense, self.plan, self.rest, self.runs) = (dense, plan, rest, runs);
        self.generation = frame.order_generation();
        Ok(())
    }

    /// The clip.
    pub fn clip(&self) -> &Clip {
        &self.clip
    }

    /// How many rows (animated nodes) the pose has.
    pub fn len(&self) -> usize {
        self.dense.len()
    }

    /// `true` when the clip animates no node.
    pub fn is_empty(&self) -> bool {
        self.dense.is_empty()
    }

    /// The dense index of each row, increasing.
    pub fn dense_indices(&self) -> &[u32] {
        &self.dense
    }

    /// The runs of consecutive dense indices: `(first dense index, rows)`; a pose is
    /// written as one [`PoseWriter::set_range_par`] per run.
    pub fn runs(&self) -> impl ExactSizeIterator<Item = (usize, std::ops::Range<usize>)> + '_ {
        self.runs.iter().map(|&(first, a, b)| (first, a..b))
    }

    /// The scene's order generation the rows were bound to (ask the scene's
    /// [`Scene::pose_writer`] with it).
    pub fn order_generation(&self) -> u64 {
        self.generation
    }

    /// The rows' locals when binding, as TRS (a sheared matrix local loses its shear),
    /// a buffer to sample into.
    pub fn rest_pose(&self) -> Vec<Row> {
        self.rest.clone()
    }

    /// Samples the clip at `time` (seconds, clamped to the keys as every sampler is) into
    /// `pose`, one row per animated node ([`Self::len`] rows): every animated part is
    /// written, the others are left as they are. Allocates nothing; on rayon's pool by
    /// ranges of rows when the clip is large (bit for bit the serial result).
    ///
    /// # Errors
    /// [`AnimationError::OutputLength`] when `pose` does not have [`Self::len`] rows
    /// (nothing written).
    pub fn sample(&mut self, time: f32, pose: &mut [Row]) -> Result<()> {
        if pose.len() != self.plan.len() {
            return Err(AnimationError::OutputLength {
                expected: self.plan.len(),
                got: pose.len(),
            });
        }
        let channels = self.clip.channels();
        for_each_range(&mut self.plan, pose, &|i| i, &|_, plan, out, _| {
            for (p, row) in plan.iter_mut().zip(out) {
                sample_row(channels, time, p, row);
            }
            true
        });
        Ok(())
    }

    /// Writes `pose` (as [`Self::sample`] fills it) through `writer`, one
    /// [`PoseWriter::set_range_par_each`] per run of consecutive dense indices (on rayon's
    /// pool for long runs, each row checked by the task that writes it: one pass over the
    /// pose, bit for bit the serial writes). The writer must be of
    /// [`Self::order_generation`] (rebind after a topology change); returns how many rows
    /// were written.
    ///
    /// # Errors
    /// [`AnimationError::OutputLength`] for a pose of the wrong length (nothing written);
    /// the writer's errors ([`SceneError::InvalidTransform`] for a row that is not finite
    /// or not a unit rotation, naming the first such row's node): every other row is
    /// written, and each refused row's node keeps its local. Rows that
    /// [`Self::sample`] fills from the clip are never refused (the keys are finite,
    /// rotations come out normalised) unless a translation or scale overflows `f32`
    /// between two keys.
    pub fn write(&self, writer: &mut PoseWriter<'_>, pose: &[Row]) -> Result<usize> {
        if pose.len() != self.plan.len() {
            return Err(AnimationError::OutputLength {
                expected: self.plan.len(),
                got: pose.len(),
            });
        }
        let (mut written, mut error) = (0, None);
        for &(first, a, b) in &self.runs {
            let rows = &pose[a..b];
            match writer.set_range_par_each(first, rows.len(), |k| rows[k]) {
                Ok(n) => written += n,
                Err(e) => {
                    error.get_or_insert(e);
                }
            }
        }
        error.map_or(Ok(written), |e| Err(e.into()))
    }
}

/// Samples the animated parts of one row (LINEAR vec3 and quaternion channels with fixed
/// widths, every other interpolation through the sampler's general path).
#[inline]
fn sample_row(channels: &[crate::Channel], time: f32, p: &mut Plan, row: &mut Row) {
    let [ct, cr, cs] = p.channels;
    let [kt, kr, ks] = &mut p.cursors;
    if let Some(ch) = channels.get(ct as usize) {
        let mut v = row.0.to_array();
        ch.sampler().sample_bound(time, kt, &mut v);
        row.0 = Vec3::from_array(v);
    }
    if let Some(ch) = channels.get(cr as usize) {
        let mut v = row.1.to_array();
        ch.sampler().sample_bound(time, kr, &mut v);
        row.1 = Quat::from_array(v);
    }
    if let Some(ch) = channels.get(cs as usize) {
        let mut v = row.2.to_array();
        ch.sampler().sample_bound(time, ks, &mut v);
        row.2 = Vec3::from_array(v);
    }
}
