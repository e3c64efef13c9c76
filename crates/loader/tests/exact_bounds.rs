//! Exact world bounds of the sample files against independent tools: yourdfpy/trimesh
//! (`URDF.load(...).scene.bounds`, visual meshes, zero configuration) for the robots in
//! ../shared/urdf-samples, and gltf-transform 4 (`getBounds` of the default scene, the
//! numbers `gltf-transform inspect` prints, rounded) for ../shared/gltf-samples. Those
//! tools ignore skins and morph targets, so posed files are only checked against the
//! conservative box.

#![allow(clippy::excessive_precision)] // reference values as the tools printed them

use armature_loader::{LoadOptions, load};
use armature_scenegraph::{Aabb, MeshRef, SkinRef};
use glam::Vec3;

/// (URDF under urdf-samples, min, max) from yourdfpy 0.0.58 / trimesh 4.
const URDF: &[(&str, [f32; 3], [f32; 3])] = &[
    (
        "ur5/robots/ur_description/urdf/ur5_robot.urdf",
        [-0.073366, -0.110000, -0.048491],
        [0.856180, 0.204361, 0.157670],
    ),
    (
        "panda/robots/panda_description/urdf/panda.urdf",
        [-0.154086, -0.129392, 0.000000],
        [0.171189, 0.129935, 1.114663],
    ),
    (
        "pr2/robots/pr2_description/urdf/pr2.urdf",
        [-0.342938, -0.333375, -0.005000],
        [0.970287, 0.333375, 1.327125],
    ),
    (
        "icub/robots/icub_description/robots/icub.urdf",
        [-0.255500, -0.157215, -0.597565],
        [0.255500, 0.281101, 0.347355],
    ),
    (
        "romeo/robots/romeo_description/urdf/romeo.urdf",
        [-0.133571, -0.244899, -0.877520],
        [0.520240, 0.244899, 0.521745],
    ),
    (
        "solo12/robots/solo_description/robots/solo12.urdf",
        [-0.224100, -0.160400, -0.335993],
        [0.224100, 0.160400, 0.028000],
    ),
    (
        "synthetic/joint_zoo.urdf",
        [-0.100000, -0.301806, -0.050000],
        [0.390798, 0.100000, 0.417951],
    ),
];

