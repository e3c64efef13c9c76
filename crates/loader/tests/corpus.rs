//! Every asset of the reference corpus `../shared/gltf-samples` loads, and its world and
//! normal matrices, determinants, node order, parents, depths and mesh/skin/camera
//! indices match the independently computed float64 values in `expected/` (see its
//! README) to 1e-5 relative.

use std::path::{Path, PathBuf};

use armature_loader::{LoadOptions, Loaded, load};
use armature_math::normal_matrix;
use serde_json::Value;

fn expected_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            expected_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "json") {
            out.push(p);
        }
    }
}

/// `|a − e| ≤ 1e-5 · max(1, max |e|)` element-wise.
fn close(actual: &[f32], expected: &Value, what: &str) -> Result<(), String> {
    let e: Vec<f64> = expected
        .as_array()
        .ok_or(format!("{what}: not an array"))?
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    if e.len() != actual.len() {
        return Err(format!(
            "{what}: {} values, expected {}",
            actual.len(),
            e.len()
        ));
    }
    let scale = e.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (i, (a, e)) in actual.iter().zip(&e).enumerate() {
        if (*a as f64 - e).abs() > 1e-5 * scale {
            return Err(format!("{what}[{i}] = {a}, expected {e} (scale {scale})"));
        }
    }
    Ok(())
}

fn opt_index(v: &Value) -> Option<usize> {
    v.as_u64().map(|x| x as usize)
}

/// Compares a load with one expected JSON; returns the mismatches.
fn compare(loaded: &Loaded, exp: &Value) -> Vec<String> {
    let mut errs = Vec::new();
    let scene = &loaded.scene;
    if loaded.scene_index != opt_index(&exp["scene"]) {
        errs.push(format!(
            "scene {:?}, expected {}",
            loaded.scene_index, exp["scene"]
        ));
    }
    if loaded.nodes.source_len() as u64 != exp["node_count"].as_u64().unwrap() {
        errs.push(format!(
            "node_count {}, expected {}",
            loaded.nodes.source_len(),
            exp["node_count"]
        ));
    }
    if loaded.scenes.len() as u64 != exp["scene_count"].as_u64().unwrap() {
        errs.push(format!(
            "scene_count {}, expected {}",
            loaded.scenes.len(),
            exp["scene_count"]
        ));
    }
    let order: Vec<_> = scene.iter_pre_order().collect();
    let nodes = exp["nodes"].as_array().unwrap();
    if order.len() != nodes.len() {
        errs.push(format!(
            "{} nodes loaded, expected {}",
            order.len(),
            nodes.len()
        ));
        return errs;
    }
    for (&id, en) in order.iter().zip(nodes) {
        let src = loaded
            .nodes
            .source(id)
            .expect("every loaded node has a source");
        let idx = en["index"].as_u64().unwrap() as usize;
        let tag = format!("node {idx}");
        if src.index != idx {
            errs.push(format!(
                "pre-order: found node {} where node {idx} was expected",
                src.index
            ));
            continue;
        }
        if loaded.nodes.node(idx) != Some(id) {
            errs.push(format!("{tag}: the index → NodeId map disagrees"));
        }
        if scene.name(id).unwrap() != en["name"].as_str() {
            errs.push(format!(
                "{tag}: name {:?}, expected {}",
                scene.name(id).unwrap(),
                en["name"]
            ));
        }
        let parent = scene
            .parent(id)
            .unwrap()
            .map(|p| loaded.nodes.index_of(p).unwrap());
        if parent != opt_index(&en["parent"]) || src.parent != parent {
            errs.push(format!(
                "{tag}: parent {parent:?}, expected {}",
                en["parent"]
            ));
        }
        if scene.depth(id).unwrap() as u64 != en["depth"].as_u64().unwrap() {
            errs.push(format!(
                "{tag}: depth {}, expected {}",
                scene.depth(id).unwrap(),
                en["depth"]
            ));
        }
        for (field, got) in [
            ("mesh", src.mesh),
            ("skin", src.skin),
            ("camera", src.camera),
        ] {
            if got != opt_index(&en[field]) {
                errs.push(format!("{tag}: {field} {got:?}, expected {}", en[field]));
            }
        }
        if let Some(m) = src.mesh {
            let r = scene
                .get::<armature_scenegraph::MeshRef>(id)
                .expect("mesh node has a MeshRef");
            if r.0 != loaded.meshes[m] {
                errs.push(format!("{tag}: MeshRef is not mesh {m}'s asset"));
            }
        }
        let local = scene.local(id).unwrap().to_mat4().to_cols_array();
        if let Err(e) = close(&local, &en["local"], &format!("{tag} local")) {
            errs.push(e);
        }
        let world = scene.world(id).unwrap();
        if let Err(e) = close(
            &glam::Mat4::from(world).to_cols_array(),
            &en["world"],
            &format!("{tag} world"),
        ) {
            errs.push(e);
        }
        let nm = normal_matrix(world.matrix3);
        match (&en["normal"], nm.singular) {
            (Value::Null, true) => {}
            (Value::Null, false) => errs.push(format!(
                "{tag}: normal matrix found, expected singular (null)"
            )),
            (_, true) => errs.push(format!(
                "{tag}: world matrix judged singular, expected a normal matrix"
            )),
            (n, false) => {
                if let Err(e) = close(&nm.matrix.to_cols_array(), n, &format!("{tag} normal")) {
                    errs.push(e);
                }
            }
        }
        let det = en["world_det"].as_f64().unwrap();
        if (nm.determinant < 0.0) != (det < 0.0)
            || (nm.determinant as f64 - det).abs() > 1e-5 * det.abs().max(1.0)
        {
            errs.push(format!(
                "{tag}: world_det {}, expected {det}",
                nm.determinant
            ));
        }
        if scene.is_mirrored(id).unwrap() != (det < 0.0) {
            errs.push(format!("{tag}: is_mirrored disagrees with world_det {det}"));
        }
    }
    errs
}

#[test]
fn every_corpus_asset_matches_its_reference_matrices() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let mut files = Vec::new();
    expected_files(&root.join("expected"), &mut files);
    assert_eq!(
        files.len(),
        84,
        "the corpus README promises 84 assets with expected JSON"
    );
    let mut failures = Vec::new();
    for exp_path in &files {
        let rel = exp_path.strip_prefix(root.join("expected")).unwrap();
        let asset = root.join(rel.to_str().unwrap().trim_end_matches(".json"));
        let exp: Value = serde_json::from_str(&std::fs::read_to_string(exp_path).unwrap()).unwrap();
        assert_eq!(
            exp["file"].as_str(),
            asset.file_name().and_then(|f| f.to_str())
        );
        match load(&asset, &LoadOptions::default()) {
            Ok(loaded) => {
                for e in compare(&loaded, &exp) {
                    failures.push(format!("{}: {e}", rel.display()));
                }
            }
            Err(e) => failures.push(format!("{}: load failed: {e}", rel.display())),
        }
    }
    assert!(
        failures.is_empty(),
        "{} problems:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
