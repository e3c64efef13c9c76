"""Benchmarks of the Python package (issue 22), each against its baseline in the same run.

* forward_kinematics on Romeo (../shared/urdf-samples), B configurations in one call,
  against the Rust ``Robot::forward_kinematics_into`` loop over the same rows (the
  ``fk_all_links`` case of the Rust benchmarks, one thread), in the same process;
  the same with ``RAYON_NUM_THREADS=1`` (a subprocess) for a one-core comparison;
* a Python loop over Pinocchio's ``forwardKinematics`` + ``updateFramePlacements`` and
  over yourdfpy's ``update_cfg`` (when installed in this environment: ``pip install pin
  yourdfpy``);
* ``armature.load`` + ``world_matrices()`` of the generated 100 000-node glTF file of
  ``crates/loader/benches/load.rs`` against the Rust ``armature_loader::load`` of the
  same file.

Build the package optimised first (``maturin build --release`` and install the wheel, or
``pip install .``), then: ``python crates/python/bench/bench.py [--rounds N]``. Prints a
Markdown table (best of N per case, ns) with the load average; the machine's other work
makes every figure noisy.
"""

import argparse
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

import armature
from armature import _armature as native

ROOT = pathlib.Path(__file__).resolve().parents[3]
ROMEO = ROOT.parent / "shared/urdf-samples/romeo/robots/romeo_description/urdf/romeo.urdf"


def best(f, rounds):
    """The fastest of `rounds` calls of `f`, in ns; what `f` returns is freed after the
    clock stops (as the Rust baselines drop their results untimed)."""
    t = math.inf
    for _ in range(rounds):
        t0 = time.perf_counter_ns()
        kept = f()
        t = min(t, time.perf_counter_ns() - t0)
        del kept
    return t


def paired(py, rust, turns):
    """The median and quartiles over `turns` alternating turns of the ratio py / rust
    (each a time of one call): on a shared machine the load changes between separate
    measurements, less within one turn."""
    r = []
    for _ in range(turns):
        a = best(py, 1)
        b = rust()
        r.append(a / b)
    r.sort()
    q = lambda p: r[round((len(r) - 1) * p)]  # noqa: E731
    return q(0.25), q(0.5), q(0.75)


def romeo():
    return armature.load(ROMEO, packages={"example-robot-data": ROMEO.parents[3]}, quiet=True)


def configurations(s, b, seed=1):
    lo, hi = s.joint_limits.T
    return np.random.default_rng(seed).uniform(lo, hi, size=(b, len(lo)))


def fk_case(b, rounds):
    """(armature ns/config, Rust fk_all_links ns/config)."""
    s = romeo()
    q = configurations(s, b)
    s.forward_kinematics(q)  # warm the model cache and the pool
    py = best(lambda: s.forward_kinematics(q), rounds) / b
    order = native._bench_robot_joint_order(s)
    cols = [s.joint_names.index(n) for n in order]
    q_robot = np.ascontiguousarray(q[:, cols], dtype=np.float32)
    rust = native._bench_fk_all_links(s, q_robot, rounds)
    pair = paired(lambda: s.forward_kinematics(q), lambda: b * native._bench_fk_all_links(s, q_robot, 1), 3 * rounds)
    return py, rust, pair


def pinocchio_case(b, rounds):
    try:
        import pinocchio as pin
    except ImportError:
        return None
    model = pin.buildModelFromUrdf(str(ROMEO))
    data = model.createData()
    qs = [pin.randomConfiguration(model) for _ in range(b)]

    def loop():
        for q in qs:
            pin.forwardKinematics(model, data, q)
            pin.updateFramePlacements(model, data)

    return best(loop, rounds) / b, pin.__version__


def yourdfpy_case(b, rounds):
    try:
        import yourdfpy
    except ImportError:
        return None
    robot = yourdfpy.URDF.load(
        str(ROMEO), load_meshes=False, build_collision_scene_graph=False, load_collision_meshes=False
    )
    names = robot.actuated_joint_names
    lo = np.array([robot.joint_map[n].limit.lower for n in names])
    hi = np.array([robot.joint_map[n].limit.upper for n in names])
    qs = np.random.default_rng(2).uniform(lo, hi, size=(b, len(names)))

    def loop():
        for q in qs:
            robot.update_cfg(q)

    return best(loop, rounds) / b, yourdfpy.__version__ if hasattr(yourdfpy, "__version__") else "?"


