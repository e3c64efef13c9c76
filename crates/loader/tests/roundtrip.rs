//! The writer: every corpus asset, written as `.glb`, as `.gltf` + `.bin` and as an
//! embedded `.gltf`, loads back with the same hierarchy, transforms (TRS stays TRS, a
//! matrix stays a matrix), world matrices, meshes, materials, textures, cameras and
//! lights. The written files are also checked by the Khronos glTF-Validator when node
//! and the npm package `gltf-validator` are available (see `validator_accepts_…`).

mod validator;

use validator::Validator;

use std::path::{Path, PathBuf};

use armature_loader::gltf::write::{self, export};
use armature_loader::{LoadOptions, Loaded, load, load_bytes};
use armature_scenegraph::{Camera, Light, LightKind, Material, MeshRef, Scene, Transform};
use glam::{Quat, Vec3};

fn corpus_files() -> Option<Vec<PathBuf>> {
    let root = armature_testdata::shared_dir("gltf-samples")?;
    fn walk(d: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() && !p.ends_with("expected") {
                walk(&p, out);
            } else if p.extension().is_some_and(|e| e == "gltf" || e == "glb") {
                out.push(p);
            }
        }
    }
    let mut v = Vec::new();
    walk(&root, &mut v);
    v.sort();
    Some(v)
}

fn no_images() -> LoadOptions {
    LoadOptions {
        skip_images: true,
        ..Default::default()
    }
}

/// Asserts that two scenes are the same in everything the writer writes.
fn assert_same(a: &Scene, b: &Scene, what: &str) {
    let (oa, ob): (Vec<_>, Vec<_>) = (a.iter_pre_order().collect(), b.iter_pre_order().collect());
    assert_eq!(oa.len(), ob.len(), "{what}: node count");
    for (i, (&na, &nb)) in oa.iter().zip(&ob).enumerate() {
        let w = format!("{what}: node {i}");
        assert_eq!(a.name(na).unwrap(), b.name(nb).unwrap(), "{w}");
        assert_eq!(a.depth(na).unwrap(), b.depth(nb).unwrap(), "{w}");
        let (la, lb) = (a.local(na).unwrap(), b.local(nb).unwrap());
        assert_eq!(la.is_matrix(), lb.is_matrix(), "{w}: transform kind");
        assert!(
            la.to_affine().abs_diff_eq(lb.to_affine(), 1e-6),
            "{w}: local {la:?} vs {lb:?}"
        );
        let (wa, wb) = (a.world(na).unwrap(), b.world(nb).unwrap());
        let scale = glam::Mat4::from(wa)
            .to_cols_array()
            .iter()
            .fold(1f32, |m, v| m.max(v.abs()));
        assert!(wa.abs_diff_eq(wb, 1e-6 * scale), "{w}: world");
        match (a.get::<MeshRef>(na), b.get::<MeshRef>(nb)) {
            (Ok(ma), Ok(mb)) => {
                let (ma, mb) = (&a.assets.meshes[ma.0], &b.assets.meshes[mb.0]);
                assert_eq!(ma.name, mb.name, "{w}");
                assert_eq!(ma.weights, mb.weights, "{w}");
                assert_eq!(ma.primitives.len(), mb.primitives.len(), "{w}");
                for (pa, pb) in ma.primitives.iter().zip(&mb.primitives) {
                    assert_eq!(pa.topology, pb.topology, "{w}");
                    assert_eq!(pa.positions, pb.positions, "{w}");
                    assert_eq!(pa.normals, pb.normals, "{w}");
                    assert_eq!(pa.tangents, pb.tangents, "{w}");
                    assert_eq!(pa.uvs, pb.uvs, "{w}");
                    assert_eq!(pa.colors, pb.colors, "{w}");
                    assert_eq!(pa.indices, pb.indices, "{w}");
                    assert_eq!(pa.morph_targets, pb.morph_targets, "{w}");
                    let mat = |s: &Scene, m: Option<armature_scenegraph::MaterialId>| {
                        m.map(|m| {
                            let x = &s.assets.materials[m];
                            // Texture ids differ between scenes; compare the rest.
                            Material {
                                base_color_texture: None,
                                metallic_roughness_texture: None,
                                normal_texture: None,
                                occlusion_texture: None,
                                emissive_texture: None,
                                ..x.clone()
                            }
                        })
                    };
                    assert_eq!(mat(a, pa.material), mat(b, pb.material), "{w}: material");
                }
            }
            (Err(_), Err(_)) => {}
            other => panic!("{w}: mesh presence differs: {other:?}"),
        }
        assert_eq!(
            a.get::<Camera>(na).ok(),
            b.get::<Camera>(nb).ok(),
            "{w}: camera"
        );
        assert_eq!(
            a.get::<Light>(na).ok(),
            b.get::<Light>(nb).ok(),
            "{w}: light"
        );
    }
}

