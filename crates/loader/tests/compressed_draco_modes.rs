//! KHR_draco_mesh_compression beyond indexed TRIANGLES: a POINTS point cloud (sequential
//! and k-d tree), an indexed TRIANGLE_STRIP and non-indexed TRIANGLES (sequential and
//! edgebreaker), each Draco file made by Google's encoder beside its uncompressed original
//! (`tests/compressed/make_draco_modes.mjs`). Each load is compared with the original
//! (within the quantisation step) and with what Google's decoder read of the same stream
//! (`compressed/draco_modes_reference.json`: exactly, both dequantise the same integers);
//! the modes Draco data is not read for are one-line errors.
#![cfg(feature = "draco")]

use armature_testdata::glb;
use std::path::{Path, PathBuf};

use armature_loader::gltf::load_from_slice;
use armature_loader::{LoadError, LoadOptions, Loaded, load};
use armature_scenegraph::{Primitive, Topology};
use glam::{Vec3, Vec4};
use serde_json::Value;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/compressed")
        .join(name)
}

fn loaded(name: &str) -> Loaded {
    load(fixture(name), &LoadOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The one primitive of a fixture.
fn primitive(l: &Loaded) -> &Primitive {
    let mesh = &l.scene.assets.meshes[l.meshes[0]];
    assert_eq!(mesh.primitives.len(), 1);
    &mesh.primitives[0]
}

/// What Google's decoder read of fixture `name`.
fn reference(name: &str) -> Value {
    let text = std::fs::read_to_string(fixture("draco_modes_reference.json")).unwrap();
    let all: Value = serde_json::from_str(&text).unwrap();
    all[name].clone()
}

fn floats(v: &Value) -> Vec<f32> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect()
}

fn vec3s(v: &Value) -> Vec<Vec3> {
    floats(v).chunks_exact(3).map(Vec3::from_slice).collect()
}

/// One quantisation step of `bits` bits over the positions' box.
fn step(positions: &[Vec3], bits: u32) -> f32 {
    let (lo, hi) = positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    (hi - lo).max_element() / ((1u32 << bits) - 1) as f32
}

fn assert_near(a: Vec3, b: Vec3, tolerance: f32, what: &str) {
    assert!(
        (a - b).abs().max_element() <= tolerance,
        "{what}: {a} against {b} (tolerance {tolerance})"
    );
}

/// A 10-bit octahedral normal is within about 2⁻⁸ rad of the original's direction.
const NORMAL_TOLERANCE: f32 = 4e-3;

#[test]
fn a_sequential_point_cloud_keeps_its_points_in_order() {
    let original = loaded("points.glb");
    let want = primitive(&original);
    let draco = loaded("points_draco_sequential.glb");
    let got = primitive(&draco);
    assert_eq!(got.topology, Topology::Points);
    assert_eq!(got.indices, None);
    assert_eq!(got.positions.len(), 240);
    assert_eq!(want.positions.len(), 240);
    // Exactly what Google's decoder gives, point by point.
    let r = reference("points_draco_sequential.glb");
    assert_eq!(r["geometry"], "point_cloud");
    assert_eq!(got.positions, vec3s(&r["attributes"]["POSITION"]));
    assert_eq!(got.normals, vec3s(&r["attributes"]["NORMAL"]));
    let colors: Vec<Vec4> = floats(&r["attributes"]["COLOR_0"])
        .chunks_exact(4)
        .map(|c| Vec4::from_slice(c) / 255.0)
        .collect();
    assert_eq!(got.colors, colors);
    // And the original within the quantisation: positions 14 bits, normals 10, colours
    // (8-bit integers, not quantised) exactly.
    let s = step(&want.positions, 14);
    for i in 0..240 {
        assert_near(
            got.positions[i],
            want.positions[i],
            s,
            &format!("point {i}"),
        );
        assert_near(
            got.normals[i],
            want.normals[i],
            NORMAL_TOLERANCE,
            &format!("normal {i}"),
        );
        assert_eq!(got.colors[i], want.colors[i], "colour {i}");
    }
    assert!(draco.scene.bounds().is_some());
}

#[test]
fn a_kd_tree_point_cloud_holds_the_same_points_in_its_own_order() {
    let original = loaded("points.glb");
    let want = primitive(&original);
    let draco = loaded("points_draco_kdtree.glb");
    let got = primitive(&draco);
    assert_eq!(got.topology, Topology::Points);
    assert_eq!(got.indices, None);
    let r = reference("points_draco_kdtree.glb");
    assert_eq!(got.positions, vec3s(&r["attributes"]["POSITION"]));
    assert_eq!(got.normals, vec3s(&r["attributes"]["NORMAL"]));
    // The k-d tree reorders the points; the original's red channel is its point's index.
    let s = step(&want.positions, 14);
    let mut seen = vec![false; 240];
    let mut moved = 0;
    for (k, (p, c)) in got.positions.iter().zip(&got.colors).enumerate() {
        let i = (c.x * 255.0).round() as usize;
        assert!(!seen[i], "point {i} twice");
        seen[i] = true;
        moved += usize::from(i != k);
        assert_near(*p, want.positions[i], s, &format!("point {i}"));
        assert_near(
            got.normals[k],
            want.normals[i],
            NORMAL_TOLERANCE,
            &format!("normal {i}"),
        );
        assert_eq!(*c, want.colors[i], "colour {i}");
    }
    assert!(seen.iter().all(|&s| s));
    assert!(
        moved > 0,
        "the k-d tree kept the order: the test shows nothing"
    );
}

/// The triangles of a primitive as corner positions.
fn corner_triangles(p: &Primitive) -> Vec<[Vec3; 3]> {
    assert_eq!(p.topology, Topology::Triangles);
    let at = |i: usize| p.positions[p.indices.as_ref().map_or(i, |x| x[i] as usize)];
    let n = p.indices.as_ref().map_or(p.positions.len(), Vec::len);
    (0..n / 3)
        .map(|t| [at(3 * t), at(3 * t + 1), at(3 * t + 2)])
        .collect()
}

fn assert_same_triangles(got: &[[Vec3; 3]], want: &[[Vec3; 3]], s: f32) {
    assert_eq!(got.len(), want.len());
    for (t, (a, b)) in got.iter().zip(want).enumerate() {
        for k in 0..3 {
            assert_near(a[k], b[k], s, &format!("triangle {t} corner {k}"));
        }
    }
}

#[test]
fn an_indexed_triangle_strip_draws_its_decoded_indices_as_a_strip() {
    let original = loaded("strip.glb");
    let draco = loaded("strip_draco.glb");
    let (want, got) = (primitive(&original), primitive(&draco));
    // Nine strip indices: seven triangles, every other one's winding turned.
    let tw = corner_triangles(want);
    assert_eq!(tw.len(), 7);
    let tg = corner_triangles(got);
    assert_same_triangles(&tg, &tw, step(&want.positions, 14));
    let r = reference("strip_draco.glb");
    assert_eq!(got.positions, vec3s(&r["attributes"]["POSITION"]));
    assert_eq!(r["faces"].as_array().unwrap().len(), 9);
}

/// Triangles in a canonical form, to compare sets: each rotated (winding kept) to start
/// at its least corner, the list sorted; positions rounded to a grid finer than `s`.
fn canonical(tris: &[[Vec3; 3]], s: f32) -> Vec<[[i64; 3]; 3]> {
    let q = |v: Vec3| (v / s).round().as_i64vec3().to_array();
    let mut out: Vec<[[i64; 3]; 3]> = tris
        .iter()
        .map(|t| {
            let c = t.map(q);
            let first = (0..3).min_by_key(|&k| c[k]).unwrap();
            [c[first], c[(first + 1) % 3], c[(first + 2) % 3]]
        })
        .collect();
    out.sort();
    out
}

#[test]
fn non_indexed_triangles_are_unindexed_from_the_decoded_faces() {
    let original = loaded("unindexed.glb");
    let want = primitive(&original);
    assert_eq!(want.indices, None);
    let tw = corner_triangles(want);
    assert_eq!(tw.len(), 24);
    let s = step(&want.positions, 14);
    for name in [
        "unindexed_draco_sequential.glb",
        "unindexed_draco_edgebreaker.glb",
    ] {
        let draco = loaded(name);
        let got = primitive(&draco);
        assert_eq!(got.indices, None, "{name}");
        assert_eq!(got.positions.len(), 72, "{name}: one vertex a corner");
        // Google's decoder welded the 72 corners into the grid's 20 points; un-indexed
        // along its faces they are the loaded vertices, exactly.
        let r = reference(name);
        let points = vec3s(&r["attributes"]["POSITION"]);
        assert_eq!(points.len(), 20, "{name}");
        let corners: Vec<Vec3> = r["faces"]
            .as_array()
            .unwrap()
            .iter()
            .map(|i| points[i.as_u64().unwrap() as usize])
            .collect();
        assert_eq!(got.positions, corners, "{name}");
        assert!(got.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
        // The same triangles as the original, with their winding (edgebreaker reorders
        // them and may rotate their corners).
        let tg = corner_triangles(got);
        if name.contains("sequential") {
            assert_same_triangles(&tg, &tw, s);
        }
        // A grid four times finer than the step: the two sides round alike.
        assert_eq!(canonical(&tg, s / 4.0).len(), 24);
        let (a, b) = (canonical(&tg, 0.25), canonical(&tw, 0.25));
        assert_eq!(a, b, "{name}");
    }
}

// --- What is not read: one clear line each -----------------------------------------------

fn parts(name: &str) -> (Value, Vec<u8>) {
    glb::split(&std::fs::read(fixture(name)).unwrap())
}

fn load_err(json: &Value, bin: &[u8]) -> LoadError {
    match load_from_slice(&glb::join(json, bin), None, &LoadOptions::default()) {
        Ok(_) => panic!("a file Draco data is not read for loaded"),
        Err(e) => e,
    }
}

fn assert_one_line(e: &LoadError, wanted: &[&str]) {
    let text = e.to_string();
    assert!(!text.contains('\n'), "{text}");
    for w in wanted {
        assert!(text.contains(w), "{text:?} lacks {w:?}");
    }
}

#[test]
fn lines_and_fans_are_one_error_naming_the_mode() {
    let (json, bin) = parts("strip_draco.glb");
    for (mode, name) in [
        (1, "LINES"),
        (2, "LINE_LOOP"),
        (3, "LINE_STRIP"),
        (6, "TRIANGLE_FAN"),
    ] {
        let mut j = json.clone();
        j["meshes"][0]["primitives"][0]["mode"] = mode.into();
        let e = load_err(&j, &bin);
        assert_one_line(
            &e,
            &[
                "meshes[0].primitives[0]",
                "KHR_draco_mesh_compression",
                &format!("this one is {name}"),
            ],
        );
    }
}

#[test]
fn points_need_a_point_cloud_without_indices() {
    // An indexed POINTS primitive over a point cloud: nothing fills its indices.
    let (json, bin) = parts("strip_draco.glb");
    let mut j = json.clone();
    j["meshes"][0]["primitives"][0]["mode"] = 0.into();
    assert_one_line(
        &load_err(&j, &bin),
        &["POINTS", "\"indices\"", "point cloud"],
    );
    // A triangle mesh's Draco data drawn as POINTS (its indices accessor, the last, gone).
    let indices = j["meshes"][0]["primitives"][0]
        .as_object_mut()
        .unwrap()
        .remove("indices")
        .unwrap();
    let accessors = j["accessors"].as_array_mut().unwrap();
    assert_eq!(indices, accessors.len() - 1);
    accessors.pop();
    assert_one_line(
        &load_err(&j, &bin),
        &[
            "meshes[0].primitives[0]",
            "must be a point cloud",
            "triangle mesh",
        ],
    );
    // A point cloud's data for a TRIANGLES primitive: it decodes no triangles.
    let (mut json, bin) = parts("points_draco_sequential.glb");
    json["meshes"][0]["primitives"][0]["mode"] = 4.into();
    assert_one_line(&load_err(&json, &bin), &["decodes to 0 triangles"]);
}

#[test]
fn declared_counts_must_match_the_decoded_geometry() {
    // Non-indexed triangles whose accessors do not declare whole triangles.
    let (json, bin) = parts("unindexed_draco_sequential.glb");
    let mut j = json.clone();
    for a in j["accessors"].as_array_mut().unwrap() {
        a["count"] = 71.into();
    }
    assert_one_line(&load_err(&j, &bin), &["71 vertices", "whole number"]);
    // Fewer corners than the faces decode: the decoder's ceiling stops it.
    let mut j = json.clone();
    for a in j["accessors"].as_array_mut().unwrap() {
        a["count"] = 69.into();
    }
    let e = load_err(&j, &bin);
    assert_one_line(&e, &["meshes[0].primitives[0]"]);
    // A point cloud declared with more points than it holds.
    let (mut json, bin) = parts("points_draco_kdtree.glb");
    for a in json["accessors"].as_array_mut().unwrap() {
        a["count"] = 241.into();
    }
    assert_one_line(
        &load_err(&json, &bin),
        &["decodes to 240 vertices", "declare 241"],
    );
}

#[test]
fn truncated_or_corrupted_point_clouds_never_panic() {
    for name in ["points_draco_sequential.glb", "points_draco_kdtree.glb"] {
        let (json, bin) = parts(name);
        let view = &json["bufferViews"][json["meshes"][0]["primitives"][0]["extensions"]
            ["KHR_draco_mesh_compression"]["bufferView"]
            .as_u64()
            .unwrap() as usize];
        let at = view["byteOffset"].as_u64().unwrap_or(0) as usize;
        let len = view["byteLength"].as_u64().unwrap() as usize;
        // Every truncation of the stream is a typed error.
        for cut in (0..len).step_by(7) {
            let mut j = json.clone();
            let v = json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]
                ["bufferView"]
                .as_u64()
                .unwrap() as usize;
            j["bufferViews"][v]["byteLength"] = cut.into();
            let e = load_err(&j, &bin);
            assert!(!e.to_string().contains('\n'), "{name} cut at {cut}: {e}");
        }
        // Byte flips load or fail, never panic.
        for i in (at..at + len).step_by(3) {
            let mut b = bin.clone();
            b[i] ^= 0x5a;
            let _ = load_from_slice(&glb::join(&json, &b), None, &LoadOptions::default());
        }
    }
}
