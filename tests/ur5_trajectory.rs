//! A UR5 trajectory (../shared/urdf-samples) played at its sample times poses every link
//! as `armature inspect --joints` does with that sample's row: the CSV is parsed for the
//! loaded robot, made a clip (linear and cubic), played by the animation player at each
//! sample time, and every link's world matrix compared with the CLI's, within 1e-5.
#![cfg(feature = "cli")]

use std::path::{Path, PathBuf};

use armature_animation::{LayerId, LoopMode, Player, Trajectory, TrajectoryInterpolation};
use armature_kinematics::Joint;
use armature_loader::{LoadOptions, Loaded};
use armature_testdata::armature_cli;
use glam::Mat4;
use serde_json::Value;

const JOINTS: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

/// Five samples at uneven times, every value inside UR5's ±2π limits (the last rows
/// beyond ±π, so that they are not folded into the principal range anywhere).
const ROWS: [(f32, [f32; 6]); 5] = [
    (0.0, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
    (0.4, [0.5, -1.2, 1.1, -0.3, 0.9, -2.0]),
    (1.0, [-1.3, -0.4, 2.4, 1.6, -0.7, 3.0]),
    (1.75, [2.9, -2.2, -1.0, -2.6, 1.9, -4.5]),
    (2.5, [-3.6, 1.3, 0.25, 4.1, -5.2, 6.0]),
];

fn ur5() -> Option<PathBuf> {
    let root = armature_testdata::shared_dir("urdf-samples")?;
    Some(root.join("ur5/robots/ur_description/urdf/ur5_robot.urdf"))
}

fn csv() -> String {
    let mut text = format!("time,{}\n", JOINTS.join(","));
    for (t, row) in ROWS {
        let values: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        text.push_str(&format!("{t},{}\n", values.join(",")));
    }
    text
}

/// `armature inspect ur5 --json --joints {row}`: every node's name and world matrix.
fn inspect(urdf: &Path, row: &[f32; 6]) -> Vec<(String, [f64; 16])> {
    let joints: serde_json::Map<String, Value> = JOINTS
        .iter()
        .zip(row)
        .map(|(j, v)| (j.to_string(), Value::from(*v as f64)))
        .collect();
    let joints = Value::Object(joints).to_string();
    let json = armature_cli!().json([
        "inspect",
        urdf.to_str().unwrap(),
        "--json",
        "--joints",
        &joints,
    ]);
    json["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| {
            let w: Vec<f64> = n["world"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            (
                n["name"].as_str().unwrap().to_owned(),
                w.try_into().unwrap(),
            )
        })
        .collect()
}

/// Poses `loaded` by `player`'s `layer` at `t`; every node's name and world matrix.
fn played(loaded: &mut Loaded, player: &mut Player, layer: LayerId, t: f32) -> Vec<(String, Mat4)> {
    player.seek(layer, t).unwrap();
    player.evaluate();
    player.apply(&mut loaded.scene).unwrap();
    loaded.scene.update();
    let s = &loaded.scene;
    s.iter_pre_order()
        .map(|id| {
            let name = s.name(id).unwrap().unwrap_or_default().to_owned();
            (name, Mat4::from(s.world(id).unwrap()))
        })
        .collect()
}

#[test]
fn a_ur5_trajectory_at_its_sample_times_poses_the_links_as_inspect_joints_does() {
    let Some(urdf) = ur5() else {
        return;
    };
    let mut loaded = armature_loader::load(&urdf, &LoadOptions::default()).unwrap();
    let trajectory = Trajectory::parse(&csv(), &loaded.scene).unwrap();
    assert_eq!(trajectory.times(), ROWS.map(|r| r.0));
    let expected: Vec<_> = ROWS.iter().map(|(_, row)| inspect(&urdf, row)).collect();
    for interpolation in [
        TrajectoryInterpolation::Linear,
        TrajectoryInterpolation::Cubic,
    ] {
        let clip = trajectory.to_clip("run", interpolation).unwrap();
        assert_eq!(clip.duration(), 2.5);
        assert_eq!(clip.channels().len(), 6);
        let mut player = Player::new(&loaded.scene, vec![clip]).unwrap();
        let layer = player.add_layer(0).unwrap();
        player.set_loop_mode(layer, LoopMode::Once).unwrap();
        for ((t, row), cli) in ROWS.iter().zip(&expected) {
            let ours = played(&mut loaded, &mut player, layer, *t);
            // The joints themselves hold the row.
            for (name, q) in JOINTS.iter().zip(row) {
                let (_, joint) = loaded
                    .scene
                    .iter::<Joint>()
                    .find(|(_, j)| j.name() == *name)
                    .unwrap();
                assert!((joint.position()[0] - q).abs() < 1e-6, "{name} at {t}");
            }
            // Every link, in the same depth-first order, within 1e-5.
            assert_eq!(ours.len(), cli.len());
            assert!(ours.len() >= 11, "{}", ours.len());
            for ((name, m), (cli_name, w)) in ours.iter().zip(cli) {
                assert_eq!(name, cli_name);
                for (a, b) in m.to_cols_array().iter().zip(w) {
                    assert!(
                        (*a as f64 - b).abs() < 1e-5,
                        "{interpolation:?}, t {t}, link {name}: {m} vs {w:?}"
                    );
                }
            }
        }
    }
}