/// (file under gltf-samples, min, max) from gltf-transform 4's `getBounds`.
const GLTF: &[(&str, [f32; 3], [f32; 3])] = &[
    (
        "glTF-Asset-Generator/Animation_Node/Animation_Node_00.gltf",
        [-0.300000, -0.300000, -0.300000],
        [0.300000, 0.300000, 0.300000],
    ),
    (
        "glTF-Asset-Generator/Animation_Node/Animation_Node_01.gltf",
        [-0.300000, -0.300000, -0.300000],
        [0.300000, 0.300000, 0.300000],
    ),
    (
        "glTF-Asset-Generator/Animation_Node/Animation_Node_02.gltf",
        [-0.300000, -0.300000, -0.300000],
        [0.300000, 0.300000, 0.300000],
    ),
    (
        "glTF-Asset-Generator/Animation_Node/Animation_Node_03.gltf",
        [-0.300000, -0.300000, -0.300000],
        [0.300000, 0.300000, 0.300000],
    ),
    (
        "glTF-Asset-Generator/Animation_Node/Animation_Node_04.gltf",
        [-0.300000, -0.300000, -0.300000],
        [0.300000, 0.300000, 0.300000],
    ),
    (
        "glTF-Asset-Generator/Animation_Node/Animation_Node_05.gltf",
        [-0.300000, -0.300000, -0.300000],
        [0.300000, 0.300000, 0.300000],
    ),
    (
        "glTF-Asset-Generator/Animation_NodeMisc/Animation_NodeMisc_00.gltf",
        [-0.300000, -0.300000, -0.300000],
        [0.300000, 0.300000, 0.300000],
    ),
    (
        "glTF-Asset-Generator/Animation_NodeMisc/Animation_NodeMisc_01.gltf",
        [-0.300000, -0.300000, -0.300000],
        [0.300000, 0.300000, 0.300000],
    ),
    (
        "glTF-Asset-Generator/Animation_NodeMisc/Animation_NodeMisc_02.gltf",
        [-0.300000, -0.300000, -0.300000],
        [0.300000, 0.300000, 0.300000],
    ),
    (
        "glTF-Asset-Generator/Animation_NodeMisc/Animation_NodeMisc_03.gltf",
        [-0.300000, -0.300000, -0.300000],
        [0.300000, 0.300000, 0.300000],
    ),
    (
        "glTF-Asset-Generator/Animation_NodeMisc/Animation_NodeMisc_04.gltf",
        [-0.350000, -0.150000, -0.150000],
        [0.350000, 0.150000, 0.150000],
    ),
    (
        "glTF-Asset-Generator/Animation_NodeMisc/Animation_NodeMisc_05.gltf",
        [-0.409808, -0.300000, -0.409808],
        [0.409808, 0.300000, 0.409808],
    ),
    (
        "glTF-Asset-Generator/Animation_NodeMisc/Animation_NodeMisc_06.gltf",
        [-0.409808, -0.300000, -0.409808],
        [0.409808, 0.300000, 0.409808],
    ),
    (
        "glTF-Asset-Generator/Animation_NodeMisc/Animation_NodeMisc_07.gltf",
        [-0.300000, -0.300000, -0.300000],
        [0.300000, 0.300000, 0.300000],
    ),
    (
        "glTF-Asset-Generator/Animation_Skin/Animation_Skin_00.gltf",
        [-0.250000, 0.000000, -0.500000],
        [0.250000, 0.000000, 0.500000],
    ),
    (
        "glTF-Asset-Generator/Animation_Skin/Animation_Skin_01.gltf",
        [-0.250000, 0.000000, -0.500000],
        [0.250000, 0.000000, 0.500000],
    ),
    (
        "glTF-Asset-Generator/Animation_Skin/Animation_Skin_02.gltf",
        [-0.500000, 0.000000, -0.250000],
        [0.500000, 0.000000, 0.250000],
    ),
    (
        "glTF-Asset-Generator/Animation_Skin/Animation_Skin_03.gltf",
        [-0.250000, 0.000000, -0.500000],
        [0.250000, 0.000000, 0.500000],
    ),
    (
        "glTF-Asset-Generator/Animation_Skin/Animation_Skin_04.gltf",
        [-0.250000, 0.000000, -0.500000],
        [0.250000, 0.000000, 0.500000],
    ),
    (
        "glTF-Asset-Generator/Animation_Skin/Animation_Skin_05.gltf",
        [-0.250000, -0.000000, -0.500000],
        [0.250000, 0.143301, 0.500000],
    ),
    (
        "glTF-Asset-Generator/Animation_Skin/Animation_Skin_06.gltf",
        [-0.480000, -0.480000, -0.300000],
        [0.480000, 0.480000, 0.300000],
    ),
    (
        "glTF-Asset-Generator/Animation_Skin/Animation_Skin_07.gltf",
        [-0.250000, 0.000000, -0.400000],
        [0.250000, 0.000000, 0.400000],
    ),
    (
        "glTF-Asset-Generator/Animation_Skin/Animation_Skin_08.gltf",
        [-0.250000, 0.000000, -0.400000],
        [0.250000, 0.250000, 0.600000],
    ),
    (
        "glTF-Asset-Generator/Animation_Skin/Animation_Skin_09.gltf",
        [-0.375000, 0.000000, -0.250000],
        [0.375000, 0.000000, 0.500000],
    ),
    (
        "glTF-Asset-Generator/Animation_SkinType/Animation_SkinType_00.gltf",
        [-0.250000, 0.000000, -0.500000],
        [0.250000, 0.000000, 0.500000],
    ),
    (
        "glTF-Asset-Generator/Animation_SkinType/Animation_SkinType_01.gltf",
        [-0.250000, 0.000000, -0.500000],
        [0.250000, 0.000000, 0.500000],
    ),
    (
        "glTF-Asset-Generator/Animation_SkinType/Animation_SkinType_02.gltf",
        [-0.250000, 0.000000, -0.500000],
        [0.250000, 0.000000, 0.500000],
    ),
    (
        "glTF-Asset-Generator/Animation_SkinType/Animation_SkinType_03.gltf",
        [-0.250000, 0.000000, -0.500000],
        [0.250000, 0.000000, 0.500000],
    ),
    (
        "glTF-Asset-Generator/Buffer_Interleaved/Buffer_Interleaved_00.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Buffer_Interleaved/Buffer_Interleaved_01.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Buffer_Interleaved/Buffer_Interleaved_02.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Buffer_Interleaved/Buffer_Interleaved_03.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Buffer_Interleaved/Buffer_Interleaved_04.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_00.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_01.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_02.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_03.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_04.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_05.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_06.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_07.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_08.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_09.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_10.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_11.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_12.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_13.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_14.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_15.gltf",
        [-0.500000, -0.500000, 0.000000],
        [0.500000, 0.500000, 0.000000],
    ),
    (
        "glTF-Asset-Generator/Node_Attribute/Node_Attribute_00.gltf",
        [-7.500000, -2.500000, -7.500000],
        [7.500000, 7.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_Attribute/Node_Attribute_01.gltf",
        [-9.500000, -1.000000, -9.500000],
        [7.500000, 9.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_Attribute/Node_Attribute_02.gltf",
        [-9.500000, -2.500000, -7.500000],
        [7.500000, 7.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_Attribute/Node_Attribute_03.gltf",
        [-7.500000, -1.000000, -7.500000],
        [7.500000, 9.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_Attribute/Node_Attribute_04.gltf",
        [-7.500000, -2.500000, -9.500000],
        [7.500000, 7.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_Attribute/Node_Attribute_05.gltf",
        [-7.500000, -2.500000, -7.500000],
        [7.500000, 7.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_Attribute/Node_Attribute_06.gltf",
        [-9.000000, -3.000000, -9.000000],
        [7.500000, 9.000000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_Attribute/Node_Attribute_07.gltf",
        [-7.500000, -1.000000, -7.500000],
        [7.500000, 11.000000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_Attribute/Node_Attribute_08.gltf",
        [-7.500000, -1.000000, -7.500000],
        [7.500000, 11.000000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_00.gltf",
        [-7.500000, -1.000000, -7.500000],
        [7.500000, 9.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_01.gltf",
        [-7.500000, -1.000000, -7.500000],
        [7.500000, 9.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_02.gltf",
        [-7.500000, -5.500000, -7.500000],
        [7.500000, 4.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_03.gltf",
        [-7.500000, -5.500000, -7.500000],
        [7.500000, 4.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_04.gltf",
        [-7.500000, -1.000000, -7.500000],
        [7.500000, 9.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_05.gltf",
        [-7.500000, -5.500000, -7.500000],
        [7.500000, 4.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_06.gltf",
        [-7.500000, -5.500000, -7.500000],
        [7.500000, 4.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_07.gltf",
        [-7.500000, -1.000000, -7.500000],
        [7.500000, 9.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_08.gltf",
        [-7.500000, -5.500000, -7.500000],
        [7.500000, 4.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_09.gltf",
        [-7.500000, -5.500000, -7.500000],
        [7.500000, 4.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_10.gltf",
        [-7.500000, -1.000000, -7.500000],
        [7.500000, 9.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_11.gltf",
        [-7.500000, -5.500000, -7.500000],
        [7.500000, 4.500000, 7.500000],
    ),
    (
        "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_12.gltf",
        [-7.500000, -5.500000, -7.500000],
        [7.500000, 4.500000, 7.500000],
    ),
    (
        "glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb",
        [-371.692263, -180.971558, -139.999993],
        [371.692169, 92.041562, 127.999996],
    ),
    (
        "glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf",
        [-1.000000, -1.000000, -1.000000],
        [1.000000, 1.000000, 1.000000],
    ),
    (
        "glTF-Sample-Models/BoxTextured/glTF-Binary/BoxTextured.glb",
        [-0.500000, -0.500000, -0.500000],
        [0.500000, 0.500000, 0.500000],
    ),
    (
        "glTF-Sample-Models/BoxTextured/glTF-Embedded/BoxTextured.gltf",
        [-0.500000, -0.500000, -0.500000],
        [0.500000, 0.500000, 0.500000],
    ),
    (
        "glTF-Sample-Models/BoxTextured/glTF/BoxTextured.gltf",
        [-0.500000, -0.500000, -0.500000],
        [0.500000, 0.500000, 0.500000],
    ),
    (
        "glTF-Sample-Models/Cameras/glTF/Cameras.gltf",
        [0.000000, 0.000000, -0.707592],
        [1.000000, 0.706622, 0.000000],
    ),
    (
        "glTF-Sample-Models/MorphPrimitivesTest/glTF/MorphPrimitivesTest.gltf",
        [-0.500000, 0.000000, -0.500000],
        [0.500000, 0.000000, 0.500000],
    ),
    (
        "glTF-Sample-Models/MultipleScenes/glTF-Embedded/MultipleScenes.gltf",
        [0.000000, 0.000000, 0.000000],
        [1.000000, 1.000000, 0.000000],
    ),
    (
        "glTF-Sample-Models/SimpleMeshes/glTF-Embedded/SimpleMeshes.gltf",
        [0.000000, 0.000000, 0.000000],
        [2.000000, 1.000000, 0.000000],
    ),
    (
        "glTF-Sample-Models/SimpleMorph/glTF/SimpleMorph.gltf",
        [0.000000, 0.000000, 0.000000],
        [1.000000, 0.500000, 0.000000],
    ),
    (
        "glTF-Sample-Models/SimpleSparseAccessor/glTF-Embedded/SimpleSparseAccessor.gltf",
        [0.000000, 0.000000, 0.000000],
        [6.000000, 4.000000, 0.000000],
    ),
    (
        "glTF-Sample-Models/TextureTransformTest/glTF/TextureTransformTest.gltf",
        [-1.600000, -1.141267, 0.000000],
        [1.600000, 1.050000, 0.010000],
    ),
    (
        "glTF-Sample-Models/Triangle/glTF-Embedded/Triangle.gltf",
        [0.000000, 0.000000, 0.000000],
        [1.000000, 1.000000, 0.000000],
    ),
];

fn check(name: &str, b: Aabb, min: [f32; 3], max: [f32; 3], tol: f32) {
    let (min, max) = (Vec3::from(min), Vec3::from(max));
    let scale = (max - min).max_element().max(1e-3);
    let err = (b.min - min).abs().max((b.max - max).abs()).max_element();
    assert!(
        err <= tol * scale,
        "{name}: {:?}..{:?}, expected {min:?}..{max:?} (off by {err})",
        b.min,
        b.max
    );
}

fn contains(outer: Aabb, inner: Aabb) -> bool {
    let eps = 1e-5 * (outer.max - outer.min).max_element().max(1.0);
    (outer.min - eps).cmple(inner.min).all() && (outer.max + eps).cmpge(inner.max).all()
}

#[test]
fn robot_bounds_match_yourdfpy() {
    let Some(dir) = armature_testdata::shared_dir("urdf-samples") else {
        return;
    };
    for &(file, min, max) in URDF {
        let mut loaded = load(dir.join(file), &LoadOptions::default()).unwrap();
        loaded.scene.update();
        let b = loaded.scene.bounds().unwrap();
        // trimesh tessellates URDF cylinders and spheres otherwise than Armature does.
        check(file, b, min, max, 2e-4);
        assert!(
            contains(loaded.scene.culling_bounds().unwrap(), b),
            "{file}"
        );
    }
}

#[test]
fn the_issue_s_examples_are_no_longer_over_estimated() {
    let Some(dir) = armature_testdata::shared_dir("urdf-samples") else {
        return;
    };
    let mut panda = load(dir.join(URDF[1].0), &LoadOptions::default()).unwrap();
    panda.scene.update();
    let x = panda.scene.bounds().unwrap().max.x;
    assert!((x - 0.1712).abs() < 5e-4, "{x}");
    assert!(panda.scene.culling_bounds().unwrap().max.x > 0.175);
    let mut romeo = load(dir.join(URDF[4].0), &LoadOptions::default()).unwrap();
    romeo.scene.update();
    let b = romeo.scene.bounds().unwrap();
    assert!(
        (b.max.y - 0.2449).abs() < 5e-4 && (b.min.y + 0.2449).abs() < 5e-4,
        "{b:?}"
    );
}

#[test]
fn gltf_bounds_match_gltf_transform() {
    let Some(dir) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let mut compared = 0;
    for &(file, min, max) in GLTF {
        let mut loaded = load(dir.join(file), &LoadOptions::default()).unwrap();
        let scene = &mut loaded.scene;
        scene.update();
        let b = scene.bounds().unwrap();
        assert!(contains(scene.culling_bounds().unwrap(), b), "{file}");
        let posed = scene.iter::<SkinRef>().next().is_some()
            || scene.iter::<MeshRef>().any(|(_, m)| {
                let mesh = &scene.assets.meshes[m.0];
                mesh.morph_target_count() > 0
            });
        if posed {
            continue;
        }
        check(file, b, min, max, 1e-5);
        compared += 1;
    }
    assert!(compared >= 60, "{compared}");
}

#[test]
fn engine_y_max_is_the_vertices_not_the_rotated_boxes() {
    let Some(dir) = armature_testdata::shared_dir("gltf-samples") else {
        return;
    };
    let file = "glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb";
    let mut loaded = load(dir.join(file), &LoadOptions::default()).unwrap();
    loaded.scene.update();
    let y = loaded.scene.bounds().unwrap().max.y;
    assert!((y - 92.0416).abs() < 1e-2, "{y}");
    assert!(loaded.scene.culling_bounds().unwrap().max.y > 110.0);
}
