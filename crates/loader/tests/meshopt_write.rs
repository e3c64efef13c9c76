//! `convert … --meshopt` (the writer's [`Export::compress_meshopt`]): the samples written
//! with EXT_meshopt_compression load back exactly as written without it (the codecs are
//! lossless on Armature's floats and indices, up to the rotation of a triangle's corners
//! that the TRIANGLES codec may make), are smaller, and the Khronos validator
//! accepts them (when its npm package is installed, as `.ci/run` does).
#![cfg(feature = "meshopt")]

mod validator;

use validator::Validator;

use std::path::{Path, PathBuf};

use armature_loader::gltf::write::{self, Export};
use armature_loader::{LoadOptions, Loaded, load};
use armature_scenegraph::{MeshRef, Scene};

const SAMPLES: &[&str] = &[
    "glTF-Sample-Models/BoxTextured/glTF-Binary/BoxTextured.glb",
    "glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf",
    "glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb",
    "glTF-Asset-Generator/Animation_Node/Animation_Node_01.gltf",
    "glTF-Asset-Generator/Animation_Skin/Animation_Skin_01.gltf",
    "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_09.gltf",
];

/// One primitive's positions and normals (as bits), indices and morph target count.
type PrimitiveData = (Vec<[u32; 3]>, Vec<[u32; 3]>, Option<Vec<u32>>, usize);

/// Every drawn primitive's data, in scene order, bit for bit.
fn geometry(scene: &Scene) -> Vec<PrimitiveData> {
    scene
        .iter_pre_order()
        .filter_map(|id| scene.get::<MeshRef>(id).ok())
        .flat_map(|MeshRef(m)| scene.assets.meshes[*m].primitives.iter())
        .map(|p| {
            (
                p.positions
                    .iter()
                    .map(|v| v.to_array().map(f32::to_bits))
                    .collect(),
                p.normals
                    .iter()
                    .map(|v| v.to_array().map(f32::to_bits))
                    .collect(),
                p.indices.as_ref().map(|i| {
                    if p.topology != armature_scenegraph::Topology::Triangles {
                        return i.clone();
                    }
                    // The TRIANGLES codec may rotate a triangle's corners (keeping its
                    // winding): each triangle from its smallest index.
                    i.chunks_exact(3)
                        .flat_map(|c| {
                            let k = (0..3).min_by_key(|&k| c[k]).unwrap_or(0);
                            [c[k], c[(k + 1) % 3], c[(k + 2) % 3]]
                        })
                        .collect()
                }),
                p.morph_targets.len(),
            )
        })
        .collect()
}

fn write_both(l: &Loaded, dir: &Path, stem: &str) -> (Export, Export, PathBuf) {
    let plain = write::export_with_animations(&l.scene, &l.animations).unwrap();
    let mut packed = plain.clone();
    packed.compress_meshopt().unwrap();
    plain
        .write_glb(&dir.join(format!("{stem}.plain.glb")))
        .unwrap();
    let path = dir.join(format!("{stem}.glb"));
    packed.write_glb(&path).unwrap();
    packed
        .write_gltf(&dir.join(format!("{stem}.gltf")))
        .unwrap();
    (plain, packed, path)
}

#[test]
fn written_meshopt_files_load_back_as_written() {
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for rel in SAMPLES {
        let l = load(root.join(rel), &LoadOptions::default()).unwrap();
        let stem = Path::new(rel).file_stem().unwrap().to_str().unwrap();
        let (plain, packed, path) = write_both(&l, dir.path(), stem);
        // The reference: the same scene written without compression, loaded back.
        let l = load(
            dir.path().join(format!("{stem}.plain.glb")),
            &LoadOptions::default(),
        )
        .unwrap();
        assert_eq!(
            packed.json["extensionsRequired"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|e| *e == "EXT_meshopt_compression")
                .count(),
            1,
            "{rel}"
        );
        assert_eq!(
            packed.json["buffers"][1]["byteLength"],
            plain.bin.len(),
            "{rel}"
        );
        assert!(packed.json["buffers"][1].get("uri").is_none());
        // (A few vertices do not pay for the codecs' headers.)
        if plain.bin.len() > 4096 {
            assert!(packed.bin.len() < plain.bin.len(), "{rel}: not smaller");
        }
        for p in [path.clone(), path.with_extension("gltf")] {
            let back = load(&p, &LoadOptions::default()).unwrap();
            assert_eq!(geometry(&back.scene), geometry(&l.scene), "{}", p.display());
            assert_eq!(back.animations.len(), l.animations.len());
            let worlds = |s: &Scene| -> Vec<[f32; 16]> {
                s.iter_pre_order()
                    .map(|id| glam::Mat4::from(s.world(id).unwrap()).to_cols_array())
                    .collect()
            };
            assert_eq!(worlds(&back.scene), worlds(&l.scene), "{}", p.display());
            let d = armature_loader::inspect::Inspection::new("x", &back).to_json();
            for m in d["meshes"].as_array().unwrap() {
                assert_eq!(m["compression"], "EXT_meshopt_compression", "{rel}");
            }
        }
    }
}

#[test]
fn the_validator_accepts_written_meshopt_files() {
    let Some(validator) = Validator::find() else {
        return;
    };
    let Some(root) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for rel in SAMPLES {
        let l = load(root.join(rel), &LoadOptions::default()).unwrap();
        let stem = Path::new(rel).file_stem().unwrap().to_str().unwrap();
        let (_, _, path) = write_both(&l, dir.path(), stem);
        files.push(path.clone());
        files.push(path.with_extension("gltf"));
    }
    let reports = validator.reports(&files);
    for r in &reports {
        assert_eq!(r["errors"], 0, "{r}");
    }
}
