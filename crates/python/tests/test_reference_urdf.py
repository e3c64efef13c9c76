"""URDF robots against the reference link poses of ../shared/urdf-samples/expected
(Pinocchio in float64, cross-checked with yourdfpy): set_joints + world_matrices, and
forward_kinematics of all configurations at once."""

import json
import pathlib

import numpy as np
import pytest

import armature
from conftest import col_major, shared

ROBOTS = [
    "ur5/robots/ur_description/urdf/ur5_robot.urdf",
    "panda/robots/panda_description/urdf/panda.urdf",
    "pr2/robots/pr2_description/urdf/pr2.urdf",
    "icub/robots/icub_description/robots/icub.urdf",
    "romeo/robots/romeo_description/urdf/romeo.urdf",
    "solo12/robots/solo_description/robots/solo12.urdf",
    "synthetic/joint_zoo.urdf",
]


def load_robot(root: pathlib.Path, rel: str) -> armature.Scene:
    robot = root / rel.split("/")[0]
    return armature.load(root / rel, packages={"example-robot-data": str(robot)}, quiet=True)


def references(root: pathlib.Path, rel: str):
    folder = root / "expected" / pathlib.Path(rel).parent
    name = pathlib.Path(rel).name
    return [json.loads((folder / f"{name}.{c}.json").read_text()) for c in ("zero", "1", "2", "3")]


def independent_values(ref, s: armature.Scene):
    """The reference configuration as set_joints' mapping (mimic joints left out)."""
    out = {}
    at = 0
    for j in ref["joints"]:
        if j["mimic"] is not None:
            continue
        n = j["nq"]
        out[j["name"]] = ref["q"][at] if n == 1 else np.array(ref["q"][at : at + n])
        at += n
    assert set(out) == set(s.joint_names)
    return out


def compare(world: np.ndarray, s: armature.Scene, ref, what: str):
    names = s.names
    assert sorted(names) == sorted(link["name"] for link in ref["links"]), what
    for link in ref["links"]:
        i = s.index(link["name"])
        got = world[i].astype(np.float64)
        want = col_major(link["world"])
        np.testing.assert_allclose(got, want, rtol=1e-5, atol=2e-5, err_msg=f"{what}: {link['name']}")


@pytest.mark.parametrize("rel", ROBOTS)
def test_hierarchy_and_joints_match_the_reference(rel):
    root = shared("urdf-samples")
    s = load_robot(root, rel)
    ref = references(root, rel)[0]
    parent_of = {link["name"]: link["parent"] for link in ref["links"]}
    names = s.names
    parents = s.parents
    assert parents.dtype == np.int32 and parents.shape == (len(names),)
    for i, name in enumerate(names):
        p = parents[i]
        assert (names[p] if p >= 0 else None) == parent_of[name], name
        # Depth-first pre-order: every parent comes before its children.
        assert p < i
    movable = [j["name"] for j in ref["joints"] if j["mimic"] is None]
    assert sorted(s.joint_names) == sorted(movable)
    limits = s.joint_limits
    assert limits.dtype == np.float64 and limits.shape == (len(movable), 2)
    by_name = {j["name"]: j for j in ref["joints"]}
    for name, (lo, hi) in zip(s.joint_names, limits):
        j = by_name[name]
        want_lo = j["lower"] if j["lower"] is not None else -np.inf
        want_hi = j["upper"] if j["upper"] is not None else np.inf
        np.testing.assert_allclose([lo, hi], [want_lo, want_hi], rtol=1e-6, err_msg=name)


@pytest.mark.parametrize("rel", ROBOTS)
def test_set_joints_gives_the_reference_poses(rel):
    root = shared("urdf-samples")
    s = load_robot(root, rel)
    limits = dict(zip(s.joint_names, s.joint_limits))
    for k, ref in enumerate(references(root, rel)):
        values = independent_values(ref, s)
        outside = [
            n
            for n, v in values.items()
            if np.ndim(v) == 0 and not limits[n][0] <= np.float32(v) <= limits[n][1]
        ]
        if outside:
            # (Panda's "zero" configuration is outside panda_joint4's limits.)
            before = s.world_matrices()
            with pytest.raises(ValueError, match=outside[0]):
                s.set_joints(values)
            np.testing.assert_array_equal(s.world_matrices(), before)
            continue
        s.set_joints(values)
        world = s.world_matrices()
        assert world.dtype == np.float32 and world.shape == (len(s.names), 4, 4)
        compare(world, s, ref, f"{rel} config {k}")
        positions = s.joint_positions
        for name, v in independent_values(ref, s).items():
            np.testing.assert_allclose(positions[name], v, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("rel", [r for r in ROBOTS if "joint_zoo" not in r])
def test_forward_kinematics_gives_the_reference_poses_per_row(rel):
    root = shared("urdf-samples")
    s = load_robot(root, rel)
    refs = references(root, rel)
    q = np.array([[independent_values(r, s)[n] for n in s.joint_names] for r in refs])
    before = s.world_matrices()
    out = s.forward_kinematics(q)
    assert out.dtype == np.float32 and out.shape == (len(refs), len(s.names), 4, 4)
    for k, ref in enumerate(refs):
        compare(out[k], s, ref, f"{rel} fk row {k}")
    # The scene itself is unchanged.
    np.testing.assert_array_equal(s.world_matrices(), before)


def test_joint_zoo_planar_and_floating_joints():
    root = shared("urdf-samples")
    rel = "synthetic/joint_zoo.urdf"
    s = load_robot(root, rel)
    pos = s.joint_positions
    kinds = {j["name"]: j["type"] for j in references(root, rel)[0]["joints"]}
    for name, kind in kinds.items():
        if name not in pos:
            continue
        if kind == "floating":
            assert isinstance(pos[name], np.ndarray) and pos[name].shape == (7,)
        elif kind == "planar":
            assert isinstance(pos[name], np.ndarray) and pos[name].shape == (3,)
        else:
            assert type(pos[name]) is float
    # Planar and floating joints take more than one value: forward_kinematics refuses.
    with pytest.raises(ValueError, match="1-DoF"):
        s.forward_kinematics(np.zeros((1, len(s.joint_names))))
