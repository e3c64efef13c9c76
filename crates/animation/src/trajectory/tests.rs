use super::*;
use crate::{Cursor, Player};
use armature_scenegraph::Transform;
use glam::Vec3;
use proptest::prelude::*;

/// A two-joint arm: `shoulder` revolute in [−2, 2], `slide` prismatic in [0, 0.5], plus
/// a floating joint `free` and a mimic joint `finger`.
fn robot() -> (Scene, NodeId, NodeId) {
    let mut s = Scene::new();
    let base = s.spawn(None, Transform::IDENTITY).unwrap();
    let a = s.spawn(Some(base), Transform::IDENTITY).unwrap();
    s.insert(a, Joint::revolute("shoulder", Vec3::Z, -2.0, 2.0).unwrap())
        .unwrap();
    let b = s
        .spawn(Some(a), Transform::from_translation(Vec3::X))
        .unwrap();
    s.insert(b, Joint::prismatic("slide", Vec3::X, 0.0, 0.5).unwrap())
        .unwrap();
    let c = s.spawn(Some(base), Transform::IDENTITY).unwrap();
    s.insert(c, Joint::floating("free")).unwrap();
    let d = s.spawn(Some(b), Transform::IDENTITY).unwrap();
    s.insert(
        d,
        Joint::revolute("finger", Vec3::Z, -1.0, 1.0)
            .unwrap()
            .with_mimic(a, 0.5, 0.0)
            .unwrap(),
    )
    .unwrap();
    (s, a, b)
}

fn sample(clip: &Clip, channel: usize, t: f32) -> f32 {
    let mut out = [0.0];
    clip.channels()[channel]
        .sampler()
        .sample(t, &mut Cursor::default(), &mut out)
        .unwrap();
    out[0]
}

#[test]
fn linear_and_cubic_clips() {
    let (mut s, a, b) = robot();
    let csv = "time, shoulder, slide\r\n\n1.0,0.0,0.0\n2.0,1.0,0.25\n3.0,0.0,0.5\n\n";
    let traj = Trajectory::parse(csv, &s).unwrap();
    assert_eq!(traj.times(), &[1.0, 2.0, 3.0]);
    assert_eq!(traj.row(1).unwrap(), &[1.0, 0.25]);
    assert_eq!(traj.joints()[0], ("shoulder".to_owned(), a));
    let lin = traj
        .to_clip("lin", TrajectoryInterpolation::Linear)
        .unwrap();
    assert_eq!(lin.duration(), 3.0);
    assert_eq!(sample(&lin, 0, 1.5), 0.5);
    assert_eq!(sample(&lin, 1, 2.5), 0.375);
    // Cubic, shoulder: tangents 1, (0 − 0)/2 = 0, −1. At t = 1.5 (s = ½):
    // 0.5·0 + 0.125·1 + 0.5·1 − 0.125·0 = 0.625.
    let cub = traj.to_clip("cub", TrajectoryInterpolation::Cubic).unwrap();
    assert_eq!(sample(&cub, 0, 1.5), 0.625);
    for (k, &t) in traj.times().iter().enumerate() {
        assert_eq!(sample(&cub, 0, t), traj.row(k).unwrap()[0]);
        assert_eq!(sample(&cub, 1, t), traj.row(k).unwrap()[1]);
    }
    // Played at a sample time, the joints hold that row.
    let mut p = Player::new(&s, vec![cub]).unwrap();
    let l = p.add_layer(0).unwrap();
    p.seek(l, 2.0).unwrap();
    p.update(&mut s, 0.0).unwrap();
    assert_eq!(s.get::<Joint>(a).unwrap().value(), 1.0);
    assert_eq!(s.get::<Joint>(b).unwrap().value(), 0.25);
}

fn error_of(csv: &str) -> AnimationError {
    let (s, _, _) = robot();
    Trajectory::parse(csv, &s).unwrap_err()
}

