//! glTF animations as clips, checked on the reference corpus `../shared/gltf-samples`
//! (Asset-Generator `Animation_Node*`, `Animation_NodeMisc*`, `Animation_Skin*`,
//! AnimatedMorphCube, SimpleMorph): every channel sampled at its keys, between keys,
//! before the first and after the last key, against values computed here in f64 from the
//! raw keyframes (read straight from the JSON and `.bin`, not through the loader) with
//! the glTF specification's formulas: lerp, slerp (Appendix C), the cubic Hermite spline.
//! Then the same through the player on the loaded scene (locals with rest values for the
//! parts a clip does not animate). Hand-made files check normalized integer outputs,
//! skipped samplers and channels on nodes that are not loaded.

use std::path::{Path, PathBuf};

use armature_animation::{Cursor, LoopMode, Player, Property};
use armature_loader::{LoadOptions, Loaded, load, load_bytes};
use glam::{Mat4, Quat, Vec3};
use serde_json::Value;

/// One channel's raw keyframes, read independently of the loader.
struct RawChannel {
    node: usize,
    path: String,
    interpolation: String,
    times: Vec<f64>,
    /// Flat values (with tangents for CUBICSPLINE).
    values: Vec<f64>,
    width: usize,
}

/// Reads float accessor `index` of `doc` (buffers from files beside `dir`).
fn read_floats(doc: &Value, dir: &Path, index: usize) -> Vec<f64> {
    let acc = &doc["accessors"][index];
    assert_eq!(
        acc["componentType"], 5126,
        "the corpus samples store floats"
    );
    let comps = match acc["type"].as_str().unwrap() {
        "SCALAR" => 1,
        "VEC3" => 3,
        "VEC4" => 4,
        other => panic!("{other}"),
    };
    let count = acc["count"].as_u64().unwrap() as usize;
    let view = &doc["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
    let buffer = &doc["buffers"][view["buffer"].as_u64().unwrap() as usize];
    let bytes = std::fs::read(dir.join(buffer["uri"].as_str().unwrap())).unwrap();
    let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
        + acc["byteOffset"].as_u64().unwrap_or(0) as usize;
    let stride = view["byteStride"].as_u64().unwrap_or(4 * comps as u64) as usize;
    let mut out = Vec::with_capacity(count * comps);
    for e in 0..count {
        for c in 0..comps {
            let at = start + e * stride + 4 * c;
            out.push(f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as f64);
        }
    }
    out
}

/// Every channel of animation `a`.
fn raw_channels(doc: &Value, dir: &Path, a: usize) -> Vec<RawChannel> {
    let anim = &doc["animations"][a];
    anim["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|ch| {
            let s = &anim["samplers"][ch["sampler"].as_u64().unwrap() as usize];
            let node = ch["target"]["node"].as_u64().unwrap() as usize;
            let path = ch["target"]["path"].as_str().unwrap().to_owned();
            let times = read_floats(doc, dir, s["input"].as_u64().unwrap() as usize);
            let values = read_floats(doc, dir, s["output"].as_u64().unwrap() as usize);
            let interpolation = s["interpolation"].as_str().unwrap_or("LINEAR").to_owned();
            let per_key = if interpolation == "CUBICSPLINE" { 3 } else { 1 };
            let width = values.len() / (times.len() * per_key);
            RawChannel {
                node,
                path,
                interpolation,
                times,
                values,
                width,
            }
        })
        .collect()
}

fn normalize(v: &[f64]) -> Vec<f64> {
    let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    v.iter().map(|x| x / n).collect()
}

/// Slerp along the shorter arc, the specification's Appendix C, in f64.
fn slerp(a: &[f64], b: &[f64], s: f64) -> Vec<f64> {
    let (a, b) = (normalize(a), normalize(b));
    let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
    let sign = if dot < 0.0 { -1.0 } else { 1.0 };
    let theta = dot.abs().min(1.0).acos();
    if theta < 1e-9 {
        return a.clone();
    }
    let (wa, wb) = (
        ((1.0 - s) * theta).sin() / theta.sin(),
        sign * (s * theta).sin() / theta.sin(),
    );
    a.iter().zip(&b).map(|(x, y)| wa * x + wb * y).collect()
}

impl RawChannel {
    fn rotation(&self) -> bool {
        self.path == "rotation"
    }

    /// The value of key `k` (`part`: 0 in-tangent, 1 value, 2 out-tangent for cubic).
    fn part(&self, k: usize, part: usize) -> &[f64] {
        let w = self.width;
        let start = if self.interpolation == "CUBICSPLINE" {
            (3 * k + part) * w
        } else {
            k * w
        };
        &self.values[start..start + w]
    }

