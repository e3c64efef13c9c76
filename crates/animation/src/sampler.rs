//! Keyframe samplers: times and values, interpolated exactly as glTF 2.0 defines it.
//!
//! A [`Sampler`] holds strictly increasing, finite keyframe times and one value per key
//! (three per key for [`Interpolation::CubicSpline`]: in-tangent, value, out-tangent),
//! checked when it is built. Values are flat `f32` runs of [`ValueKind::width`] numbers:
//! a translation or scale ([`ValueKind::Vec3`]), a rotation quaternion `x y z w`
//! ([`ValueKind::Quat`]), `n` plain numbers ([`ValueKind::Scalars`]: morph weights, the
//! position of a revolute/prismatic/continuous (1) or planar (3) joint), or the 7 numbers
//! `x y z qx qy qz qw` of a floating joint ([`ValueKind::Floating`], whose quaternion part
//! is interpolated as a rotation).
//!
//! Sampling at time `t` (glTF 2.0, §3.11 and Appendix C):
//! * before the first key: the first value; after the last key: the last value; a
//!   one-key sampler is constant. Times need not start at 0.
//! * `Step`: the value of the last key at or before `t`.
//! * `Linear`: `(1−s)·v_k + s·v_{k+1}` with `s = (t − t_k)/(t_{k+1} − t_k)`; rotations by
//!   slerp along the shorter arc (`v_{k+1}` negated when `v_k·v_{k+1} < 0`), evaluated
//!   without trigonometry by [`slerp`](crate::slerp): within
//!   [`SLERP_MAX_ERROR`](crate::slerp::SLERP_MAX_ERROR) (1e-6) per component of the exact
//!   slerp, for every angle (keys nearly equal included).
//! * `CubicSpline`: the Hermite spline
//!   `p(s) = (2s³−3s²+1)·v_k + t_d(s³−2s²+s)·b_k + (−2s³+3s²)·v_{k+1} + t_d(s³−s²)·a_{k+1}`
//!   with `t_d = t_{k+1} − t_k`, `b_k` the out-tangent of key `k` and `a_{k+1}` the
//!   in-tangent of key `k+1` (tangents are derivatives per second); rotations are
//!   renormalised afterwards.
//!
//! Keys are found by binary search, or through a [`Cursor`] that remembers the last
//! segment so that forward playback costs O(1) per sample (amortised). Sampling never
//! allocates: it writes into caller-provided slices or returns glam values.
//!
//! ```
//! use armature_animation::{Cursor, Interpolation, Sampler};
//! use glam::Vec3;
//! let s = Sampler::vec3(Interpolation::Linear, vec![1.0, 3.0], &[Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0)])?;
//! let mut cursor = Cursor::default();
//! assert_eq!(s.sample_vec3(0.0, &mut cursor), Some(Vec3::ZERO)); // before the first key
//! assert_eq!(s.sample_vec3(2.0, &mut cursor), Some(Vec3::new(1.0, 0.0, 0.0)));
//! assert_eq!(s.sample_vec3(9.0, &mut cursor), Some(Vec3::new(2.0, 0.0, 0.0))); // after the last
//! # Ok::<(), armature_animation::AnimationError>(())
//! ```

use std::sync::Arc;

use glam::{Quat, Vec3};

use crate::error::{AnimationError, Result};

/// A key rotation whose length is within this of 1 is kept as it is instead of being
/// divided by its length (which can move an already normalised quaternion by an ulp).
const UNIT_LENGTH_TOLERANCE: f32 = 4.0 * f32::EPSILON;

/// How values between keyframes are found (glTF's `sampler.interpolation`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Interpolation {
    /// Hold the value of the last key at or before the time.
    Step,
    /// Linear interpolation; slerp for rotations.
    Linear,
    /// Cubic Hermite spline; every key stores in-tangent, value, out-tangent.
    CubicSpline,
}

/// What one keyframe value is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ValueKind {
    /// Three numbers: a translation or a scale.
    Vec3,
    /// A rotation quaternion `x y z w`.
    Quat,
    /// `n` independent numbers, interpolated one by one: morph target weights, or the
    /// position of a 1-value (revolute, prismatic, continuous) or 3-value (planar) joint.
    Scalars(usize),
    /// A floating joint's position `x y z qx qy qz qw`: a translation, then a rotation
    /// interpolated as one.
    Floating,
}