def generated_gltf(n):
    """The 100 000-node file of crates/loader/benches/load.rs, node for node."""
    children = [[] for _ in range(n)]
    for i in range(1, n):
        children[(i - 1) // 4].append(i)
    nodes = []
    for i, c in enumerate(children):
        f = float(i)
        if i % 7 == 3:
            node = {"matrix": [1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, f * 0.01, 0.5, 0, 1]}
        else:
            s, co = math.sin(f * 0.001), math.cos(f * 0.001)
            node = {"translation": [0.1, f * 0.001, 0.2], "rotation": [0, s, 0, co], "scale": [1, 1, 1]}
        node["name"] = f"node{i}"
        if c:
            node["children"] = c
        if i % 10 == 0:
            node["mesh"] = 0
        nodes.append(node)
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}
        ],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [
            {"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}
        ],
    }


def load_case(rounds):
    with tempfile.TemporaryDirectory() as d:
        path = pathlib.Path(d) / "generated_100k.gltf"
        path.write_text(json.dumps(generated_gltf(100_000)))

        def py():
            s = armature.load(path, quiet=True)
            return s, s.world_matrices()

        py()
        t_py = best(py, rounds)
        t_rust = native._bench_load(path, rounds)
        pair = paired(py, lambda: native._bench_load(path, 1), rounds)
    return t_py, t_rust, pair


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--fk-only", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.fk_only:
        print(json.dumps(fk_case(args.batch, args.rounds)))
        return
    load_before = os.getloadavg()
    py, rust, fk_pair = fk_case(args.batch, args.rounds)
    one = subprocess.run(
        [sys.executable, __file__, "--fk-only", "--rounds", str(args.rounds), "--batch", str(args.batch)],
        env={**os.environ, "RAYON_NUM_THREADS": "1"},
        capture_output=True,
        text=True,
        check=True,
    )
    py1, rust1, fk1_pair = json.loads(one.stdout)
    pin = pinocchio_case(args.batch, args.rounds)
    ydf = yourdfpy_case(min(args.batch, 200), max(1, args.rounds // 3))
    t_load_py, t_load_rust, load_pair = load_case(args.rounds)
    load_after = os.getloadavg()
    threads = os.environ.get("RAYON_NUM_THREADS") or str(os.cpu_count())
    print(f"armature {armature.__version__}, Python {sys.version.split()[0]}, numpy {np.__version__}, {os.cpu_count()} CPUs")
    print(f"load average before {load_before[0]:.2f}, after {load_after[0]:.2f} (1 min)")
    print()
    print("| case | ns per configuration (or per load), best of the rounds | ratio of the bests | paired ratio: median (quartiles) |")
    print("|---|---|---|---|")
    print(f"| Rust `fk_all_links` (Romeo, 1 thread), baseline | {rust:.0f} | 1.00 | |")
    print(f"| `forward_kinematics`, B = {args.batch}, rayon on {threads} threads | {py:.0f} | {py / rust:.2f}× Rust | {fk_pair[1]:.2f} ({fk_pair[0]:.2f}–{fk_pair[2]:.2f}) |")
    print(f"| `forward_kinematics`, B = {args.batch}, RAYON_NUM_THREADS=1 (Rust baseline that run: {rust1:.0f}) | {py1:.0f} | {py1 / rust1:.2f}× Rust | {fk1_pair[1]:.2f} ({fk1_pair[0]:.2f}–{fk1_pair[2]:.2f}) |")
    if pin:
        print(f"| Pinocchio {pin[1]} loop: `forwardKinematics` + `updateFramePlacements` | {pin[0]:.0f} | {pin[0] / py:.1f}× slower than `forward_kinematics` | |")
    else:
        print("| Pinocchio | not installed (`pip install pin`) | | |")
    if ydf:
        print(f"| yourdfpy {ydf[1]} loop: `update_cfg` (200 configurations) | {ydf[0]:.0f} | {ydf[0] / py:.0f}× slower than `forward_kinematics` | |")
    else:
        print("| yourdfpy | not installed (`pip install yourdfpy`) | | |")
    print(f"| Rust `armature_loader::load`, 100 000-node glTF, baseline | {t_load_rust:.0f} | 1.00 | |")
    print(f"| `armature.load` + `world_matrices()`, same file | {t_load_py:.0f} | {t_load_py / t_load_rust:.2f}× Rust | {load_pair[1]:.2f} ({load_pair[0]:.2f}–{load_pair[2]:.2f}) |")


if __name__ == "__main__":
    main()
