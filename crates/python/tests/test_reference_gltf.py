"""glTF samples against the reference world matrices of ../shared/gltf-samples/expected
(float64, cross-checked with three.js): names, parents, local, world and normal matrices
in the reference's depth-first order."""

import json

import numpy as np
import pytest

import armature
from conftest import col_major, shared


def cases():
    try:
        root = shared("gltf-samples")
    except BaseException:  # skip/fail is raised again inside the test
        return ["(missing)"]
    return sorted(
        str(p.relative_to(root / "expected"))[: -len(".json")]
        for p in (root / "expected").rglob("*.json")
    )


@pytest.mark.parametrize("rel", cases())
def test_matrices_match_the_reference(rel):
    root = shared("gltf-samples")
    ref = json.loads((root / "expected" / f"{rel}.json").read_text())
    s = armature.load(root / rel, quiet=True)
    nodes = ref["nodes"]
    assert len(s) == len(nodes) == len(s.names)
    assert s.names == [n["name"] or "" for n in nodes]
    position = {n["index"]: i for i, n in enumerate(nodes)}
    want_parents = [position[n["parent"]] if n["parent"] is not None else -1 for n in nodes]
    assert s.parents.tolist() == want_parents
    local, world, normal = s.local_matrices(), s.world_matrices(), s.normal_matrices()
    assert local.dtype == world.dtype == normal.dtype == np.float32
    assert normal.shape == (len(nodes), 3, 3)
    for i, n in enumerate(nodes):
        scale = max(1.0, np.abs(col_major(n["world"])).max())
        np.testing.assert_allclose(local[i], col_major(n["local"]), rtol=1e-5, atol=1e-5 * scale)
        np.testing.assert_allclose(world[i], col_major(n["world"]), rtol=1e-5, atol=1e-5 * scale)
        if n["normal"] is not None:
            want = np.array(n["normal"]).reshape(3, 3).T
            np.testing.assert_allclose(
                normal[i], want, rtol=1e-4, atol=1e-5 * max(1.0, np.abs(want).max())
            )
        # Row-major, column-vector convention: the translation is the last column.
        np.testing.assert_allclose(world[i][:3, 3], col_major(n["world"])[:3, 3], rtol=1e-5, atol=1e-5 * scale)
        np.testing.assert_array_equal(world[i][3], [0, 0, 0, 1])