impl ValueKind {
    /// Numbers per value.
    pub const fn width(self) -> usize {
        match self {
            ValueKind::Vec3 => 3,
            ValueKind::Quat => 4,
            ValueKind::Scalars(n) => n,
            ValueKind::Floating => 7,
        }
    }

    /// Where a quaternion `x y z w` starts inside a value, for the kinds that hold one.
    pub const fn rotation_offset(self) -> Option<usize> {
        match self {
            ValueKind::Quat => Some(0),
            ValueKind::Floating => Some(3),
            _ => None,
        }
    }
}

impl std::fmt::Display for ValueKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ValueKind::Vec3 => f.write_str("3-vectors"),
            ValueKind::Quat => f.write_str("quaternions"),
            ValueKind::Scalars(n) => write!(f, "{n} number(s) per key"),
            ValueKind::Floating => f.write_str("floating-joint positions (7 numbers)"),
        }
    }
}

/// Remembers the segment of the last sample, so that the next sample at a later time
/// (forward playback) finds its key in O(1) instead of by binary search. One cursor per
/// sampler and player layer; a cursor used with another sampler is harmless (it is only a
/// hint, checked before use).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cursor {
    key: usize,
}

impl Cursor {
    /// A cursor at the first segment.
    pub const fn new() -> Self {
        Cursor { key: 0 }
    }
}

/// Where a time falls among the keys.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Segment {
    /// Exactly the value of key `k` (before the first, after the last, one key, or STEP).
    Key(usize),
    /// Between key `k` and `k + 1`, at fraction `s ∈ [0, 1)`, the keys `dt` apart.
    Between { k: usize, s: f32, dt: f32 },
}

/// Keyframe times and values with an interpolation mode. See the [module docs](self).
///
/// Storage: the times and then the values, in one shared block of numbers (`keys`,
/// from `start` on): a sampler built alone owns a block of its own (one heap block, not
/// one for the times and one for the values), and [`Clip::new`](crate::Clip::new) packs
/// the blocks of all its channels one after the other into one block for the clip, so
/// that sampling a clip reads one contiguous run of memory, channel after channel, as a
/// flat loop over inline arrays does. Cloning a sampler (or a clip) shares the block.
#[derive(Clone)]
pub struct Sampler {
    interpolation: Interpolation,
    kind: ValueKind,
    keys: Arc<[f32]>,
    /// Where this sampler's times start in `keys`; its values follow them.
    start: usize,
    /// How many keys (at least 1).
    count: usize,
}

impl PartialEq for Sampler {
    fn eq(&self, other: &Sampler) -> bool {
        self.interpolation == other.interpolation
            && self.kind == other.kind
            && self.times() == other.times()
            && self.values() == other.values()
    }
}

impl std::fmt::Debug for Sampler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sampler")
            .field("interpolation", &self.interpolation)
            .field("kind", &self.kind)
            .field("times", &self.times())
            .field("values", &self.values())
            .finish()
    }
}

