"""ewa.dask.warpPerspective on a real dask.distributed LocalCluster (two worker processes on the
loopback interface) and on the threaded scheduler: the one-call warp of the whole image
within 1 LSB (8-bit) or 1e-4 relative (float), for every border mode, a strong minification,
a perspective, a horizon inside the output and a road seen from above; chunks read only
their windows."""

import dask.array as da
import distributed
import numpy as np
import pytest

import ewa
import ewa.dask

BORDERS = [ewa.BORDER_CONSTANT, ewa.BORDER_REPLICATE, ewa.BORDER_REFLECT,
           ewa.BORDER_REFLECT_101, ewa.BORDER_WRAP, ewa.BORDER_TRANSPARENT]
CASES = {
    # Source -> destination; the last, a plane seen to its horizon (row 100 of the output).
    "minify": (np.array([[0.3, 0.05, 10], [0.02, 0.35, 5], [1e-5, 2e-5, 1]]), (300, 220)),
    "perspective": (np.array([[0.8, 0.1, 40], [-0.05, 0.9, 30], [0.0008, 0.0012, 1]]),
                    (500, 400)),
    "horizon": (np.linalg.inv(np.array([[64, 0, -64 * 399.5], [0, 0, 64 * 640],
                                        [0, 1, -100.0]])), (800, 500)),
    # A road from above: the output sees the source's rows below its horizon (row 377.9),
    # the source's centre lies above it.
    "from_above": (np.array([[-0.2194207586004117, -0.3969420758600412, 237.7683034401647],
                             [0.0, -0.8820935019112042, 352.8374007644814],
                             [0.0, -0.002646280505733611, 1.0]]), (300, 300)),
}


