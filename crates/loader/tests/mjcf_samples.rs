//! The MJCF samples of `../shared/mjcf-samples` against MuJoCo's own body poses (MuJoCo
//! 4.2.0, `mj_kinematics`) at every configuration listed, and the generated cases in
//! `tests/data/mjcf_random.json` (more random qpos per sample, from the same MuJoCo):
//! every body's world pose within 1e-5 through the scene (single precision), and within
//! 1e-9 through `MjcfModel::world_poses` (double precision). Joints (order, qpos
//! addresses, ranges, qpos0) and keyframes are compared too.

#![cfg(feature = "mjcf")]

use std::path::Path;

use armature_loader::mjcf::{self, MjcfModel};
use armature_loader::{LoadOptions, Loaded};
use armature_scenegraph::{NodeId, Scene};
use serde_json::Value;

use armature_testdata::mjcf_samples as samples;

fn load(path: &Path) -> Loaded {
    armature_loader::load(path, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The node named `name` among the children of `parent` that is a body node.
fn child_named(scene: &Scene, model: &MjcfModel, parent: NodeId, name: &str) -> NodeId {
    let bodies: Vec<NodeId> = (0..model.bodies().len())
        .filter_map(|i| model.body_node(i))
        .collect();
    let found: Vec<NodeId> = scene
        .children(parent)
        .unwrap()
        .filter(|&c| scene.name(c).unwrap() == Some(name))
        .collect();
    assert!(!found.is_empty(), "no child {name:?}");
    // The body comes before a geom or site of the same name.
    assert!(
        bodies.contains(&found[0]),
        "{name:?}: the first child so named is the body"
    );
    found[0]
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Poses the scene as `args` say (the `armature inspect` arguments of the case).
fn pose(loaded: &mut Loaded, args: &[Value], qpos: &[f64]) {
    let args: Vec<&str> = args.iter().map(|a| a.as_str().unwrap()).collect();
    match args.as_slice() {
        [] => {}
        ["--keyframe", k] => mjcf::set_keyframe(&mut loaded.scene, k).unwrap(),
        ["--qpos", q] => {
            let q: Vec<f64> = serde_json::from_str(q).unwrap();
            assert_eq!(q, qpos);
            mjcf::set_qpos(&mut loaded.scene, &q).unwrap();
        }
        other => panic!("unknown case arguments {other:?}"),
    }
    loaded.scene.update();
}

fn check_case(loaded: &mut Loaded, case: &Value, what: &str) -> usize {
    let qpos = numbers(&case["qpos"]);
    pose(loaded, case["args"].as_array().unwrap(), &qpos);
    let n = compare(loaded, case, what, &qpos);
    // The scene's qpos reads back as set (quaternions normalised).
    let model = mjcf::model(&loaded.scene).unwrap();
    let back = model.qpos(&loaded.scene);
    assert_eq!(back.len(), qpos.len());
    for ji in 0..model.joints().len() {
        let (a, b) = (
            model.joint_position(ji, &back).unwrap(),
            model.joint_position(ji, &qpos).unwrap(),
        );
        let near = a
            .iter()
            .zip(&b)
            .all(|(x, y)| (x - y).abs() <= 1e-6 * y.abs().max(1.0));
        assert!(near, "{what}: joint {ji}: {a:?} vs {b:?}");
    }
    n
}

/// Poses through the joint API: qpos with every Armature joint's values at qpos0 (a
/// free joint below a body, which is none, would take the case's), then each Armature
/// joint — a body's stacked joints included — set by its name to the case's value with
/// `set_joints` (MuJoCo allows values outside a range: those are stored unchecked and
/// written with `apply_joints`); then compares with MuJoCo.
fn check_case_through_joints(loaded: &mut Loaded, case: &Value, what: &str) -> usize {
    use armature_kinematics::{JointId, apply_joints, find_joint_id, set_joints};
    let qpos = numbers(&case["qpos"]);
    let model = mjcf::model(&loaded.scene).unwrap().clone();
    let mut mixed = qpos.clone();
    for &(ji, _) in model.armature_joints() {
        let j = &model.joints()[ji];
        mixed[j.qpos_adr..j.qpos_adr + j.kind.nq()].copy_from_slice(&j.qpos0);
    }
    mjcf::set_qpos(&mut loaded.scene, &mixed).unwrap();
    let names = model.joint_names();
    let values: Vec<(JointId, Vec<f32>)> = model
        .armature_joints()
        .iter()
        .map(|&(ji, id)| {
            // The name finds the same joint id the model lists.
            assert_eq!(find_joint_id(&loaded.scene, &names[ji]), Some(id), "{what}");
            (id, model.joint_position(ji, &qpos).unwrap())
        })
        .collect();
    let writes: Vec<(JointId, &[f32])> = values.iter().map(|(n, v)| (*n, v.as_slice())).collect();
    if set_joints(&mut loaded.scene, &writes).is_err() {
        for (id, v) in &values {
            let j = loaded
                .scene
                .get_mut::<armature_kinematics::Joint>(id.node)
                .unwrap();
            j.set_position_of_unchecked(id.index, v).unwrap();
        }
        apply_joints(&mut loaded.scene).unwrap();
    }
    loaded.scene.update();
    compare(loaded, case, &format!("{what} through the joints"), &qpos)
}

fn compare(loaded: &mut Loaded, case: &Value, what: &str, qpos: &[f64]) -> usize {
    let model = mjcf::model(&loaded.scene).unwrap().clone();
    let exact = model.world_poses(qpos).unwrap();
    let scene = &loaded.scene;
    // The Armature joints (what --joints and the viewer move) agree with the pose.
    for &(ji, id) in model.armature_joints() {
        let joint = scene.get::<armature_kinematics::Joint>(id.node).unwrap();
        let local = scene.local(id.node).unwrap().to_affine();
        assert!(
            joint.local_transform().to_affine().abs_diff_eq(local, 2e-5),
            "{what}: joint {:?}",
            model.joints()[ji].name
        );
    }
    let world_node = model.body_node(0).unwrap();
    assert_eq!(scene.name(world_node).unwrap(), Some("world"));
    let mut nodes = vec![world_node];
    let mut checked = 0;
    for (i, b) in case["bodies"].as_array().unwrap().iter().enumerate() {
        let name = b["name"].as_str().unwrap();
        let expected = numbers(&b["world"]);
        let node = if i == 0 {
            world_node
        } else {
            let parent = b["parent"].as_str().unwrap();
            let pi = model
                .bodies()
                .iter()
                .position(|x| x.name == parent)
                .unwrap();
            child_named(scene, &model, nodes[pi], name)
        };
        assert_eq!(model.bodies()[i].name, name, "{what}: body order");
        nodes.push(node);
        if i == 0 {
            nodes.pop();
        }
        let got = glam::Mat4::from(scene.world(node).unwrap()).to_cols_array();
        let e64 = exact[i].to_cols_array();
        for k in 0..16 {
            let tol = if (12..15).contains(&k) {
                1e-5 * expected[k].abs().max(1.0)
            } else {
                1e-5
            };
            assert!(
                (got[k] as f64 - expected[k]).abs() <= tol,
                "{what}: body {name:?} entry {k}: {} vs MuJoCo's {}",
                got[k],
                expected[k]
            );
            assert!(
                (e64[k] - expected[k]).abs() <= 1e-9 * expected[k].abs().max(1.0),
                "{what}: body {name:?} entry {k} (double precision): {} vs MuJoCo's {}",
                e64[k],
                expected[k]
            );
        }
        checked += 1;
    }
    checked
}

fn check_model(root: &Path, expected: &Value) -> usize {
    let file = root.join(expected["model"].as_str().unwrap());
    let mut loaded = load(&file);
    assert_eq!(loaded.format, armature_loader::Format::Mjcf);
    let model = mjcf::model(&loaded.scene).unwrap().clone();
    let what = file.display().to_string();
    assert_eq!(
        model.nq() as u64,
        expected["nq"].as_u64().unwrap(),
        "{what}: nq"
    );
    assert_eq!(
        model.bodies().len() as u64,
        expected["nbody"].as_u64().unwrap(),
        "{what}"
    );
    let joints = expected["joints"].as_array().unwrap();
    assert_eq!(model.joints().len(), joints.len(), "{what}: joints");
    for (j, e) in model.joints().iter().zip(joints) {
        assert_eq!(j.name.as_deref(), e["name"].as_str(), "{what}");
        assert_eq!(j.kind.name(), e["type"].as_str().unwrap(), "{what}");
        assert_eq!(model.bodies()[j.body].name, e["body"].as_str().unwrap());
        assert_eq!(j.qpos_adr as u64, e["qpos_adr"].as_u64().unwrap());
        let q0 = numbers(&e["qpos0"]);
        assert_eq!(j.qpos0.len(), q0.len());
        for (a, b) in j.qpos0.iter().zip(&q0) {
            assert!(
                (a - b).abs() < 1e-9,
                "{what}: joint {:?} qpos0 {a} vs {b}",
                j.name
            );
        }
        match (&j.range, e["range"].as_array()) {
            (None, None) => {}
            (Some(r), Some(er)) => {
                for (a, b) in r.iter().zip(er) {
                    assert!(
                        (a - b.as_f64().unwrap()).abs() < 1e-9,
                        "{what}: {:?} range",
                        j.name
                    );
                }
            }
            (r, er) => panic!("{what}: joint {:?}: range {r:?} vs {er:?}", j.name),
        }
    }
    let keys = expected["keyframes"].as_array().unwrap();
    assert_eq!(model.keyframes().len(), keys.len(), "{what}: keyframes");
    for (k, e) in model.keyframes().iter().zip(keys) {
        assert_eq!(k.name.as_deref(), e["name"].as_str());
        let q = numbers(&e["qpos"]);
        assert!(
            k.qpos.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9),
            "{what}: key {:?}",
            k.name
        );
    }
    let mut checked = 0;
    for case in expected["cases"].as_array().unwrap() {
        let label = format!("{what} ({})", case["label"].as_str().unwrap());
        checked += check_case(&mut loaded, case, &label);
        check_case_through_joints(&mut loaded, case, &label);
    }
    checked
}

#[test]
fn every_sample_matches_mujoco_at_every_listed_qpos() {
    let Some(root) = samples() else { return };
    let mut files = Vec::new();
    let mut stack = vec![root.join("expected")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "json") {
                files.push(p);
            }
        }
    }
    files.sort();
    assert_eq!(files.len(), 13, "the README lists 13 models");
    let mut bodies = 0;
    for f in &files {
        let expected: Value = serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
        bodies += check_model(&root, &expected);
    }
    assert!(bodies > 400, "{bodies} body poses compared");
    // Every joint is an Armature joint: the joint API moved them all (the Panda's 9,
    // the Go2's free joint and 12 hinges, the humanoid's 22 with its 2-3 hinges per hip,
    // abdomen and foot).
    let panda = load(&root.join("menagerie/franka_emika_panda/scene.xml"));
    let m = mjcf::model(&panda.scene).unwrap();
    assert_eq!(m.armature_joints().len(), 9);
    let humanoid = load(&root.join("dm_control/suite/humanoid.xml"));
    let m = mjcf::model(&humanoid.scene).unwrap();
    assert_eq!(m.armature_joints().len(), m.joints().len());
    assert_eq!(m.joints().len(), 22);
    let stacked = m
        .armature_joints()
        .iter()
        .filter(|(_, id)| id.index > 0)
        .count();
    let extra: usize = m
        .bodies()
        .iter()
        .map(|b| b.joints.len().saturating_sub(1))
        .sum();
    assert_eq!(stacked, extra);
    assert!(stacked >= 9, "{stacked} stacked joints");
}

