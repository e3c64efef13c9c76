"""The package's interface: version, errors and warnings, indices and names, set_joints'
all-or-nothing rule, forward_kinematics' input handling, bounds, morph weights, skins,
pose, save, and the GIL being released."""

import json
import pathlib
import re
import threading
import warnings

import numpy as np
import pytest

import armature
from conftest import ROOT, cli_error, col_major, inspect_json, shared

UR5 = "ur5/robots/ur_description/urdf/ur5_robot.urdf"
PANDA = "panda/robots/panda_description/urdf/panda.urdf"
ROMEO = "romeo/robots/romeo_description/urdf/romeo.urdf"


def robot(rel: str) -> armature.Scene:
    root = shared("urdf-samples")
    return armature.load(
        root / rel, packages={"example-robot-data": root / rel.split("/")[0]}, quiet=True
    )


def write(tmp_path: pathlib.Path, name: str, doc: dict) -> pathlib.Path:
    p = tmp_path / name
    p.write_text(json.dumps(doc))
    return p


def test_version_is_the_crate_version():
    text = (ROOT / "Cargo.toml").read_text()
    version = re.search(r'\[workspace\.package\][^\[]*?version = "([^"]+)"', text).group(1)
    assert armature.__version__ == version


def test_load_error_is_a_value_error_with_the_cli_message(tmp_path):
    missing = tmp_path / "missing.gltf"
    with pytest.raises(armature.LoadError) as e:
        armature.load(missing)
    assert isinstance(e.value, ValueError)
    msg = str(e.value)
    assert not msg.startswith("error:") and "\n" not in msg and str(missing) in msg
    bad = tmp_path / "bad.gltf"
    bad.write_text('{"asset": {"version": "2.0"}, "nodes": [')
    with pytest.raises(armature.LoadError) as e2:
        armature.load(str(bad))
    # The CLI prints the same line after `error: `.
    assert cli_error("inspect", missing) == msg
    assert cli_error("inspect", bad) == str(e2.value)


def test_scene_selects_glTF_scenes_only(tmp_path):
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}, {"name": "second", "nodes": [1]}],
        "nodes": [{"name": "a"}, {"name": "b", "translation": [1, 2, 3]}],
    }
    p = write(tmp_path, "two.gltf", doc)
    assert armature.load(p).names == ["a"]
    assert armature.load(p, scene=1).names == ["b"]
    assert armature.load(p, scene="second").names == ["b"]
    with pytest.raises(armature.LoadError):
        armature.load(p, scene=2)
    s = robot(UR5)
    with pytest.raises(armature.LoadError, match="applies to glTF files"):
        armature.load(shared("urdf-samples") / UR5, scene=0, quiet=True)
    assert len(s) == 11


def test_warnings_go_to_the_warnings_module_unless_quiet(tmp_path):
    doc = {
        "asset": {"version": "2.0"},
        "extensionsUsed": ["EXT_made_up"],
        "scenes": [{"nodes": [0]}],
        "nodes": [{}],
    }
    p = write(tmp_path, "w.gltf", doc)
    with pytest.warns(armature.LoadWarning, match="EXT_made_up") as rec:
        s = armature.load(p)
    assert issubclass(armature.LoadWarning, UserWarning)
    assert [str(w.message) for w in rec] == s.warnings and len(s.warnings) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        q = armature.load(p, quiet=True)
    assert q.warnings == s.warnings
    # The CLI's --json lists the same warnings.
    assert inspect_json(p)["warnings"] == s.warnings


