//! glTF as it is shipped: files made by `gltf-transform quantize` and `gltf-transform
//! meshopt` (the fixtures in `tests/data/compressed`, made by its `make.sh` from
//! `../shared/gltf-samples`) load as their uncompressed originals do: the same vertex
//! counts, the same world-space vertices and bounds within the quantisation error.
//!
//! The quantizer moves the dequantisation (an offset and a scale) into the mesh nodes'
//! transforms, and the meshopt command reorders vertices, so the comparison is in world
//! space: every original vertex has a compressed one within the tolerance, and back.

use std::path::{Path, PathBuf};

use armature_loader::{LoadOptions, Loaded, load};
use armature_scenegraph::{MeshRef, Scene};
use glam::Vec3;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/compressed")
        .join(name)
}

fn original(rel: &str) -> Option<Loaded> {
    let dir = armature_testdata::shared_dir("gltf-samples")?;
    Some(load(dir.join(rel), &LoadOptions::default()).unwrap())
}

fn compressed(name: &str) -> Loaded {
    load(fixture(name), &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{name} does not load: {e}"))
}

/// Every drawn vertex in world space, with its world normal, over the whole scene.
fn world_vertices(scene: &Scene) -> Vec<(Vec3, Vec3)> {
    let mut out = Vec::new();
    for (id, MeshRef(mesh)) in scene.iter::<MeshRef>() {
        let world = scene.world(id).unwrap();
        let normal = glam::Mat3::from(world.matrix3).inverse().transpose();
        for p in &scene.assets.meshes[*mesh].primitives {
            for (i, v) in p.positions.iter().enumerate() {
                let n = p
                    .normals
                    .get(i)
                    .map_or(Vec3::ZERO, |n| (normal * *n).normalize_or_zero());
                out.push((world.transform_point3(*v), n));
            }
        }
    }
    out
}

fn vertex_count(scene: &Scene) -> usize {
    scene
        .iter::<MeshRef>()
        .map(|(_, MeshRef(m))| {
            scene.assets.meshes[*m]
                .primitives
                .iter()
                .map(|p| p.positions.len())
                .sum::<usize>()
        })
        .sum()
}

/// Each vertex of `a` has one in `b` within `pos_tol` (and its normal within `normal_tol`).
fn covered(
    a: &[(Vec3, Vec3)],
    b: &[(Vec3, Vec3)],
    pos_tol: f32,
    normal_tol: f32,
) -> Result<(), String> {
    for (i, (p, n)) in a.iter().enumerate() {
        let hit = b
            .iter()
            .any(|(q, m)| p.distance(*q) <= pos_tol && n.distance(*m) <= normal_tol);
        if !hit {
            let nearest = b
                .iter()
                .map(|(q, _)| p.distance(*q))
                .fold(f32::INFINITY, f32::min);
            return Err(format!(
                "vertex {i} at {p} (normal {n}) has no match (nearest position {nearest})"
            ));
        }
    }
    Ok(())
}

/// The compressed fixture against the original sample: vertex counts, bounds, and the
/// world-space vertices both ways.
fn same_geometry(original: &Loaded, compressed: &Loaded, pos_tol: f32, normal_tol: f32) {
    assert_eq!(
        vertex_count(&original.scene),
        vertex_count(&compressed.scene),
        "vertex counts"
    );
    let (a, b) = (
        original.scene.bounds().unwrap(),
        compressed.scene.bounds().unwrap(),
    );
    assert!(
        a.min.distance(b.min) <= pos_tol && a.max.distance(b.max) <= pos_tol,
        "bounds {a:?} against {b:?}"
    );
    let (va, vb) = (
        world_vertices(&original.scene),
        world_vertices(&compressed.scene),
    );
    covered(&va, &vb, pos_tol, normal_tol).unwrap();
    covered(&vb, &va, pos_tol, normal_tol).unwrap();
}

/// The scene's extent, for a tolerance relative to it.
fn extent(l: &Loaded) -> f32 {
    let b = l.scene.bounds().unwrap();
    (b.max - b.min).max_element()
}

#[test]
fn quantized_box_loads_as_the_original() {
    let Some(orig) = original("glTF-Sample-Models/BoxTextured/glTF-Binary/BoxTextured.glb") else {
        return;
    };
    let q = compressed("box_quantized.glb");
    // gltf-transform's quantize: int16 positions (14 bits over the mesh's box), int16
    // normals (10 bits); 1/1000 of the extent and 1/100 on normals bound both errors.
    let ext = extent(&orig);
    same_geometry(&orig, &q, ext * 1e-3, 1e-2);
    let g = q.gltf.as_ref().unwrap();
    assert_eq!(g.extensions_required, ["KHR_mesh_quantization"]);
    // Nothing about the extension is left to warn about.
    assert!(q.warnings.is_empty(), "{:?}", q.warnings);
}

#[test]
fn quantized_morph_cube_keeps_its_targets() {
    let Some(orig) = original("glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf")
    else {
        return;
    };
    let q = compressed("morph_cube_quantized.glb");
    let ext = extent(&orig);
    same_geometry(&orig, &q, ext * 1e-3, 1e-2);
    let targets = |l: &Loaded| {
        let (_, MeshRef(m)) = l.scene.iter::<MeshRef>().next().unwrap();
        l.scene.assets.meshes[*m].primitives[0].morph_targets.len()
    };
    assert_eq!(targets(&orig), 2);
    assert_eq!(targets(&q), 2);
}

/// The inspect document's extension lists come from the table: read, ignored with the
/// reason, and a required extension that is not read refuses the file with it.
#[test]
fn inspect_says_what_each_extension_means() {
    use armature_loader::inspect::Inspection;
    let q = compressed("box_quantized.glb");
    let d = Inspection::new("box_quantized.glb", &q).to_json();
    assert_eq!(
        d["extensions_required"],
        serde_json::json!([{"name": "KHR_mesh_quantization", "supported": true,
                            "status": "read", "reason": null}])
    );
    let json = |required: &str| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["KHR_materials_clearcoat","KHR_mesh_quantization"],
                "extensionsRequired":[{required}],"scenes":[{{"nodes":[0]}}],"nodes":[{{}}]}}"#
        )
    };
    let l =
        armature_loader::gltf::load_from_slice(json("").as_bytes(), None, &LoadOptions::default())
            .unwrap();
    assert!(
        l.warnings
            .iter()
            .any(|w| w.contains("KHR_materials_clearcoat") && w.contains("not drawn")),
        "{:?}",
        l.warnings
    );
    let d = Inspection::new("x.gltf", &l).to_json();
    assert_eq!(d["extensions_used"][0]["status"], "ignored");
    assert_eq!(
        d["extensions_used"][0]["reason"],
        "clearcoat layers are not drawn by Armature's renderer"
    );
    assert_eq!(d["extensions_used"][1]["status"], "read");
    let err = armature_loader::gltf::load_from_slice(
        json(r#""KHR_materials_clearcoat""#).as_bytes(),
        None,
        &LoadOptions::default(),
    )
    .err()
    .unwrap();
    assert_eq!(
        err.to_string(),
        "the file requires the extension KHR_materials_clearcoat, which Armature does not read: \
         clearcoat layers are not drawn by Armature's renderer"
    );
}