def scene(channels=3, dtype=np.uint8):
    rng = np.random.default_rng(0)
    yy, xx = np.mgrid[0:600, 0:800]
    grey = ((xx // 7 + yy // 7) % 2) * 200 + rng.integers(0, 40, (600, 800))
    img = np.dstack([grey, grey[::-1], grey[:, ::-1]])[..., :channels].astype(np.float64)
    img = img[..., 0] if channels == 1 else img
    return (img / 255).astype(dtype) if dtype == np.float32 else img.astype(dtype)


def whole(img, M, dsize, border):
    dst = None
    if border == ewa.BORDER_TRANSPARENT:
        dst = np.zeros((dsize[1], dsize[0]) + img.shape[2:], img.dtype)
    return ewa.warpPerspective(img, M, dsize, dst=dst, borderMode=border,
                               borderValue=(9, 80, 200))


def boundary(M, dsize, shape):
    """Pixels whose source point lies within 1e-3 texels of the image's area: TRANSPARENT's
    in-or-out test, which float rounding of the translated matrix may decide either way."""
    N = np.linalg.inv(M)
    yy, xx = np.mgrid[0:dsize[1], 0:dsize[0]]
    p = N @ np.stack([xx.ravel(), yy.ravel(), np.ones(xx.size)])
    u, v = p[0] / p[2], p[1] / p[2]
    near = lambda a, e: np.abs(a - e) < 1e-3
    h, w = shape[:2]
    return (near(u, -0.5) | near(u, w - 0.5) | near(v, -0.5) | near(v, h - 0.5)).reshape(
        dsize[1], dsize[0])


def assert_close(got, want, M, dsize, border, outliers=0.0):
    """Within 1 LSB (uint8) or 1e-4 (float); `outliers`: the share of uint8 values that may
    differ by more (the sharp filters' anti-ringing clamp, see below)."""
    if border == ewa.BORDER_TRANSPARENT:
        skip = boundary(M, dsize, want.shape)
        got, want = got.copy(), want.copy()
        got[skip] = 0
        want[skip] = 0
    if want.dtype == np.uint8:
        d = np.abs(got.astype(int) - want)
        assert (d > 1).mean() <= outliers, ((d > 1).sum(), d.max())
    else:
        np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-4 * np.abs(want).max())


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("border", BORDERS)
def test_cluster_equals_one_call(client, case, border):
    img = scene()
    M, dsize = CASES[case]
    src = da.from_array(img, chunks=(256, 256, 3))
    future = client.compute(ewa.dask.warpPerspective(src, M, dsize, chunks=128,
                                                     borderMode=border, borderValue=(9, 80, 200)))
    got = future.result()
    assert got.shape == (dsize[1], dsize[0], 3) and got.dtype == np.uint8
    assert_close(got, whole(img, M, dsize, border), M, dsize, border)
    # The threaded scheduler: the same tasks, the same bits.
    threads = ewa.dask.warpPerspective(src, M, dsize, chunks=128, borderMode=border,
                                       borderValue=(9, 80, 200)).compute(scheduler="threads")
    np.testing.assert_array_equal(threads, got)


@pytest.mark.parametrize("case", CASES)
def test_threads_equal_one_call_float(case):
    img = scene(1, np.float32)
    M, dsize = CASES[case]
    src = da.from_array(img, chunks=(200, 300))
    for border in [ewa.BORDER_CONSTANT, ewa.BORDER_WRAP]:
        got = ewa.dask.warpPerspective(src, M, dsize, chunks=(100, 150), borderMode=border,
                                       borderValue=0.25).compute(scheduler="threads")
        want = ewa.warpPerspective(img, M, dsize, borderMode=border, borderValue=0.25)
        assert_close(got, want, M, dsize, border)


def test_the_visible_side_is_the_librarys():
    # The road from above, its matrix scaled by -1 as well: the side of the horizon warped is
    # the one on which the output sees the source (the library's choice), the flat source's
    # value everywhere, chunked as in one call.
    M, dsize = CASES["from_above"]
    img = np.full((600, 800, 3), (200, 150, 100), np.uint8)
    src = da.from_array(img, chunks=(256, 256, 3))
    for k in (1.0, -1.0):
        got = ewa.dask.warpPerspective(src, M * k, dsize, chunks=100).compute(scheduler="threads")
        want = ewa.warpPerspective(img, M * k, dsize)
        np.testing.assert_array_equal(got, want)
        assert np.abs(want[2:-2, 2:-2].astype(int) - (200, 150, 100)).max() <= 1


def test_chunks_read_only_their_windows(monkeypatch):
    img = scene()
    windows = []
    warp_block = ewa.dask._warp_block

    def recording(window, *args):
        windows.append(None if window is None else window.shape)
        return warp_block(window, *args)

    monkeypatch.setattr(ewa.dask, "_warp_block", recording)
    src = da.from_array(img, chunks=(100, 100, 3))
    M, dsize = CASES["minify"]
    out = ewa.dask.warpPerspective(src, M, dsize, chunks=64, borderValue=(9, 80, 200))
    got = out.compute(scheduler="synchronous")
    assert_close(got, whole(img, M, dsize, ewa.BORDER_CONSTANT), M, dsize, ewa.BORDER_CONSTANT)
    # 0.3x: a 64x64 chunk draws on ~213x183 source texels, widened by the filter and the
    # pyramid's reach: each task holds a small part of the source, none all of it.
    assert len(windows) == len(out.chunks[0]) * len(out.chunks[1])
    areas = [w[0] * w[1] for w in windows if w is not None]
    assert max(areas) < 0.3 * img.shape[0] * img.shape[1], max(areas)


def coarse_path(monkeypatch):
    """Makes horizon chunks of the test scene (600x800x3) warp from its level 3 (levels 1 to 3
    built from windows of 256 source pixels) and records what their tasks read: each band's
    level and window shape, the coarse level's shape and number."""
    monkeypatch.setattr(ewa.dask, "_COARSE_BYTES", 120_000)
    monkeypatch.setattr(ewa.dask, "_COARSE_WINDOW", 256)
    seen = []
    horizon_block = ewa.dask._warp_horizon_block

    def recording(bands, coarse, level, *args):
        seen.append(([(j, w.shape) for j, w, _, _ in bands], coarse.shape, level))
        return horizon_block(bands, coarse, level, *args)

    monkeypatch.setattr(ewa.dask, "_warp_horizon_block", recording)
    return seen


@pytest.mark.parametrize("border, filter", [
    (ewa.BORDER_CONSTANT, ewa.Filter.Gaussian), (ewa.BORDER_REPLICATE, ewa.Filter.Gaussian),
    (ewa.BORDER_TRANSPARENT, ewa.Filter.Gaussian), (ewa.BORDER_CONSTANT, ewa.Filter.Robidoux),
    (ewa.BORDER_REPLICATE, ewa.Filter.Robidoux), (ewa.BORDER_REPLICATE, ewa.Filter.Lanczos)])
def test_horizon_chunks_warp_from_a_coarse_level(monkeypatch, border, filter):
    seen = coarse_path(monkeypatch)
    img = scene()
    M, dsize = CASES["horizon"]
    params = ewa.Params(filter=filter)
    src = da.from_array(img, chunks=(256, 256, 3))
    got = ewa.dask.warpPerspective(src, M, dsize, chunks=128, borderMode=border,
                                   borderValue=(9, 80, 200),
                                   params=params).compute(scheduler="threads")
    dst = np.zeros_like(got) if border == ewa.BORDER_TRANSPARENT else None
    want = ewa.warpPerspective(img, M, dsize, dst=dst, borderMode=border,
                               borderValue=(9, 80, 200), params=params)
    # The anti-ringing clamp's range takes the texels of positive weight: a texel at a lobe's
    # zero crossing is in it or not by the last bit of its weight, which a window's position
    # (the chunk's source origin subtracted in float) can flip, moving an isolated pixel by
    # a few levels (up to 9 of 255 seen, on 9 of these 1.2 million values).
    sharp = filter != ewa.Filter.Gaussian
    assert_close(got, want, M, dsize, border, outliers=2e-5 if sharp else 0.0)
    # The horizon (row 100) crosses the chunks of rows 0-127: every one warped from level 3
    # (800x600 -> 100x75 texels, and CONSTANT's margins), its finer pixels from windows of
    # the finer levels they use (on this small image, with their margins, the windows are
    # most of each level; the benchmark's 40000x40000 raster has them small). Those rows see
    # the plane beyond the source's far edge (source row 1517 and on): under REPLICATE every
    # chunk's pixels read levels 1 and 2 (the anisotropy clamp binds there, so each pixel's
    # level is half of log2 of the clamp's widening coarser than the plain target's); under
    # CONSTANT and TRANSPARENT only the Gaussian's pixels next to the horizon, whose
    # footprints reach back to the source, read a finer level than 3 (level 2, in some
    # of the chunks across the source's width), while Robidoux's level there is 1.3 coarser.
    margin = ewa.pyramidLevelMargin(3, border)
    assert len(seen) == len(range(0, dsize[0], 128))
    for bands, coarse, level in seen:
        assert level == 3 and coarse == (75 + 2 * margin, 100 + 2 * margin, 3)
        for j, shape in bands:
            w, h = ewa.pyramidLevelSize((800, 600), j, border)
            assert shape[0] <= h and shape[1] <= w
    levels = [{j for j, _ in bands} for bands, _, _ in seen]
    if border == ewa.BORDER_REPLICATE:
        assert all({1, 2} <= js for js in levels), levels
    elif filter == ewa.Filter.Gaussian:
        assert {2} in levels and all(js <= {2} for js in levels), levels
    else:
        assert all(js == set() for js in levels), levels


@pytest.mark.parametrize("filter", [ewa.Filter.Gaussian, ewa.Filter.Robidoux, ewa.Filter.Lanczos])
def test_planned_levels_are_the_librarys(filter):
    # The planner's level choice (_levels) against the one warpPerspectiveFromLevel applies:
    # from level j the library writes exactly the pixels whose level is j or coarser. The
    # plane to its horizon holds both kinds of pixel, those where the anisotropy clamp binds
    # (near the horizon) and those where it does not.
    img = scene(1, np.float32)
    M, dsize = CASES["horizon"]
    N = np.linalg.inv(M)
    params = ewa.Params(filter=filter)
    visible, _, _, _, K = ewa.dask._samples(N, 0, dsize[0], 0, dsize[1], dsize[0], dsize[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        level = np.where(visible, ewa.dask._levels(*(np.where(visible, k, 0.0) for k in K),
                                                   params), np.inf)
    for j in (1, 2, 3):
        dst = np.full((dsize[1], dsize[0]), np.nan, np.float32)
        ewa.warpPerspectiveFromLevel(ewa.pyramidLevel(img, j, params=params), j, (800, 600),
                                     dst, M, params=params)
        written = ~np.isnan(dst)
        # Rounding apart (float in the kernel): pixels within 1e-3 of level j are not judged.
        judged = visible & np.isfinite(level) & (np.abs(level - j) > 1e-3)
        assert judged.sum() > 0.3 * judged.size
        predicted = level >= j
        assert (written == predicted)[judged].all(), (j, (written != predicted)[judged].sum())


def test_horizon_chunks_of_a_wide_plane(monkeypatch):
    # A 2048x2048 raster as a plane to its horizon, as bench/dask_zarr.py's: the chunks across
    # the horizon hold pixels of every level: windows of levels 0 to 2, and level 3 whole.
    seen = coarse_path(monkeypatch)
    monkeypatch.setattr(ewa.dask, "_COARSE_BYTES", 1 << 20)
    rng = np.random.default_rng(3)
    yy, xx = np.mgrid[0:2048, 0:2048]
    img = (((xx // 37 + yy // 37) % 2) * 150 + rng.integers(0, 60, xx.shape)).astype(np.uint8)
    width, height, yh, side = 2000, 1000, 125, 2048
    b = (height - 1 - yh) * 25.0
    a = side / 2 * (height - 1 - yh) / (width / 2)
    N = np.array([[a, side / 2, -(a * (width - 1) / 2 + side / 2 * yh)], [0, 0, b],
                  [0, 1, -yh]])
    got = ewa.dask.warpPerspective(da.from_array(img, chunks=512), N, (width, height),
                                   chunks=512, flags=ewa.WARP_INVERSE_MAP).compute(
                                       scheduler="threads")
    want = ewa.warpPerspective(img, N, (width, height), flags=ewa.WARP_INVERSE_MAP)
    assert np.abs(got.astype(int) - want).max() <= 1
    assert seen and all(level == 3 for _, _, level in seen)
    windows = [(j, shape) for bands, _, _ in seen for j, shape in bands]
    assert {j for j, _ in windows} == {0, 1, 2}
    # No task reads the whole source (the windows of levels 1 and 2 are, with their margins,
    # up to all of those small levels here).
    assert max(shape[0] * shape[1] for j, shape in windows if j == 0) < 0.7 * side * side


def test_horizon_chunks_on_the_cluster(client, monkeypatch):
    seen = coarse_path(monkeypatch)
    img = scene(4)
    M, dsize = CASES["horizon"]
    src = da.from_array(img, chunks=(256, 256, 4))
    out = ewa.dask.warpPerspective(src, M, dsize, chunks=(64, 200), borderValue=(9, 80, 200))
    got = client.compute(out).result()
    assert_close(got, whole(img, M, dsize, ewa.BORDER_CONSTANT), M, dsize, ewa.BORDER_CONSTANT)
    assert seen == []  # the tasks ran in the workers, not here
    # The horizon chunks' tasks share one coarse level: a single key in the graph.
    keys = [k for k in dict(out.__dask_graph__()) if "_assemble" in str(k)]
    assert len(keys) == 1, keys


def test_chunks_outside_the_source_read_nothing():
    def unreadable(block):
        raise AssertionError("the source was read")

    src = da.zeros((600, 800, 3), dtype=np.uint8, chunks=(200, 200, 3)).map_blocks(
        unreadable, dtype=np.uint8)
    M = np.array([[1, 0, 5000], [0, 1, 5000], [0, 0, 1.0]])  # the image lands far away
    got = ewa.dask.warpPerspective(src, M, (256, 192), chunks=64, borderValue=(9, 80, 200))
    got = got.compute(scheduler="threads")
    assert (got == np.array([9, 80, 200], np.uint8)).all()


def test_errors_are_the_calls():
    src = da.from_array(scene(), chunks=256)
    with pytest.raises(ewa.ArgumentError, match="singular"):
        ewa.dask.warpPerspective(src, np.zeros((3, 3)), (100, 100))
    with pytest.raises(ewa.FormatError, match="dtype float64"):
        ewa.dask.warpPerspective(src.astype(np.float64), np.eye(3), (100, 100))
    with pytest.raises(ewa.ArgumentError, match="empty"):
        ewa.dask.warpPerspective(src, np.eye(3), (0, 100))


def test_rasters_beyond_one_calls_limits():
    # A destination 40000 pixels wide: one call refuses it (32767 a side at most); each
    # task's chunk is within the limit.
    src = da.full((8, 80000), 7, dtype=np.uint8, chunks=(8, 8192))
    with pytest.raises(ewa.ArgumentError, match="dsize 40000x8 is above the limit"):
        ewa.warpPerspective(np.full((8, 80000), 7, np.uint8), np.eye(3), (40000, 8))
    M = np.array([[0.5, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    out = ewa.dask.warpPerspective(src, M, (40000, 8), chunks=(8, 4096),
                                   borderMode=ewa.BORDER_REPLICATE)
    got = out.compute(scheduler="threads")
    assert got.shape == (8, 40000) and (got == 7).all()


def maps():
    Y, X = np.mgrid[0:400, 0:500].astype(np.float32)
    mx = (X * 1.4 + 30 * np.sin(Y / 40) - 20).astype(np.float32)
    my = (Y * 1.3 + 0.001 * X * Y + 10).astype(np.float32)
    mx[50:60, 70:90] = np.nan  # no source there: the border value
    return mx, my


@pytest.mark.parametrize("border", BORDERS)
def test_remap_on_the_cluster_equals_one_call(client, border):
    img = scene()
    mx, my = maps()
    dst = np.zeros((400, 500, 3), np.uint8) if border == ewa.BORDER_TRANSPARENT else None
    want = ewa.remap(img, mx, my, ewa.INTER_LINEAR, dst=dst, borderMode=border,
                     borderValue=(9, 80, 200))
    src = da.from_array(img, chunks=(256, 256, 3))
    out = ewa.dask.remap(src, da.from_array(mx, chunks=128), da.from_array(my, chunks=128),
                         ewa.INTER_LINEAR, chunks=100, borderMode=border,
                         borderValue=(9, 80, 200))
    future = client.compute(out)
    got = future.result()
    # Translating positions by whole texels is exact in float32: the same bits here.
    assert np.abs(got.astype(int) - want).max() <= 1
    np.testing.assert_array_equal(out.compute(scheduler="threads"), got)


def test_remap_one_map_and_threads():
    img = scene(1, np.float32)
    mx, my = maps()
    packed = np.dstack([mx, my])
    want = ewa.remap(img, packed, None, ewa.INTER_LINEAR, borderMode=ewa.BORDER_REFLECT_101)
    got = ewa.dask.remap(da.from_array(img, chunks=200), da.from_array(packed, chunks=(90, 90, 2)),
                         None, ewa.INTER_LINEAR, chunks=(80, 120),
                         borderMode=ewa.BORDER_REFLECT_101).compute(scheduler="threads")
    np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-5)
    with pytest.raises(ewa.FormatError, match="float32"):
        ewa.dask.remap(da.from_array(img), mx.astype(np.float64), my, ewa.INTER_LINEAR)
    with pytest.raises(ewa.ArgumentError, match="interpolation"):
        ewa.dask.remap(da.from_array(img), mx, my, 0)


def swath(side=300):
    """bench/pyresample_swath.py's swath: rows that fan out and bow onto a side x side grid."""
    r, c = np.mgrid[0:side, 0:side].astype(np.float64)
    s, t = (c - 0.5 * side) / side, r / side
    fan = 0.8 + 0.4 * t
    mx = (side * (0.5 + 0.45 * fan * s)).astype(np.float32)
    my = (side * (0.05 + 0.9 * t + 0.08 * (4 * s * s - 1))).astype(np.float32)
    mx[100:104, 50:60] = np.nan  # no samples there
    return mx, my


def assert_splat_close(got, want, coverage):
    # Pixels whose coverage lies at min_coverage may be gated either way by float sums.
    skip = np.abs(coverage - 0.5) < 1e-4
    tol = 1 if np.issubdtype(want.dtype, np.integer) else 1e-4 * max(1.0, np.abs(want).max())
    got, want = got.astype(np.float64), want.astype(np.float64)
    got[skip], want[skip] = 0, 0
    assert np.abs(got - want).max() <= tol


@pytest.mark.parametrize("channels", [1, 3, 4])
def test_splat_on_the_cluster_equals_one_call(client, channels):
    mx, my = swath()
    src = scene(min(channels, 3))[:300, :300]
    if channels == 4:
        src = np.dstack([src, src[..., :1]])
    want, coverage = ewa.splat(src, mx, my, (300, 300), borderValue=7)
    rows = (64, -1) + ((-1,) if channels > 1 else ())
    out = ewa.dask.splat(da.from_array(src, chunks=rows), da.from_array(mx, chunks=(64, -1)),
                         da.from_array(my, chunks=(64, -1)), (300, 300), chunks=100,
                         borderValue=7)
    future = client.compute(out)
    got = future.result()
    assert_splat_close(got, want, coverage)
    np.testing.assert_array_equal(out.compute(scheduler="threads"), got)


def test_splat_float_threads_and_errors():
    mx, my = swath()
    src = scene(1, np.float32)[:300, :300]
    want, coverage = ewa.splat(src, mx, my, (320, 280))
    got = ewa.dask.splat(da.from_array(src, chunks=(50, -1)), mx, my, (320, 280),
                         chunks=(90, 110)).compute(scheduler="threads")
    assert_splat_close(got, want, coverage)
    with pytest.raises(ewa.ArgumentError, match="arr's size"):
        ewa.dask.splat(da.from_array(src), mx[:10], my, (100, 100))
    with pytest.raises(ewa.FormatError, match="float32"):
        ewa.dask.splat(da.from_array(src), mx.astype(np.float64), my, (100, 100))