def test_names_parents_index_and_unnamed_nodes(tmp_path):
    doc = {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [2, 0]}],
        "nodes": [
            {"name": "twin", "children": [1]},
            {"translation": [0, 1, 0]},
            {"name": "twin", "children": [3]},
            {"name": "leaf", "scale": [2, 2, 2]},
        ],
    }
    s = armature.load(write(tmp_path, "n.gltf", doc))
    # Depth-first: roots in scene order (node 2 first), children in order; not file order.
    assert s.names == ["twin", "leaf", "twin", ""]
    assert s.parents.tolist() == [-1, 0, -1, 2]
    assert s.index("twin") == 0 and s.index("") == 3 and s.index("leaf") == 1
    with pytest.raises(KeyError):
        s.index("nope")
    w = s.world_matrices()
    np.testing.assert_array_equal(w[3][:3, 3], [0, 1, 0])
    np.testing.assert_array_equal(np.diag(w[1]), [2, 2, 2, 1])
    # Copies, not views: writing into one changes nothing.
    w[:] = 0
    assert s.world_matrices()[1][0, 0] == 2
    assert s.bounds() is None  # nothing is drawn
    assert s.morph_weights(0).shape == (0,) and s.morph_weights("leaf").dtype == np.float32
    ref = inspect_json(write(tmp_path, "n.gltf", doc))
    assert [n["name"] or "" for n in ref["nodes"]] == s.names
    for i, n in enumerate(ref["nodes"]):
        np.testing.assert_array_equal(s.world_matrices()[i], col_major(n["world"]).astype(np.float32))
        np.testing.assert_array_equal(s.local_matrices()[i], col_major(n["local"]).astype(np.float32))


def test_singular_normal_matrix_is_the_cofactor_fallback(tmp_path):
    doc = {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"scale": [2, 0, 4]}],
    }
    s = armature.load(write(tmp_path, "z.gltf", doc))
    n = s.normal_matrices()[0]
    # The cofactor matrix of diag(2, 0, 4): diag(0, 8, 0), finite.
    np.testing.assert_array_equal(n, np.diag([0.0, 8.0, 0.0]).astype(np.float32))


def test_set_joints_is_all_or_nothing_and_names_the_joint():
    s = robot(PANDA)
    before_w = s.world_matrices()
    before_q = s.joint_positions
    cases = [
        ({"panda_joint1": 0.5, "no_such_joint": 0.1}, "no_such_joint"),
        ({"panda_joint1": 0.5, "panda_finger_joint2": 0.01}, "panda_finger_joint2"),  # mimic
        ({"panda_joint1": 0.5, "panda_joint4": 1.0}, "panda_joint4"),  # outside [-3.07, -0.07]
        ({"panda_joint1": 0.5, "panda_joint2": float("nan")}, "panda_joint2"),
        ({"panda_joint1": 0.5, "panda_joint8": 0.0}, "panda_joint8"),  # fixed
    ]
    for mapping, name in cases:
        with pytest.raises(ValueError, match=name):
            s.set_joints(mapping)
        np.testing.assert_array_equal(s.world_matrices(), before_w)
        assert s.joint_positions == before_q
    # Limits are inclusive.
    lo, hi = s.joint_limits[s.joint_names.index("panda_joint4")]
    s.set_joints({"panda_joint4": lo})
    assert s.joint_positions["panda_joint4"] == pytest.approx(lo)
    s.set_joints({"panda_joint4": hi, "panda_finger_joint1": 0.04})
    # The mimic joint follows its leader: both fingers open.
    left = s.world_matrices()[s.index("panda_leftfinger")]
    right = s.world_matrices()[s.index("panda_rightfinger")]
    hand = s.world_matrices()[s.index("panda_hand")]
    gap = np.linalg.inv(hand.astype(np.float64)) @ (left[:, 3] - right[:, 3])
    assert gap[1] == pytest.approx(0.08, abs=1e-5)
    assert "panda_finger_joint2" not in s.joint_positions


