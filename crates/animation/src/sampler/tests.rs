use super::*;
use proptest::prelude::*;

fn sample1(s: &Sampler, t: f32) -> Vec<f32> {
    let mut out = vec![0.0; s.width()];
    s.sample(t, &mut Cursor::default(), &mut out).unwrap();
    out
}

fn v(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(x, y, z)
}

#[test]
fn step_holds_the_previous_key_and_clamps_outside() {
    // Times start at 1, not 0.
    let s = Sampler::vec3(
        Interpolation::Step,
        vec![1.0, 2.0, 4.0],
        &[v(0.0, 0.0, 0.0), v(1.0, 2.0, 3.0), v(5.0, 5.0, 5.0)],
    )
    .unwrap();
    let mut c = Cursor::default();
    let at = |t: f32, c: &mut Cursor| s.sample_vec3(t, c).unwrap();
    assert_eq!(at(-3.0, &mut c), v(0.0, 0.0, 0.0), "before the first key");
    assert_eq!(at(1.0, &mut c), v(0.0, 0.0, 0.0));
    assert_eq!(at(1.999, &mut c), v(0.0, 0.0, 0.0));
    assert_eq!(at(2.0, &mut c), v(1.0, 2.0, 3.0), "at a key: that key");
    assert_eq!(at(3.9, &mut c), v(1.0, 2.0, 3.0));
    assert_eq!(at(4.0, &mut c), v(5.0, 5.0, 5.0));
    assert_eq!(at(100.0, &mut c), v(5.0, 5.0, 5.0), "after the last key");
    assert_eq!(
        at(f32::NAN, &mut c),
        v(0.0, 0.0, 0.0),
        "NaN samples the first key"
    );
}

#[test]
fn linear_vec3_by_hand() {
    let s = Sampler::vec3(
        Interpolation::Linear,
        vec![1.0, 2.0, 4.0],
        &[v(0.0, 0.0, 0.0), v(1.0, 2.0, 3.0), v(5.0, 5.0, 5.0)],
    )
    .unwrap();
    assert_eq!(sample1(&s, 0.0), [0.0, 0.0, 0.0]);
    assert_eq!(sample1(&s, 1.5), [0.5, 1.0, 1.5]);
    assert_eq!(sample1(&s, 2.0), [1.0, 2.0, 3.0]);
    // s = (3 − 2)/(4 − 2) = 0.5 between (1,2,3) and (5,5,5).
    assert_eq!(sample1(&s, 3.0), [3.0, 3.5, 4.0]);
    assert_eq!(sample1(&s, 4.5), [5.0, 5.0, 5.0]);
}

#[test]
fn cubic_spline_hermite_by_hand() {
    // Keys at t = 0 and 2 (t_d = 2): (in, value, out) = (0, 1, 3) and (−1, 2, 0).
    let s = Sampler::scalars(
        Interpolation::CubicSpline,
        1,
        vec![0.0, 2.0],
        vec![0.0, 1.0, 3.0, -1.0, 2.0, 0.0],
    )
    .unwrap();
    // t = 0.5: s = 0.25; h00 = 0.84375, h10 = 0.140625, h01 = 0.15625, h11 = −0.046875.
    // p = 0.84375·1 + 2·0.140625·3 + 0.15625·2 + 2·(−0.046875)·(−1) = 2.09375.
    assert_eq!(sample1(&s, 0.5), [2.09375]);
    assert_eq!(sample1(&s, 0.0), [1.0]);
    assert_eq!(sample1(&s, 2.0), [2.0]);
    assert_eq!(
        sample1(&s, -1.0),
        [1.0],
        "before the first key: the value, not a tangent"
    );
    assert_eq!(sample1(&s, 7.0), [2.0]);
    // t = 1: s = 0.5; h00 = 0.5, h10 = 0.125, h01 = 0.5, h11 = −0.125:
    // 0.5 + 2·0.125·3 + 1 + 2·(−0.125)·(−1) = 2.5.
    assert_eq!(sample1(&s, 1.0), [2.5]);
}

/// An independent slerp: a · exp(s · log(a⁻¹ b)), through axis–angle.
fn slerp_by_axis_angle(a: Quat, b: Quat, s: f32) -> Quat {
    let mut rel = a.inverse() * b;
    if rel.w < 0.0 {
        rel = -rel; // the shorter way round
    }
    let (axis, angle) = rel.to_axis_angle();
    a * Quat::from_axis_angle(axis, angle * s)
}

#[test]
fn linear_rotation_is_slerp_on_the_shorter_arc() {
    let a = Quat::from_rotation_z(0.2);
    let b = Quat::from_rotation_x(1.0) * Quat::from_rotation_z(0.5);
    let expected = slerp_by_axis_angle(a, b, 0.25);
    for b_given in [b, -b] {
        let s = Sampler::quat(Interpolation::Linear, vec![0.0, 2.0], &[a, b_given]).unwrap();
        let got = s.sample_quat(0.5, &mut Cursor::default()).unwrap();
        assert!(
            got.abs_diff_eq(expected, 1e-6) || got.abs_diff_eq(-expected, 1e-6),
            "{got} vs {expected}"
        );
        assert!((got.length() - 1.0).abs() < 1e-6);
    }
    // Nearly equal keys (the closed form's 0/0) interpolate between them.
    let c = a * Quat::from_rotation_x(1e-6);
    let s = Sampler::quat(Interpolation::Linear, vec![0.0, 1.0], &[a, c]).unwrap();
    let got = s.sample_quat(0.5, &mut Cursor::default()).unwrap();
    assert!(got.abs_diff_eq(a, 1e-5));
}

