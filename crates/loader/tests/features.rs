//! Loading features on the reference corpus, each checked against hand-computed values
//! or an independent second path (the `gltf` crate's own buffer import and accessor
//! readers, which the library itself does not use).

use std::path::{Path, PathBuf};

use armature_loader::{
    Format, LoadError, LoadOptions, Loaded, MorphWeights, SceneSelection, SkinRef, load, load_bytes,
};
use armature_scenegraph::{Camera, MeshRef, Projection, Topology, Transform};
use glam::{Vec2, Vec3, Vec4};

fn corpus(rel: &str) -> Option<PathBuf> {
    armature_testdata::shared_dir("gltf-samples").map(|d| d.join(rel))
}

fn load_ok(p: &Path) -> Loaded {
    load(p, &LoadOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn all_assets(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() && !p.ends_with("expected") {
            all_assets(&p, out);
        } else if p.extension().is_some_and(|e| e == "gltf" || e == "glb") {
            out.push(p);
        }
    }
    out.sort();
}

/// Every attribute of every primitive equals what the gltf crate's readers decode from
/// the same file (strided, interleaved, sparse, normalized integer data included).
/// Primitives that the loader rewrote (flat normals unroll the indices; strips, fans
/// and loops become lists) are compared through the rewrite.
#[test]
fn accessors_match_the_gltf_crates_readers_on_every_asset() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let mut files = Vec::new();
    all_assets(&root, &mut files);
    assert_eq!(files.len(), 84);
    let mut checked = 0;
    for f in &files {
        let loaded = load_ok(f);
        let g = gltf::Gltf::open(f).unwrap();
        let buffers = gltf::import_buffers(&g.document, f.parent(), g.blob.clone()).unwrap();
        for gm in g.document.meshes() {
            let mesh = &loaded.scene.assets.meshes[loaded.meshes[gm.index()]];
            assert_eq!(mesh.primitives.len(), gm.primitives().len());
            for (gp, p) in gm.primitives().zip(&mesh.primitives) {
                let r = gp.reader(|b| Some(&buffers[b.index()].0));
                let pos: Vec<Vec3> = r.read_positions().unwrap().map(Vec3::from).collect();
                let n = pos.len();
                let raw_idx: Vec<u32> = match r.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..n as u32).collect(),
                };
                // The loader's vertex k is the file's vertex order[k].
                let unrolled = p.indices.is_none() && p.positions.len() != n
                    || gp.mode() == gltf::mesh::Mode::Triangles && r.read_normals().is_none();
                let order: Vec<usize> = if unrolled {
                    let list = match gp.mode() {
                        gltf::mesh::Mode::Triangles => raw_idx.clone(),
                        gltf::mesh::Mode::TriangleStrip => (0..raw_idx.len() - 2)
                            .flat_map(|i| {
                                let o = i % 2;
                                [raw_idx[i], raw_idx[i + 1 + o], raw_idx[i + 2 - o]]
                            })
                            .collect(),
                        gltf::mesh::Mode::TriangleFan => (0..raw_idx.len() - 2)
                            .flat_map(|i| [raw_idx[i + 1], raw_idx[i + 2], raw_idx[0]])
                            .collect(),
                        m => panic!("unexpected unrolled mode {m:?}"),
                    };
                    list.into_iter().map(|i| i as usize).collect()
                } else {
                    (0..n).collect()
                };
                let what = format!("{} mesh {} prim {}", f.display(), gm.index(), gp.index());
                assert_eq!(p.positions.len(), order.len(), "{what}");
                for (k, &o) in order.iter().enumerate() {
                    assert_eq!(p.positions[k], pos[o], "{what}: position {k}");
                }
                if let Some(nr) = r.read_normals() {
                    let nr: Vec<Vec3> = nr.map(Vec3::from).collect();
                    assert!(
                        order
                            .iter()
                            .enumerate()
                            .all(|(k, &o)| p.normals[k] == nr[o]),
                        "{what}: normals"
                    );
                }
                if let Some(t) = r.read_tex_coords(0) {
                    let t: Vec<Vec2> = t.into_f32().map(Vec2::from).collect();
                    for (k, &o) in order.iter().enumerate() {
                        assert!(
                            p.uvs[k].abs_diff_eq(t[o], 1e-6),
                            "{what}: uv {k} {} vs {}",
                            p.uvs[k],
                            t[o]
                        );
                    }
                }
                if let Some(c) = r.read_colors(0) {
                    let c: Vec<Vec4> = c.into_rgba_f32().map(Vec4::from).collect();
                    for (k, &o) in order.iter().enumerate() {
                        assert!(p.colors[k].abs_diff_eq(c[o], 1e-6), "{what}: colour {k}");
                    }
                }
                if let Some(j) = r.read_joints(0) {
                    let j: Vec<[u16; 4]> = j.into_u16().collect();
                    assert!(
                        order.iter().enumerate().all(|(k, &o)| p.joints[k] == j[o]),
                        "{what}: joints"
                    );
                }
                if let Some(w) = r.read_weights(0) {
                    let w: Vec<Vec4> = w.into_f32().map(Vec4::from).collect();
                    for (k, &o) in order.iter().enumerate() {
                        assert!(p.weights[k].abs_diff_eq(w[o], 1e-6), "{what}: weights {k}");
                    }
                }
                if let Some(t) = r.read_tangents() {
                    let t: Vec<Vec4> = t.map(Vec4::from).collect();
                    assert!(
                        order
                            .iter()
                            .enumerate()
                            .all(|(k, &o)| p.tangents[k] == t[o]),
                        "{what}: tangents"
                    );
                }
                if !unrolled && gp.mode() == gltf::mesh::Mode::Triangles {
                    assert_eq!(
                        p.indices.clone().unwrap_or_else(|| (0..n as u32).collect()),
                        raw_idx,
                        "{what}: indices"
                    );
                }
                let targets: Vec<_> = r.read_morph_targets().collect();
                assert_eq!(p.morph_targets.len(), targets.len(), "{what}");
                for (t, (tp, _, _)) in p.morph_targets.iter().zip(targets) {
                    if let Some(tp) = tp {
                        let tp: Vec<Vec3> = tp.map(Vec3::from).collect();
                        assert!(
                            order
                                .iter()
                                .enumerate()
                                .all(|(k, &o)| t.positions[k] == tp[o]),
                            "{what}: morph positions"
                        );
                    }
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 100, "only {checked} primitives checked");
}

#[test]
fn sparse_accessor_replaces_three_positions() {
    let Some(p) =
        corpus("glTF-Sample-Models/SimpleSparseAccessor/glTF-Embedded/SimpleSparseAccessor.gltf")
    else {
        return;
    };
    let l = load_ok(&p);
    let prim = &l.scene.assets.meshes[l.meshes[0]].primitives[0];
    let has = |v: Vec3| prim.positions.contains(&v);
    // Base data: a 7×2 grid at y = 0 and y = 1; sparse replaces vertices 8, 10, 12.
    assert!(
        has(Vec3::new(1.0, 2.0, 0.0))
            && has(Vec3::new(3.0, 3.0, 0.0))
            && has(Vec3::new(5.0, 4.0, 0.0))
    );
    assert!(
        !has(Vec3::new(1.0, 1.0, 0.0))
            && !has(Vec3::new(3.0, 1.0, 0.0))
            && !has(Vec3::new(5.0, 1.0, 0.0))
    );
    let b = prim.bounds().unwrap();
    assert_eq!((b.min, b.max), (Vec3::ZERO, Vec3::new(6.0, 4.0, 0.0)));
    assert_eq!(
        prim.positions.len(),
        36,
        "36 indices unrolled for flat normals"
    );
}

#[test]
fn primitive_modes_become_lists_with_counter_clockwise_triangles() {
    let Some(dir) = corpus("glTF-Asset-Generator/Mesh_PrimitiveMode") else {
        return;
    };
    let prim = |i: usize| {
        let l = load_ok(&dir.join(format!("Mesh_PrimitiveMode_{i:02}.gltf")));
        l.scene.assets.meshes[l.meshes[0]].primitives[0].clone()
    };
    let p = prim(0);
    assert_eq!(
        (p.topology, p.positions.len(), p.indices.is_none()),
        (Topology::Points, 1024, true)
    );
    let p = prim(7);
    assert_eq!(
        (p.topology, p.indices.as_ref().map(Vec::len)),
        (Topology::Points, Some(1024))
    );
    assert_eq!(
        (prim(1).topology, prim(1).element_count()),
        (Topology::Lines, 8)
    );
    assert_eq!(prim(8).indices, Some(vec![0, 3, 3, 2, 2, 1, 1, 0]));
    // Loop [0, 3, 2, 1] closes back to 0; strip [0, 3, 2, 1, 0] gives the same lines.
    assert_eq!(prim(9).indices, Some(vec![0, 3, 3, 2, 2, 1, 1, 0]));
    assert_eq!(prim(10).indices, Some(vec![0, 3, 3, 2, 2, 1, 1, 0]));
    assert_eq!(prim(2).indices, Some(vec![0, 1, 1, 2, 2, 3, 3, 0]));
    assert_eq!(prim(3).indices, Some(vec![0, 1, 1, 2, 2, 3, 3, 4]));
    // Every triangle mode (strip, fan, list; with and without indices; u8/u16/u32) draws
    // the same two triangles facing +Z, so the flat normals are all +Z.
    for i in [4, 5, 6, 11, 12, 13, 14, 15] {
        let p = prim(i);
        assert_eq!(p.topology, Topology::Triangles, "{i}");
        assert_eq!(p.element_count(), 6, "{i}");
        assert!(
            p.normals.iter().all(|&n| n.abs_diff_eq(Vec3::Z, 1e-6)),
            "{i}: {:?}",
            p.normals
        );
    }
    // u8, u16 and u32 indices give identical primitives.
    assert_eq!(prim(13), prim(14));
    assert_eq!(prim(13), prim(15));
}

#[test]
fn multiple_scenes_default_and_selection() {
    let Some(p) = corpus("glTF-Sample-Models/MultipleScenes/glTF-Embedded/MultipleScenes.gltf")
    else {
        return;
    };
    let l = load_ok(&p);
    assert_eq!(
        (l.default_scene, l.scene_index, l.scenes.len()),
        (Some(1), Some(1), 2)
    );
    assert_eq!(l.scene.node_count(), l.scenes[1].roots.len());
    let l0 = load(
        &p,
        &LoadOptions::default().with_scene(SceneSelection::Index(0)),
    )
    .unwrap();
    assert_eq!(l0.scene_index, Some(0));
    let roots0: Vec<usize> = l0
        .scene
        .roots()
        .map(|r| l0.nodes.index_of(r).unwrap())
        .collect();
    assert_eq!(roots0, l0.scenes[0].roots);
    assert!(l0.unreachable.is_empty());
    // load() names the file around the problem (LoadError::InFile); cause() is the
    // problem itself.
    let e = load(
        &p,
        &LoadOptions::default().with_scene(SceneSelection::Index(2)),
    )
    .unwrap_err();
    match e.cause() {
        LoadError::NoSuchScene { wanted, .. } => assert_eq!(wanted, "2"),
        other => panic!("{other:?}"),
    }
    let e = load(
        &p,
        &LoadOptions::default().with_scene(SceneSelection::Name("nope".into())),
    )
    .unwrap_err();
    assert!(matches!(e.cause(), LoadError::NoSuchScene { .. }));
}

#[test]
fn triangle_without_scene_property_uses_scene_0() {
    let Some(p) = corpus("glTF-Sample-Models/Triangle/glTF-Embedded/Triangle.gltf") else {
        return;
    };
    let l = load_ok(&p);
    assert_eq!((l.default_scene, l.scene_index), (Some(0), Some(0)));
}

#[test]
fn a_file_without_scenes_loads_all_root_nodes() {
    let json =
        br#"{"asset":{"version":"2.0"},"nodes":[{"children":[2]},{"name":"b"},{"name":"c"}]}"#;
    let l = load_bytes(json, &LoadOptions::default()).unwrap();
    assert_eq!(l.scene_index, None);
    assert_eq!(l.scene.node_count(), 3);
    let roots: Vec<usize> = l
        .scene
        .roots()
        .map(|r| l.nodes.index_of(r).unwrap())
        .collect();
    assert_eq!(roots, [0, 1]);
    assert!(l.unreachable.is_empty());
}

#[test]
fn unreachable_nodes_are_reported_not_loaded() {
    let Some(p) = corpus("glTF-Asset-Generator/Animation_Skin/Animation_Skin_03.gltf") else {
        return;
    };
    let l = load_ok(&p);
    assert_eq!(l.nodes.source_len(), 3);
    assert_eq!(l.scene.node_count(), 1);
    assert_eq!(l.unreachable.len(), 2);
    for &u in &l.unreachable {
        assert_eq!(l.nodes.node(u), None);
    }
    // The skin's joints are among the unreachable nodes: parsed, but not in the scene.
    assert!(l.skins[0].joints.iter().all(|j| l.unreachable.contains(j)));
    assert!(l.skins[0].joint_nodes.iter().all(Option::is_none));
}

#[test]
fn missing_texture_is_a_warning_and_the_material_keeps_its_factors() {
    let Some(dir) = corpus("glTF-Asset-Generator/Node_NegativeScale") else {
        return;
    };
    for i in 0..13 {
        let l = load_ok(&dir.join(format!("Node_NegativeScale_{i:02}.gltf")));
        assert!(
            l.warnings
                .iter()
                .any(|w| w.contains("MetallicRoughness_Nodes.png")),
            "{i}: {:?}",
            l.warnings
        );
        let m = &l.scene.assets.materials[l.materials[0]];
        assert!(m.metallic_roughness_texture.is_none(), "{i}");
        assert!(
            m.base_color_texture.is_some(),
            "{i}: the base colour image exists"
        );
    }
}

#[test]
fn box_textured_in_three_containers_is_the_same() {
    let Some(dir) = corpus("glTF-Sample-Models/BoxTextured") else {
        return;
    };
    let a = load_ok(&dir.join("glTF/BoxTextured.gltf"));
    let b = load_ok(&dir.join("glTF-Binary/BoxTextured.glb"));
    let c = load_ok(&dir.join("glTF-Embedded/BoxTextured.gltf"));
    assert_eq!(
        (a.format, b.format, c.format),
        (Format::Gltf, Format::Glb, Format::Gltf)
    );
    for other in [&b, &c] {
        assert_eq!(
            a.scene.frame().world_matrices(),
            other.scene.frame().world_matrices()
        );
        let (ma, mo) = (
            &a.scene.assets.meshes[a.meshes[0]],
            &other.scene.assets.meshes[other.meshes[0]],
        );
        assert_eq!(ma.primitives[0].positions, mo.primitives[0].positions);
        assert_eq!(ma.primitives[0].uvs, mo.primitives[0].uvs);
        assert_eq!(ma.primitives[0].indices, mo.primitives[0].indices);
        let (ta, to) = (
            &a.scene.assets.textures[a.textures[0].unwrap()],
            &other.scene.assets.textures[other.textures[0].unwrap()],
        );
        assert_eq!((ta.width, ta.height), (to.width, to.height));
        assert_eq!(ta.rgba8, to.rgba8);
        assert!(other.warnings.is_empty(), "{:?}", other.warnings);
    }
    // The parent's `matrix` is kept as a matrix, exactly; the child holds the mesh.
    let root = a.nodes.node(0).unwrap();
    assert_eq!(
        a.scene.local(root).unwrap(),
        Transform::Matrix(glam::Affine3A::from_cols_array(&[
            1., 0., 0., 0., 0., -1., 0., 1., 0., 0., 0., 0.
        ]))
    );
    let child = a.nodes.node(1).unwrap();
    assert_eq!(a.scene.get::<MeshRef>(child).unwrap().0, a.meshes[0]);
    let mat = &a.scene.assets.materials[a.materials[0]];
    let tex = mat.base_color_texture.unwrap();
    assert_eq!(Some(tex.texture), a.textures[0]);
    let t = &a.scene.assets.textures[tex.texture];
    assert_eq!(t.rgba8.len(), (t.width * t.height * 4) as usize);
}

#[test]
fn a_mesh_used_by_two_nodes_is_loaded_once() {
    let Some(p) = corpus("glTF-Sample-Models/SimpleMeshes/glTF-Embedded/SimpleMeshes.gltf") else {
        return;
    };
    let l = load_ok(&p);
    assert_eq!(l.scene.assets.meshes.len(), 1);
    let refs: Vec<_> = l.scene.iter::<MeshRef>().map(|(_, m)| m.0).collect();
    assert_eq!(refs, [l.meshes[0], l.meshes[0]]);
}

#[test]
fn cameras_are_components() {
    let Some(p) = corpus("glTF-Sample-Models/Cameras/glTF/Cameras.gltf") else {
        return;
    };
    let l = load_ok(&p);
    let g = gltf::Gltf::open(&p).unwrap();
    let mut seen = 0;
    for n in g.document.nodes().filter(|n| n.camera().is_some()) {
        let cam = l
            .scene
            .get::<Camera>(l.nodes.node(n.index()).unwrap())
            .unwrap();
        match (n.camera().unwrap().projection(), cam.projection) {
            (
                gltf::camera::Projection::Perspective(p),
                Projection::Perspective {
                    yfov,
                    aspect_ratio,
                    znear,
                    zfar,
                },
            ) => {
                assert_eq!(
                    (yfov, aspect_ratio, znear, zfar),
                    (p.yfov(), p.aspect_ratio(), p.znear(), p.zfar())
                );
            }
            (
                gltf::camera::Projection::Orthographic(o),
                Projection::Orthographic {
                    xmag,
                    ymag,
                    znear,
                    zfar,
                },
            ) => {
                assert_eq!(
                    (xmag, ymag, znear, zfar),
                    (o.xmag(), o.ymag(), o.znear(), o.zfar())
                );
            }
            other => panic!("projection kind differs: {other:?}"),
        }
        seen += 1;
    }
    assert_eq!(
        seen, 2,
        "Cameras.gltf has a perspective and an orthographic camera"
    );
}

#[test]
fn texture_transforms_are_read() {
    let Some(p) = corpus("glTF-Sample-Models/TextureTransformTest/glTF/TextureTransformTest.gltf")
    else {
        return;
    };
    let l = load_ok(&p);
    let g = gltf::Gltf::open(&p).unwrap();
    let mut with = 0;
    for gm in g.document.materials() {
        let m = &l.scene.assets.materials[l.materials[gm.index().unwrap()]];
        let info = gm.pbr_metallic_roughness().base_color_texture().unwrap();
        match (
            info.texture_transform(),
            m.base_color_texture.unwrap().transform,
        ) {
            (Some(t), Some(ours)) => {
                assert_eq!(ours.offset.to_array(), t.offset());
                assert_eq!(ours.rotation, t.rotation());
                assert_eq!(ours.scale.to_array(), t.scale());
                with += 1;
            }
            (None, None) => {}
            (a, b) => panic!(
                "material {:?}: file has a transform: {}, loaded: {b:?}",
                gm.index(),
                a.is_some()
            ),
        }
    }
    assert!(with >= 6, "{with}");
}

#[test]
fn morph_targets_and_weights() {
    let Some(p) = corpus("glTF-Sample-Models/SimpleMorph/glTF/SimpleMorph.gltf") else {
        return;
    };
    let l = load_ok(&p);
    let mesh = &l.scene.assets.meshes[l.meshes[0]];
    assert_eq!(mesh.weights, [0.5, 0.5]);
    assert_eq!(mesh.primitives[0].morph_targets.len(), 2);
    let node = l.nodes.node(0).unwrap();
    assert_eq!(l.scene.get::<MorphWeights>(node).unwrap().0, [0.5, 0.5]);
    // The weights animation has one value per target per keyframe.
    let ch = &l.animations[0].channels()[0];
    assert_eq!(ch.property(), armature_loader::Property::Weights);
    assert_eq!(ch.target(), node);
    let s = ch.sampler();
    assert_eq!(s.width(), 2);
    assert_eq!(s.values().len(), s.key_count() * 2);
}

#[test]
fn skins_and_animations_are_parsed() {
    let Some(dir) = corpus("glTF-Asset-Generator") else {
        return;
    };
    let l = load_ok(&dir.join("Animation_Skin/Animation_Skin_06.gltf"));
    assert_eq!(l.skins.len(), 2);
    for s in &l.skins {
        assert_eq!(s.inverse_bind_matrices.len(), s.joints.len());
        assert!(s.joint_nodes.iter().all(Option::is_some));
        for m in &s.inverse_bind_matrices {
            assert!(m.is_finite() && m.determinant().abs() > 1e-6);
        }
    }
    assert!(l.scene.iter::<SkinRef>().count() >= 1);
    for i in 0..6 {
        let l = load_ok(&dir.join(format!("Animation_Node/Animation_Node_{i:02}.gltf")));
        let a = &l.animations[0];
        assert!(a.duration() > 0.0);
        for ch in a.channels() {
            assert_eq!(l.nodes.index_of(ch.target()), Some(0));
            let times = ch.sampler().times();
            assert!(times.windows(2).all(|w| w[0] < w[1]));
        }
    }
}

#[test]
fn data_uris_of_both_mime_types_load() {
    // 3 vertices of a triangle, as octet-stream and as gltf-buffer.
    let floats: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    use base64::Engine;
    let b64 = base64::engine::general_purpose::STANDARD.encode(&floats);
    for mime in ["application/octet-stream", "application/gltf-buffer"] {
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}}],
            "bufferViews":[{{"buffer":0,"byteLength":36}}],
            "buffers":[{{"byteLength":36,"uri":"data:{mime};base64,{b64}"}}]}}"#
        );
        let l = load_bytes(json.as_bytes(), &LoadOptions::default()).unwrap();
        let p = &l.scene.assets.meshes[l.meshes[0]].primitives[0];
        assert_eq!(p.positions, [Vec3::ZERO, Vec3::X, Vec3::Y]);
        assert_eq!(p.normals, [Vec3::Z; 3], "flat normals of a CCW triangle");
    }
}

