//! Fuzz target: any text parsed as a CSV joint trajectory (for a robot with revolute,
//! continuous, prismatic and mimic joints) must give `Ok` or a typed one-line error,
//! never a panic; a trajectory that parses makes a clip of both interpolations.
#![no_main]

use std::sync::OnceLock;

use armature_animation::{Trajectory, TrajectoryInterpolation};
use armature_kinematics::Joint;
use armature_scenegraph::{Scene, Transform};
use glam::Vec3;
use libfuzzer_sys::fuzz_target;

fn robot() -> &'static Scene {
    static ROBOT: OnceLock<Scene> = OnceLock::new();
    ROBOT.get_or_init(|| {
        let mut scene = Scene::new();
        let shoulder = scene.spawn(None, Transform::IDENTITY).unwrap();
        let joint = Joint::revolute("shoulder", Vec3::Z, -2.0, 2.0).unwrap();
        scene.insert(shoulder, joint).unwrap();
        let joints = [
            Joint::continuous("wrist", Vec3::X).unwrap(),
            Joint::prismatic("slide", Vec3::Y, 0.0, 0.5).unwrap(),
            Joint::revolute("finger", Vec3::Z, -1.0, 1.0)
                .unwrap()
                .with_mimic(shoulder, 0.5, 0.0)
                .unwrap(),
            Joint::floating("base"),
        ];
        let mut parent = shoulder;
        for joint in joints {
            let node = scene.spawn(Some(parent), Transform::IDENTITY).unwrap();
            scene.insert(node, joint).unwrap();
            parent = node;
        }
        scene
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match Trajectory::parse(text, robot()) {
        Ok(t) => {
            for i in [TrajectoryInterpolation::Linear, TrajectoryInterpolation::Cubic] {
                let _ = t.to_clip("fuzz", i);
            }
        }
        Err(e) => {
            let message = e.to_string();
            assert!(!message.contains('\n'), "a multi-line error: {message}");
            assert!(message.len() < 1024, "a long error: {} bytes", message.len());
        }
    }
});