#[test]
fn every_corpus_asset_round_trips_through_all_three_containers() {
    let Some(files) = corpus_files() else { return };
    let dir = tempfile::tempdir().unwrap();
    for f in &files {
        let a = load(f, &no_images()).unwrap();
        let e = export(&a.scene).unwrap();
        let what = f.display().to_string();
        let glb = load_bytes(&e.to_glb().unwrap(), &LoadOptions::default()).unwrap();
        assert_same(&a.scene, &glb.scene, &format!("{what} (glb)"));
        let emb = load_bytes(e.to_gltf_embedded().as_bytes(), &LoadOptions::default()).unwrap();
        assert_same(&a.scene, &emb.scene, &format!("{what} (embedded)"));
        let out = dir.path().join(format!(
            "{} copy.gltf",
            f.file_stem().unwrap().to_str().unwrap()
        ));
        e.write_gltf(&out).unwrap();
        let sep = load(&out, &LoadOptions::default()).unwrap();
        assert_same(&a.scene, &sep.scene, &format!("{what} (gltf + bin)"));
        assert!(
            glb.warnings.is_empty() && sep.warnings.is_empty(),
            "{what}: {:?}",
            sep.warnings
        );
    }
}

#[test]
fn textures_round_trip_pixel_exact() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let a = load(
        root.join("glTF-Sample-Models/BoxTextured/glTF-Binary/BoxTextured.glb"),
        &LoadOptions::default(),
    )
    .unwrap();
    let bytes = export(&a.scene).unwrap().to_glb().unwrap();
    let b = load_bytes(&bytes, &LoadOptions::default()).unwrap();
    assert_same(&a.scene, &b.scene, "BoxTextured");
    let (ma, mb) = (
        &a.scene.assets.materials[a.materials[0]],
        &b.scene.assets.materials[b.materials[0]],
    );
    let (ta, tb) = (
        &a.scene.assets.textures[ma.base_color_texture.unwrap().texture],
        &b.scene.assets.textures[mb.base_color_texture.unwrap().texture],
    );
    assert_eq!(
        (ta.width, ta.height, &ta.sampler),
        (tb.width, tb.height, &tb.sampler)
    );
    assert!(ta.rgba8 == tb.rgba8, "pixels differ after PNG re-encoding");
}

/// A hand-built scene with everything the writer covers.
fn sample_scene() -> Scene {
    let mut s = Scene::new();
    let mat = s.assets.materials.insert(Material {
        name: Some("glow".into()),
        emissive: Vec3::new(1.0, 0.5, 0.0),
        emissive_strength: 4.0,
        unlit: true,
        double_sided: true,
        alpha_mode: armature_scenegraph::AlphaMode::Mask { cutoff: 0.25 },
        ..Material::from_color(Vec3::new(0.2, 0.4, 0.6))
    });
    let mut prim = armature_scenegraph::Primitive::triangles(
        vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        vec![0, 1, 2],
    );
    prim.normals = vec![Vec3::Z; 3];
    prim.material = Some(mat);
    let mesh = s
        .assets
        .meshes
        .insert(armature_scenegraph::Mesh::from_primitive(
            Some("tri".into()),
            prim,
        ));
    let root = s
        .spawn_named(
            "root",
            None,
            Transform::from_translation(Vec3::new(1.0, 2.0, 3.0)),
        )
        .unwrap();
    let shear = glam::Affine3A::from_cols_array(&[1., 0., 0., 0.5, 1., 0., 0., 0., 1., 4., 5., 6.]);
    let skewed = s
        .spawn_named("skewed", Some(root), Transform::Matrix(shear))
        .unwrap();
    s.insert(skewed, MeshRef(mesh)).unwrap();
    let cam = s
        .spawn_named(
            "cam",
            Some(root),
            Transform::from_rotation(Quat::from_rotation_y(0.5)),
        )
        .unwrap();
    s.insert(
        cam,
        Camera {
            name: Some("eye".into()),
            projection: armature_scenegraph::Projection::Perspective {
                yfov: 0.8,
                aspect_ratio: Some(1.5),
                znear: 0.1,
                zfar: None,
            },
        },
    )
    .unwrap();
    let lamp = s
        .spawn_named(
            "lamp",
            None,
            Transform::from_scale(Vec3::new(1.0, -1.0, 2.0)),
        )
        .unwrap();
    s.insert(
        lamp,
        Light {
            name: None,
            color: Vec3::new(1.0, 0.9, 0.8),
            intensity: 5.0,
            range: Some(10.0),
            kind: LightKind::Spot {
                inner_cone_angle: 0.2,
                outer_cone_angle: 0.6,
            },
        },
    )
    .unwrap();
    let bulb = s.spawn(Some(lamp), Transform::IDENTITY).unwrap();
    s.insert(bulb, MeshRef(mesh)).unwrap();
    s.update();
    s
}

