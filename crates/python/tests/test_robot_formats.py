"""xacro and MJCF through the Python package: a `.xacro` file loaded with `xacro_args`
poses its links exactly as ROS xacro's own expansion of it does (the reference URDF in
../shared/xacro-samples/expected), and an MJCF model's bodies sit where MuJoCo puts them
(../shared/mjcf-samples/expected, qpos0)."""

import json

import numpy as np
import pytest

import armature
from conftest import shared

XACRO_CASES = ["diffbot_mock", "rrbot_gazebo", "zoo_a_variant"]


def _case(cases, case_id):
    return next(c for c in cases["cases"] if c["id"] == case_id)


@pytest.mark.parametrize("case_id", XACRO_CASES)
def test_xacro_with_args_equals_ros_expansion(case_id, monkeypatch):
    root = shared("xacro-samples")
    cases = json.loads((root / "cases.json").read_text())
    case = _case(cases, case_id)
    for name, value in case.get("env", {}).items():
        monkeypatch.setenv(name, value)
    desc = cases["descriptions"][case["description"]]
    packages = {name: str(root / d) for name, d in desc["packages"].items()}
    s = armature.load(
        root / case["file"],
        packages=packages,
        xacro_args=case.get("args", {}),
        allow_outside_root="--allow-outside-root" in case.get("flags", []),
        quiet=True,
    )
    ref = armature.load(
        root / "expected" / f"{case_id}.urdf",
        packages=packages,
        allow_outside_root=True,
        quiet=True,
    )
    assert s.names == ref.names
    np.testing.assert_allclose(s.world_matrices(), ref.world_matrices(), atol=1e-6)
    assert s.joint_names == ref.joint_names


def test_xacro_args_change_the_robot(monkeypatch):
    root = shared("xacro-samples")
    cases = json.loads((root / "cases.json").read_text())
    case = _case(cases, "zoo_a_variant")
    for name, value in case["env"].items():
        monkeypatch.setenv(name, value)
    desc = cases["descriptions"][case["description"]]
    packages = {name: str(root / d) for name, d in desc["packages"].items()}
    variant = armature.load(root / case["file"], packages=packages, xacro_args=case["args"], quiet=True)
    plain = armature.load(root / case["file"], packages=packages, quiet=True)
    ref = armature.load(root / "expected" / "zoo_a_variant.urdf", packages=packages, quiet=True)
    assert variant.names == ref.names
    assert variant.names != plain.names
    assert any(n.startswith(case["args"]["prefix"]) for n in variant.names)


def test_mjcf_bodies_at_mujoco_qpos0():
    root = shared("mjcf-samples")
    expected = json.loads(
        (root / "expected" / "menagerie" / "franka_emika_panda" / "scene.xml.json").read_text()
    )
    s = armature.load(root / "menagerie" / "franka_emika_panda" / "scene.xml", quiet=True)
    case = next(c for c in expected["cases"] if c["label"] == "qpos0")
    worlds = s.world_matrices()
    for body in case["bodies"]:
        # the reference lists 16 column-major numbers, as inspect --json does
        want = np.array(body["world"]).reshape(4, 4).T
        np.testing.assert_allclose(worlds[s.index(body["name"])], want, atol=1e-5)
    assert len(case["bodies"]) == expected["nbody"]
