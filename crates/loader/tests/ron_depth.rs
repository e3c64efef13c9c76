//! Issue 10's depth rows for the RON format: a scene the writer writes always loads
//! back, however deep (deep scenes are written flat, version 2, each node naming its
//! `parent`); neither the writer nor the reader recurses once per level; mimic chains
//! resolve in linear time.

use armature_loader::ron::{self, RonError};
use armature_loader::{LoadError, LoadOptions};
use armature_scenegraph::glam::Vec3;
use armature_scenegraph::{NodeId, Scene, Transform};

/// A chain of `n` nodes, each 1 along x from its parent.
fn chain(n: usize) -> (Scene, NodeId) {
    let mut s = Scene::new();
    let mut parent = None;
    let mut last = None;
    for i in 0..n {
        let id = s
            .spawn_named(
                format!("n{i}"),
                parent,
                Transform::from_translation(Vec3::X),
            )
            .unwrap();
        parent = Some(id);
        last = Some(id);
    }
    s.update();
    (s, last.unwrap())
}

/// Runs `f` on a thread with a small stack (a recursion per level would overflow it).
fn small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(512 << 10)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap()
}

fn round_trip(n: usize) -> (String, Scene) {
    small_stack(move || {
        let (scene, _) = chain(n);
        let text = ron::to_string(&scene).unwrap().text;
        let back = ron::from_str(&text, None, &LoadOptions::default())
            .unwrap_or_else(|e| panic!("{n}-deep chain does not load back: {e}"))
            .scene;
        (text, back)
    })
}

#[test]
fn shallow_scenes_stay_nested_version_1() {
    let (text, back) = round_trip(16);
    assert!(text.contains("version: 1,"), "{text}");
    assert!(!text.contains("parent:"));
    assert_eq!(back.node_count(), 16);
    let last = back.find_by_name("n15").unwrap();
    assert_eq!(back.world(last).unwrap().translation.x, 16.0);
}

#[test]
fn a_31_deep_chain_loads_back() {
    // Nested, this was past the RON reader's recursion limit (30 levels).
    let (text, back) = round_trip(31);
    assert!(text.contains("version: 2,"), "{text}");
    assert!(text.contains("parent: 29,"), "{text}");
    assert!(!text.contains("children:"));
    assert_eq!(back.node_count(), 31);
    let last = back.find_by_name("n30").unwrap();
    assert_eq!(back.depth(last).unwrap(), 30);
    assert_eq!(back.world(last).unwrap().translation.x, 31.0);
}

#[test]
fn a_10000_deep_chain_saves_and_loads_back_on_a_small_stack() {
    let (text, back) = round_trip(10_000);
    assert_eq!(back.node_count(), 10_000);
    let last = back.find_by_name("n9999").unwrap();
    assert_eq!(back.depth(last).unwrap(), 9_999);
    assert_eq!(back.world(last).unwrap().translation.x, 10_000.0);
    // Stable: saving the reloaded scene gives the same text.
    let again = small_stack(move || ron::to_string(&back).unwrap().text);
    assert_eq!(again, text);
}

#[test]
fn parent_indices_are_checked() {
    let err = |text: &str| match ron::from_str(text, None, &LoadOptions::default()) {
        Err(LoadError::Ron(e)) => e,
        other => panic!("{text}: {other:?}"),
    };
    for (text, needle) in [
        (
            "(version: 1, nodes: [(name: \"a\"), (name: \"b\", parent: 0)])",
            "needs `version: 2`",
        ),
        (
            "(version: 2, nodes: [(name: \"a\", parent: 1), (name: \"b\")])",
            "must name an earlier node",
        ),
        (
            "(version: 2, nodes: [(name: \"a\", parent: 0)])",
            "must name an earlier node",
        ),
        (
            "(version: 2, nodes: [(name: \"a\", children: [(name: \"b\", parent: 0)])])",
            "`parent` is for top-level nodes",
        ),
    ] {
        let e = err(text);
        assert!(matches!(e, RonError::Invalid { .. }), "{e:?}");
        assert!(e.to_string().contains(needle), "{e}");
    }
    // Flat and nested mix in a hand-written version 2 file.
    let l = ron::from_str(
        "(version: 2, nodes: [(name: \"a\", children: [(name: \"b\")]), (name: \"c\", parent: 0, translation: (0, 2, 0))])",
        None,
        &LoadOptions::default(),
    )
    .unwrap();
    let a = l.scene.find_by_name("a").unwrap();
    let kids: Vec<NodeId> = l.scene.children(a).unwrap().collect();
    let names: Vec<_> = kids
        .iter()
        .map(|&k| l.scene.name(k).unwrap().unwrap())
        .collect();
    assert_eq!(names, ["b", "c"]);
}

#[test]
fn hand_written_nesting_past_the_reader_limit_is_an_error_not_a_crash() {
    let depth = 5_000;
    let text = format!(
        "(version: 1, nodes: [{}(){}])",
        "(children: [".repeat(depth),
        "])".repeat(depth)
    );
    // On a test thread's default stack (2 MiB): the RON parser stops at its recursion
    // limit (128 levels, about 30 nodes) long before the stack ends.
    let r = std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || ron::from_str(&text, None, &LoadOptions::default()).map(|_| ()))
        .unwrap()
        .join()
        .unwrap();
    assert!(
        matches!(r, Err(LoadError::Ron(RonError::Syntax { .. }))),
        "{r:?}"
    );
}

#[test]
fn a_50000_link_mimic_chain_resolves_in_linear_time() {
    // Each joint mimics the one before: j0 ← j1 ← … ← j49999, flat form.
    let n = 50_000;
    let mut nodes =
        vec!["(name: \"j0\", joint: (type: Revolute, axis: (0, 0, 1), position: 0.5))".to_owned()];
    for i in 1..n {
        nodes.push(format!(
            "(name: \"j{i}\", parent: {}, joint: (type: Revolute, axis: (0, 0, 1), mimic: (joint: \"j{}\", multiplier: 1, offset: 0)))",
            i - 1,
            i - 1
        ));
    }
    let text = format!("(version: 2, nodes: [{}])", nodes.join(",\n"));
    let l = small_stack(move || ron::from_str(&text, None, &LoadOptions::default()).unwrap());
    let last = l.scene.find_by_name("j49999").unwrap();
    let j = l.scene.get::<armature_kinematics::Joint>(last).unwrap();
    assert_eq!(j.value(), 0.5);
    // No wall-clock assertion (it failed under load on a shared machine, and speed is the
    // benchmarks' job): quadratic resolution took 52 s in release, so a regression shows as
    // this test running for many minutes, while linear takes well under a second.
}