#[test]
fn lights_are_components() {
    let json = br#"{"asset":{"version":"2.0"},"extensionsUsed":["KHR_lights_punctual"],
        "extensions":{"KHR_lights_punctual":{"lights":[
            {"type":"spot","color":[1,0.5,0],"intensity":20,"range":9,"spot":{"innerConeAngle":0.1,"outerConeAngle":0.5}},
            {"type":"directional","intensity":3}]}},
        "scenes":[{"nodes":[0,1]}],
        "nodes":[{"extensions":{"KHR_lights_punctual":{"light":0}}},{"extensions":{"KHR_lights_punctual":{"light":1}}}]}"#;
    let l = load_bytes(json, &LoadOptions::default()).unwrap();
    let spot = l
        .scene
        .get::<armature_scenegraph::Light>(l.nodes.node(0).unwrap())
        .unwrap();
    assert_eq!(spot.color, Vec3::new(1.0, 0.5, 0.0));
    assert_eq!((spot.intensity, spot.range), (20.0, Some(9.0)));
    assert_eq!(
        spot.kind,
        armature_scenegraph::LightKind::Spot {
            inner_cone_angle: 0.1,
            outer_cone_angle: 0.5
        }
    );
    let sun = l
        .scene
        .get::<armature_scenegraph::Light>(l.nodes.node(1).unwrap())
        .unwrap();
    assert_eq!(
        (sun.kind, sun.color, sun.intensity),
        (armature_scenegraph::LightKind::Directional, Vec3::ONE, 3.0)
    );
    assert_eq!(
        l.nodes.source(l.nodes.node(1).unwrap()).unwrap().light,
        Some(1)
    );
}

