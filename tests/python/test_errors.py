"""Bad input is refused with an exception naming the problem; nothing crashes."""

import os
import subprocess
import sys

import cv2
import numpy as np
import pytest

import ewa
from conftest import TILT, image

SRC = image((32, 40, 3), np.uint8)


def refused(cls, match, call, *args, **kwargs):
    with pytest.raises(cls, match=match) as info:
        call(*args, **kwargs)
    assert isinstance(info.value, ewa.error)
    return info.value


def test_error_classes():
    assert issubclass(ewa.ArgumentError, ewa.error) and issubclass(ewa.ArgumentError, ValueError)
    assert issubclass(ewa.FormatError, ewa.error) and issubclass(ewa.FormatError, TypeError)
    assert issubclass(ewa.DeviceError, ewa.error) and issubclass(ewa.DeviceError, RuntimeError)


@pytest.mark.parametrize("dtype", [np.float64, np.int32, np.int16, np.int8, np.bool_,
                                   np.complex64])
def test_wrong_dtype(dtype):
    e = refused(ewa.FormatError, "src has dtype", ewa.warpPerspective, SRC.astype(dtype), TILT)
    assert e.code == -210  # cv2.error's StsUnsupportedFormat


@pytest.mark.parametrize("channels", [2, 5, 600])
def test_wrong_channel_count(channels):
    refused(ewa.FormatError, f"src has {channels} channels", ewa.warpPerspective,
            np.zeros((8, 8, channels), np.uint8), TILT)


@pytest.mark.parametrize("shape", [(0, 10, 3), (10, 0), (0, 0)])
def test_empty_source(shape):
    e = refused(ewa.ArgumentError, "src is empty", ewa.warpPerspective,
                np.zeros(shape, np.uint8), TILT)
    assert e.code == -5  # StsBadArg


@pytest.mark.parametrize("src", [np.zeros(10, np.uint8), np.zeros((2, 3, 4, 3), np.uint8)])
def test_wrong_dimensions(src):
    refused(ewa.ArgumentError, "HxW or HxWxC", ewa.warpPerspective, src, TILT)


def test_not_an_array():
    refused(ewa.FormatError, "must be a numpy array, got str", ewa.warpPerspective, "img.png",
            TILT)
    refused(ewa.FormatError, "src has dtype int64", ewa.warpPerspective, [[1, 2], [3, 4]], TILT)


@pytest.mark.parametrize("M,match", [
    (np.full((3, 3), np.nan), "NaN or Inf"),
    (np.array([[1, 0, np.inf], [0, 1, 0], [0, 0, 1.0]]), "NaN or Inf"),
    (np.zeros((3, 3)), "singular"),
    (np.eye(2), "3x3"),
])
def test_bad_matrix(M, match):
    refused(ewa.ArgumentError, match, ewa.warpPerspective, SRC, M)


def test_matrix_dtype():
    refused(ewa.FormatError, "M has dtype", ewa.warpPerspective, SRC, np.eye(3, dtype=np.int64))


@pytest.mark.parametrize("dst,match", [
    (np.zeros((30, 40, 3), np.uint8), r"dst must be \(32, 40, 3\) of uint8, got \(30, 40, 3\)"),
    (np.zeros((32, 40, 3), np.float32), "got .* of float32"),
    (np.zeros((32, 40), np.uint8), r"got \(32, 40\)"),
    (np.zeros((32, 80, 3), np.uint8)[:, ::2], "whole pixels per row"),
    ("out", "writable numpy array"),
])
def test_wrong_dst(dst, match):
    refused(ewa.ArgumentError, match, ewa.warpPerspective, SRC, TILT, dst=dst)


def test_read_only_dst():
    dst = np.zeros_like(SRC)
    dst.flags.writeable = False
    refused(ewa.ArgumentError, "dst is read-only", ewa.warpPerspective, SRC, TILT, dst=dst)


@pytest.mark.parametrize("value,match", [
    ((1, 2, 3, 4, 5), "at most 4"),
    ("white", "number or a sequence"),
    ((1, "a"), "entry 1 is not a number"),
    ((np.nan,), "NaN"),
])
def test_bad_border_value(value, match):
    refused(ewa.ArgumentError, match, ewa.warpPerspective, SRC, TILT, borderValue=value)