#[test]
fn generated_random_configurations_match_mujoco() {
    let Some(root) = samples() else { return };
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mjcf_random.json");
    let all: Value = serde_json::from_str(&std::fs::read_to_string(data).unwrap()).unwrap();
    let mut bodies = 0;
    for m in all["models"].as_array().unwrap() {
        let file = root.join(m["model"].as_str().unwrap());
        let mut loaded = load(&file);
        for case in m["cases"].as_array().unwrap() {
            let label = format!("{} ({})", file.display(), case["label"].as_str().unwrap());
            bodies += check_case(&mut loaded, case, &label);
            check_case_through_joints(&mut loaded, case, &label);
        }
    }
    assert!(bodies > 500, "{bodies} body poses compared");
}

/// The humanoid's joints, by name, against its qpos: for random qpos (the free joint
/// anywhere, every hinge within its range), `set_qpos` and setting each joint by its
/// name with `set_joints` (one call per joint, in a shuffled order) give the same world
/// matrix for every node (bodies, geoms and sites) to 1e-5, and the same qpos read back.
mod qpos_and_joints_by_name {
    use super::*;
    use armature_kinematics::{find_joint_id, set_joints};
    use proptest::prelude::*;

    fn humanoid() -> Option<Loaded> {
        let root = samples()?;
        Some(load(&root.join("dm_control/suite/humanoid.xml")))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        #[test]
        fn give_identical_poses(
            unit in prop::collection::vec(0.0f64..1.0, 22),
            pos in prop::array::uniform3(-2.0f64..2.0),
            quat in prop::array::uniform4(-1.0f64..1.0),
            shuffle in any::<u64>(),
        ) {
            let Some(mut by_qpos) = humanoid() else { return Ok(()) };
            let mut by_name = humanoid().unwrap();
            let model = mjcf::model(&by_qpos.scene).unwrap().clone();
            prop_assume!(quat.iter().map(|v| v * v).sum::<f64>() > 1e-3);
            let mut qpos = model.qpos0().to_vec();
            for (ji, j) in model.joints().iter().enumerate() {
                let a = j.qpos_adr;
                match j.kind {
                    mjcf::JointType::Free => {
                        qpos[a..a + 3].copy_from_slice(&pos);
                        qpos[a + 3..a + 7].copy_from_slice(&quat);
                    }
                    _ => {
                        let [lo, hi] = j.range.unwrap_or([-3.0, 3.0]);
                        qpos[a] = lo + (hi - lo) * unit[ji];
                    }
                }
            }
            mjcf::set_qpos(&mut by_qpos.scene, &qpos).unwrap();
            by_qpos.scene.update();
            let names = model.joint_names();
            let mut order: Vec<usize> = (0..names.len()).collect();
            let mut s = shuffle;
            for i in (1..order.len()).rev() {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                order.swap(i, (s >> 33) as usize % (i + 1));
            }
            for ji in order {
                let id = find_joint_id(&by_name.scene, &names[ji]).unwrap();
                let value = model.joint_position(ji, &qpos).unwrap();
                set_joints(&mut by_name.scene, &[(id, &value)]).unwrap();
            }
            by_name.scene.update();
            let (a, b) = (&by_qpos.scene, &by_name.scene);
            for (na, nb) in a.iter_pre_order().zip(b.iter_pre_order()) {
                let (wa, wb) = (a.world(na).unwrap(), b.world(nb).unwrap());
                prop_assert!(wa.abs_diff_eq(wb, 1e-5), "{:?}: {:?} vs {:?}", a.name(na), wa, wb);
            }
            // The qpos read back: the same joint positions (quaternions normalised).
            let (qa, qb) = (mjcf::model(a).unwrap().qpos(a), mjcf::model(b).unwrap().qpos(b));
            for (ji, name) in names.iter().enumerate() {
                let (x, y) = (model.joint_position(ji, &qa).unwrap(), model.joint_position(ji, &qb).unwrap());
                let near = x.iter().zip(&y).all(|(u, v)| (u - v).abs() < 1e-6);
                prop_assert!(near, "joint {}: {:?} vs {:?}", name, x, y);
            }
        }
    }
}
