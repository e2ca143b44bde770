"""The module in a real process: threads overlap (the GIL is released), cv2 file round trips,
one copy of OpenCV's libraries shared with cv2."""

import ast
import pathlib
import threading
import time

import cv2
import numpy as np

import ewa
from conftest import TILT, image


def test_two_threads_warp_at_the_same_time():
    # The C++ reference runs on the calling thread alone; two calls from two threads, started
    # together, run at the same time only if the GIL is released while they run. Held, the
    # second would start after the first ended.
    src = image((240, 320, 3), np.uint8)
    params = ewa.Params(backend=ewa.Backend.Reference)
    M = np.array([[1.6, 0.2, 10], [0.1, 1.5, 5], [0.0002, 0.0004, 1]])
    ewa.warpPerspective(src, M, (480, 360), params=params)
    barrier = threading.Barrier(2)
    spans = []

    def one():  # ~30-100 ms
        barrier.wait()
        start = time.perf_counter()
        ewa.warpPerspective(src, M, (480, 360), params=params)
        spans.append((start, time.perf_counter()))

    threads = [threading.Thread(target=one) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    (a0, a1), (b0, b1) = sorted(spans)
    assert b0 < a0 + 0.5 * (a1 - a0), spans  # the later started early in the earlier one


def test_python_threads_run_while_a_warp_runs():
    src = image((720, 1280, 4), np.uint8)
    M = np.array([[1.0, 0.8, -200], [0, 2.2, -300], [0, 0.0028, 1]])
    ewa.warpPerspective(src, M, (1280, 720))  # kernels built
    done = threading.Event()
    ticks = []

    def warp():
        for _ in range(3):
            ewa.warpPerspective(src, M, (1280, 720))
        done.set()

    start = time.perf_counter()
    worker = threading.Thread(target=warp)
    worker.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    elapsed = time.perf_counter() - start
    gaps = np.diff([start] + ticks + [time.perf_counter()])
    # Holding the GIL through a call would stall this loop for the whole call.
    assert gaps.max() < 0.5 * elapsed / 3, (gaps.max(), elapsed)


def test_round_trip_through_cv2_files(tmp_path):
    src = image((60, 80, 3), np.uint8)
    cv2.imwrite(str(tmp_path / "in.png"), src)
    loaded = cv2.imread(str(tmp_path / "in.png"), cv2.IMREAD_UNCHANGED)
    out = ewa.warpPerspective(loaded, TILT, (64, 48))
    assert cv2.imwrite(str(tmp_path / "out.png"), out)
    back = cv2.imread(str(tmp_path / "out.png"), cv2.IMREAD_UNCHANGED)
    np.testing.assert_array_equal(back, out)
    np.testing.assert_array_equal(out, ewa.warpPerspective(src, TILT, (64, 48)))
    # 16-bit with alpha, and one-channel, as cv2 reads them.
    rgba16 = image((30, 40, 4), np.uint16)
    cv2.imwrite(str(tmp_path / "in16.png"), rgba16)
    out16 = ewa.warpPerspective(cv2.imread(str(tmp_path / "in16.png"), cv2.IMREAD_UNCHANGED),
                                TILT, (20, 16))
    assert out16.dtype == np.uint16 and out16.shape == (16, 20, 4)
    gray = cv2.imread(str(tmp_path / "in.png"), cv2.IMREAD_GRAYSCALE)
    assert ewa.warpPerspective(gray, TILT, (20, 16)).shape == (16, 20)


def test_opencv_libraries_loaded_once():
    ewa.warpPerspective(image((8, 8), np.uint8), np.eye(3))
    with open("/proc/self/maps") as maps:
        cores = {line.split()[-1] for line in maps if "libopencv_core" in line}
    assert len(cores) == 1, cores
    assert cv2.__file__ and ewa.deviceName()


def test_stubs_describe_every_public_name():
    stub = pathlib.Path(ewa._ewa.__file__).with_name("_ewa.pyi")
    tree = ast.parse(stub.read_text())
    declared = {getattr(node, "name", None) for node in tree.body}
    declared |= {t.id for node in tree.body if isinstance(node, ast.AnnAssign)
                 for t in [node.target]}
    module_names = {n for n in dir(ewa._ewa) if not n.startswith("_")}
    assert module_names <= declared, module_names - declared
    assert (pathlib.Path(ewa.__file__).parent / "py.typed").exists()