/// The world matrix of every node (by file index) at time `t` of clip `clip` (no clip:
/// the rest pose).
fn posed_worlds(loaded: &mut Loaded, clip: Option<usize>, t: f32) -> Vec<glam::Mat4> {
    use armature_animation::{LoopMode, Player};
    if let Some(c) = clip {
        let mut player = Player::new(&loaded.scene, vec![loaded.animations[c].clone()]).unwrap();
        let layer = player.add_layer(0).unwrap();
        player.set_loop_mode(layer, LoopMode::Once).unwrap();
        player.seek(layer, t).unwrap();
        player.evaluate();
        player.apply(&mut loaded.scene).unwrap();
    }
    loaded.scene.update();
    (0..loaded.nodes.source_len())
        .filter_map(|i| loaded.nodes.node(i))
        .map(|id| glam::Mat4::from(loaded.scene.world(id).unwrap()))
        .collect()
}

#[cfg(feature = "meshopt")]
mod meshopt {
    use super::*;

    fn pair(rel: &str, fixture_name: &str, normal_tol: f32) -> Option<(Loaded, Loaded)> {
        let orig = original(rel)?;
        let m = compressed(fixture_name);
        let ext = extent(&orig);
        same_geometry(&orig, &m, ext * 1e-3, normal_tol);
        let g = m.gltf.as_ref().unwrap();
        assert!(
            g.extensions_required
                .iter()
                .any(|e| e == "EXT_meshopt_compression"),
            "{fixture_name} is not meshopt-compressed"
        );
        Some((orig, m))
    }

