"""MJCF through the Python package: MuJoCo's qpos (`set_qpos`, `qpos`, `qpos_names`),
keyframes (`set_keyframe`) and the Armature joints of MJCF joints (`set_joints`), against
MuJoCo's own body poses in ../shared/mjcf-samples/expected (every case of every model:
qpos0, `--keyframe` and `--qpos` configurations)."""

import json

import numpy as np
import pytest

import armature
from conftest import shared

MODELS = [
    "dm_control/suite/cartpole.xml",
    "dm_control/suite/acrobot.xml",
    "dm_control/suite/cheetah.xml",
    "dm_control/suite/finger.xml",
    "dm_control/suite/humanoid.xml",
    "dm_control/suite/reacher.xml",
    "dm_control/third_party/kinova/jaco_hand.xml",
    "menagerie/franka_emika_panda/scene.xml",
    "menagerie/unitree_go2/scene.xml",
    "menagerie/shadow_hand/scene_right.xml",
    "menagerie/shadow_hand/right_hand_keyframes.xml",
    "synthetic/zoo_degree.xml",
    "synthetic/zoo_radian.mjcf",
]


def _expected(root, model):
    return json.loads((root / "expected" / (model + ".json")).read_text())


def _body_indices(s, bodies):
    """The node index of each reference body: the node of its name among the children
    of its parent body's node (geoms and sites may share a body's name)."""
    names, parents = s.names, s.parents
    out = {}
    for b in bodies:
        if b["parent"] is None:
            out[b["name"]] = names.index(b["name"])
            continue
        p = out[b["parent"]]
        out[b["name"]] = next(
            i for i, n in enumerate(names) if n == b["name"] and parents[i] == p
        )
    return out


def _check_bodies(s, case, what):
    worlds = s.world_matrices()
    at = _body_indices(s, case["bodies"])
    for b in case["bodies"]:
        want = np.array(b["world"]).reshape(4, 4).T  # column-major in the reference
        np.testing.assert_allclose(
            worlds[at[b["name"]]], want, atol=1e-5, err_msg=f"{what}: body {b['name']}"
        )


@pytest.mark.parametrize("model", MODELS)
def test_every_case_matches_mujoco(model):
    root = shared("mjcf-samples")
    expected = _expected(root, model)
    s = armature.load(root / model, quiet=True)
    assert s.nq == expected["nq"]
    assert s.mjcf_joint_names == [
        j["name"] if j["name"] is not None else s.mjcf_joint_names[i]
        for i, j in enumerate(expected["joints"])
    ]
    assert len(s.qpos_names) == s.nq
    assert s.keyframe_names == [k["name"] for k in expected["keyframes"]]
    np.testing.assert_allclose(
        s.qpos0, [v for j in expected["joints"] for v in j["qpos0"]], atol=1e-9
    )
    for case in expected["cases"]:
        args = case["args"]
        if not args:
            s.set_qpos(s.qpos0)
        elif args[0] == "--keyframe":
            s.set_keyframe(args[1])
        else:
            s.set_qpos(json.loads(args[1]))
        _check_bodies(s, case, f"{model} ({case['label']})")
        np.testing.assert_allclose(
            _unit(s, s.qpos), _unit(s, case["qpos"]), atol=1e-6, err_msg=case["label"]
        )


def _unit(s, q):
    """`q` with its ball and free quaternions normalised (as `Scene.qpos` reads back)."""
    q = np.array(q, dtype=np.float64)
    names = s.qpos_names
    for i, n in enumerate(names):
        if n.endswith("[w]") or n.endswith("[qw]"):
            q[i : i + 4] /= np.linalg.norm(q[i : i + 4])
    return q


def test_joints_of_mjcf_bodies_move_as_qpos_does():
    """A body's only joint is an Armature joint: `set_joints` with the qpos values gives
    MuJoCo's poses (the Panda at its random case; hinges and slides)."""
    root = shared("mjcf-samples")
    model = "menagerie/franka_emika_panda/scene.xml"
    expected = _expected(root, model)
    case = next(c for c in expected["cases"] if c["label"] == "random 1")
    s = armature.load(root / model, quiet=True)
    assert s.joint_names == s.mjcf_joint_names
    q = json.loads(case["args"][1])
    s.set_joints(dict(zip(s.joint_names, q)))
    _check_bodies(s, case, "set_joints")
    np.testing.assert_allclose(s.qpos, q, atol=1e-6)