#[test]
fn a_hand_built_scene_round_trips_with_extensions() {
    let s = sample_scene();
    let e = export(&s).unwrap();
    // The shear matrix is kept exactly, with a warning that glTF forbids it.
    assert!(
        e.warnings.iter().any(|w| w.contains("shear")),
        "{:?}",
        e.warnings
    );
    let used = e.json["extensionsUsed"].as_array().unwrap();
    for ext in [
        "KHR_lights_punctual",
        "KHR_materials_unlit",
        "KHR_materials_emissive_strength",
    ] {
        assert!(used.iter().any(|u| u == ext), "{ext}");
    }
    let b = load_bytes(&e.to_glb().unwrap(), &LoadOptions::default()).unwrap();
    assert_same(&s, &b.scene, "sample scene");
    // The shared mesh is written once.
    assert_eq!(b.scene.assets.meshes.len(), 1);
}

#[test]
fn write_chooses_the_container_by_extension() {
    let dir = tempfile::tempdir().unwrap();
    let s = sample_scene();
    write::write(&s, dir.path().join("a.glb")).unwrap();
    assert_eq!(
        &std::fs::read(dir.path().join("a.glb")).unwrap()[..4],
        b"glTF"
    );
    write::write(&s, dir.path().join("b.gltf")).unwrap();
    assert!(dir.path().join("b.bin").is_file());
    assert!(matches!(
        write::write(&s, dir.path().join("c.obj")),
        Err(armature_loader::WriteError::UnsupportedFormat { .. })
    ));
    let l: Loaded = load(dir.path().join("b.gltf"), &LoadOptions::default()).unwrap();
    assert_same(&s, &l.scene, "b.gltf");
}

#[test]
fn validator_accepts_the_written_files() {
    let Some(validator) = Validator::find() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let mut written = Vec::new();
    let s = sample_scene();
    let mut scenes = vec![("sample".to_owned(), s)];
    if let Some(files) = corpus_files() {
        for f in files {
            // Images decoded and re-encoded only for the small textured boxes.
            let images = f.to_str().unwrap().contains("BoxTextured")
                || f.to_str().unwrap().contains("TextureTransform");
            let opts = LoadOptions {
                skip_images: !images,
                ..Default::default()
            };
            let l = load(&f, &opts).unwrap();
            scenes.push((f.file_stem().unwrap().to_str().unwrap().to_owned(), l.scene));
        }
    }
    for (i, (name, scene)) in scenes.iter().enumerate() {
        let glb = dir.path().join(format!("{i}_{name}.glb"));
        let gltf = dir.path().join(format!("{i}_{name}.gltf"));
        write::write(scene, &glb).unwrap();
        write::write(scene, &gltf).unwrap();
        written.push(glb);
        written.push(gltf);
    }
    let reports = validator.reports(&written);
    let failures: Vec<String> = reports
        .iter()
        .filter(|r| r["errors"].as_u64().unwrap() > 0)
        .map(|r| format!("{}: {}", r["file"].as_str().unwrap(), r["messages"]))
        .collect();
    let count = reports.len();
    let warnings: u64 = reports
        .iter()
        .map(|r| r["warnings"].as_u64().unwrap())
        .sum();
    eprintln!(
        "gltf-validator: {count} written files, 0 errors allowed, {warnings} warnings in all"
    );
    assert!(
        failures.is_empty(),
        "validator errors:\n{}",
        failures.join("\n")
    );
}

