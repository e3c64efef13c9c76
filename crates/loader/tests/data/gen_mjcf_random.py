"""Generates mjcf_random.json: more random configurations of the MJCF samples in
../shared/mjcf-samples with MuJoCo's own body world poses (mj_kinematics), in the
format of the samples' expected/*.json cases. Run once with MuJoCo from PyPI:

    python3 -m venv /tmp/mj && /tmp/mj/bin/pip install mujoco
    /tmp/mj/bin/python crates/loader/tests/data/gen_mjcf_random.py ../shared/mjcf-samples
"""
import json, sys, pathlib
import numpy as np
import mujoco

root = pathlib.Path(sys.argv[1])
models = [
    "dm_control/suite/cartpole.xml", "dm_control/suite/acrobot.xml",
    "dm_control/suite/cheetah.xml", "dm_control/suite/finger.xml",
    "dm_control/suite/humanoid.xml", "dm_control/suite/reacher.xml",
    "dm_control/third_party/kinova/jaco_hand.xml",
    "menagerie/franka_emika_panda/scene.xml", "menagerie/unitree_go2/scene.xml",
    "menagerie/shadow_hand/scene_right.xml",
    "menagerie/shadow_hand/right_hand_keyframes.xml",
    "synthetic/zoo_degree.xml", "synthetic/zoo_radian.mjcf",
]
rng = np.random.default_rng(24)
r = lambda v: float("%.12g" % v)

def rand_quat():
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)

out = {"mujoco": mujoco.__version__, "seed": 24, "models": []}
for name in models:
    m = mujoco.MjModel.from_xml_path(str(root / name))
    d = mujoco.MjData(m)
    cases = []
    for k in range(4):
        q = m.qpos0.copy()
        for j in range(m.njnt):
            a, t = m.jnt_qposadr[j], m.jnt_type[j]
            lim = m.jnt_limited[j]
            lo, hi = m.jnt_range[j]
            if t == mujoco.mjtJoint.mjJNT_HINGE:
                q[a] = rng.uniform(lo, hi) if lim else rng.uniform(-np.pi, np.pi)
            elif t == mujoco.mjtJoint.mjJNT_SLIDE:
                q[a] = rng.uniform(lo, hi) if lim else rng.uniform(-0.5, 0.5)
            elif t == mujoco.mjtJoint.mjJNT_BALL:
                q[a:a + 4] = rand_quat() * (rng.uniform(0.5, 2) if k % 2 else 1)
            else:
                q[a:a + 3] = rng.uniform(-1, 1, 3)
                q[a + 3:a + 7] = rand_quat() * (rng.uniform(0.5, 2) if k % 2 else 1)
        q = np.array([r(v) for v in q])
        mujoco.mj_resetData(m, d)
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        bodies = []
        for b in range(m.nbody):
            x = d.xmat[b].reshape(3, 3)
            world = [x[0, 0], x[1, 0], x[2, 0], 0, x[0, 1], x[1, 1], x[2, 1], 0,
                     x[0, 2], x[1, 2], x[2, 2], 0, *d.xpos[b], 1]
            p = m.body_parentid[b]
            bodies.append({"name": mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b),
                           "parent": None if b == 0 else mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, p),
                           "world": [r(v) for v in world]})
        label = "random %d%s" % (k, " (unnormalised quaternions)" if k % 2 else "")
        cases.append({"label": label, "args": ["--qpos", json.dumps(list(q))],
                      "qpos": list(q), "bodies": bodies})
    out["models"].append({"model": name, "cases": cases})
json.dump(out, open(pathlib.Path(__file__).with_name("mjcf_random.json"), "w"), separators=(",", ":"))