def test_bad_border_mode_and_size():
    refused(ewa.ArgumentError, "borderMode", ewa.warpPerspective, SRC, TILT, borderMode=99)
    refused(ewa.ArgumentError, "dsize", ewa.warpPerspective, SRC, TILT, (-5, 10))
    refused(ewa.ArgumentError, "dsize|too large", ewa.warpPerspective, SRC, TILT, (40000, 40000))


def test_bad_params():
    refused(ewa.ArgumentError, "sigma_r", ewa.warpPerspective, SRC, TILT,
            params=ewa.Params(sigma_r=-1))
    refused(ewa.ArgumentError, "cutoff", ewa.warpPerspective, SRC, TILT,
            params=ewa.Params(cutoff=100))
    refused(ewa.ArgumentError, "linear", ewa.warpPerspective, SRC.astype(np.float32), TILT,
            params=ewa.Params(linear_light=True))


def test_remap_errors():
    m = np.zeros((10, 10), np.float32)
    refused(ewa.ArgumentError, "interpolation|INTER", ewa.remap, SRC, m, m, cv2.INTER_NEAREST)
    refused(ewa.FormatError, "map1 has dtype", ewa.remap, SRC, m.astype(np.float64), m,
            cv2.INTER_LINEAR)
    refused(ewa.FormatError, "single map must be CV_32FC2", ewa.remap, SRC, m, None,
            cv2.INTER_LINEAR)
    refused(ewa.ArgumentError, "map1 is 10x10 but map2 is 10x5", ewa.remap, SRC, m, m[:5],
            cv2.INTER_LINEAR)


def test_splat_errors():
    refused(ewa.ArgumentError, "coverage must be", ewa.splatPerspective, SRC, TILT,
            coverage=np.zeros((32, 40), np.uint8))
    m = np.full((32, 40), np.nan, np.float32)
    refused(ewa.ArgumentError, "no valid", ewa.splat, SRC, m, m)


def test_fit_homography_errors():
    square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    refused(ewa.ArgumentError, "at least 4|fewer than 4", ewa.fitHomography, square[:3],
            square[:3])
    refused(ewa.ArgumentError, "lie on one line", ewa.fitHomography, [[0, 0], [1, 1], [2, 2], [3, 3]],
            square)
    refused(ewa.ArgumentError, "Nx2", ewa.fitHomography, np.zeros((4, 3)), np.zeros((4, 3)))
    refused(ewa.ArgumentError, "Nx2 array of numbers", ewa.fitHomography, [["a", "b"]] * 4,
            square)
    refused(ewa.ArgumentError, "method 7", ewa.fitHomography, square, square, 7)


def test_wrong_argument_types_are_type_errors():
    with pytest.raises(TypeError):
        ewa.warpPerspective(SRC, TILT, "big")
    with pytest.raises(TypeError):
        ewa.warpPerspective(SRC, TILT, params="fast")


def test_no_such_device_is_a_device_error():
    code = ("import numpy as np, ewa\n"
            "try:\n"
            "    ewa.warpPerspective(np.zeros((8, 8), np.uint8), np.eye(3))\n"
            "except ewa.DeviceError as e:\n"
            "    print('DeviceError', isinstance(e, RuntimeError), e)\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, env={**os.environ, "EWA_DEVICE": "no-such"})
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("DeviceError True ewa:"), run.stdout
    assert "no-such" in run.stdout


@pytest.mark.parametrize("points", [np.eye(3), 1.5, np.zeros((5, 5, 5)), np.ones((4, 2), complex),
                                    np.ones((4, 2), bool), [[1, 2], [3]]])
def test_fit_homography_refuses_what_is_no_point_list(points):
    square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    refused(ewa.ArgumentError, "Nx2", ewa.fitHomography, points, square)


@pytest.mark.parametrize("dtype", ["x", 1.5, np.zeros(3), np.float64, "complex64"])
def test_warp_plan_refuses_bad_dtypes(dtype):
    refused(ewa.FormatError, "dtype", ewa.WarpPlan.perspective, (8, 8), dtype, np.eye(3))
