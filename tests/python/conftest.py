"""Shared set-up of the Python tests: the kernel cache, test images, and `cpp`, which runs the
same call through the C++ library (tests/python/oracle.cpp) for bit-for-bit comparison."""

import os
import pathlib
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[2]
# PoCL compiles kernels at first use; the build's cache makes later runs fast.
os.environ.setdefault("POCL_CACHE_DIR", str(ROOT / "build" / "pocl_cache"))
os.environ.setdefault("EWA_KERNEL_CACHE", str(ROOT / "build" / "ewa_kernel_cache"))

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import ewa  # noqa: E402

ORACLE = pathlib.Path(os.environ.get("EWA_PY_ORACLE", ROOT / "build" / "tests" / "ewa_py_oracle"))

PARAM_FIELDS = ["sigma_r", "sigma_h", "cutoff", "pyramid", "max_anisotropy", "min_coverage",
                "max_footprint", "anti_ringing", "linear_light", "filter", "alpha", "backend"]

# A perspective that minifies towards the top (a plane seen at an angle), source -> destination.
TILT = np.array([[0.55, -0.12, 6.0], [0.02, 0.35, 4.0], [0.0004, -0.0035, 1.0]])


def image(shape, dtype, seed=0):
    """A test image: a checkerboard (aliases when minified) plus noise, over dtype's range."""
    rng = np.random.default_rng(seed)
    h, w = shape[:2]
    yy, xx = np.mgrid[0:h, 0:w]
    base = ((xx // 3 + yy // 3) % 2).astype(np.float64) * 0.7 + 0.15
    if len(shape) == 3:
        base = base[..., None] * np.linspace(0.6, 1.0, shape[2])
    value = np.clip(base + rng.normal(0, 0.08, shape), 0, 1)
    if dtype == np.uint8:
        return np.round(value * 255).astype(np.uint8)
    if dtype == np.uint16:
        return np.round(value * 65535).astype(np.uint16)
    return value.astype(np.float32)


def _write(fs, name, value):
    if isinstance(value, str):
        fs.write(name, value)
    elif isinstance(value, np.ndarray):
        fs.write(name, value)
    else:
        fs.write(name, float(value))


def cpp(tmp_path, op, params=None, **inputs):
    """Runs op in C++ on the given inputs; returns the results the oracle wrote, by name."""
    in_path, out_path = tmp_path / f"{op}_in.yml", tmp_path / f"{op}_out.yml"
    fs = cv2.FileStorage(str(in_path), cv2.FILE_STORAGE_WRITE | cv2.FILE_STORAGE_BASE64)
    fs.write("op", op)
    for name, value in inputs.items():
        if value is not None:
            _write(fs, name, value)
    if params is not None:
        for field in PARAM_FIELDS:
            v = getattr(params, field)
            _write(fs, field, v.value if hasattr(v, "value") else v)
    fs.release()
    run = subprocess.run([str(ORACLE), str(in_path), str(out_path)], capture_output=True,
                         text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    fs = cv2.FileStorage(str(out_path), cv2.FILE_STORAGE_READ)
    out = {}
    for name in ["dst", "coverage", "H", "mask"]:
        node = fs.getNode(name)
        if not node.empty():
            out[name] = node.mat()
    for name in ["rms", "max"]:
        node = fs.getNode(name)
        if not node.empty():
            out[name] = node.real()
    return out


def value4(v):
    """borderValue as cv2 reads it, for the oracle: a number is (v, 0, 0, 0)."""
    if np.isscalar(v):
        return np.array([[float(v), 0, 0, 0]])
    return np.array([list(v) + [0] * (4 - len(v))], dtype=np.float64)


@pytest.fixture(scope="session", autouse=True)
def oracle_built():
    assert ORACLE.exists(), f"{ORACLE} is missing: build the C++ tests first (scripts/test.sh)"
