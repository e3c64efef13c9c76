//! Blending the layers' samples into one pose.
//!
//! For every animated slot (node, property) the player collects the contributions
//! `(wᵢ, vᵢ)` of the layers whose clips animate it, in layer order, skipping layers of
//! weight 0 (so such a layer changes nothing, bit for bit). With `W = Σ wᵢ`:
//!
//! * `W = 0`: the rest value (captured when binding).
//! * `0 < W < 1`: the remainder `1 − W` goes to the rest value: `Σ wᵢ vᵢ + (1 − W)·rest`.
//!   A single layer at weight ½ moves a node half-way from its rest pose to the clip's.
//! * `W ≥ 1`: normalised, `Σ wᵢ vᵢ / W`; the rest value does not take part.
//!
//! Translations, scales, morph weights and joint positions blend by this weighted sum
//! (the translation part of a floating joint too). Rotations (and a floating joint's
//! quaternion) use a **sign-corrected weighted sum**: each quaternion is flipped into the
//! hemisphere of the first contribution (`q ↦ −q` when `q·q₁ < 0`; `q` and `−q` are the
//! same rotation, but summing them would cancel), the weighted quaternions are summed and
//! the sum normalised. Why this and not iterated slerp:
//!
//! * it is cheap (one dot product and four multiply-adds a contribution, one
//!   normalisation) and independent of the order of the contributions once the reference
//!   is fixed (iterated slerp `slerp(slerp(a, b, ·), c, ·)` depends on the order and needs
//!   a re-weighting per step);
//! * for two rotations it follows the same great arc as slerp and is exact at the
//!   endpoints and at equal weights (the normalised midpoint *is* the slerp midpoint);
//!   in between it is nlerp, whose rotation angle deviates from slerp's by at most 0.9°
//!   for rotations 90° apart and 8.1° for 180° apart (far less for the small differences
//!   blending usually sees);
//! * the trade-off: it is not slerp's constant-speed interpolation in the weight (a
//!   crossfade between two very different poses turns slower at the ends, faster in
//!   the middle), and for three or more widely spread rotations the result depends on which
//!   contribution is first (the hemisphere reference). A sum of quaternions in one
//!   hemisphere is never zero, so the result is always defined.

use glam::Quat;

use crate::Channel;
use crate::bind::Slot;
use crate::sampler::Cursor;

/// The blended rotation of weighted unit quaternions by the rule of the
/// [module docs](self) (without a rest value): sign-corrected against the first, summed,
/// normalised. Weights ≤ 0 are skipped; `None` when no weight is positive.
///
/// ```
/// use armature_animation::blend::blend_rotations;
/// use glam::Quat;
/// let a = Quat::from_rotation_z(0.0);
/// let b = -Quat::from_rotation_z(1.0); // the same rotation as +q, other hemisphere
/// let mid = blend_rotations(&[(a, 1.0), (b, 1.0)]).unwrap();
/// assert!(mid.abs_diff_eq(Quat::from_rotation_z(0.5), 1e-6));
/// ```
pub fn blend_rotations(weighted: &[(Quat, f32)]) -> Option<Quat> {
    let mut reference = None;
    let mut sum = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
    for &(q, w) in weighted.iter().filter(|(_, w)| *w > 0.0) {
        let r = *reference.get_or_insert(q);
        sum += hemisphere(q, r) * w;
    }
    reference.map(|_| sum.normalize())
}

#[inline]
fn hemisphere(q: Quat, reference: Quat) -> Quat {
    if q.dot(reference) < 0.0 { -q } else { q }
}

/// Per-slot sums of weighted contributions, reused every frame (no allocation once
/// sized).
#[derive(Clone, Debug, Default)]
pub(crate) struct Accumulator {
    sum: Vec<f32>,
    /// Σ wᵢ per slot.
    weight: Vec<f32>,
    /// The first contribution's quaternion, per slot (only read for rotation kinds).
    reference: Vec<Quat>,
}

impl Accumulator {
    /// Sizes the buffers for `slots` slots of `values` numbers in all (their contents are
    /// whatever they were: [`AccView::clear`] zeroes them).
    pub(crate) fn size(&mut self, slots: usize, values: usize) {
        self.sum.resize(values, 0.0);
        self.weight.resize(slots, 0.0);
        self.reference.resize(slots, Quat::IDENTITY);
    }

    /// All slots, to accumulate into or to split into ranges of slots.
    pub(crate) fn view(&mut self) -> AccView<'_> {
        AccView {
            sum: &mut self.sum,
            weight: &mut self.weight,
            reference: &mut self.reference,
            slot_base: 0,
            value_base: 0,
        }
    }

    #[cfg(test)]
    fn reset(&mut self, slots: usize, values: usize) {
        self.size(slots, values);
        self.view().clear();
    }

    #[cfg(test)]
    fn add(&mut self, index: usize, slot: &Slot, value: &[f32], w: f32) {
        self.view().add(index, slot, value, w);
    }

    #[cfg(test)]
    fn finish(&mut self, slots: &[Slot], rest: &[f32], out: &mut [f32]) {
        self.view().finish(slots, rest, out);
    }
}