def test_forward_kinematics_accepts_any_real_dtype_and_layout():
    s = robot(UR5)
    n = len(s.joint_names)
    rng = np.random.default_rng(7)
    q = rng.uniform(-3, 3, size=(5, n))
    want = s.forward_kinematics(q)
    for variant in (q.astype(np.float32), np.asfortranarray(q), q.tolist()):
        np.testing.assert_allclose(s.forward_kinematics(variant), want, atol=1e-5)
    np.testing.assert_array_equal(s.forward_kinematics(np.repeat(q, 2, axis=0)[::2]), want)
    ints = np.array([[0, 1, -1, 2, 0, 1]], dtype=np.int16)
    np.testing.assert_allclose(s.forward_kinematics(ints)[0], s.forward_kinematics(ints.astype(float))[0])
    # Each row equals setting the joints and reading the world matrices.
    s.set_joints(dict(zip(s.joint_names, q[3])))
    np.testing.assert_allclose(want[3], s.world_matrices(), atol=2e-6)
    assert s.forward_kinematics(np.zeros((0, n))).shape == (0, len(s), 4, 4)
    for bad in (np.zeros((2, n + 1)), np.zeros(n), np.zeros((1, n), dtype=complex)):
        with pytest.raises(ValueError):
            s.forward_kinematics(bad)
    q[1, 2] = np.inf
    with pytest.raises(ValueError, match="elbow_joint"):
        s.forward_kinematics(q)


def test_forward_kinematics_of_mimic_joints_and_large_batches():
    s = robot(ROMEO)
    n = len(s.joint_names)
    assert n == 33  # 55 movable, 22 of them mimic joints
    lo, hi = s.joint_limits.T
    rng = np.random.default_rng(3)
    q = rng.uniform(lo, hi, size=(300, n))
    out = s.forward_kinematics(q)
    for b in (0, 151, 299):
        s.set_joints(dict(zip(s.joint_names, q[b])))
        np.testing.assert_allclose(out[b], s.world_matrices(), atol=2e-6)


def test_the_gil_is_released_during_forward_kinematics():
    s = robot(ROMEO)
    q = np.zeros((20000, len(s.joint_names)))
    done = threading.Event()
    ticks = 0

    def fk():
        s.forward_kinematics(q)
        done.set()

    t = threading.Thread(target=fk)
    t.start()
    while not done.is_set():
        ticks += 1
    t.join()
    # With the GIL held for the whole call, this loop could not have run meanwhile.
    assert ticks > 100


def test_urdf_bounds_and_inspect_frame_match_the_cli():
    root = shared("urdf-samples")
    s = robot(UR5)
    ref = inspect_json(root / UR5, "--package", f"example-robot-data={root / 'ur5'}", "--quiet")
    assert [n["name"] for n in ref["nodes"]] == s.names
    for i, n in enumerate(ref["nodes"]):
        np.testing.assert_allclose(s.world_matrices()[i], col_major(n["world"]), atol=1e-6)
    lo, hi = s.bounds()
    assert lo.dtype == np.float32 and lo.shape == (3,)
    np.testing.assert_allclose(lo, ref["bounds"]["min"], atol=1e-6)
    np.testing.assert_allclose(hi, ref["bounds"]["max"], atol=1e-6)
    assert [j["name"] for j in ref["joints"] if j["type"] != "fixed" and j["mimic"] is None] == s.joint_names


def test_pose_morph_weights_and_skins_match_inspect_animation():
    root = shared("gltf-samples")
    for rel, node in [
        ("glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf", 0),
        ("glTF-Asset-Generator/Animation_Skin/Animation_Skin_01.gltf", None),
    ]:
        s = armature.load(root / rel, quiet=True)
        assert s.animations == [c["name"] or "" for c in inspect_json(root / rel)["animations"]]
        s.pose(0, 0.75)
        ref = inspect_json(root / rel, "--animation", "0", "--time", "0.75")
        for i, n in enumerate(ref["nodes"]):
            np.testing.assert_allclose(s.world_matrices()[i], col_major(n["world"]), atol=1e-6)
            want = n["weights"] or []
            np.testing.assert_allclose(s.morph_weights(i), want, atol=1e-6)
        file_to_position = {n["index"]: i for i, n in enumerate(ref["nodes"])}
        for k, skin in enumerate(ref["skins"]):
            assert s.skin_joints(k).tolist() == [file_to_position.get(j, -1) for j in skin["joints"]]
            got = s.skin_joint_matrices(k)
            assert got.shape == (len(skin["joints"]), 4, 4)
            for j, m in enumerate(skin["joint_matrices"]):
                np.testing.assert_allclose(got[j], col_major(m), atol=1e-6)
        if ref["bounds"] is None:
            assert s.bounds() is None
        else:
            np.testing.assert_allclose(s.bounds()[0], ref["bounds"]["min"], atol=1e-5)
            np.testing.assert_allclose(s.bounds()[1], ref["bounds"]["max"], atol=1e-5)
    with pytest.raises(IndexError):
        s.pose(5, 0.0)
    with pytest.raises(KeyError):
        s.pose("no such clip", 0.0)
    with pytest.raises(ValueError):
        s.pose(0, float("nan"))


