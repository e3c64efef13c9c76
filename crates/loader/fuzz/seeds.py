#!/usr/bin/env python3
"""Writes the seed inputs of the issue-20 and issue-25 fuzz targets into seeds/<target>/ (run from
crates/loader/fuzz/): small real files from ../shared where they exist, hand-written
ones otherwise, and the animated glTF samples (.gltf + .bin) packed as .glb, so that
load_bytes (which has no folder) can read their buffers."""

import json
import os
import pathlib
import struct

SHARED = pathlib.Path("../../../../shared")
SEEDS = pathlib.Path("seeds")


def put(target, name, data):
    folder = SEEDS / target
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_bytes(data if isinstance(data, bytes) else data.encode())


def glb(gltf_path):
    doc = json.loads(gltf_path.read_text())
    bins = b""
    if doc.get("buffers"):
        uri = doc["buffers"][0].get("uri")
        if uri and not uri.startswith("data:"):
            bins = (gltf_path.parent / uri).read_bytes()
            del doc["buffers"][0]["uri"]
    for image in doc.get("images", []):
        image.pop("uri", None)  # textures are not what these targets fuzz
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    bins += b"\0" * (-len(bins) % 4)
    chunks = struct.pack("<II", len(text), 0x4E4F534A) + text
    if bins:
        chunks += struct.pack("<II", len(bins), 0x004E4942) + bins
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


TRIANGLE_DAE = """<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><created>2026-01-01T00:00:00</created><modified>2026-01-01T00:00:00</modified><unit meter="0.01"/><up_axis>Z_UP</up_axis></asset>
  <library_effects><effect id="e"><profile_COMMON><technique sid="t"><phong><diffuse><color>1 0 0 1</color></diffuse></phong></technique></profile_COMMON></effect></library_effects>
  <library_materials><material id="m"><instance_effect url="#e"/></material></library_materials>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="12">0 0 0 1 0 0 0 1 0 1 1 0</float_array>
      <technique_common><accessor source="#pa" count="4" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <source id="n"><float_array id="na" count="3">0 0 1</float_array>
      <technique_common><accessor source="#na" count="1" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1" material="red"><input semantic="VERTEX" source="#v" offset="0"/><input semantic="NORMAL" source="#n" offset="1"/><p>0 0 1 0 2 0</p></triangles>
    <polylist count="1"><input semantic="VERTEX" source="#v" offset="0"/><vcount>4</vcount><p>0 1 3 2</p></polylist>
    <tristrips count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2 3</p></tristrips>
    <trifans count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 3 2</p></trifans>
  </mesh></geometry></library_geometries>
  <library_nodes><node id="leaf"><rotate>0 0 1 90</rotate><instance_geometry url="#g"><bind_material><technique_common><instance_material symbol="red" target="#m"/></technique_common></bind_material></instance_geometry></node></library_nodes>
  <library_visual_scenes><visual_scene id="s"><node id="root"><translate>1 2 3</translate><scale>2 2 2</scale><matrix>1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1</matrix><instance_node url="#leaf"/><instance_node url="#leaf"/><node id="child"><lookat>0 0 5 0 0 0 0 1 0</lookat><instance_geometry url="#g"/></node></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""

OBJ = """mtllib mesh.mtl
o part
v 0 0 0
v 1 0 0
v 0 1 0
v 1 1 0
vn 0 0 1
vt 0 0
vt 1 1
g left
usemtl red
f 1/1/1 2/2/1 3/1/1
g right
usemtl blue
f 2//1 4//1 3//1
f -1 -2 -3 -4

#MTL
newmtl red
Kd 1 0 0
d 0.5
newmtl blue
Kd 0 0 1
Tr 0.2
"""

ASCII_STL = """solid tri
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 1 0
 endloop
endfacet
endsolid tri
"""

CSV = """time,shoulder,wrist,slide
0.0,0.0,0.0,0.0
0.5,1.0,3.14,0.25
1.0,-1.5,-10,0.5

2.0,2.0,100,0.0
"""

put("load_collada", "triangle.dae", TRIANGLE_DAE)
for dae in ["urdf-samples/romeo/robots/romeo_description/meshes/V1/visual/LWristYaw.dae",
            "urdf-samples/icub/robots/icub_description/meshes/upmc/collision/icub_simple_collision_l_foot.dae"]:
    if (SHARED / dae).exists():
        put("load_collada", os.path.basename(dae), (SHARED / dae).read_bytes())
put("load_obj", "mesh.obj", OBJ)
put("load_stl", "ascii.stl", ASCII_STL)
binary = b"binary" + b"\0" * 74 + struct.pack("<I", 1) + struct.pack("<12f", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0) + b"\0\0"
put("load_stl", "binary.stl", binary)
stl = SHARED / "urdf-samples/pr2/robots/pr2_description/meshes/shoulder_v0/shoulder_pan.stl"
if stl.exists():
    put("load_stl", "shoulder_pan.stl", stl.read_bytes())
put("load_trajectory", "arm.csv", CSV)
put("load_trajectory", "cubic.csv", "TIME , shoulder\n0,0\n1e-3,1e-3\n")
generator = SHARED / "gltf-samples/glTF-Asset-Generator"
samples = SHARED / "gltf-samples/glTF-Sample-Models"
for folder in ["Animation_Skin", "Animation_SkinType", "Animation_Node", "Animation_NodeMisc"]:
    for g in sorted((generator / folder).glob("*.gltf"))[:6]:
        put("load_gltf_animated", g.stem + ".glb", glb(g))
for g in [samples / "AnimatedMorphCube/glTF/AnimatedMorphCube.gltf",
          samples / "SimpleMorph/glTF/SimpleMorph.gltf",
          samples / "MorphPrimitivesTest/glTF/MorphPrimitivesTest.gltf"]:
    if g.exists():
        put("load_gltf_animated", g.stem + ".glb", glb(g))
# load_gltf_compressed (issue 25): the compressed fixtures of the loader's tests, every
# .glb under 64 KiB (meshopt, quantized, Draco of each mode, KTX2 ETC1S/UASTC, WebP).
TESTS = pathlib.Path("../tests")
for folder in [TESTS / "compressed", TESTS / "data/compressed"]:
    for g in sorted(folder.glob("*.glb")):
        if g.stat().st_size <= 65536:
            put("load_gltf_compressed", g.name, g.read_bytes())
print("seeds:", {p.name: len(list(p.iterdir())) for p in SEEDS.iterdir()})
