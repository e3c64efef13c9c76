#!/usr/bin/env bash
# Regenerates the compressed glTF fixtures of this folder from ../shared/gltf-samples with
# gltf-transform 4.5.1 (npm @gltf-transform/cli, meshoptimizer). The outputs are committed, so
# the tests need no npm; rerun this only to change them:
#   npm install --prefix node-tools @gltf-transform/cli@4.5.1 meshoptimizer   # in the repo root
#   bash crates/loader/tests/data/compressed/make.sh
# What each file exercises is listed in README.md beside this script.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../../../.." && pwd)"
samples="${SAMPLES:-$root/../shared/gltf-samples}"
gt="${GLTF_TRANSFORM:-$root/node-tools/node_modules/.bin/gltf-transform}"
km="$samples/glTF-Sample-Models"
ag="$samples/glTF-Asset-Generator"
cd "$here"
# KHR_mesh_quantization: int16 positions, int8 normals, uint16 UVs (where they lie in [0, 1]).
"$gt" quantize "$km/BoxTextured/glTF-Binary/BoxTextured.glb" box_quantized.glb
"$gt" quantize "$km/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf" morph_cube_quantized.glb
# EXT_meshopt_compression (with KHR_mesh_quantization): ATTRIBUTES + OCTAHEDRAL normals,
# TRIANGLES indices, a fallback buffer with a byteLength and no uri.
"$gt" meshopt "$km/BoxTextured/glTF-Binary/BoxTextured.glb" box_meshopt.glb
"$gt" meshopt "$km/BoxTextured/glTF-Binary/BoxTextured.glb" box_meshopt.gltf
# Morph targets with OCTAHEDRAL tangents (and their deltas).
"$gt" meshopt "$km/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf" morph_cube_meshopt.glb
# EXPONENTIAL translation and scale outputs, QUATERNION rotation outputs.
"$gt" meshopt "$ag/Animation_Node/Animation_Node_00.gltf" anim_translation_meshopt.glb
"$gt" meshopt "$ag/Animation_Node/Animation_Node_01.gltf" anim_rotation_meshopt.glb
"$gt" meshopt "$ag/Animation_Node/Animation_Node_02.gltf" anim_scale_meshopt.glb
# INDICES mode (line strip indices), and points without indices.
"$gt" meshopt "$ag/Mesh_PrimitiveMode/Mesh_PrimitiveMode_09.gltf" lines_meshopt.glb
"$gt" meshopt "$ag/Mesh_PrimitiveMode/Mesh_PrimitiveMode_00.gltf" points_meshopt.glb