fn at(e: &AnimationError) -> (usize, Option<usize>) {
    match e {
        AnimationError::Trajectory { line, column, .. } => (*line, *column),
        AnimationError::OutOfLimits { line, column, .. } => (*line, Some(*column)),
        other => panic!("not a trajectory error: {other}"),
    }
}

#[test]
fn errors_name_line_and_column() {
    assert_eq!(at(&error_of("")), (1, None));
    assert_eq!(at(&error_of("t,shoulder\n0,0\n")), (1, Some(1)));
    assert_eq!(at(&error_of("time\n0\n")), (1, None));
    let e = error_of("time,shoulder,elbow\n0,0,0\n");
    assert_eq!(at(&e), (1, Some(3)));
    assert!(e.to_string().contains("no joint named \"elbow\""), "{e}");
    assert!(
        e.to_string().contains("shoulder, slide"),
        "lists the joints: {e}"
    );
    assert_eq!(at(&error_of("time,shoulder,shoulder\n")), (1, Some(3)));
    assert!(
        error_of("time,free\n0,0\n")
            .to_string()
            .contains("floating")
    );
    assert!(
        error_of("time,finger\n0,0\n")
            .to_string()
            .contains("mimics")
    );
    assert_eq!(at(&error_of("time,shoulder\n")), (2, None), "no samples");
    assert_eq!(
        at(&error_of("time,shoulder\n0,0\n\n1,0,3\n")),
        (4, None),
        "field count"
    );
    assert_eq!(at(&error_of("time,shoulder\n0,0\n1,abc\n")), (3, Some(2)));
    assert_eq!(
        at(&error_of("time,shoulder\n0,0\n1,\n")),
        (3, Some(2)),
        "empty field"
    );
    assert_eq!(at(&error_of("time,shoulder\n0,NaN\n")), (2, Some(2)));
    assert_eq!(
        at(&error_of("time,shoulder\n0,1e40\n")),
        (2, Some(2)),
        "overflows f32"
    );
    assert_eq!(at(&error_of("time,shoulder\n0,0\n0,0\n")), (3, Some(1)));
    let e = error_of("time,shoulder,slide\n0,0,0\n1,0,0.7\n");
    assert_eq!(at(&e), (3, Some(3)));
    assert!(
        matches!(e, AnimationError::OutOfLimits { ref joint, value, .. } if joint == "slide" && value == 0.7)
    );
}

#[derive(Clone, Debug)]
enum Corruption {
    Text,
    Nan,
    ExtraField,
    MissingField,
    TimeBack,
    OutOfLimits,
}

proptest! {
    #[test]
    fn errors_name_the_corrupted_line(
        rows in 1usize..12,
        bad in 0usize..12,
        blank_lines in prop::collection::vec(any::<bool>(), 12),
        corruption in prop_oneof![
            Just(Corruption::Text), Just(Corruption::Nan), Just(Corruption::ExtraField),
            Just(Corruption::MissingField), Just(Corruption::TimeBack), Just(Corruption::OutOfLimits),
        ],
    ) {
        let bad = bad % rows;
        let mut csv = String::from("time,shoulder,slide\n");
        let mut line = 1;
        let mut bad_line = 0;
        for (r, &blank) in blank_lines.iter().enumerate().take(rows) {
            if blank {
                csv.push('\n');
                line += 1;
            }
            line += 1;
            let t = r as f32 * 0.5;
            let row = if r != bad {
                format!("{t},{},0.1", (r as f32 * 0.1).sin())
            } else {
                bad_line = line;
                match corruption {
                    Corruption::Text => format!("{t},x,0.1"),
                    Corruption::Nan => format!("{t},0,nan"),
                    Corruption::ExtraField => format!("{t},0,0.1,9"),
                    Corruption::MissingField => format!("{t},0"),
                    Corruption::TimeBack => format!("{},0,0.1", if r == 0 { f32::NAN } else { t - 0.75 }),
                    Corruption::OutOfLimits => format!("{t},2.5,0.1"),
                }
            };
            csv.push_str(&row);
            csv.push('\n');
        }
        let e = error_of(&csv);
        prop_assert_eq!(at(&e).0, bad_line, "{}", e);
        let named = format!("line {bad_line}");
        prop_assert!(e.to_string().contains(&named), "{}", e);
    }
}