/// A contiguous range of an [`Accumulator`]'s slots (from slot `slot_base`, whose numbers
/// start at `value_base`): ranges of slots accumulate and finish independently.
pub(crate) struct AccView<'a> {
    sum: &'a mut [f32],
    weight: &'a mut [f32],
    reference: &'a mut [Quat],
    slot_base: usize,
    value_base: usize,
}

impl<'a> AccView<'a> {
    /// How many slots the view holds.
    fn len(&self) -> usize {
        self.weight.len()
    }

    /// No contribution yet.
    pub(crate) fn clear(&mut self) {
        self.sum.fill(0.0);
        self.weight.fill(0.0);
    }

    /// The slots before `slot` (an index of the whole accumulator, inside the view, whose
    /// numbers start at `value`) and the ones from it.
    fn split_at(self, slot: usize, value: usize) -> (AccView<'a>, AccView<'a>) {
        let (s, v) = (slot - self.slot_base, value - self.value_base);
        let (sl, sr) = self.sum.split_at_mut(v);
        let (wl, wr) = self.weight.split_at_mut(s);
        let (rl, rr) = self.reference.split_at_mut(s);
        (
            AccView {
                sum: sl,
                weight: wl,
                reference: rl,
                ..self
            },
            AccView {
                sum: sr,
                weight: wr,
                reference: rr,
                slot_base: slot,
                value_base: value,
            },
        )
    }

    /// Adds `w · value` to slot `index` (of the whole accumulator, inside the view;
    /// `value` has the slot's width, `w > 0`).
    #[inline]
    pub(crate) fn add(&mut self, index: usize, slot: &Slot, value: &[f32], w: f32) {
        let (index, offset) = (index - self.slot_base, slot.offset - self.value_base);
        let sum = &mut self.sum[offset..offset + value.len()];
        let first = self.weight[index] == 0.0;
        self.weight[index] += w;
        match slot.kind.rotation_offset() {
            None => {
                for (s, &v) in sum.iter_mut().zip(value) {
                    *s += w * v;
                }
            }
            Some(r) => {
                for i in (0..r).chain(r + 4..value.len()) {
                    sum[i] += w * value[i];
                }
                let q = Quat::from_slice(&value[r..]);
                if first {
                    self.reference[index] = q;
                }
                let q = hemisphere(q, self.reference[index]) * w;
                let acc = Quat::from_slice(&sum[r..]) + q;
                sum[r..r + 4].copy_from_slice(&acc.to_array());
            }
        }
    }

    /// Writes the blended value of every slot of the view into `out` (the view's part of
    /// a buffer laid out as `rest`; `slots` and `rest` are the whole binding's).
    pub(crate) fn finish(&self, slots: &[Slot], rest: &[f32], out: &mut [f32]) {
        let mine = &slots[self.slot_base..self.slot_base + self.len()];
        for (index, slot) in mine.iter().enumerate() {
            let range = slot.offset..slot.offset + slot.kind.width();
            let local = range.start - self.value_base..range.end - self.value_base;
            let (sum, rest, out) = (&self.sum[local.clone()], &rest[range], &mut out[local]);
            let w = self.weight[index];
            if w == 0.0 {
                out.copy_from_slice(rest);
                continue;
            }
            // W < 1: the remainder goes to the rest value; W ≥ 1: normalise by W.
            let (scale, rest_w) = if w < 1.0 {
                (1.0, 1.0 - w)
            } else {
                (1.0 / w, 0.0)
            };
            for ((o, &s), &r) in out.iter_mut().zip(sum).zip(rest) {
                *o = s * scale + r * rest_w;
            }
            if let Some(r) = slot.kind.rotation_offset() {
                let rest_q = hemisphere(Quat::from_slice(&rest[r..]), self.reference[index]);
                let q = Quat::from_slice(&sum[r..]) + rest_q * rest_w;
                out[r..r + 4].copy_from_slice(&q.normalize().to_array());
            }
        }
    }
}

/// At most this many layers of positive weight are blended on rayon's pool (more blend
/// on the calling thread: each parallel task keeps every layer's share on its stack).
pub(crate) const MAX_PARALLEL_LAYERS: usize = 8;

/// One layer's share of a blend: its channels (with their slots and cursors) whose slots
/// lie in a range of slots, its weight and its clip time.
#[derive(Debug, Default)]
pub(crate) struct LayerPart<'a> {
    pub(crate) channels: &'a [Channel],
    /// Per channel, its slot (increasing for a part that is split).
    pub(crate) slots: &'a [usize],
    pub(crate) cursors: &'a mut [Cursor],
    pub(crate) weight: f32,
    pub(crate) time: f32,
}