impl Sampler {
    /// A sampler from flat values: `width` numbers per key (three such runs per key for
    /// `CubicSpline`: in-tangent, value, out-tangent).
    ///
    /// # Errors
    /// No keys, a non-finite or non-increasing time, a value count that does not fit, a
    /// non-finite value, or a zero rotation quaternion as a key value. Key rotations are
    /// normalised (tangents are kept as given); one already of unit length within a few
    /// ulps is kept bit for bit, so normalising twice changes nothing.
    pub fn new(
        interpolation: Interpolation,
        kind: ValueKind,
        times: Vec<f32>,
        mut values: Vec<f32>,
    ) -> Result<Sampler> {
        check_times(&times)?;
        let width = kind.width();
        if width == 0 {
            return Err(AnimationError::ZeroWidth);
        }
        let cubic = interpolation == Interpolation::CubicSpline;
        let per_key = if cubic { 3 * width } else { width };
        let expected = times.len() * per_key;
        if values.len() != expected {
            return Err(AnimationError::ValueCount {
                keys: times.len(),
                width,
                cubic,
                expected,
                got: values.len(),
            });
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(AnimationError::NonFiniteValue {
                key: i / per_key,
                value: values[i],
            });
        }
        if let Some(off) = kind.rotation_offset() {
            let value_start = if cubic { width } else { 0 };
            for (key, chunk) in values.chunks_exact_mut(per_key).enumerate() {
                let q = &mut chunk[value_start + off..value_start + off + 4];
                let quat = Quat::from_slice(q);
                let len = quat.length();
                if len <= 1e-12 || len.is_nan() {
                    return Err(AnimationError::ZeroQuaternion { key });
                }
                // A key of unit length within rounding is kept bit for bit: normalising
                // is then idempotent, so a written and read-back key is the same number.
                if (len - 1.0).abs() > UNIT_LENGTH_TOLERANCE {
                    q.copy_from_slice(&(quat / len).to_array());
                }
            }
        }
        let count = times.len();
        let mut keys = times;
        keys.extend_from_slice(&values);
        Ok(Sampler {
            interpolation,
            kind,
            keys: keys.into(),
            start: 0,
            count,
        })
    }

    /// How many numbers this sampler keeps in its block: the times and the values.
    pub(crate) fn block_len(&self) -> usize {
        self.count + self.values_len()
    }

    /// The sampler's times and values, as one run of numbers (what [`Sampler::repacked`]
    /// copies).
    pub(crate) fn block(&self) -> &[f32] {
        &self.keys[self.start..self.start + self.block_len()]
    }

    /// The same sampler reading its times and values from `keys` at `start` (where the
    /// caller copied [`Sampler::block`]).
    pub(crate) fn repacked(&self, keys: &Arc<[f32]>, start: usize) -> Sampler {
        debug_assert_eq!(&keys[start..start + self.block_len()], self.block());
        Sampler {
            interpolation: self.interpolation,
            kind: self.kind,
            keys: Arc::clone(keys),
            start,
            count: self.count,
        }
    }

    /// How many numbers the values take (with tangents for `CubicSpline`).
    fn values_len(&self) -> usize {
        let per_key = if self.interpolation == Interpolation::CubicSpline {
            3 * self.kind.width()
        } else {
            self.kind.width()
        };
        self.count * per_key
    }

    /// A translation or scale sampler.
    pub fn vec3(interpolation: Interpolation, times: Vec<f32>, values: &[Vec3]) -> Result<Self> {
        let flat = values.iter().flat_map(|v| v.to_array()).collect();
        Sampler::new(interpolation, ValueKind::Vec3, times, flat)
    }

    /// A rotation sampler (quaternions need not be normalised; zero ones are rejected).
    pub fn quat(interpolation: Interpolation, times: Vec<f32>, values: &[Quat]) -> Result<Self> {
        let flat = values.iter().flat_map(|v| v.to_array()).collect();
        Sampler::new(interpolation, ValueKind::Quat, times, flat)
    }

    /// A sampler of `width` plain numbers per key (morph weights, 1- or 3-value joints).
    pub fn scalars(
        interpolation: Interpolation,
        width: usize,
        times: Vec<f32>,
        values: Vec<f32>,
    ) -> Result<Self> {
        Sampler::new(interpolation, ValueKind::Scalars(width), times, values)
    }

    /// The interpolation mode.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// What each value is.
    pub fn kind(&self) -> ValueKind {
        self.kind
    }

    /// Numbers per value.
    pub fn width(&self) -> usize {
        self.kind.width()
    }

    /// The keyframe times, strictly increasing.
    #[inline]
    pub fn times(&self) -> &[f32] {
        &self.keys[self.start..self.start + self.count]
    }

    /// All values, flat (with tangents for `CubicSpline`).
    #[inline]
    pub fn values(&self) -> &[f32] {
        let at = self.start + self.count;
        &self.keys[at..at + self.values_len()]
    }

    /// The number of keyframes (at least 1).
    pub fn key_count(&self) -> usize {
        self.count
    }

