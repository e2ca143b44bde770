"""Every function of the Python module against the C++ library on the same inputs: the bits
must be the same (the module only converts arrays and arguments)."""

import cv2
import numpy as np
import pytest

import ewa
from conftest import TILT, cpp, image, value4

DTYPES = [np.uint8, np.uint16, np.float32]
BORDERS = [cv2.BORDER_CONSTANT, cv2.BORDER_REPLICATE, cv2.BORDER_REFLECT, cv2.BORDER_REFLECT_101,
           cv2.BORDER_WRAP, cv2.BORDER_TRANSPARENT]


def warp_both(tmp_path, src, M, dsize, flags=0, border=cv2.BORDER_CONSTANT, value=0,
              params=None, dst=None):
    ours = ewa.warpPerspective(src, M, dsize, dst=None if dst is None else dst.copy(),
                               flags=flags, borderMode=border, borderValue=value, params=params)
    theirs = cpp(tmp_path, "warpPerspective", params=params, src=src, M=np.asarray(M),
                 dsize_w=dsize[0], dsize_h=dsize[1], flags=flags, border=border,
                 value=value4(value), dst=dst)["dst"]
    return ours, theirs


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
@pytest.mark.parametrize("channels", [1, 3, 4])
def test_warp_perspective_every_dtype_and_channel_count(tmp_path, dtype, channels):
    shape = (48, 64) if channels == 1 else (48, 64, channels)
    src = image(shape, dtype)
    ours, theirs = warp_both(tmp_path, src, TILT, (40, 30))
    assert ours.dtype == dtype
    assert ours.shape == ((30, 40) if channels == 1 else (30, 40, channels))
    np.testing.assert_array_equal(ours, theirs.reshape(ours.shape))


@pytest.mark.parametrize("border", BORDERS)
def test_warp_perspective_every_border(tmp_path, border):
    src = image((48, 64, 3), np.uint8)
    dst = np.full((30, 40, 3), 77, np.uint8) if border == cv2.BORDER_TRANSPARENT else None
    ours, theirs = warp_both(tmp_path, src, TILT, (40, 30), border=border, value=(10, 200, 30),
                             dst=dst)
    np.testing.assert_array_equal(ours, theirs)


@pytest.mark.parametrize("params", [
    ewa.Params(filter=ewa.Filter.Robidoux),
    ewa.Params(filter=ewa.Filter.Lanczos, anti_ringing=False),
    ewa.Params(pyramid=False),
    ewa.Params(linear_light=True, sigma_h=0.6),
    ewa.Params(alpha=ewa.Alpha.Premultiplied, max_anisotropy=4),
], ids=["robidoux", "lanczos", "exact", "linear_light", "premultiplied"])
def test_warp_perspective_params(tmp_path, params):
    src = image((48, 64, 4), np.uint8)
    ours, theirs = warp_both(tmp_path, src, TILT, (40, 30), params=params)
    np.testing.assert_array_equal(ours, theirs)


def test_warp_perspective_inverse_map_and_default_size(tmp_path):
    src = image((48, 64, 3), np.float32)
    M = np.linalg.inv(TILT)
    ours = ewa.warpPerspective(src, M, flags=cv2.WARP_INVERSE_MAP)
    assert ours.shape == src.shape
    theirs = cpp(tmp_path, "warpPerspective", src=src, M=M, flags=cv2.WARP_INVERSE_MAP,
                 value=value4(0))["dst"]
    np.testing.assert_array_equal(ours, theirs)


def test_warp_perspective_float32_matrix_and_reference_backend(tmp_path):
    src = image((24, 32), np.uint8)
    M = TILT.astype(np.float32)
    params = ewa.Params(backend=ewa.Backend.Reference)
    ours, theirs = warp_both(tmp_path, src, M, (20, 16), params=params)
    np.testing.assert_array_equal(ours, theirs)


def test_source_gives_the_array_result():
    src = image((48, 64, 3), np.uint16)
    prepared = ewa.Source(src)
    assert prepared.shape == src.shape and prepared.dtype == "uint16"
    for border in [cv2.BORDER_CONSTANT, cv2.BORDER_WRAP]:
        np.testing.assert_array_equal(
            ewa.warpPerspective(prepared, TILT, (40, 30), borderMode=border),
            ewa.warpPerspective(src, TILT, (40, 30), borderMode=border))


