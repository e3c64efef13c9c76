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

use crate::bind::Slot;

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
    pub(crate) fn reset(&mut self, slots: usize, values: usize) {
        self.sum.clear();
        self.sum.resize(values, 0.0);
        self.weight.clear();
        self.weight.resize(slots, 0.0);
        self.reference.resize(slots, Quat::IDENTITY);
    }

    /// Adds `w · value` to slot `index` (`value` has the slot's width, `w > 0`).
    #[inline]
    pub(crate) fn add(&mut self, index: usize, slot: &Slot, value: &[f32], w: f32) {
        let sum = &mut self.sum[slot.offset..slot.offset + value.len()];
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

    /// Writes every slot's blended value into `out` (the layout of `rest`).
    pub(crate) fn finish(&self, slots: &[Slot], rest: &[f32], out: &mut [f32]) {
        for (index, slot) in slots.iter().enumerate() {
            let range = slot.offset..slot.offset + slot.kind.width();
            let (sum, rest, out) = (
                &self.sum[range.clone()],
                &rest[range.clone()],
                &mut out[range],
            );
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