    /// The last keyframe time.
    pub fn end_time(&self) -> f32 {
        self.times()[self.count - 1]
    }

    /// The value of key `k` (without tangents), or `None` past the last key.
    pub fn key_value(&self, k: usize) -> Option<&[f32]> {
        (k < self.count).then(|| self.value(k))
    }

    /// The key whose segment `[t_k, t_{k+1})` contains `t`, by binary search: `None`
    /// before the first key, the last key at or after it.
    pub fn key_index(&self, t: f32) -> Option<usize> {
        self.times().partition_point(|&x| x <= t).checked_sub(1)
    }

    /// Samples at time `t` into `out` (exactly [`Self::width`] numbers). A NaN `t`
    /// samples the first key.
    ///
    /// # Errors
    /// [`AnimationError::OutputLength`] when `out` has the wrong length (nothing written).
    pub fn sample(&self, t: f32, cursor: &mut Cursor, out: &mut [f32]) -> Result<()> {
        if out.len() != self.width() {
            return Err(AnimationError::OutputLength {
                expected: self.width(),
                got: out.len(),
            });
        }
        let seg = self.locate(t, cursor);
        self.eval_into(seg, out);
        Ok(())
    }

    /// [`Self::sample`] for a caller that matched `out`'s length to [`Self::width`] when
    /// binding (the player): no length check, and LINEAR translations, scales and
    /// rotations evaluated inline with fixed widths (the same arithmetic, bit for bit).
    #[inline]
    pub(crate) fn sample_bound(&self, t: f32, cursor: &mut Cursor, out: &mut [f32]) {
        let seg = self.locate(t, cursor);
        if let (Interpolation::Linear, Segment::Between { k, s, .. }) = (self.interpolation, seg) {
            // Linear values start right after the times.
            let values = &self.keys[self.start + self.count..];
            match self.kind {
                ValueKind::Vec3 => {
                    if let (Some(ab), Some(out)) =
                        (values.get(3 * k..3 * k + 6), out.first_chunk_mut::<3>())
                    {
                        let (a, b) = (Vec3::from_slice(&ab[..3]), Vec3::from_slice(&ab[3..]));
                        *out = (a + (b - a) * s).to_array();
                        return;
                    }
                }
                ValueKind::Quat => {
                    if let (Some(ab), Some(out)) =
                        (values.get(4 * k..4 * k + 8), out.first_chunk_mut::<4>())
                    {
                        let (a, b) = (Quat::from_slice(&ab[..4]), Quat::from_slice(&ab[4..]));
                        *out = slerp_unit(a, b, s).to_array();
                        return;
                    }
                }
                _ => {}
            }
        }
        if out.len() == self.width() {
            self.eval_into(seg, out);
        }
    }

    /// Samples a [`ValueKind::Vec3`] sampler; `None` for other kinds.
    pub fn sample_vec3(&self, t: f32, cursor: &mut Cursor) -> Option<Vec3> {
        (self.kind == ValueKind::Vec3).then(|| {
            let mut out = [0.0; 3];
            self.eval_into(self.locate(t, cursor), &mut out);
            Vec3::from_array(out)
        })
    }

    /// Samples a [`ValueKind::Quat`] sampler (a unit quaternion); `None` for other kinds.
    pub fn sample_quat(&self, t: f32, cursor: &mut Cursor) -> Option<Quat> {
        (self.kind == ValueKind::Quat).then(|| {
            let mut out = [0.0; 4];
            self.eval_into(self.locate(t, cursor), &mut out);
            Quat::from_array(out)
        })
    }