/// glTF has no per-node material: a `MaterialRef` override is written as a copy of the
/// mesh with the override on its primitives, shared by every node with the same pair.
#[test]
fn per_node_material_overrides_become_mesh_variants() {
    use armature_scenegraph::{MaterialRef, Mesh, Primitive};
    let mut s = Scene::new();
    let blue = s
        .assets
        .materials
        .insert(Material::from_color(Vec3::new(0.0, 0.0, 1.0)));
    let red = s
        .assets
        .materials
        .insert(Material::from_color(Vec3::new(1.0, 0.0, 0.0)));
    let mut tri = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
    tri.material = Some(blue);
    let mesh = s
        .assets
        .meshes
        .insert(Mesh::from_primitive(Some("tri".into()), tri));
    let names = ["plain", "red_a", "red_b"];
    for (i, name) in names.iter().enumerate() {
        let n = s
            .spawn_named(*name, None, Transform::from_translation(Vec3::X * i as f32))
            .unwrap();
        s.insert(n, MeshRef(mesh)).unwrap();
        if i > 0 {
            s.insert(n, MaterialRef(red)).unwrap();
        }
    }
    let exported = export(&s).unwrap();
    assert!(exported.warnings.is_empty(), "{:?}", exported.warnings);
    assert_eq!(
        exported.json["meshes"].as_array().unwrap().len(),
        2,
        "one variant for both red nodes"
    );
    let back = load_bytes(&exported.to_glb().unwrap(), &no_images()).unwrap();
    let color_of = |name: &str| {
        let n = back.scene.find_by_name(name).unwrap();
        let MeshRef(m) = *back.scene.get::<MeshRef>(n).unwrap();
        let mat = back.scene.assets.meshes[m].primitives[0].material.unwrap();
        back.scene.assets.materials[mat].base_color.truncate()
    };
    assert_eq!(color_of("plain"), Vec3::new(0.0, 0.0, 1.0));
    assert_eq!(color_of("red_a"), Vec3::new(1.0, 0.0, 0.0));
    assert_eq!(color_of("red_b"), Vec3::new(1.0, 0.0, 0.0));
}

/// glTF has no joints: writing a robot says so instead of dropping them silently, and the
/// node keeps the joint's current pose.
#[test]
fn joints_are_reported_when_written_to_gltf() {
    use armature_kinematics::Joint;
    let mut s = Scene::new();
    let base = s.spawn_named("base", None, Transform::IDENTITY).unwrap();
    let arm = s
        .spawn_named("arm", Some(base), Transform::IDENTITY)
        .unwrap();
    let mut joint = Joint::continuous("elbow", Vec3::Z)
        .unwrap()
        .with_origin(Transform::from_translation(Vec3::Y))
        .unwrap();
    joint.set_position(&[0.5]).unwrap();
    s.set_local(arm, joint.local_transform()).unwrap();
    s.insert(arm, joint).unwrap();
    let exported = export(&s).unwrap();
    assert_eq!(exported.warnings.len(), 1, "{:?}", exported.warnings);
    assert!(
        exported.warnings[0].contains("joint"),
        "{:?}",
        exported.warnings
    );
    let back = load_bytes(&exported.to_glb().unwrap(), &no_images()).unwrap();
    let arm_back = back.scene.find_by_name("arm").unwrap();
    assert!(
        back.scene
            .world(arm_back)
            .unwrap()
            .abs_diff_eq(s.compute_world(arm).unwrap(), 1e-6)
    );
}

#[test]
fn an_inconsistent_primitive_is_a_bad_mesh_error_with_the_mesh_error_as_source() {
    use armature_scenegraph::{Mesh, Primitive};
    let mut s = Scene::new();
    let mesh = Mesh {
        name: Some("broken".into()),
        primitives: vec![Primitive {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            indices: Some(vec![0, 1, 7]),
            ..Default::default()
        }],
        weights: Vec::new(),
    };
    let id = s.assets.meshes.insert(mesh);
    let n = s.spawn(None, Transform::IDENTITY).unwrap();
    s.insert(n, MeshRef(id)).unwrap();
    let e = export(&s).unwrap_err();
    match &e {
        armature_loader::WriteError::BadMesh {
            mesh, primitive, ..
        } => assert_eq!((mesh.as_deref(), *primitive), (Some("broken"), 0)),
        other => panic!("{other:?}"),
    }
    let source = std::error::Error::source(&e)
        .and_then(|s| s.downcast_ref::<armature_scenegraph::mesh::MeshError>());
    assert!(source.is_some(), "{e:?}");
    assert!(e.to_string().contains('7'), "{e}");
}