    fn key(&self, k: usize) -> Vec<f64> {
        let v = self.part(k, 1).to_vec();
        if self.rotation() { normalize(&v) } else { v }
    }

    /// The specification's value at time `t`.
    fn expected(&self, t: f64) -> Vec<f64> {
        let n = self.times.len();
        if t <= self.times[0] {
            return self.key(0);
        }
        if t >= self.times[n - 1] {
            return self.key(n - 1);
        }
        let k = self.times.iter().rposition(|&x| x <= t).unwrap();
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let (dt, s) = (t1 - t0, (t - t0) / (t1 - t0));
        match self.interpolation.as_str() {
            "STEP" => self.key(k),
            "LINEAR" if self.rotation() => slerp(&self.key(k), &self.key(k + 1), s),
            "LINEAR" => {
                let (a, b) = (self.key(k), self.key(k + 1));
                a.iter().zip(&b).map(|(x, y)| x + s * (y - x)).collect()
            }
            "CUBICSPLINE" => {
                let (s2, s3) = (s * s, s * s * s);
                let (vk, bk) = (self.part(k, 1), self.part(k, 2));
                let (ak1, vk1) = (self.part(k + 1, 0), self.part(k + 1, 1));
                let p: Vec<f64> = (0..self.width)
                    .map(|i| {
                        (2.0 * s3 - 3.0 * s2 + 1.0) * vk[i]
                            + dt * (s3 - 2.0 * s2 + s) * bk[i]
                            + (-2.0 * s3 + 3.0 * s2) * vk1[i]
                            + dt * (s3 - s2) * ak1[i]
                    })
                    .collect();
                if self.rotation() { normalize(&p) } else { p }
            }
            other => panic!("{other}"),
        }
    }

    /// Times to check: every key, 1/4 and 1/2 between keys, before the first, after the
    /// last.
    fn probe_times(&self) -> Vec<f64> {
        let mut out = vec![
            self.times[0] - 0.45,
            -1.0,
            self.times[self.times.len() - 1] + 0.7,
        ];
        for (k, &t) in self.times.iter().enumerate() {
            out.push(t);
            if let Some(&next) = self.times.get(k + 1) {
                out.push(t + 0.25 * (next - t));
                out.push(t + 0.5 * (next - t));
            }
        }
        out
    }
}

fn property(path: &str) -> Property {
    match path {
        "translation" => Property::Translation,
        "rotation" => Property::Rotation,
        "scale" => Property::Scale,
        "weights" => Property::Weights,
        other => panic!("{other}"),
    }
}

fn close(got: &[f32], want: &[f64], tol: f64) -> bool {
    got.len() == want.len()
        && got
            .iter()
            .zip(want)
            .all(|(g, w)| (*g as f64 - w).abs() <= tol * w.abs().max(1.0))
}

fn sample_files() -> Option<Vec<PathBuf>> {
    let root = armature_testdata::shared_dir("gltf-samples")?;
    let mut files = Vec::new();
    for folder in ["Animation_Node", "Animation_NodeMisc", "Animation_Skin"] {
        let dir = root.join("glTF-Asset-Generator").join(folder);
        let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "gltf"))
            .collect();
        v.sort();
        files.extend(v);
    }
    files.push(root.join("glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf"));
    files.push(root.join("glTF-Sample-Models/SimpleMorph/glTF/SimpleMorph.gltf"));
    Some(files)
}

fn doc_of(file: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(file).unwrap()).unwrap()
}

