"""Shared helpers of the Python tests: the reference data in ``../shared`` beside the
checkout (skipped with a message naming the folder when it is missing; a failure under
``ARMATURE_REQUIRE_SHARED=1``, as the Rust tests do), and the ``armature`` CLI binary of
the same checkout (for comparing with ``armature inspect --json``)."""

import json
import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def shared(sub: str) -> pathlib.Path:
    """``../shared/<sub>`` beside the checkout, or skip (fail under
    ARMATURE_REQUIRE_SHARED=1) when it is missing."""
    d = ROOT.parent / "shared" / sub
    if d.is_dir():
        return d
    if os.environ.get("ARMATURE_REQUIRE_SHARED") == "1":
        pytest.fail(
            f"reference data folder {d} is missing and ARMATURE_REQUIRE_SHARED=1",
            pytrace=False,
        )
    pytest.skip(
        f"reference data folder {d} not found (it sits beside the checkout as ../shared/{sub})"
    )


def cli() -> pathlib.Path:
    """The checkout's ``armature`` binary (``ARMATURE_CLI``, else target/debug or
    target/release), or skip when none is built. ``.ci/run`` builds it first, and there
    (``ARMATURE_REQUIRE_SHARED=1``) a missing binary fails."""
    candidates = [os.environ.get("ARMATURE_CLI")] + [
        str(ROOT / "target" / p / "armature") for p in ("debug", "release")
    ]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return pathlib.Path(c)
    found = shutil.which("armature")
    if found:
        return pathlib.Path(found)
    if os.environ.get("ARMATURE_REQUIRE_SHARED") == "1":
        pytest.fail("the armature CLI binary is not built (cargo build)", pytrace=False)
    pytest.skip("the armature CLI binary is not built (cargo build); comparison skipped")


def inspect_json(path, *args) -> dict:
    """``armature inspect --json PATH ARGS...`` as a dict."""
    out = subprocess.run(
        [str(cli()), "inspect", "--json", str(path), *map(str, args)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def cli_error(*args) -> str:
    """The one ``error: ...`` line the CLI prints for a failing command, without
    ``error: ``."""
    out = subprocess.run(
        [str(cli()), *map(str, args)], capture_output=True, text=True, check=False
    )
    assert out.returncode == 1, (out.stdout, out.stderr)
    line = out.stderr.strip()
    assert line.startswith("error: ") and "\n" not in line, line
    return line[len("error: ") :]


def col_major(values) -> "numpy.ndarray":  # noqa: F821
    """16 column-major numbers (as ``inspect --json`` and the reference data list them)
    as the package's row-major 4x4."""
    import numpy as np

    return np.array(values, dtype=np.float64).reshape(4, 4).T


@pytest.fixture
def urdf_samples() -> pathlib.Path:
    return shared("urdf-samples")


@pytest.fixture
def gltf_samples() -> pathlib.Path:
    return shared("gltf-samples")


def read_png(path) -> "numpy.ndarray":  # noqa: F821
    """An 8-bit RGB or RGBA, non-interlaced PNG (what ``armature render`` writes) as a
    (height, width, 4) uint8 array; a small reader so the tests need no imaging package."""
    import struct
    import zlib

    import numpy as np

    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG file"
    at, idat, header = 8, b"", None
    while at < len(data):
        (n,) = struct.unpack(">I", data[at : at + 4])
        kind, body = data[at + 4 : at + 8], data[at + 8 : at + 8 + n]
        at += 12 + n
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    width, height, depth, color, _, _, interlace = header
    assert depth == 8 and color in (2, 6) and interlace == 0, header
    channels = 4 if color == 6 else 3
    raw = zlib.decompress(idat)
    stride = width * channels
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, dtype=np.int32)
        for x in range(stride):
            a = cur[x - channels] if x >= channels else 0
            b = prev[x]
            c = prev[x - channels] if x >= channels else 0
            if f == 0:
                p = 0
            elif f == 1:
                p = a
            elif f == 2:
                p = b
            elif f == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[x] = (line[x] + p) & 0xFF
        out[y] = cur
        prev = cur
    img = out.reshape(height, width, channels)
    if channels == 3:
        img = np.concatenate([img, np.full((height, width, 1), 255, np.uint8)], axis=2)
    return img
