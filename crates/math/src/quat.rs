//! Quaternion algebra on glam's [`Quat`].
//!
//! A quaternion is `q = w + a·i + b·j + c·k`, written `(w, v)` with scalar part `w` and
//! vector part `v = (a, b, c)`. The imaginary units obey Hamilton's axioms
//! `i² = j² = k² = ijk = −1`, from which `ij = −ji = k`, `jk = −kj = i`, `ki = −ik = j`
//! follow: the product is associative but **not commutative**.
//!
//! glam stores a quaternion as `(x, y, z, w)` = `(a, b, c, w)`; [`from_wv`] and
//! [`to_wabc`] use the textbook order `(w, a, b, c)` instead. glam's operators are the
//! algebra (`+`, `-`, `q * s`, `q1 * q2` is the Hamilton product); the functions here name
//! them, add what glam leaves out (a general inverse `q*/|q|²` for non-unit quaternions,
//! pure quaternions, the sandwich product `q·v·q*` spelled out) and never assume a unit
//! input without checking.
//!
//! ```
//! use armature_math::quat::{self, I, J, K};
//! use glam::{Quat, Vec3};
//! // ij = k but ji = −k.
//! assert_eq!(quat::mul(I, J), K);
//! assert_eq!(quat::mul(J, I), -K);
//! // Rotating x by 90° about z gives y, computed as q·(0, v)·q*.
//! let q = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
//! let v = quat::rotate(q, Vec3::X).unwrap();
//! assert!(v.abs_diff_eq(Vec3::Y, 1e-6));
//! ```

use glam::{Quat, Vec3};

use super::error::MathError;

/// The real unit `1` (the identity rotation).
pub const ONE: Quat = Quat::IDENTITY;
/// The imaginary unit `i` = `(0, (1, 0, 0))`.
pub const I: Quat = Quat::from_xyzw(1.0, 0.0, 0.0, 0.0);
/// The imaginary unit `j` = `(0, (0, 1, 0))`.
pub const J: Quat = Quat::from_xyzw(0.0, 1.0, 0.0, 0.0);
/// The imaginary unit `k` = `(0, (0, 0, 1))`.
pub const K: Quat = Quat::from_xyzw(0.0, 0.0, 1.0, 0.0);

/// The quaternion `(w, v)` = `w + v.x·i + v.y·j + v.z·k` (no normalisation).
#[inline]
#[must_use]
pub fn from_wv(w: f32, v: Vec3) -> Quat {
    Quat::from_xyzw(v.x, v.y, v.z, w)
}

/// The components in the textbook order `[w, a, b, c]` (glam's is `[x, y, z, w]`).
#[inline]
#[must_use]
pub fn to_wabc(q: Quat) -> [f32; 4] {
    [q.w, q.x, q.y, q.z]
}

/// The scalar (real) part `w`.
#[inline]
#[must_use]
pub fn scalar_part(q: Quat) -> f32 {
    q.w
}

/// The vector (imaginary) part `v = (a, b, c)`.
#[inline]
#[must_use]
pub fn vector_part(q: Quat) -> Vec3 {
    Vec3::new(q.x, q.y, q.z)
}

/// The sum `q1 + q2`, component-wise.
#[inline]
#[must_use]
pub fn add(q1: Quat, q2: Quat) -> Quat {
    q1 + q2
}

/// The scaled quaternion `s·q`, component-wise.
#[inline]
#[must_use]
pub fn scale(s: f32, q: Quat) -> Quat {
    q * s
}

/// The Hamilton product `q1·q2`:
/// `(w1w2 − v1·v2, w1·v2 + w2·v1 + v1 × v2)`. Not commutative: `q1·q2 ≠ q2·q1` in general,
/// they differ by `2·v1 × v2`. Valid for any quaternions, unit or not.
#[inline]
#[must_use]
pub fn mul(q1: Quat, q2: Quat) -> Quat {
    q1 * q2
}

/// The conjugate `q* = (w, −v)`.
#[inline]
#[must_use]
pub fn conjugate(q: Quat) -> Quat {
    q.conjugate()
}

/// The squared norm `|q|² = w² + a² + b² + c² = q·q*`.
#[inline]
#[must_use]
pub fn norm_squared(q: Quat) -> f32 {
    q.length_squared()
}

/// The norm `|q|`.
#[inline]
#[must_use]
pub fn norm(q: Quat) -> f32 {
    q.length()
}

