//! The sample robots whose visuals are COLLADA (UR5, Panda, iCub, Romeo) load their
//! visual meshes, and their world-space bounds agree with yourdfpy's (trimesh) within
//! 1 mm at the same joint configurations (fixtures/robot_bounds.json, made by
//! fixtures/robot_bounds.py).

use std::path::PathBuf;

use armature_kinematics::{self as kinematics, Joint};
use armature_loader::urdf::{self, UrdfOptions};
use armature_scenegraph::glam::Vec3;
use armature_scenegraph::{MeshRef, NodeId, Scene};
use serde_json::Value;

fn samples() -> Option<PathBuf> {
    armature_testdata::shared_dir("urdf-samples")
}

fn fixture() -> Value {
    let text = include_str!("fixtures/robot_bounds.json");
    serde_json::from_str(text).unwrap()
}

/// The exact box around every vertex of every drawn mesh, in world space.
fn world_bounds(scene: &Scene) -> (Vec3, Vec3) {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for (id, MeshRef(m)) in scene.iter::<MeshRef>() {
        let world = scene.world(id).unwrap();
        for p in &scene.assets.meshes[*m].primitives {
            for v in &p.positions {
                let w = world.transform_point3(*v);
                lo = lo.min(w);
                hi = hi.max(w);
            }
        }
    }
    (lo, hi)
}

fn triangles(scene: &Scene) -> usize {
    scene
        .iter::<MeshRef>()
        .flat_map(|(_, MeshRef(m))| &scene.assets.meshes[*m].primitives)
        .map(|p| p.indices.as_ref().map_or(p.positions.len(), Vec::len) / 3)
        .sum()
}

/// Sets the leaders' positions by name (mimic joints follow).
fn pose(scene: &mut Scene, joints: &serde_json::Map<String, Value>) {
    let mut writes: Vec<(NodeId, Vec<f32>)> = Vec::new();
    for (name, v) in joints {
        let node = kinematics::find_joint(scene, name).unwrap_or_else(|| panic!("{name}"));
        if scene.get::<Joint>(node).unwrap().mimic().is_some() {
            continue;
        }
        writes.push((node, vec![v.as_f64().unwrap() as f32]));
    }
    let values: Vec<(NodeId, &[f32])> = writes.iter().map(|(n, v)| (*n, v.as_slice())).collect();
    kinematics::set_joint_positions(scene, &values).unwrap();
    scene.update();
}

#[test]
fn collada_robots_draw_their_visuals_within_a_millimetre_of_yourdfpy() {
    let Some(dir) = samples() else { return };
    let fixture = fixture();
    let mut failures = Vec::new();
    for (name, entry) in fixture["robots"].as_object().unwrap() {
        let path = dir.join(entry["urdf"].as_str().unwrap());
        let mut robot = urdf::load(&path, &UrdfOptions::default()).unwrap();
        // Every visual loads: no fallback to collision geometry, no warning.
        assert!(robot.warnings.is_empty(), "{name}: {:#?}", robot.warnings);
        // The same triangles as trimesh (COLLADA polygons fanned into triangles).
        assert_eq!(
            triangles(&robot.scene),
            entry["visual_faces"].as_u64().unwrap() as usize,
            "{name}"
        );
        for (config, want) in entry["configurations"].as_object().unwrap() {
            // Imported at q = 0 (also where that is outside a limit, as in iCub).
            robot = urdf::load(&path, &UrdfOptions::default()).unwrap();
            pose(&mut robot.scene, want["joints"].as_object().unwrap());
            let (lo, hi) = world_bounds(&robot.scene);
            let f = |k: &str| {
                let a: Vec<f32> = want[k]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap() as f32)
                    .collect();
                Vec3::new(a[0], a[1], a[2])
            };
            let (wlo, whi) = (f("min"), f("max"));
            let err = (lo - wlo).abs().max((hi - whi).abs()).max_element();
            if err >= 1e-3 {
                failures.push(format!(
                    "{name} at {config}: [{lo}, {hi}] vs yourdfpy [{wlo}, {whi}]: {err} m"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Romeo's collision meshes are missing from the samples: with the visuals loaded they
/// are not needed; asked for (a URDF naming only them), each is reported as a missing
/// file — the package resolved — with the flag that names a package folder.
#[test]
fn a_missing_mesh_file_is_reported_as_missing_not_as_a_missing_package() {
    let Some(dir) = samples() else { return };
    let romeo = dir.join("romeo/robots/romeo_description/urdf");
    let text = std::fs::read_to_string(romeo.join("romeo.urdf")).unwrap();
    // Drop the visuals, so the collision fallback tries the missing files.
    let mut stripped = String::new();
    let mut rest = text.as_str();
    while let Some(i) = rest.find("<visual") {
        stripped.push_str(&rest[..i]);
        let end = rest[i..].find("</visual>").unwrap() + i + "</visual>".len();
        // Keep an unloadable visual so the link falls back to its collision geometry.
        stripped.push_str("<visual><geometry><mesh filename=\"x.unknown\"/></geometry></visual>");
        rest = &rest[end..];
    }
    stripped.push_str(rest);
    let robot = urdf::from_str(&stripped, Some(&romeo), &UrdfOptions::default()).unwrap();
    let missing: Vec<&String> = robot
        .warnings
        .iter()
        .filter(|w| w.contains("collision") && w.contains(".dae"))
        .collect();
    assert!(!missing.is_empty(), "{:#?}", robot.warnings);
    for w in &missing {
        assert!(w.contains("does not exist"), "{w}");
        assert!(!w.contains("not found inside the root"), "{w}");
        assert!(w.contains("--package example-robot-data=DIR"), "{w}");
    }
}