    /// ATTRIBUTES with OCTAHEDRAL normals, TRIANGLES indices, the fallback buffer with no
    /// data, in .glb and in .gltf (where the fallback has no uri either).
    #[test]
    fn box_in_glb_and_gltf() {
        for name in ["box_meshopt.glb", "box_meshopt.gltf"] {
            let Some((orig, m)) = pair(
                "glTF-Sample-Models/BoxTextured/glTF-Binary/BoxTextured.glb",
                name,
                // 8-bit octahedral normals.
                2e-2,
            ) else {
                return;
            };
            assert!(m.warnings.is_empty(), "{name}: {:?}", m.warnings);
            // The texture coordinates are read through the same views: the same UVs.
            let uvs = |l: &Loaded| {
                let (_, MeshRef(id)) = l.scene.iter::<MeshRef>().next().unwrap();
                let mut v: Vec<[i64; 2]> = l.scene.assets.meshes[*id].primitives[0]
                    .uvs
                    .iter()
                    .map(|u| [(u.x * 1e4).round() as i64, (u.y * 1e4).round() as i64])
                    .collect();
                v.sort();
                v
            };
            assert_eq!(uvs(&orig), uvs(&m), "{name}");
        }
    }

    /// OCTAHEDRAL tangents and morph targets: the deltas decode to the original's.
    #[test]
    fn morph_cube_targets_and_tangents() {
        let Some((orig, m)) = pair(
            "glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf",
            "morph_cube_meshopt.glb",
            2e-2,
        ) else {
            return;
        };
        let prim = |l: &Loaded| {
            let (id, MeshRef(mesh)) = l.scene.iter::<MeshRef>().next().unwrap();
            (
                glam::Mat4::from(l.scene.world(id).unwrap()),
                l.scene.assets.meshes[*mesh].primitives[0].clone(),
            )
        };
        let ((wa, pa), (wb, pb)) = (prim(&orig), prim(&m));
        assert_eq!(pb.tangents.len(), 24);
        assert_eq!(pa.morph_targets.len(), pb.morph_targets.len());
        // Morphed world positions with each target at full weight: the same point sets.
        let ext = extent(&orig);
        for t in 0..pa.morph_targets.len() {
            let morphed =
                |w: &glam::Mat4, p: &armature_scenegraph::Primitive| -> Vec<(Vec3, Vec3)> {
                    p.positions
                        .iter()
                        .zip(&p.morph_targets[t].positions)
                        .map(|(v, d)| (w.transform_point3(*v + *d), Vec3::ZERO))
                        .collect()
                };
            covered(&morphed(&wa, &pa), &morphed(&wb, &pb), ext * 2e-3, 1.0).unwrap();
            covered(&morphed(&wb, &pb), &morphed(&wa, &pa), ext * 2e-3, 1.0).unwrap();
        }
        // Tangents stay unit vectors with a handedness of ±1.
        for t in &pb.tangents {
            assert!((t.truncate().length() - 1.0).abs() < 2e-2, "{t}");
            assert_eq!(t.w.abs(), 1.0);
        }
    }

    /// EXPONENTIAL translations and scales, QUATERNION rotations: the animated world
    /// matrices at the keys and between them match the original's.
    #[test]
    fn animation_outputs_through_every_filter() {
        for (n, name) in [
            ("00", "anim_translation_meshopt.glb"),
            ("01", "anim_rotation_meshopt.glb"),
            ("02", "anim_scale_meshopt.glb"),
        ] {
            let rel = format!("glTF-Asset-Generator/Animation_Node/Animation_Node_{n}.gltf");
            let Some((mut orig, mut m)) = pair(&rel, name, 2e-2) else {
                return;
            };
            assert_eq!(orig.animations.len(), 1);
            assert_eq!(m.animations.len(), 1);
            let duration = orig.animations[0].duration();
            assert!((duration - m.animations[0].duration()).abs() < 1e-6);
            let ext = extent(&orig);
            for k in 0..=20 {
                let t = duration * k as f32 / 20.0;
                let (a, b) = (
                    posed_worlds(&mut orig, Some(0), t),
                    posed_worlds(&mut m, Some(0), t),
                );
                // The quantizer put a scale on the mesh node: compare what it draws.
                let (va, vb) = (world_vertices(&orig.scene), world_vertices(&m.scene));
                covered(&va, &vb, ext * 2e-3, 3e-2)
                    .unwrap_or_else(|e| panic!("{name} at t = {t}: {e}"));
                // The root node carries no quantizer's offset or scale: its matrix is the
                // original's, within the filters' precision (gltf-transform's
                // EXPONENTIAL keeps 12 mantissa bits: 0.8 comes back as 0.7998).
                assert!(
                    a[0].abs_diff_eq(b[0], 5e-4),
                    "{name} at t = {t}: {} against {}",
                    a[0],
                    b[0]
                );
            }
        }
    }