/// Issue 20: a header of 40 000 columns is parsed in linear time (a scan of the joints
/// and of the columns per column took 15 s), the first joint of a name still wins, and a
/// repeated column is still found.
#[test]
fn a_wide_header_is_linear() {
    const N: usize = 40_000;
    let mut s = Scene::new();
    let mut parent = s.spawn(None, Transform::IDENTITY).unwrap();
    for i in 0..N {
        let n = s.spawn(Some(parent), Transform::IDENTITY).unwrap();
        s.insert(n, Joint::continuous(format!("j{i}"), Vec3::Z).unwrap())
            .unwrap();
        parent = n;
    }
    let names: Vec<String> = (0..N).map(|i| format!("j{i}")).collect();
    let header = format!("time,{}", names.join(","));
    let row = format!("0{}", ",0.5".repeat(N));
    let start = std::time::Instant::now();
    let t = Trajectory::parse(&format!("{header}\n{row}\n"), &s).unwrap();
    assert!(
        start.elapsed() < std::time::Duration::from_secs(10),
        "{:?}",
        start.elapsed()
    );
    assert_eq!(t.joints().len(), N);
    assert_eq!(t.joints()[N - 1].1, find_joint_for_test(&s, "j39999"));
    let e = error_of_in(&format!("{header},j7\n{row},0\n"), &s);
    assert_eq!(at(&e), (1, Some(N + 2)));
    assert!(e.to_string().contains("\"j7\" appears twice"), "{e}");
}

fn find_joint_for_test(s: &Scene, name: &str) -> NodeId {
    armature_kinematics::find_joint(s, name).unwrap()
}

fn error_of_in(csv: &str, s: &Scene) -> AnimationError {
    Trajectory::parse(csv, s).unwrap_err()
}

/// Issue 20: messages quote at most 80 characters of a field: a 1 MB header field or a
/// field of NUL bytes is not echoed back whole.
#[test]
fn messages_quote_at_most_eighty_characters_of_a_field() {
    let (s, _, _) = robot();
    let long = "x".repeat(1 << 20);
    let nul = "\0".repeat(1 << 20);
    for csv in [
        format!("{long},shoulder\n0,0\n"),
        format!("{nul}\n"),
        format!("time,{long}\n0,0\n"),
        format!("time,shoulder\n0,{long}\n"),
        format!("time,shoulder,shoulder{long}\n0,0,0\n"),
    ] {
        let m = Trajectory::parse(&csv, &s).unwrap_err().to_string();
        assert!(m.len() < 600, "{} bytes: {}", m.len(), &m[..200]);
        assert!(m.contains("(1048576 bytes)") || m.contains("bytes)"), "{m}");
    }
}

/// Issue 21: a spreadsheet export starts with a UTF-8 byte-order mark; it is skipped,
/// and the header's first field is still `time` (a BOM later in the text is not).
#[test]
fn a_byte_order_mark_before_the_header_is_skipped() {
    let (s, a, _) = robot();
    let t = Trajectory::parse("\u{feff}time,shoulder\n0,0.5\n1,1.5\n", &s).unwrap();
    assert_eq!(t.times(), &[0.0, 1.0]);
    assert_eq!(t.row(1).unwrap(), &[1.5]);
    assert_eq!(t.joints()[0], ("shoulder".to_owned(), a));
    let e = Trajectory::parse("time,shoulder\n\u{feff}0,0.5\n", &s).unwrap_err();
    assert_eq!(at(&e), (2, Some(1)), "{e}");
}
