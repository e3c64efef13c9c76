//! A structure-aware generator for RON scenes (issue 10): valid syntax, hostile values
//! (NaN, infinities, huge counts, zero quaternions, inverted limits, mimic cycles, bad
//! parent indices). Every file goes through load, update, kinematics, save and reload:
//! no panic, typed errors only, and a scene that loads saves to text that loads back to
//! the same text (bit-exact round trip).

use armature_loader::{LoadOptions, ron};
use proptest::prelude::*;

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        300 => (0.1f32..10.0).prop_map(|v| format!("{v}")),
        100 => (-10.0f32..10.0).prop_map(|v| format!("{v}")),
        1 => Just("NaN".to_owned()),
        1 => Just("inf".to_owned()),
        1 => Just("-inf".to_owned()),
        1 => Just("3e38".to_owned()),
        1 => Just("1e30".to_owned()),
        1 => Just("0".to_owned()),
        1 => Just("-0.0".to_owned()),
        1 => Just("1e-40".to_owned()),
    ]
}

fn count() -> impl Strategy<Value = String> {
    prop_oneof![
        40 => (3u32..12).prop_map(|v| v.to_string()),
        2 => (0u32..3).prop_map(|v| v.to_string()),
        1 => Just("4294967295".to_owned()),
        1 => Just("4096".to_owned()),
    ]
}

fn v3() -> impl Strategy<Value = String> {
    (number(), number(), number()).prop_map(|(a, b, c)| format!("({a}, {b}, {c})"))
}

fn mesh() -> impl Strategy<Value = String> {
    prop_oneof![
        v3().prop_map(|s| format!("Box(size: {s})")),
        (number(), count(), count())
            .prop_map(|(r, s, g)| format!("Sphere(radius: {r}, segments: {s}, rings: {g})")),
        (number(), number(), count())
            .prop_map(|(r, h, s)| format!("Cylinder(radius: {r}, height: {h}, segments: {s})")),
        (number(), number(), count(), count()).prop_map(|(r, h, s, g)| format!(
            "Capsule(radius: {r}, height: {h}, segments: {s}, rings: {g})"
        )),
        (number(), number(), count())
            .prop_map(|(r, h, s)| format!("Cone(radius: {r}, height: {h}, segments: {s})")),
        (number(), number(), count())
            .prop_map(|(x, z, n)| format!("Plane(size: ({x}, {z}), subdivisions: {n})")),
    ]
}

fn rotation() -> impl Strategy<Value = String> {
    prop_oneof![
        1 => (number(), number(), number(), number())
            .prop_map(|(x, y, z, w)| format!("Quat({x}, {y}, {z}, {w})")),
        1 => Just("Quat(0, 0, 0, 0)".to_owned()),
        4 => Just("Quat(0, 0, 0, 1)".to_owned()),
        4 => Just("Quat(0.5, 0.5, 0.5, 0.5)".to_owned()),
        4 => v3().prop_map(|d| format!("Euler(order: ZYX, degrees: {d})")),
        4 => (v3(), number()).prop_map(|(a, d)| format!("AxisAngle(axis: {a}, degrees: {d})")),
    ]
}

fn joint(i: usize, n: usize) -> impl Strategy<Value = String> {
    let kind = prop_oneof![
        Just("Revolute"),
        Just("Continuous"),
        Just("Prismatic"),
        Just("Fixed"),
        Just("Floating"),
        Just("Planar"),
    ];
    (
        kind,
        v3(),
        proptest::option::weighted(0.3, (number(), number())),
        proptest::option::weighted(0.2, 0..n),
        proptest::option::of(number()),
    )
        .prop_map(move |(kind, axis, limits, mimic, position)| {
            let mut s = format!("(name: \"j{i}\", type: {kind}, axis: {axis}");
            if let Some((lo, hi)) = limits {
                s += &format!(", limits: ({lo}, {hi})");
            }
            if let Some(m) = mimic {
                s += &format!(", mimic: (joint: \"j{m}\", multiplier: -1, offset: 0.25)");
            }
            match (kind, position) {
                ("Floating", Some(p)) => {
                    s += &format!(
                        ", position: [{p}, 2, 3, 0.18257419, 0.36514837, 0.5477226, 0.73029674]"
                    )
                }
                ("Planar", Some(p)) => s += &format!(", position: [{p}, 0, 0.5]"),
                (_, Some(p)) => s += &format!(", position: {p}"),
                _ => {}
            }
            s + ")"
        })
}