@pytest.mark.parametrize("pair", [False, True], ids=["CV_32FC2", "two_CV_32FC1"])
@pytest.mark.parametrize("border", [cv2.BORDER_CONSTANT, cv2.BORDER_REFLECT_101])
def test_remap(tmp_path, pair, border):
    src = image((48, 64, 3), np.uint8)
    yy, xx = np.mgrid[0:36, 0:50].astype(np.float32)
    mx = (xx * 1.3 + 2 * np.sin(yy / 5)).astype(np.float32)
    my = (yy * 1.4 + 0.01 * xx * yy).astype(np.float32)
    mx[3, 4] = np.nan
    maps = (mx, my) if pair else (np.dstack([mx, my]), None)
    ours = ewa.remap(src, maps[0], maps[1], cv2.INTER_LINEAR, borderMode=border,
                     borderValue=5)
    theirs = cpp(tmp_path, "remap", src=src, map1=maps[0], map2=maps[1],
                 interpolation=cv2.INTER_LINEAR, border=border, value=value4(5))["dst"]
    assert ours.shape == (36, 50, 3)
    np.testing.assert_array_equal(ours, theirs)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_splat_perspective(tmp_path, dtype):
    src = image((48, 64, 3), dtype)
    dst, coverage = ewa.splatPerspective(src, TILT, (40, 30), borderMode=cv2.BORDER_REPLICATE)
    theirs = cpp(tmp_path, "splatPerspective", src=src, M=TILT, dsize_w=40, dsize_h=30,
                 border=cv2.BORDER_REPLICATE, value=value4(0))
    np.testing.assert_array_equal(dst, theirs["dst"])
    np.testing.assert_array_equal(coverage, theirs["coverage"])
    assert coverage.dtype == np.float32 and coverage.shape == (30, 40)


def test_splat_forward_maps(tmp_path):
    src = image((40, 50), np.float32)
    yy, xx = np.mgrid[0:40, 0:50].astype(np.float32)
    map_x = (xx * 0.8 + 3 + np.sin(yy / 4)).astype(np.float32)
    map_y = (yy * 0.7 + 2).astype(np.float32)
    map_x[5, 5] = np.nan
    dst, coverage = ewa.splat(src, map_x, map_y, (45, 32), borderValue=0.25)
    theirs = cpp(tmp_path, "splat", src=src, map1=map_x, map2=map_y, dsize_w=45, dsize_h=32,
                 value=value4(0.25))
    np.testing.assert_array_equal(dst, theirs["dst"])
    np.testing.assert_array_equal(coverage, theirs["coverage"])


def test_splat_into_given_arrays():
    src = image((40, 50, 4), np.uint8)
    dst = np.zeros((30, 40, 4), np.uint8)
    coverage = np.zeros((30, 40), np.float32)
    got_dst, got_cov = ewa.splatPerspective(src, TILT, (40, 30), dst=dst, coverage=coverage)
    assert got_dst is dst and got_cov is coverage
    fresh_dst, fresh_cov = ewa.splatPerspective(src, TILT, (40, 30))
    np.testing.assert_array_equal(dst, fresh_dst)
    np.testing.assert_array_equal(coverage, fresh_cov)


def test_fit_homography(tmp_path):
    rng = np.random.default_rng(3)
    src = rng.uniform(0, 500, (30, 2))
    H_true = np.array([[1.1, 0.05, 12], [-0.03, 0.95, 7], [1e-4, 2e-4, 1]])
    proj = cv2.perspectiveTransform(src[:, None, :], H_true)[:, 0, :]
    dst = proj + rng.normal(0, 0.3, proj.shape)
    dst[:5] += 80  # outliers
    H, mask, (rms, worst) = ewa.fitHomography(src, dst, cv2.RANSAC, 2.0)
    theirs = cpp(tmp_path, "fitHomography", src_points=src, dst_points=dst, method=1,
                 threshold=2.0, min_inliers=0.3)
    np.testing.assert_array_equal(H, theirs["H"])
    np.testing.assert_array_equal(mask, theirs["mask"])
    assert rms == theirs["rms"] and worst == theirs["max"]
    assert H.shape == (3, 3) and H.dtype == np.float64 and H[2, 2] == 1
    assert mask.shape == (30, 1) and mask.dtype == np.uint8 and mask[:5].sum() == 0