/// The multiplicative inverse `q⁻¹ = q*/|q|²` of any non-zero quaternion (glam's
/// `Quat::inverse` is only the conjugate and assumes `|q| = 1`). For a unit quaternion it
/// equals the conjugate.
///
/// # Errors
/// [`MathError::ZeroQuaternion`] when `|q|²` is zero, subnormal or not finite.
pub fn inverse(q: Quat) -> Result<Quat, MathError> {
    let n2 = q.length_squared();
    if !n2.is_finite() || n2 < f32::MIN_POSITIVE {
        return Err(MathError::ZeroQuaternion { quat: q.to_array() });
    }
    Ok(q.conjugate() * (1.0 / n2))
}

/// `q / |q|`, the unit quaternion of the same direction.
///
/// # Errors
/// [`MathError::ZeroQuaternion`] when `|q|` is zero or not finite.
pub fn normalize(q: Quat) -> Result<Quat, MathError> {
    let n = q.length();
    if !n.is_finite() || n < f32::MIN_POSITIVE {
        return Err(MathError::ZeroQuaternion { quat: q.to_array() });
    }
    Ok(q * (1.0 / n))
}

/// The pure quaternion `(0, v)`: the embedding of ℝ³ into the quaternions.
#[inline]
#[must_use]
pub fn pure(v: Vec3) -> Quat {
    from_wv(0.0, v)
}

/// Whether `q` is pure, i.e. `|w| <= tolerance`.
#[inline]
#[must_use]
pub fn is_pure(q: Quat, tolerance: f32) -> bool {
    q.w.abs() <= tolerance
}

/// Rotates `v` by the rotation of `q` as the sandwich product `q·(0, v)·q*` and returns the
/// vector part. `q` is normalised first, so any non-zero quaternion works (`q` and `s·q`
/// rotate alike, for every `s ≠ 0`, negative included).
///
/// This is the textbook definition, spelled out with two Hamilton products; glam's
/// `q * v` computes the same with fewer operations and is what library code uses.
///
/// # Errors
/// [`MathError::ZeroQuaternion`] for a zero or non-finite `q`.
pub fn rotate(q: Quat, v: Vec3) -> Result<Vec3, MathError> {
    let q = normalize(q)?;
    Ok(vector_part(q * pure(v) * q.conjugate()))
}

/// The same rotation as `q`, with `w >= 0` (of `q` and `−q`, the one whose rotation angle
/// is in `[0, π]`).
#[inline]
#[must_use]
pub fn canonical(q: Quat) -> Quat {
    if q.w < 0.0 { -q } else { q }
}

/// Whether the unit quaternions `a` and `b` describe the same rotation, allowing for the
/// double cover (`q` and `−q` are the same rotation): the angle of `a⁻¹·b` is at most
/// `tolerance` radians.
#[must_use]
pub fn same_rotation(a: Quat, b: Quat, tolerance: f32) -> bool {
    angle_between(a, b) <= tolerance
}