fn node(i: usize, n: usize) -> impl Strategy<Value = String> {
    (
        proptest::option::of(v3()),
        proptest::option::weighted(0.3, rotation()),
        proptest::option::weighted(0.2, v3()),
        proptest::option::weighted(0.3, mesh()),
        proptest::option::weighted(0.5, joint(i, n)),
        proptest::option::weighted(if i == 0 { 0.02 } else { 0.6 }, 0..i.max(1)),
    )
        .prop_map(move |(t, r, s, m, j, parent)| {
            let mut out = format!("(name: \"n{i}\"");
            if let Some(p) = parent {
                out += &format!(", parent: {p}");
            }
            if let Some(t) = t {
                out += &format!(", translation: {t}");
            }
            if let Some(r) = r {
                out += &format!(", rotation: {r}");
            }
            if let Some(s) = s {
                out += &format!(", scale: {s}");
            }
            if let Some(m) = m {
                out += &format!(", mesh: {m}");
            }
            if let Some(j) = j {
                out += &format!(", joint: {j}");
            }
            out + ")"
        })
}

fn scene() -> impl Strategy<Value = String> {
    (1usize..8).prop_flat_map(|n| {
        (0..n)
            .map(|i| node(i, n).boxed())
            .collect::<Vec<_>>()
            .prop_map(|nodes| format!("(version: 2, nodes: [{}])", nodes.join(",\n")))
    })
}

/// A tight budget: a hostile count fails fast instead of allocating.
fn opts() -> LoadOptions {
    let mut o = LoadOptions::default();
    o.limits.max_memory_bytes = 64 << 20;
    o
}

static LOADED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// One generated file through load, update, kinematics, save and reload.
fn check(text: &str) -> Result<(), TestCaseError> {
    let mut loaded = match ron::from_str(text, None, &opts()) {
        Ok(l) => l,
        Err(e) => {
            // SHOW_ERRORS=1 lists why files were refused (to tune the generator).
            if std::env::var_os("SHOW_ERRORS").is_some() {
                eprintln!("ERR {e}");
            }
            return Ok(());
        }
    };
    LOADED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    loaded.scene.update();
    for root in loaded.scene.roots().collect::<Vec<_>>() {
        let _ = armature_kinematics::Robot::from_scene(&loaded.scene, root);
    }
    let saved = ron::to_string(&loaded.scene).expect("a loaded scene saves");
    let back = ron::from_str(&saved.text, None, &opts())
        .unwrap_or_else(|e| panic!("a saved scene does not load back: {e}\n{}", saved.text));
    let again = ron::to_string(&back.scene).expect("saves again");
    prop_assert_eq!(&again.text, &saved.text, "the round trip is not exact");
    Ok(())
}

#[test]
fn hostile_scenes_load_or_fail_typed_and_saved_scenes_reload_exactly() {
    // The generator's nested strategies need more than a test thread's 2 MiB in debug
    // builds; the loader itself runs within the same thread.
    std::thread::Builder::new()
        .stack_size(32 << 20)
        .spawn(|| {
            let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
                cases: 400,
                failure_persistence: None,
                ..ProptestConfig::default()
            });
            if let Err(e) = runner.run(&scene(), |text| check(&text)) {
                panic!("{e}");
            }
            // Not vacuous: a good share of the files load (and so go round the trip).
            let loaded = LOADED.load(std::sync::atomic::Ordering::Relaxed);
            assert!(loaded >= 40, "only {loaded} of 400 generated files loaded");
            eprintln!("{loaded} of 400 generated files loaded");
        })
        .unwrap()
        .join()
        .unwrap();
}
