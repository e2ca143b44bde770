"""The Python module's call overhead: ewa.warpPerspective from Python against the same call
from C++ (tests/python/oracle.cpp, timed inside its process), on the 1280x720 RGBA8 ground
plane of bench/gather_bench.cpp and on the identity. Rounds alternate the two sides; each
side's median over all its calls is reported, with the ratio Python / C++. The outputs are
checked to be the same bits first.

usage: python bench/python_overhead.py ORACLE [ROUNDS] [CALLS]   (bench/run_python.sh)"""

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

import ewa


def checkerboard(size, square):
    yy, xx = np.mgrid[0:size, 0:size]
    on = ((xx // square + yy // square) % 2).astype(bool)
    img = np.where(on[..., None], np.uint8(230), np.uint8(40)).repeat(3, axis=2)
    return cv2.cvtColor(img, cv2.COLOR_BGR2BGRA)


def ground_plane(width, height, horizon_y, focal, texels_per_unit):
    """Destination -> source homography of a ground plane (src/scenes/scenes.cpp)."""
    s, cx = texels_per_unit, 0.5 * (width - 1)
    return np.array([[s, 0, -s * cx], [0, 0, s * focal], [0, 1, -horizon_y]], np.float64)


def photo(width, height):
    rng = np.random.default_rng(1)
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    base = 128 + 60 * np.sin(xx / 7.0 + yy / 11.0) + 40 * np.cos(xx / 3.1 - yy / 5.3)
    img = np.clip(base[..., None] + rng.normal(0, 10, (height, width, 4)), 0, 255)
    return img.astype(np.uint8)


CASES = {
    "ground_plane": (checkerboard(1024, 32), ground_plane(1280, 720, 216.0, 1024.0, 64.0),
                     cv2.BORDER_WRAP),
    "identity": (photo(1280, 720), np.eye(3), cv2.BORDER_CONSTANT),
}


def cpp_times(oracle, tmp, src, N, border, calls):
    inp, out = tmp / "in.yml", tmp / "out.yml"
    fs = cv2.FileStorage(str(inp), cv2.FILE_STORAGE_WRITE | cv2.FILE_STORAGE_BASE64)
    fs.write("op", "warpPerspective")
    fs.write("src", src)
    fs.write("M", N)
    for name, v in [("dsize_w", 1280), ("dsize_h", 720), ("flags", cv2.WARP_INVERSE_MAP),
                    ("border", border)]:
        fs.write(name, float(v))
    fs.write("value", np.zeros((1, 4)))
    fs.release()
    subprocess.run([oracle, str(inp), str(out), str(calls)], check=True)
    fs = cv2.FileStorage(str(out), cv2.FILE_STORAGE_READ)
    node = fs.getNode("ms")
    return fs.getNode("dst").mat(), [node.at(i).real() for i in range(node.size())]


def python_times(src, N, border, calls):
    times, dst = [], None
    for _ in range(calls):
        t0 = time.perf_counter()
        dst = ewa.warpPerspective(src, N, (1280, 720), flags=cv2.WARP_INVERSE_MAP,
                                  borderMode=border)
        times.append((time.perf_counter() - t0) * 1e3)
    return dst, times


def main(oracle, rounds=5, calls=5):
    print(f"device: {ewa.deviceName()}")
    print(f"{'case':14} {'C++ ms':>8} {'Python ms':>10} {'Python/C++':>11}")
    with tempfile.TemporaryDirectory() as tmp:
        for case, (src, N, border) in CASES.items():
            cpp_all, py_all = [], []
            for _ in range(rounds):
                cpp_dst, t = cpp_times(oracle, Path(tmp), src, N, border, calls)
                cpp_all += t
                py_dst, t = python_times(src, N, border, calls)
                py_all += t
                if not np.array_equal(cpp_dst, py_dst):
                    sys.exit(f"{case}: Python and C++ outputs differ")
            c, p = statistics.median(cpp_all), statistics.median(py_all)
            print(f"{case:14} {c:8.2f} {p:10.2f} {p / c:11.3f}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1], *(int(a) for a in sys.argv[2:]))