def test_fit_homography_takes_cv2_point_layouts():
    quad = np.float32([[10, 10], [300, 20], [310, 400], [5, 390]])
    rect = np.float32([[0, 0], [299, 0], [299, 399], [0, 399]])
    H, mask, _ = ewa.fitHomography(quad.reshape(-1, 1, 2), rect.tolist())
    np.testing.assert_allclose(H, cv2.getPerspectiveTransform(quad, rect), rtol=1e-6, atol=1e-9)
    assert mask.ravel().tolist() == [1, 1, 1, 1]


def test_layouts_that_are_views_or_copies_give_the_same_result():
    base = image((60, 80, 3), np.uint8)
    M = TILT
    expected_rows = ewa.warpPerspective(np.ascontiguousarray(base[5:50]), M, (40, 30))
    np.testing.assert_array_equal(ewa.warpPerspective(base[5:50], M, (40, 30)), expected_rows)
    for view in [base[:, ::2], base[::-1], base[:, :, ::-1], np.asfortranarray(base)]:
        np.testing.assert_array_equal(ewa.warpPerspective(view, M, (40, 30)),
                                      ewa.warpPerspective(np.ascontiguousarray(view), M, (40, 30)))
    read_only = base.copy()
    read_only.flags.writeable = False
    np.testing.assert_array_equal(ewa.warpPerspective(read_only, M, (40, 30)),
                                  ewa.warpPerspective(base, M, (40, 30)))


def test_dst_is_written_in_place_and_returned():
    src = image((48, 64, 3), np.uint8)
    dst = np.zeros((30, 40, 3), np.uint8)
    assert ewa.warpPerspective(src, TILT, (40, 30), dst=dst) is dst
    np.testing.assert_array_equal(dst, ewa.warpPerspective(src, TILT, (40, 30)))
    # A slice of rows of a larger array is written where it lies.
    canvas = np.zeros((50, 40, 3), np.uint8)
    ewa.warpPerspective(src, TILT, (40, 30), dst=canvas[10:40])
    np.testing.assert_array_equal(canvas[10:40], dst)
    assert not canvas[:10].any() and not canvas[40:].any()
    # One channel: HxW or HxWx1.
    gray = image((48, 64), np.uint8)
    out = np.zeros((30, 40, 1), np.uint8)
    ewa.warpPerspective(gray[..., None], TILT, (40, 30), dst=out)
    np.testing.assert_array_equal(out[..., 0], ewa.warpPerspective(gray, TILT, (40, 30)))


def test_in_place_call_reads_the_source_before_writing():
    src = image((40, 40, 3), np.uint8)
    M = np.array([[0.9, 0.1, 2], [-0.1, 0.9, 3], [0, 0, 1]])
    expected = ewa.warpPerspective(src, M)
    same = src.copy()
    assert ewa.warpPerspective(same, M, dst=same) is same
    np.testing.assert_array_equal(same, expected)
    # Views one row apart of one buffer: the source as read before any pixel is written.
    shared = np.zeros((41, 40, 3), np.uint8)
    shared[1:] = src
    ewa.warpPerspective(shared[1:], M, dst=shared[:-1])
    np.testing.assert_array_equal(shared[:-1], expected)


def test_params_defaults_and_keywords():
    p = ewa.Params()
    assert (p.sigma_r, p.sigma_h, p.cutoff, p.pyramid, p.max_anisotropy) == (0.55, 0.4, 2.0,
                                                                            True, 9.0)
    assert (p.min_coverage, p.max_footprint, p.device_memory_budget) == (0.5, 128.0, 0)
    assert (p.filter, p.alpha, p.backend) == (ewa.Filter.Gaussian, ewa.Alpha.Independent,
                                              ewa.Backend.OpenCL)
    assert p.anti_ringing and not p.linear_light
    q = ewa.Params(sigma_h=0.7, filter=ewa.Filter.Lanczos)
    q.cutoff = 3
    assert (q.sigma_h, q.filter, q.cutoff) == (0.7, ewa.Filter.Lanczos, 3.0)
    assert "sigma_h=0.7" in repr(q) and "Filter.Lanczos" in repr(q)
    with pytest.raises(TypeError):
        ewa.Params(sigma=1)
    with pytest.raises(TypeError):
        ewa.Params(0.5)  # keywords only