#[test]
fn one_key_sampler_is_constant() {
    for interp in [Interpolation::Step, Interpolation::Linear] {
        let s = Sampler::vec3(interp, vec![3.0], &[v(1.0, 2.0, 3.0)]).unwrap();
        for t in [-1.0, 3.0, 10.0] {
            assert_eq!(sample1(&s, t), [1.0, 2.0, 3.0]);
        }
    }
    let s = Sampler::scalars(
        Interpolation::CubicSpline,
        1,
        vec![3.0],
        vec![9.0, 4.0, 9.0],
    )
    .unwrap();
    assert_eq!(sample1(&s, 5.0), [4.0]);
}

#[test]
fn cubic_rotation_is_renormalised() {
    let q0 = Quat::from_rotation_y(0.3);
    let q1 = Quat::from_rotation_x(1.2);
    let tangent = Quat::from_xyzw(0.5, -0.2, 0.9, 0.1);
    let mut flat = Vec::new();
    for q in [
        Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
        q0,
        tangent,
        tangent,
        q1,
        Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
    ] {
        flat.extend(q.to_array());
    }
    let s = Sampler::new(
        Interpolation::CubicSpline,
        ValueKind::Quat,
        vec![0.0, 1.0],
        flat,
    )
    .unwrap();
    for i in 0..=10 {
        let q = s
            .sample_quat(i as f32 / 10.0, &mut Cursor::default())
            .unwrap();
        assert!((q.length() - 1.0).abs() < 1e-6, "{q}");
    }
    assert!(
        s.sample_quat(0.0, &mut Cursor::default())
            .unwrap()
            .abs_diff_eq(q0, 1e-7)
    );
}

#[test]
fn floating_joint_interpolates_its_quaternion_as_a_rotation() {
    let a = Quat::IDENTITY;
    let b = Quat::from_rotation_z(2.0);
    let key = |t: Vec3, q: Quat| [t.x, t.y, t.z, q.x, q.y, q.z, q.w];
    let mut flat = key(Vec3::ZERO, a).to_vec();
    flat.extend(key(v(2.0, 0.0, 4.0), b));
    let s = Sampler::new(
        Interpolation::Linear,
        ValueKind::Floating,
        vec![0.0, 1.0],
        flat,
    )
    .unwrap();
    let out = sample1(&s, 0.25);
    assert_eq!(&out[..3], &[0.5, 0.0, 1.0]);
    let q = Quat::from_slice(&out[3..]);
    // Slerp: a quarter of the way is exactly a rotation by 0.5 (a plain lerp would not be).
    assert!(q.abs_diff_eq(Quat::from_rotation_z(0.5), 1e-6), "{q}");
}

#[test]
fn construction_errors_are_typed() {
    use AnimationError as E;
    let lin = Interpolation::Linear;
    assert_eq!(Sampler::scalars(lin, 1, vec![], vec![]), Err(E::NoKeys));
    assert!(matches!(
        Sampler::scalars(lin, 1, vec![0.0, f32::INFINITY], vec![0.0, 1.0]),
        Err(E::NonFiniteTime { index: 1, .. })
    ));
    assert!(matches!(
        Sampler::scalars(lin, 1, vec![0.0, 1.0, 1.0], vec![0.0; 3]),
        Err(E::TimesNotIncreasing {
            index: 2,
            previous: 1.0,
            time: 1.0
        })
    ));
    assert!(matches!(
        Sampler::scalars(Interpolation::CubicSpline, 2, vec![0.0, 1.0], vec![0.0; 4]),
        Err(E::ValueCount {
            expected: 12,
            got: 4,
            cubic: true,
            ..
        })
    ));
    assert!(matches!(
        Sampler::scalars(lin, 1, vec![0.0, 1.0], vec![0.0, f32::NAN]),
        Err(E::NonFiniteValue { key: 1, .. })
    ));
    assert!(matches!(
        Sampler::quat(lin, vec![0.0], &[Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)]),
        Err(E::ZeroQuaternion { key: 0 })
    ));
    assert_eq!(
        Sampler::scalars(lin, 0, vec![0.0], vec![]),
        Err(E::ZeroWidth)
    );
    let s = Sampler::scalars(lin, 2, vec![0.0], vec![1.0, 2.0]).unwrap();
    let mut out = [7.0; 3];
    assert!(matches!(
        s.sample(0.0, &mut Cursor::default(), &mut out),
        Err(E::OutputLength {
            expected: 2,
            got: 3
        })
    ));
    assert_eq!(out, [7.0; 3], "nothing written");
    assert_eq!(
        s.sample_vec3(0.0, &mut Cursor::default()),
        None,
        "wrong kind"
    );
    // Key rotations are normalised.
    let s = Sampler::quat(lin, vec![0.0], &[Quat::from_xyzw(0.0, 0.0, 0.0, 2.0)]).unwrap();
    assert_eq!(s.key_value(0).unwrap(), &[0.0, 0.0, 0.0, 1.0]);
}