def test_save_writes_what_loads_back(tmp_path):
    s = robot(UR5)
    s.set_joints({"elbow_joint": 1.0})
    s.save(tmp_path / "ur5.ron")
    back = armature.load(tmp_path / "ur5.ron", quiet=True)
    assert back.names == s.names
    np.testing.assert_allclose(back.world_matrices(), s.world_matrices(), atol=1e-5)
    s.save(tmp_path / "ur5.glb")
    glb = armature.load(tmp_path / "ur5.glb", quiet=True)
    # glTF is y-up: the robot is written upright, Rx(-90°) before its z-up pose.
    turn = np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]], dtype=np.float32)
    np.testing.assert_allclose(
        glb.world_matrices()[glb.index("tool0")], turn @ s.world_matrices()[s.index("tool0")], atol=1e-5
    )
    for bad in ("x.urdf", "x.txt", "noext"):
        with pytest.raises(ValueError):
            s.save(tmp_path / bad)


def render_or_skip(s: armature.Scene, *args, **kw):
    import os

    try:
        return s.render(*args, **kw)
    except RuntimeError as e:
        if "adapter" in str(e) and not (os.environ.get("ARMATURE_REQUIRE_SHARED") == "1" or os.environ.get("CI")):
            pytest.skip(f"no GPU adapter: {e}")
        raise


@pytest.mark.parametrize(
    "rel,flags,kw",
    [
        ("gltf-samples/glTF-Sample-Models/BoxTextured/glTF/BoxTextured.gltf", [], {}),
        (
            "gltf-samples/glTF-Sample-Models/AnimatedMorphCube/glTF/AnimatedMorphCube.gltf",
            ["--orbit", "-20,40", "--background", "#ffffff"],
            {"orbit": (-20, 40), "background": (255, 255, 255)},
        ),
        ("urdf-samples/synthetic/joint_zoo.urdf", ["--background", "#102030"], {"background": "#102030"}),
        (
            "gltf-samples/glTF-Asset-Generator/Animation_Skin/Animation_Skin_06.gltf",
            ["--animation", "0", "--time", "0.7"],
            {},
        ),
    ],
)
def test_render_draws_what_the_cli_draws(tmp_path, rel, flags, kw):
    from conftest import cli, read_png

    path = shared(rel.split("/")[0]).parent / rel
    s = armature.load(path, quiet=True)
    if "--animation" in flags:
        # A posed scene is drawn as `render --animation A --time T` draws it.
        s.pose(0, 0.7)
    before = s.world_matrices()
    img = render_or_skip(s, 96, 64, **kw)
    assert img.dtype == np.uint8 and img.shape == (64, 96, 4)
    np.testing.assert_array_equal(s.world_matrices(), before)
    out = tmp_path / "cli.png"
    import subprocess

    r = subprocess.run(
        [str(cli()), "render", str(path), "-o", str(out), "--size", "96x64", "--quiet", *flags],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    want = read_png(out)
    diff = np.abs(img.astype(int) - want.astype(int))
    assert diff.max() <= 3, f"{(diff > 3).sum()} pixels differ, max {diff.max()}"
    assert len(np.unique(img.reshape(-1, 4), axis=0)) > 10  # something is drawn