def test_joints_of_bodies_with_several_joints_move_as_qpos_does():
    """The humanoid's hips (three hinges), abdomen and feet (two) are Armature joints
    too, stacked on their body's node: `set_joints` by name, one joint at a time, gives
    the poses `set_qpos` gives, and `qpos` reads back the same vector."""
    root = shared("mjcf-samples")
    s = armature.load(root / "dm_control/suite/humanoid.xml", quiet=True)
    assert s.joint_names == s.mjcf_joint_names
    assert len(s.joint_names) == 22
    limits = s.joint_limits
    q = np.array(s.qpos0)
    values = {}
    at = 0
    for name, (lo, hi) in zip(s.joint_names, limits):
        if name == s.joint_names[0]:  # the free joint: x y z, w x y z
            q[:7] = [0.1, -0.2, 1.1, 0.8, 0.2, 0.4, -0.4]
            values[name] = [0.1, -0.2, 1.1, 0.2, 0.4, -0.4, 0.8]
            at = 7
            continue
        v = lo + 0.7 * (hi - lo) if np.isfinite(lo) else 0.3
        q[at] = v
        values[name] = v
        at += 1
    by_qpos = armature.load(root / "dm_control/suite/humanoid.xml", quiet=True)
    by_qpos.set_qpos(q)
    for name in reversed(s.joint_names):
        s.set_joints({name: values[name]})
    np.testing.assert_allclose(s.world_matrices(), by_qpos.world_matrices(), atol=1e-5)
    np.testing.assert_allclose(_unit(s, s.qpos), _unit(s, q), atol=1e-6)
    # All or nothing: a stacked hinge out of its range changes nothing.
    before = s.world_matrices()
    with pytest.raises(ValueError, match="right_hip_y"):
        s.set_joints({"abdomen_z": 0.1, "right_hip_y": 9.0})
    np.testing.assert_array_equal(s.world_matrices(), before)


def test_set_qpos_is_all_or_nothing_with_typed_errors():
    root = shared("mjcf-samples")
    s = armature.load(root / "dm_control/suite/humanoid.xml", quiet=True)
    q = s.qpos0.copy()
    q[7] = 0.3
    s.set_qpos(q)
    before = s.world_matrices()
    for bad in ([0.0] * (s.nq - 1), list(q) + [0.0], np.full(s.nq, np.nan)):
        with pytest.raises(armature.QposError, match="qpos"):
            s.set_qpos(bad)
        np.testing.assert_array_equal(s.world_matrices(), before)
    inf = q.copy()
    inf[3] = np.inf
    with pytest.raises(armature.QposError, match=r"qpos\[3\]"):
        s.set_qpos(inf)
    with pytest.raises(ValueError):
        s.set_qpos(np.zeros((2, s.nq)))
    with pytest.raises(TypeError):
        s.set_qpos("0 0 0")
    assert issubclass(armature.QposError, ValueError)
    np.testing.assert_array_equal(s.world_matrices(), before)
    np.testing.assert_allclose(s.qpos, q)


def test_keyframes_by_name_and_index():
    root = shared("mjcf-samples")
    model = "menagerie/franka_emika_panda/scene.xml"
    expected = _expected(root, model)
    s = armature.load(root / model, quiet=True)
    assert s.keyframe_names == ["home"]
    s.set_keyframe(0)
    by_index = s.world_matrices()
    s.set_qpos(s.qpos0)
    s.set_keyframe("home")
    np.testing.assert_array_equal(s.world_matrices(), by_index)
    np.testing.assert_allclose(s.qpos, expected["keyframes"][0]["qpos"], atol=1e-9)
    s.set_keyframe(-1)
    with pytest.raises(KeyError, match="home"):
        s.set_keyframe("away")
    with pytest.raises(KeyError):
        s.set_keyframe(1)
    with pytest.raises(TypeError):
        s.set_keyframe(True)


def test_qpos_names_and_errors_on_other_formats():
    root = shared("mjcf-samples")
    s = armature.load(root / "dm_control/suite/humanoid.xml", quiet=True)
    assert s.qpos_names[:7] == [
        "root[x]",
        "root[y]",
        "root[z]",
        "root[qw]",
        "root[qx]",
        "root[qy]",
        "root[qz]",
    ]
    assert s.qpos_names[7] == s.mjcf_joint_names[1]
    urdf = shared("urdf-samples")
    robot = next(p for p in sorted(urdf.rglob("*.urdf")))
    u = armature.load(robot, quiet=True)
    with pytest.raises(ValueError, match="not an MJCF model"):
        u.set_qpos([])
    with pytest.raises(ValueError, match="not an MJCF model"):
        u.nq