/// The angle in radians (in `[0, π]`) of the rotation that takes `a` to `b`, i.e. of
/// `b·a⁻¹`. Both are normalised first; a zero or non-finite input gives `NaN`.
///
/// Computed as `4·atan2(|a − b|, |a + b|)` on the hemisphere where `a·b >= 0`, which is
/// accurate for tiny and for large angles alike (glam's `Quat::angle_between` uses an
/// approximated `acos` of the dot product, which loses digits near 0).
#[must_use]
pub fn angle_between(a: Quat, b: Quat) -> f32 {
    let (Ok(a), Ok(b)) = (normalize(a), normalize(b)) else {
        return f32::NAN;
    };
    let b = if a.dot(b) < 0.0 { -b } else { b };
    // |a − b| = 2 sin(θ/2), |a + b| = 2 cos(θ/2) for the 4-D angle θ between a and b; the
    // rotation angle is 2θ.
    4.0 * (a - b).length().atan2((a + b).length())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The Hamilton product written out component by component, as in the lecture.
    fn hamilton_by_hand(p: [f32; 4], q: [f32; 4]) -> [f32; 4] {
        let [w1, a1, b1, c1] = p;
        let [w2, a2, b2, c2] = q;
        [
            w1 * w2 - a1 * a2 - b1 * b2 - c1 * c2,
            w1 * a2 + w2 * a1 + b1 * c2 - c1 * b2,
            w1 * b2 + w2 * b1 + c1 * a2 - a1 * c2,
            w1 * c2 + w2 * c1 + a1 * b2 - b1 * a2,
        ]
    }

    fn q(w: f32, a: f32, b: f32, c: f32) -> Quat {
        Quat::from_xyzw(a, b, c, w)
    }

    #[test]
    fn hamilton_axioms() {
        let minus_one = -ONE;
        assert_eq!(mul(I, I), minus_one);
        assert_eq!(mul(J, J), minus_one);
        assert_eq!(mul(K, K), minus_one);
        assert_eq!(mul(mul(I, J), K), minus_one);
        assert_eq!(mul(I, J), K);
        assert_eq!(mul(J, I), -K);
        assert_eq!(mul(J, K), I);
        assert_eq!(mul(K, J), -I);
        assert_eq!(mul(K, I), J);
        assert_eq!(mul(I, K), -J);
    }

    #[test]
    fn product_formula_by_component() {
        // (1 + 2i + 3j + 4k)(5 + 6i + 7j + 8k) = −60 + 12i + 30j + 24k (by hand).
        let p = q(1.0, 2.0, 3.0, 4.0);
        let r = q(5.0, 6.0, 7.0, 8.0);
        assert_eq!(to_wabc(mul(p, r)), [-60.0, 12.0, 30.0, 24.0]);
        // Reverse order: −60 + 20i + 14j + 32k; the vector parts differ by 2·v1×v2.
        assert_eq!(to_wabc(mul(r, p)), [-60.0, 20.0, 14.0, 32.0]);
        let cross = Vec3::new(2.0, 3.0, 4.0).cross(Vec3::new(6.0, 7.0, 8.0));
        assert_eq!(vector_part(mul(p, r) - mul(r, p)), 2.0 * cross);
    }

    #[test]
    fn add_scale_conjugate_norm() {
        let p = q(1.0, 2.0, 3.0, 4.0);
        let r = q(0.5, -1.0, 0.0, 2.0);
        assert_eq!(to_wabc(add(p, r)), [1.5, 1.0, 3.0, 6.0]);
        assert_eq!(to_wabc(scale(2.0, p)), [2.0, 4.0, 6.0, 8.0]);
        assert_eq!(to_wabc(conjugate(p)), [1.0, -2.0, -3.0, -4.0]);
        assert_eq!(norm_squared(p), 30.0);
        assert_eq!(norm(q(0.0, 3.0, 0.0, 4.0)), 5.0);
        // |q|² = q·q*
        assert_eq!(to_wabc(mul(p, conjugate(p))), [30.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn general_inverse() {
        let p = q(1.0, 2.0, 3.0, 4.0);
        let inv = inverse(p).unwrap();
        let expected = Quat::from_xyzw(-2.0, -3.0, -4.0, 1.0) / 30.0;
        assert!(inv.abs_diff_eq(expected, 1e-8), "{inv:?}");
        assert!(mul(p, inv).abs_diff_eq(ONE, 1e-6));
        assert!(mul(inv, p).abs_diff_eq(ONE, 1e-6));
        // For a unit quaternion the inverse is the conjugate.
        let u = Quat::from_rotation_y(0.3);
        assert!(inverse(u).unwrap().abs_diff_eq(conjugate(u), 1e-7));
        assert!(matches!(
            inverse(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)),
            Err(MathError::ZeroQuaternion { .. })
        ));
        assert!(inverse(Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0)).is_err());
    }

    #[test]
    fn pure_embedding() {
        let v = Vec3::new(1.0, -2.0, 3.0);
        let p = pure(v);
        assert!(is_pure(p, 0.0));
        assert!(!is_pure(ONE, 0.5));
        assert_eq!(vector_part(p), v);
        assert_eq!(scalar_part(p), 0.0);
        // The product of two pure quaternions is (−v1·v2, v1×v2).
        let w = Vec3::new(0.5, 1.0, 0.0);
        let prod = mul(pure(v), pure(w));
        assert_eq!(prod.w, -v.dot(w));
        assert_eq!(vector_part(prod), v.cross(w));
    }

    #[test]
    fn rotate_by_sandwich_hand_values() {
        // 120° about (1,1,1)/√3 cycles the axes: x → y → z → x.
        let q = Quat::from_axis_angle(Vec3::ONE.normalize(), 2.0 * std::f32::consts::FRAC_PI_3);
        assert!(rotate(q, Vec3::X).unwrap().abs_diff_eq(Vec3::Y, 1e-6));
        assert!(rotate(q, Vec3::Y).unwrap().abs_diff_eq(Vec3::Z, 1e-6));
        // Non-unit and negated quaternions rotate the same.
        let v = Vec3::new(0.3, -1.0, 2.0);
        let a = rotate(q, v).unwrap();
        assert!(rotate(q * -3.0, v).unwrap().abs_diff_eq(a, 1e-5));
        assert!(rotate(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0), v).is_err());
    }

    #[test]
    fn angle_between_is_accurate_for_small_angles() {
        // b is a rotation by 1e-4 about x; its cos(5e-5) rounds to 1.0 in f32, so an
        // acos-based angle would be 0.
        let a = Quat::IDENTITY;
        let b = Quat::from_xyzw(5e-5f32.sin(), 0.0, 0.0, 5e-5f32.cos());
        assert_eq!(b.w, 1.0);
        assert!((angle_between(a, b) - 1e-4).abs() < 1e-10);
        let c = Quat::from_rotation_x(0.1);
        let d = Quat::from_rotation_x(0.1 + 1e-3);
        assert!((angle_between(c, d) - 1e-3).abs() < 1e-6);
        // q and −q: same rotation.
        assert!(angle_between(a, -a) == 0.0);
        assert!(same_rotation(a, -a, 0.0));
        assert!((angle_between(Quat::IDENTITY, Quat::from_rotation_z(3.0)) - 3.0).abs() < 1e-6);
        // Rotations by +2.5 and −2.5 about z are 2π − 5 apart the short way.
        let e = angle_between(Quat::from_rotation_z(2.5), Quat::from_rotation_z(-2.5));
        assert!((e - (std::f32::consts::TAU - 5.0)).abs() < 1e-5);
        assert!(angle_between(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0), a).is_nan());
        assert_eq!(canonical(-a), a);
    }

    fn arb_quat() -> impl Strategy<Value = Quat> {
        (-2.0f32..2.0, -2.0f32..2.0, -2.0f32..2.0, -2.0f32..2.0)
            .prop_map(|(x, y, z, w)| Quat::from_xyzw(x, y, z, w))
    }

    fn arb_unit() -> impl Strategy<Value = Quat> {
        arb_quat().prop_filter_map("near zero", |q| {
            normalize(q).ok().filter(|_| q.length() > 0.1)
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn glam_product_matches_formula(p in arb_quat(), r in arb_quat()) {
            let hand = hamilton_by_hand(to_wabc(p), to_wabc(r));
            let got = to_wabc(mul(p, r));
            for i in 0..4 {
                prop_assert!((hand[i] - got[i]).abs() < 1e-5, "{i}: {hand:?} vs {got:?}");
            }
        }

        #[test]
        fn associative(p in arb_quat(), r in arb_quat(), s in arb_quat()) {
            prop_assert!(mul(mul(p, r), s).abs_diff_eq(mul(p, mul(r, s)), 1e-4));
        }

        #[test]
        fn norm_is_multiplicative(p in arb_quat(), r in arb_quat()) {
            prop_assert!((norm(mul(p, r)) - norm(p) * norm(r)).abs() < 1e-4);
        }

        #[test]
        fn inverse_of_product(p in arb_unit(), r in arb_unit()) {
            // (pr)⁻¹ = r⁻¹p⁻¹
            let lhs = inverse(mul(p, r)).unwrap();
            let rhs = mul(inverse(r).unwrap(), inverse(p).unwrap());
            prop_assert!(lhs.abs_diff_eq(rhs, 1e-5));
        }

        #[test]
        fn sandwich_matches_glam_and_preserves_length(q in arb_unit(), x in -5.0f32..5.0, y in -5.0f32..5.0, z in -5.0f32..5.0) {
            let v = Vec3::new(x, y, z);
            let a = rotate(q, v).unwrap();
            prop_assert!(a.abs_diff_eq(q * v, 1e-4));
            prop_assert!((a.length() - v.length()).abs() < 1e-4);
            // q and −q are the same rotation.
            prop_assert!(rotate(-q, v).unwrap().abs_diff_eq(a, 1e-4));
        }

        #[test]
        fn composition_is_the_product(q1 in arb_unit(), q2 in arb_unit(), x in -5.0f32..5.0, y in -5.0f32..5.0, z in -5.0f32..5.0) {
            // R_{q1}(R_{q2}(v)) = R_{q1·q2}(v)
            let v = Vec3::new(x, y, z);
            let nested = rotate(q1, rotate(q2, v).unwrap()).unwrap();
            let composed = rotate(mul(q1, q2), v).unwrap();
            prop_assert!(nested.abs_diff_eq(composed, 1e-4));
        }
    }
}