def test_constants_are_cv2s():
    for name in ["BORDER_CONSTANT", "BORDER_REPLICATE", "BORDER_REFLECT", "BORDER_REFLECT_101",
                 "BORDER_WRAP", "BORDER_TRANSPARENT", "WARP_INVERSE_MAP", "INTER_LINEAR",
                 "INTER_CUBIC", "INTER_AREA", "RANSAC", "LMEDS", "RHO", "USAC_MAGSAC"]:
        assert getattr(ewa, name) == getattr(cv2, name), name


def test_warp_plan_gives_the_calls_bits():
    src = image((48, 64, 4), np.uint8)
    plan = ewa.WarpPlan.perspective(src.shape, src.dtype, TILT, (40, 30),
                                    borderMode=cv2.BORDER_WRAP)
    assert plan.dsize == (40, 30) and not plan.isSplat
    want = ewa.warpPerspective(src, TILT, (40, 30), borderMode=cv2.BORDER_WRAP)
    for frame in [src, src.copy()]:
        np.testing.assert_array_equal(plan.apply(frame), want)
    out = np.zeros_like(want)
    assert plan.apply(src, dst=out) is out
    np.testing.assert_array_equal(out, want)

    splat = ewa.WarpPlan.splatPerspective(src.shape, "uint8", TILT, (40, 30))
    assert splat.isSplat and splat.memoryBytes > 0
    dst, coverage = splat.apply(src)
    want_dst, want_cov = ewa.splatPerspective(src, TILT, (40, 30))
    np.testing.assert_array_equal(dst, want_dst)
    np.testing.assert_array_equal(coverage, want_cov)

    gray = image((48, 64), np.float32)
    yy, xx = np.mgrid[0:30, 0:40].astype(np.float32)
    mx, my = xx * 1.5, yy * 1.5
    remap = ewa.WarpPlan.remap(gray.shape, np.float32, mx, my, cv2.INTER_LINEAR)
    np.testing.assert_array_equal(remap.apply(gray),
                                  ewa.remap(gray, mx, my, cv2.INTER_LINEAR))


def test_warp_plan_refuses_other_images_and_bad_shapes():
    plan = ewa.WarpPlan.perspective((48, 64, 3), np.uint8, TILT)
    with pytest.raises(ewa.ArgumentError, match="the plan is for 64x48"):
        plan.apply(image((48, 65, 3), np.uint8))
    with pytest.raises(ewa.ArgumentError, match="coverage is for splat plans"):
        plan.apply(image((48, 64, 3), np.uint8), coverage=np.zeros((48, 64), np.float32))
    with pytest.raises(ewa.FormatError, match="dtype float64"):
        ewa.WarpPlan.perspective((48, 64), np.float64, TILT)
    with pytest.raises(ewa.ArgumentError, match="srcShape"):
        ewa.WarpPlan.perspective((48,), np.uint8, TILT)
    with pytest.raises(ewa.ArgumentError, match="singular"):
        ewa.WarpPlan.perspective((48, 64), np.uint8, np.zeros((3, 3)))


def test_a_warp_from_a_pyramid_level_gives_the_whole_warp_where_it_writes():
    # A plane to its horizon: near the horizon the pixels use level 2 or coarser.
    src = image((192, 256, 3), np.uint8)
    M = np.linalg.inv(np.array([[16, 0, -16 * 127.5], [0, 0, 16 * 300], [0, 1, -40.0]]))
    whole = ewa.warpPerspective(src, M, (256, 192))
    level = ewa.pyramidLevel(src, 2)
    w, h = ewa.pyramidLevelSize((256, 192), 2)
    assert level.shape == (h, w, 3) and level.dtype == np.float32
    assert ewa.pyramidLevelMargin(2) == 2 and w == 64 + 4
    a, b = np.zeros_like(whole), np.full_like(whole, 255)
    assert ewa.warpPerspectiveFromLevel(level, 2, (256, 192), a, M) is a
    ewa.warpPerspectiveFromLevel(level, 2, (256, 192), b, M)
    written = (a == b).all(axis=2)
    assert 0.1 < written.mean() < 0.9
    np.testing.assert_array_equal(a[written], whole[written])
    with pytest.raises(ewa.ArgumentError, match="use warpPerspective"):
        ewa.warpPerspectiveFromLevel(level, 0, (256, 192), a, M)
    with pytest.raises(ewa.ArgumentError, match="level_image is 68x52"):
        ewa.warpPerspectiveFromLevel(level, 3, (256, 192), a, M)
    with pytest.raises(ewa.ArgumentError, match="levels 0 to 8"):
        ewa.pyramidLevel(src, 9)