#[test]
fn every_channel_samples_as_the_specification_says() {
    let Some(files) = sample_files() else {
        return;
    };
    assert_eq!(files.len(), 6 + 8 + 10 + 2);
    let mut checked = 0;
    for file in &files {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let doc = doc_of(file);
        let loaded = load(file, &LoadOptions::default()).unwrap();
        let anims = doc["animations"].as_array().map_or(0, Vec::len);
        assert_eq!(loaded.animations.len(), anims, "{name}");
        for a in 0..anims {
            let clip = &loaded.animations[a];
            let raw = raw_channels(&doc, file.parent().unwrap(), a);
            let loaded_raw: Vec<&RawChannel> = raw
                .iter()
                .filter(|r| loaded.nodes.node(r.node).is_some())
                .collect();
            assert_eq!(
                clip.channels().len(),
                loaded_raw.len(),
                "{name} animation {a}"
            );
            // glTF's duration: over every sampler, loaded target or not.
            let duration = raw
                .iter()
                .map(|r| *r.times.last().unwrap())
                .fold(0.0, f64::max);
            assert!((clip.duration() as f64 - duration).abs() < 1e-6, "{name}");
            for r in loaded_raw {
                let node = loaded.nodes.node(r.node).unwrap();
                let ch = clip
                    .channels()
                    .iter()
                    .find(|c| c.target() == node && c.property() == property(&r.path))
                    .unwrap_or_else(|| panic!("{name}: no channel for node {}", r.node));
                let mut out = vec![0.0; r.width];
                let mut cursor = Cursor::default();
                for t in r.probe_times() {
                    ch.sampler()
                        .sample(t as f32, &mut cursor, &mut out)
                        .unwrap();
                    let want = r.expected(t);
                    assert!(
                        close(&out, &want, 2e-6),
                        "{name} animation {a} node {} {} at t = {t}: {out:?}, expected {want:?}",
                        r.node,
                        r.path
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 300, "{checked}");
}

/// The node's rest TRS from the file (the corpus animates TRS nodes only).
fn rest_trs(doc: &Value, node: usize) -> (Vec3, Quat, Vec3) {
    let n = &doc["nodes"][node];
    let v = |k: &str, d: &[f32]| -> Vec<f32> {
        n[k].as_array().map_or(d.to_vec(), |a| {
            a.iter().map(|x| x.as_f64().unwrap() as f32).collect()
        })
    };
    (
        Vec3::from_slice(&v("translation", &[0.0; 3])),
        Quat::from_slice(&v("rotation", &[0.0, 0.0, 0.0, 1.0])),
        Vec3::from_slice(&v("scale", &[1.0; 3])),
    )
}

fn pose(loaded: &mut Loaded, clip: usize, t: f32) -> Player {
    let mut player = Player::new(&loaded.scene, vec![loaded.animations[clip].clone()]).unwrap();
    let layer = player.add_layer(0).unwrap();
    player.set_loop_mode(layer, LoopMode::Once).unwrap();
    player.seek(layer, t).unwrap();
    player.evaluate();
    player.apply(&mut loaded.scene).unwrap();
    loaded.scene.update();
    player
}

#[test]
fn the_player_poses_loaded_nodes_with_rest_values_for_the_rest() {
    let Some(files) = sample_files() else {
        return;
    };
    for file in &files {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let doc = doc_of(file);
        let dir = file.parent().unwrap();
        let clips = load(file, &LoadOptions::default())
            .unwrap()
            .animations
            .len();
        for a in 0..clips {
            // A fresh load per clip: the rest values are the file's, not another clip's pose.
            let mut loaded = load(file, &LoadOptions::default()).unwrap();
            let raw = raw_channels(&doc, dir, a);
            let duration = loaded.animations[a].duration() as f64;
            for t in [-0.45, 0.3 * duration, 0.62 * duration, duration + 1.0] {
                let player = pose(&mut loaded, a, t as f32);
                let nodes: std::collections::BTreeSet<usize> = raw
                    .iter()
                    .filter(|r| loaded.nodes.node(r.node).is_some())
                    .map(|r| r.node)
                    .collect();
                for n in nodes {
                    let id = loaded.nodes.node(n).unwrap();
                    let (mut tr, mut rot, mut sc) = rest_trs(&doc, n);
                    for r in raw.iter().filter(|r| r.node == n) {
                        let v: Vec<f32> = r.expected(t).iter().map(|&x| x as f32).collect();
                        match r.path.as_str() {
                            "translation" => tr = Vec3::from_slice(&v),
                            "rotation" => rot = Quat::from_slice(&v),
                            "scale" => sc = Vec3::from_slice(&v),
                            _ => assert!(
                                close(player.weights(id).unwrap(), &r.expected(t), 2e-6),
                                "{name}: weights at {t}"
                            ),
                        }
                    }
                    let want = Mat4::from_scale_rotation_translation(sc, rot, tr);
                    let got = loaded.scene.local(id).unwrap().to_mat4();
                    assert!(
                        got.abs_diff_eq(want, 1e-5),
                        "{name} animation {a} node {n} at t = {t}: {got:?} vs {want:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn joints_outside_the_loaded_scene_use_their_own_parent_chain() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    // Skin_03's joints 1 and 2 are in no scene.
    let file = root.join("glTF-Asset-Generator/Animation_Skin/Animation_Skin_03.gltf");
    let loaded = load(&file, &LoadOptions::default()).unwrap();
    assert!(loaded.nodes.node(1).is_none() && loaded.nodes.node(2).is_none());
    // Their joint matrices come from the file's rest pose of their own parent chain.
    let doc = doc_of(&file);
    let skin = &loaded.skins[0];
    let m = skin.joint_matrices(&loaded.scene).unwrap();
    let (t1, r1, s1) = rest_trs(&doc, 1);
    let (t2, r2, s2) = rest_trs(&doc, 2);
    let world2 = Mat4::from_scale_rotation_translation(s1, r1, t1)
        * Mat4::from_scale_rotation_translation(s2, r2, t2);
    assert!(
        m[1].abs_diff_eq(world2 * skin.inverse_bind_matrices[1], 1e-6),
        "{:?}",
        m[1]
    );
}

/// A one-triangle glTF with two morph targets, a data-URI buffer holding `bin`, and the
/// given accessors, buffer views and animations.
fn handmade(bin: &[u8], views: &str, accessors: &str, animations: &str) -> Vec<u8> {
    use base64::Engine;
    let b64 = base64::engine::general_purpose::STANDARD.encode(bin);
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0,1]}}],
        "nodes":[{{"mesh":0}},{{"name":"plain"}},{{"name":"unloaded"}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"targets":[{{"POSITION":1}},{{"POSITION":2}}]}}]}}],
        "buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{b64}"}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":36}},{{"buffer":0,"byteOffset":72,"byteLength":36}},{views}],
        "accessors":[
          {{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
          {{"bufferView":1,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[0,0,1]}},
          {{"bufferView":2,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[0,0,1]}},
          {accessors}],
        "animations":[{animations}]}}"#,
        bin.len()
    )
    .into_bytes()
}