    /// Finds the segment of `t`, trying the cursor's segment, the next one and the first
    /// one (a looping clip that wrapped) before a binary search.
    fn locate(&self, t: f32, cursor: &mut Cursor) -> Segment {
        let times = self.times();
        let n = times.len();
        if n == 1 || t <= times[0] || t.is_nan() {
            return Segment::Key(0);
        }
        if t >= times[n - 1] {
            return Segment::Key(n - 1);
        }
        // Here n ≥ 2 and times[0] < t < times[n−1]: some k < n−1 has t_k ≤ t < t_{k+1}.
        let c = cursor.key;
        let k = if c + 1 < n && times[c] <= t && t < times[c + 1] {
            c
        } else if c + 2 < n && times[c + 1] <= t && t < times[c + 2] {
            c + 1
        } else if t < times[1] {
            // A looping clip wrapped around to its start.
            0
        } else {
            times.partition_point(|&x| x <= t) - 1
        };
        cursor.key = k;
        if self.interpolation == Interpolation::Step {
            return Segment::Key(k);
        }
        let dt = times[k + 1] - times[k];
        Segment::Between {
            k,
            s: (t - times[k]) / dt,
            dt,
        }
    }

    /// The value of key `k`.
    fn value(&self, k: usize) -> &[f32] {
        let w = self.width();
        let start = if self.interpolation == Interpolation::CubicSpline {
            (3 * k + 1) * w
        } else {
            k * w
        };
        &self.values()[start..start + w]
    }

    /// `CubicSpline` only: the in-tangent (`which = 0`) or out-tangent (`which = 2`).
    fn tangent(&self, k: usize, which: usize) -> &[f32] {
        let w = self.width();
        let start = (3 * k + which) * w;
        &self.values()[start..start + w]
    }

    fn eval_into(&self, seg: Segment, out: &mut [f32]) {
        let (k, s, dt) = match seg {
            Segment::Key(k) => {
                out.copy_from_slice(self.value(k));
                return;
            }
            Segment::Between { k, s, dt } => (k, s, dt),
        };
        let (a, b) = (self.value(k), self.value(k + 1));
        match self.interpolation {
            Interpolation::Step => out.copy_from_slice(a),
            Interpolation::Linear => {
                if self.kind != ValueKind::Quat {
                    for ((o, &x), &y) in out.iter_mut().zip(a).zip(b) {
                        *o = x + s * (y - x);
                    }
                }
                if let Some(r) = self.kind.rotation_offset() {
                    let q = slerp_unit(Quat::from_slice(&a[r..]), Quat::from_slice(&b[r..]), s);
                    out[r..r + 4].copy_from_slice(&q.to_array());
                }
            }
            Interpolation::CubicSpline => {
                let (s2, s3) = (s * s, s * s * s);
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = dt * (s3 - 2.0 * s2 + s);
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = dt * (s3 - s2);
                let (bk, ak1) = (self.tangent(k, 2), self.tangent(k + 1, 0));
                for i in 0..out.len() {
                    out[i] = h00 * a[i] + h10 * bk[i] + h01 * b[i] + h11 * ak1[i];
                }
                if let Some(r) = self.kind.rotation_offset() {
                    // A degenerate spline through zero falls back to the key's rotation.
                    let q = normalized_or(Quat::from_slice(&out[r..]), Quat::from_slice(&a[r..]));
                    out[r..r + 4].copy_from_slice(&q.to_array());
                }
            }
        }
    }
}

/// `q` normalised, or `fallback` when `q` has (nearly) zero length.
fn normalized_or(q: Quat, fallback: Quat) -> Quat {
    let len = q.length();
    if len > 1e-12 && len.is_finite() {
        q / len
    } else {
        fallback
    }
}

/// Slerp of two unit quaternions along the shorter arc (glTF Appendix C), without
/// trigonometry: [`crate::slerp::slerp`], within [`crate::slerp::SLERP_MAX_ERROR`] per
/// component of the exact result (keys are checked and normalised when a [`Sampler`] is
/// built, and this runs once per rotation channel per frame).
#[inline]
pub(crate) fn slerp_unit(a: Quat, b: Quat, s: f32) -> Quat {
    crate::slerp::slerp(a, b, s)
}

fn check_times(times: &[f32]) -> Result<()> {
    if times.is_empty() {
        return Err(AnimationError::NoKeys);
    }
    for (index, &time) in times.iter().enumerate() {
        if !time.is_finite() {
            return Err(AnimationError::NonFiniteTime { index, time });
        }
        if index > 0 && time <= times[index - 1] {
            return Err(AnimationError::TimesNotIncreasing {
                index,
                previous: times[index - 1],
                time,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