    /// INDICES mode (a line strip's index sequence), and points without indices.
    #[test]
    fn index_sequences_and_points() {
        for (n, name) in [("09", "lines_meshopt.glb"), ("00", "points_meshopt.glb")] {
            let rel =
                format!("glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_{n}.gltf");
            let Some((orig, m)) = pair(&rel, name, 1.0) else {
                return;
            };
            let indices = |l: &Loaded| {
                let (_, MeshRef(id)) = l.scene.iter::<MeshRef>().next().unwrap();
                let p = &l.scene.assets.meshes[*id].primitives[0];
                (p.topology, p.indices.as_ref().map(Vec::len))
            };
            assert_eq!(indices(&orig), indices(&m), "{name}");
        }
    }

    /// `box_meshopt.gltf` with its JSON edited by `edit`, loaded from the fixture folder.
    fn edited(
        edit: impl FnOnce(&mut serde_json::Value),
    ) -> Result<Loaded, armature_loader::LoadError> {
        let path = fixture("box_meshopt.gltf");
        let mut v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        edit(&mut v);
        let bytes = serde_json::to_vec(&v).unwrap();
        armature_loader::gltf::load_from_slice(
            &bytes,
            Some(path.parent().unwrap()),
            &LoadOptions::default(),
        )
    }

    /// Hostile extension objects and streams are typed errors, found before anything
    /// of the declared size is allocated.
    #[test]
    fn hostile_streams_are_typed_errors() {
        use armature_loader::LoadError;
        const EXT: &str = "EXT_meshopt_compression";
        assert!(edited(|_| {}).is_ok());
        let meshopt_error = |r: Result<Loaded, LoadError>| match r {
            Err(LoadError::Meshopt { view, reason }) => (view, reason),
            other => panic!("{other:?}"),
        };
        // The compressed range cut short: the decoder reports it.
        let (view, reason) = meshopt_error(edited(|v| {
            v["bufferViews"][2]["extensions"][EXT]["byteLength"] = 40.into();
        }));
        assert_eq!(view, 2);
        assert!(reason.contains("cut short or malformed"), "{reason}");
        // A huge count: refused by the size check (count × byteStride against the view),
        // not allocated.
        let (view, reason) = meshopt_error(edited(|v| {
            v["bufferViews"][1]["extensions"][EXT]["count"] = 4_000_000_000_000u64.into();
        }));
        assert_eq!(view, 1);
        assert!(reason.contains("byteLength is 96"), "{reason}");
        // A huge count with a view and fallback buffer declared to match: the buffer
        // limit refuses the declared size before anything is read.
        let err = edited(|v| {
            v["bufferViews"][1]["extensions"][EXT]["count"] = 1_000_000_000u64.into();
            v["bufferViews"][1]["byteLength"] = 4_000_000_000u64.into();
            v["buffers"][1]["byteLength"] = 4_000_000_100u64.into();
        })
        .unwrap_err();
        assert!(matches!(err, LoadError::LimitExceeded { .. }), "{err:?}");
        // The compressed range outside its buffer.
        let err = edited(|v| {
            v["bufferViews"][0]["extensions"][EXT]["byteOffset"] = 100_000.into();
        })
        .unwrap_err();
        assert!(matches!(err, LoadError::OutOfBounds { .. }), "{err:?}");
        // A stride the codec does not accept, an unknown mode.
        let (_, reason) = meshopt_error(edited(|v| {
            v["bufferViews"][2]["extensions"][EXT]["byteStride"] = 6.into();
        }));
        assert!(reason.contains("multiple of 4"), "{reason}");
        let (_, reason) = meshopt_error(edited(|v| {
            v["bufferViews"][2]["extensions"][EXT]["mode"] = "MESHLETS".into();
        }));
        assert!(reason.contains("unknown mode"), "{reason}");
        // A view of the fallback buffer without the extension: there is nothing to read.
        let (view, reason) = meshopt_error(edited(|v| {
            v["bufferViews"][3]["extensions"] = serde_json::json!({});
        }));
        assert_eq!(view, 3);
        assert!(reason.contains("fallback buffer without data"), "{reason}");
    }

    /// inspect names each mesh's compression.
    #[test]
    fn inspect_reports_mesh_compression() {
        use armature_loader::inspect::Inspection;
        let m = compressed("box_meshopt.glb");
        let d = Inspection::new("box_meshopt.glb", &m).to_json();
        assert_eq!(d["meshes"][0]["compression"], "EXT_meshopt_compression");
        assert_eq!(d["meshes"][0]["vertex_count"], 24);
        let q = compressed("box_quantized.glb");
        let d = Inspection::new("box_quantized.glb", &q).to_json();
        assert_eq!(d["meshes"][0]["compression"], serde_json::Value::Null);
    }
}