/// Strictly increasing times from positive gaps, starting anywhere.
fn times_strategy(max: usize) -> impl Strategy<Value = Vec<f32>> {
    (-5.0f32..5.0, prop::collection::vec(0.01f32..2.0, 1..max)).prop_map(|(start, gaps)| {
        let mut t = start;
        let mut out = vec![t];
        for g in gaps {
            t += g;
            out.push(t);
        }
        out
    })
}

fn unit_quat() -> impl Strategy<Value = Quat> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0).prop_filter_map(
        "non-zero",
        |(x, y, z, w)| {
            let q = Quat::from_xyzw(x, y, z, w);
            (q.length() > 0.1).then(|| q.normalize())
        },
    )
}

fn interp_strategy() -> impl Strategy<Value = Interpolation> {
    prop_oneof![
        Just(Interpolation::Step),
        Just(Interpolation::Linear),
        Just(Interpolation::CubicSpline)
    ]
}

proptest! {
    #[test]
    fn sampling_at_a_key_returns_the_key(
        times in times_strategy(8),
        interp in interp_strategy(),
        seed in prop::collection::vec(-10.0f32..10.0, 8 * 9),
    ) {
        let width = 3;
        let per_key = if interp == Interpolation::CubicSpline { 3 * width } else { width };
        let values = seed[..times.len() * per_key].to_vec();
        let s = Sampler::scalars(interp, width, times.clone(), values).unwrap();
        for (k, &t) in times.iter().enumerate() {
            prop_assert_eq!(sample1(&s, t), s.key_value(k).unwrap().to_vec());
        }
    }

    #[test]
    fn rotation_keys_are_returned_at_keys(
        times in times_strategy(6),
        qs in prop::collection::vec(unit_quat(), 6),
    ) {
        let s = Sampler::quat(Interpolation::Linear, times.clone(), &qs[..times.len()]).unwrap();
        for (k, &t) in times.iter().enumerate() {
            let got = s.sample_quat(t, &mut Cursor::default()).unwrap();
            prop_assert!(got.abs_diff_eq(qs[k], 1e-6));
        }
    }

    #[test]
    fn linear_rotation_has_constant_angular_speed(a in unit_quat(), b in unit_quat(), dt in 0.1f32..3.0) {
        let s = Sampler::quat(Interpolation::Linear, vec![1.0, 1.0 + dt], &[a, b]).unwrap();
        let total = a.angle_between(b); // rotation angle, shorter way round
        prop_assume!(total > 0.05);
        let n = 8;
        let mut c = Cursor::default();
        let mut prev = s.sample_quat(1.0, &mut c).unwrap();
        for i in 1..=n {
            let q = s.sample_quat(1.0 + dt * i as f32 / n as f32, &mut c).unwrap();
            let step = prev.angle_between(q);
            prop_assert!((step - total / n as f32).abs() < 2e-3, "step {} of {}", step, total);
            prev = q;
        }
    }

    #[test]
    fn cubic_rotations_stay_unit(
        qs in prop::collection::vec(unit_quat(), 4),
        tangents in prop::collection::vec(-3.0f32..3.0, 32),
        t in -1.0f32..3.0,
    ) {
        let mut flat = Vec::new();
        for k in 0..4 {
            flat.extend(&tangents[8 * k..8 * k + 4]);
            flat.extend(qs[k].to_array());
            flat.extend(&tangents[8 * k + 4..8 * k + 8]);
        }
        let s = Sampler::new(Interpolation::CubicSpline, ValueKind::Quat, vec![0.0, 0.5, 1.2, 2.0], flat).unwrap();
        let q = s.sample_quat(t, &mut Cursor::default()).unwrap();
        prop_assert!((q.length() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn cursor_playback_equals_binary_search(
        times in times_strategy(12),
        interp in interp_strategy(),
        seed in prop::collection::vec(-10.0f32..10.0, 12 * 3),
        steps in prop::collection::vec(-0.5f32..1.0, 1..40),
    ) {
        let per_key = if interp == Interpolation::CubicSpline { 3 } else { 1 };
        let s = Sampler::scalars(interp, 1, times.clone(), seed[..times.len() * per_key].to_vec()).unwrap();
        let mut cursor = Cursor::default();
        let mut t = times[0] - 0.5;
        for dt in steps {
            // Mostly forward, sometimes backward (a seek).
            t += dt;
            let mut a = [0.0];
            s.sample(t, &mut cursor, &mut a).unwrap();
            let b = sample1(&s, t);
            prop_assert_eq!(a[0], b[0]);
        }
    }
}