/// Samples `part`'s channels and adds them into `view`. `out` is the view's part of the
/// pose, used as the scratch space of each sample (the blend's `finish` overwrites it).
pub(crate) fn accumulate(
    part: &mut LayerPart<'_>,
    slots: &[Slot],
    view: &mut AccView<'_>,
    out: &mut [f32],
) {
    let channels = part.channels.iter().zip(part.cursors.iter_mut());
    for ((ch, cursor), &si) in channels.zip(part.slots) {
        let slot = &slots[si];
        let o = slot.offset - view.value_base;
        let Some(value) = out.get_mut(o..o + slot.kind.width()) else {
            continue;
        };
        // Widths were matched when binding, so this cannot fail.
        if ch.sampler().sample(part.time, cursor, value).is_ok() {
            view.add(si, slot, value, part.weight);
        }
    }
}

/// Blends `parts` (at most [`MAX_PARALLEL_LAYERS`], each with increasing slots) over the
/// slots of `view` into `out` (its part of the pose), halving the slots with `rayon::join`
/// down to ranges of at most `limit` slots: every slot's contributions come in layer
/// order either way, so this is bit for bit the serial blend.
pub(crate) fn blend_split(
    parts: &mut [LayerPart<'_>],
    slots: &[Slot],
    rest: &[f32],
    mut view: AccView<'_>,
    out: &mut [f32],
    limit: usize,
) {
    let n = view.len();
    if n <= limit.max(1) || n < 2 {
        view.clear();
        for part in parts.iter_mut() {
            accumulate(part, slots, &mut view, out);
        }
        view.finish(slots, rest, out);
        return;
    }
    let mid = view.slot_base + n / 2;
    let value_mid = slots[mid].offset;
    let mut left: [LayerPart<'_>; MAX_PARALLEL_LAYERS] = Default::default();
    let mut right: [LayerPart<'_>; MAX_PARALLEL_LAYERS] = Default::default();
    for ((part, l), r) in parts.iter_mut().zip(&mut left).zip(&mut right) {
        let c = part.slots.partition_point(|&s| s < mid);
        let (channels, part_slots) = (part.channels, part.slots);
        let (cl, cr) = std::mem::take(&mut part.cursors).split_at_mut(c);
        let (weight, time) = (part.weight, part.time);
        *l = LayerPart {
            channels: &channels[..c],
            slots: &part_slots[..c],
            cursors: cl,
            weight,
            time,
        };
        *r = LayerPart {
            channels: &channels[c..],
            slots: &part_slots[c..],
            cursors: cr,
            weight,
            time,
        };
    }
    let count = parts.len().min(MAX_PARALLEL_LAYERS);
    let (ol, or) = out.split_at_mut(value_mid - view.value_base);
    let (vl, vr) = view.split_at(mid, value_mid);
    rayon::join(
        || blend_split(&mut left[..count], slots, rest, vl, ol, limit),
        || blend_split(&mut right[..count], slots, rest, vr, or, limit),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clip::Property;
    use crate::sampler::ValueKind;
    use armature_scenegraph::{Scene, Transform};

    fn slot(kind: ValueKind) -> Slot {
        let mut scene = Scene::new();
        Slot {
            node: scene.spawn(None, Transform::IDENTITY).unwrap(),
            property: Property::Rotation,
            kind,
            offset: 0,
        }
    }

    #[test]
    fn rule_by_hand() {
        let s = slot(ValueKind::Scalars(2));
        let mut acc = Accumulator::default();
        let rest = [10.0, 20.0];
        let mut out = [0.0; 2];
        // W = 0.25: 0.25·(2, 4) + 0.75·(10, 20) = (8, 16).
        acc.reset(1, 2);
        acc.add(0, &s, &[2.0, 4.0], 0.25);
        acc.finish(&[s], &rest, &mut out);
        assert_eq!(out, [8.0, 16.0]);
        // W = 2: (1·(2, 4) + 1·(4, 8)) / 2 = (3, 6).
        acc.reset(1, 2);
        acc.add(0, &s, &[2.0, 4.0], 1.0);
        acc.add(0, &s, &[4.0, 8.0], 1.0);
        acc.finish(&[s], &rest, &mut out);
        assert_eq!(out, [3.0, 6.0]);
        acc.reset(1, 2);
        acc.finish(&[s], &rest, &mut out);
        assert_eq!(out, rest, "nothing contributed: the rest value");
    }

    #[test]
    fn rotations_are_sign_corrected_and_blend_with_rest() {
        let s = slot(ValueKind::Quat);
        let mut acc = Accumulator::default();
        let rest = Quat::IDENTITY.to_array();
        let mut out = [0.0; 4];
        // One layer at weight ½ with a rotation by 1 rad about z, given in the other
        // hemisphere: the result is half-way, a rotation by 0.5 rad.
        acc.reset(1, 4);
        acc.add(0, &s, &(-Quat::from_rotation_z(1.0)).to_array(), 0.5);
        acc.finish(&[s], &rest, &mut out);
        let q = Quat::from_array(out);
        assert!(
            q.abs_diff_eq(Quat::from_rotation_z(0.5), 1e-6)
                || q.abs_diff_eq(-Quat::from_rotation_z(0.5), 1e-6),
            "{q}"
        );
        assert_eq!(blend_rotations(&[(Quat::IDENTITY, 0.0)]), None);
    }
}
