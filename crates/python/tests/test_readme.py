"""The README's Python example, run as written (from the repository root, where its
``../shared`` paths point)."""

import os
import re

import pytest

from conftest import ROOT, shared


def readme_example() -> str:
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1, "the README's Python section has one Python example"
    return blocks[0]


def test_readme_example_runs(monkeypatch):
    shared("urdf-samples")
    shared("gltf-samples")
    monkeypatch.chdir(ROOT)
    env = {}
    try:
        exec(compile(readme_example(), "README.md (Python)", "exec"), env)
    except RuntimeError as e:
        # Rendering needs a GPU adapter (Mesa's lavapipe will do; .ci/run installs it).
        if "adapter" not in str(e) or os.environ.get("ARMATURE_REQUIRE_SHARED") == "1" or os.environ.get("CI"):
            raise
        pytest.skip(f"no GPU adapter: {e}")
    assert env["image"].shape == (240, 320, 4)
    assert env["poses"].shape == (1000, len(env["ur5"]), 4, 4)
