"""Scene.inspect() is the document of ``armature inspect --json`` for the same file: the
same keys in the same order and the same values, also after pose() (``--animation A
--time T``) and set_joints() (``--joints``)."""

import json

import numpy as np
import pytest

import armature
from conftest import col_major, inspect_json, shared

GLTF = [
    "glTF-Sample-Models/2CylinderEngine/glTF-Binary/2CylinderEngine.glb",
    "glTF-Sample-Models/BoxTextured/glTF/BoxTextured.gltf",
    "glTF-Sample-Models/Cameras/glTF/Cameras.gltf",
    "glTF-Sample-Models/MultipleScenes/glTF-Embedded/MultipleScenes.gltf",
    "glTF-Sample-Models/SimpleMorph/glTF/SimpleMorph.gltf",
    "glTF-Asset-Generator/Node_NegativeScale/Node_NegativeScale_05.gltf",
    "glTF-Asset-Generator/Animation_SkinType/Animation_SkinType_02.gltf",
]


@pytest.mark.parametrize("rel", GLTF)
def test_inspect_is_the_cli_document(rel):
    path = str(shared("gltf-samples") / rel)
    s = armature.load(path, quiet=True)
    got = s.inspect()
    want = inspect_json(path)
    assert list(got) == list(want)
    assert got == want
    assert got["file"] == path
    # The arrays are the document's numbers: world[i] = nodes[i]["world"] transposed.
    for i, n in enumerate(got["nodes"]):
        np.testing.assert_array_equal(s.world_matrices()[i], col_major(n["world"]).astype(np.float32))
        assert (n["name"] or "") == s.names[i]


def test_inspect_after_pose_has_the_animation_block():
    rel = "glTF-Asset-Generator/Animation_Skin/Animation_Skin_06.gltf"
    path = shared("gltf-samples") / rel
    s = armature.load(path, quiet=True)
    assert "animation" not in s.inspect()
    s.pose(0, 0.4)
    got = s.inspect()
    want = inspect_json(path, "--animation", "0", "--time", "0.4")
    assert got == want and got["animation"]["time"] == 0.4


def test_inspect_of_a_robot_after_set_joints():
    root = shared("urdf-samples")
    rel = "panda/robots/panda_description/urdf/panda.urdf"
    pkg = root / "panda"
    s = armature.load(root / rel, packages={"example-robot-data": pkg}, quiet=True)
    joints = {"panda_joint1": 0.3, "panda_joint4": -1.0, "panda_finger_joint1": 0.02}
    s.set_joints(joints)
    want = inspect_json(
        root / rel, "--package", f"example-robot-data={pkg}", "--joints", json.dumps(joints), "--quiet"
    )
    got = s.inspect()
    assert got == want
    by_name = {j["name"]: j for j in got["joints"]}
    assert by_name["panda_finger_joint2"]["position"] == pytest.approx([0.02])
    assert [j["name"] for j in got["joints"] if j["type"] != "fixed" and j["mimic"] is None] == s.joint_names