#[test]
fn interleaved_buffers_with_mixed_component_types() {
    let Some(dir) = corpus("glTF-Asset-Generator/Buffer_Interleaved") else {
        return;
    };
    for i in 0..5 {
        let p = dir.join(format!("Buffer_Interleaved_{i:02}.gltf"));
        let g = gltf::Gltf::open(&p).unwrap();
        // The files really interleave: some view has a stride larger than one element.
        let strided = g.document.accessors().any(|a| {
            a.view()
                .and_then(|v| v.stride())
                .is_some_and(|s| s > a.size())
        });
        assert!(strided, "{i}: expected an interleaved buffer view");
        let l = load_ok(&p);
        let prim = &l.scene.assets.meshes[l.meshes[0]].primitives[0];
        let n = prim.positions.len();
        assert!(
            n > 0 && prim.uvs.len() == n && prim.colors.len() == n,
            "{i}"
        );
        // Normalized integer colours and texture coordinates land in [0, 1].
        assert!(
            prim.colors
                .iter()
                .all(|c| c.cmpge(Vec4::ZERO).all() && c.cmple(Vec4::ONE).all()),
            "{i}"
        );
        assert!(
            prim.uvs
                .iter()
                .all(|t| t.cmpge(Vec2::ZERO).all() && t.cmple(Vec2::ONE).all()),
            "{i}"
        );
    }
}

#[test]
fn a_very_deep_chain_loads_without_recursion() {
    // 20 000 nodes, each the only child of the previous one, each translated by +x.
    let n = 20_000;
    let nodes: Vec<serde_json::Value> = (0..n)
        .map(|i| {
            let mut v = serde_json::json!({"translation": [1.0, 0.0, 0.0]});
            if i + 1 < n {
                v["children"] = serde_json::json!([i + 1]);
            }
            v
        })
        .collect();
    let doc = serde_json::json!({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": nodes});
    let l = load_bytes(doc.to_string().as_bytes(), &LoadOptions::default()).unwrap();
    let last = l.nodes.node(n - 1).unwrap();
    assert_eq!(l.scene.depth(last).unwrap(), n - 1);
    assert_eq!(l.scene.world(last).unwrap().translation.x, n as f32);
}