/// Triangle positions and two targets (108 bytes), then `extra`.
fn triangle_bin(extra: &[u8]) -> Vec<u8> {
    let mut bin: Vec<u8> = [
        [0f32, 0., 0., 1., 0., 0., 0., 1., 0.],
        [0f32, 0., 1., 0., 0., 0., 0., 0., 0.],
        [0f32, 0., 0., 0., 0., 1., 0., 0., 0.],
    ]
    .iter()
    .flatten()
    .flat_map(|f| f.to_le_bytes())
    .collect();
    bin.extend_from_slice(extra);
    bin
}

#[test]
fn normalized_integer_outputs_decode_as_the_specification_says() {
    // 108: times [0, 1]; 116: int8 rotations; 124: uint8, 128: int16, 132: uint16,
    // 136: int8 weights (one key of two weights each).
    let mut extra: Vec<u8> = [0f32, 1.0].iter().flat_map(|f| f.to_le_bytes()).collect();
    extra.extend([-128i8, 127, 0, 0, 0, 0, 0, 127].map(|b| b as u8));
    extra.extend([255u8, 51, 0, 0]);
    extra.extend([-32768i16, 16384].iter().flat_map(|v| v.to_le_bytes()));
    extra.extend([65535u16, 13107].iter().flat_map(|v| v.to_le_bytes()));
    extra.extend([-128i8, 64, 0, 0].map(|b| b as u8));
    let bin = triangle_bin(&extra);
    let view =
        |off: usize, len: usize| format!(r#"{{"buffer":0,"byteOffset":{off},"byteLength":{len}}}"#);
    let views = [
        view(108, 8),
        view(116, 8),
        view(124, 2),
        view(128, 4),
        view(132, 4),
        view(136, 2),
    ]
    .join(",");
    // Accessors 3.. : times (2 keys), times (1 key), rotations, 4 weight outputs.
    let accessors = r#"
        {"bufferView":3,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[1]},
        {"bufferView":3,"componentType":5126,"count":1,"type":"SCALAR","min":[0],"max":[0]},
        {"bufferView":4,"componentType":5120,"normalized":true,"count":2,"type":"VEC4"},
        {"bufferView":5,"componentType":5121,"normalized":true,"count":2,"type":"SCALAR"},
        {"bufferView":6,"componentType":5122,"normalized":true,"count":2,"type":"SCALAR"},
        {"bufferView":7,"componentType":5123,"normalized":true,"count":2,"type":"SCALAR"},
        {"bufferView":8,"componentType":5120,"normalized":true,"count":2,"type":"SCALAR"}"#;
    let weights_anim = |output: usize| {
        format!(
            r#"{{"channels":[{{"sampler":0,"target":{{"node":0,"path":"weights"}}}}],"samplers":[{{"input":4,"output":{output}}}]}}"#
        )
    };
    let animations = [
        r#"{"name":"turn","channels":[{"sampler":0,"target":{"node":1,"path":"rotation"}}],"samplers":[{"input":3,"output":5}]}"#.to_owned(),
        weights_anim(6),
        weights_anim(7),
        weights_anim(8),
        weights_anim(9),
    ]
    .join(",");
    let file = handmade(&bin, &views, accessors, &animations);
    let loaded = load_bytes(&file, &LoadOptions::default()).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    // int8: max(c / 127, −1): (−128, 127, 0, 0) → (−1, 1, 0, 0), normalised as a key.
    let rot = loaded.animations[0].channels()[0].sampler();
    let h = std::f32::consts::FRAC_1_SQRT_2;
    assert!(close(
        rot.key_value(0).unwrap(),
        &[-h as f64, h as f64, 0.0, 0.0],
        1e-6
    ));
    assert_eq!(rot.key_value(1).unwrap(), [0.0, 0.0, 0.0, 1.0]);
    let weights = |a: usize| {
        loaded.animations[a].channels()[0]
            .sampler()
            .values()
            .to_vec()
    };
    assert_eq!(weights(1), [1.0, 51.0 / 255.0]); // uint8: c / 255
    assert_eq!(weights(2), [-1.0, 16384.0 / 32767.0]); // int16: max(c / 32767, −1)
    assert_eq!(weights(3), [1.0, 13107.0 / 65535.0]); // uint16: c / 65535
    assert_eq!(weights(4), [-1.0, 64.0 / 127.0]); // int8: max(c / 127, −1)
}

#[test]
fn bad_samplers_are_skipped_with_a_warning_and_the_file_loads() {
    // 108: times [0, 1]; 116: times [1, 0.5] (decreasing); 124: three translations;
    // 160: times [0, 2.5].
    let mut extra: Vec<u8> = [0f32, 1.0, 1.0, 0.5]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    extra.extend(
        [1f32, 2., 3., 4., 5., 6., 7., 8., 9., 0., 2.5]
            .iter()
            .flat_map(|f| f.to_le_bytes()),
    );
    let bin = triangle_bin(&extra);
    let views = r#"{"buffer":0,"byteOffset":108,"byteLength":8},{"buffer":0,"byteOffset":116,"byteLength":8},{"buffer":0,"byteOffset":124,"byteLength":36},{"buffer":0,"byteOffset":160,"byteLength":8}"#;
    let accessors = r#"
        {"bufferView":3,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[1]},
        {"bufferView":4,"componentType":5126,"count":2,"type":"SCALAR","min":[0.5],"max":[1]},
        {"bufferView":5,"componentType":5126,"count":3,"type":"VEC3"},
        {"bufferView":5,"componentType":5126,"count":2,"type":"VEC3"},
        {"bufferView":6,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[2.5]}"#;
    // Sampler 0: 3 values for 2 keys; sampler 1: decreasing times; sampler 2 is fine; the
    // channel on node 2 (in no scene) is not part of the clip (with a warning saying so),
    // but its sampler 3 (keys up to 2.5 s) still counts for glTF's duration.
    let animations = r#"{"channels":[
          {"sampler":0,"target":{"node":0,"path":"translation"}},
          {"sampler":1,"target":{"node":0,"path":"scale"}},
          {"sampler":2,"target":{"node":1,"path":"translation"}},
          {"sampler":3,"target":{"node":2,"path":"translation"}}],
        "samplers":[{"input":3,"output":5},{"input":4,"output":6},{"input":3,"output":6},
                    {"input":7,"output":6}]}"#;
    let file = handmade(&bin, views, accessors, animations);
    let loaded = load_bytes(&file, &LoadOptions::default()).unwrap();
    let w = &loaded.warnings;
    assert_eq!(w.len(), 3, "{w:?}");
    assert!(
        w[0].contains("animations[0].samplers[0]") && w[0].contains("skipped"),
        "{w:?}"
    );
    assert!(
        w[1].contains("animations[0].samplers[1]") && w[1].contains("increasing"),
        "{w:?}"
    );
    assert!(
        w[2].contains("channel 3 targets node 2") && w[2].contains("outside the loaded scene"),
        "{w:?}"
    );
    let clip = &loaded.animations[0];
    assert_eq!(clip.channels().len(), 1);
    assert_eq!(clip.channels()[0].target(), loaded.nodes.node(1).unwrap());
    assert_eq!(clip.channels()[0].sampler().end_time(), 1.0);
    assert_eq!(clip.duration(), 2.5);
}
