"""ewa.dask on a raster larger than the memory each worker may use: a SIDE x SIDE uint8 array
(default 40000, generated, never held whole) stored as zarr, warped to SIDE/2 x SIDE/2 and
written back to zarr, on a dask.distributed LocalCluster with 1 and then 2 worker processes
limited to 2 GB each. Prints the wall time, Mpx/s of output and each worker's peak memory;
then the dask path's overhead against one in-memory call on an 8192x8192 image (threaded
scheduler, same process). With "horizon": only the raster seen as a ground plane to its
horizon, on 2 workers.

usage: python bench/dask_zarr.py [WORKDIR] [SIDE] [horizon]   (bench/run_dask.sh; not part of
the tests)
"""

import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

import dask.array as da
import distributed
import numpy as np

import ewa
import ewa.dask

CHUNK = 4096


def pattern(block_info=None):
    """A checkerboard of 37-texel squares with a ramp and noise: aliases when minified."""
    (y0, y1), (x0, x1) = block_info[None]["array-location"]
    yy, xx = np.mgrid[y0:y1, x0:x1]
    rng = np.random.default_rng(y0 * 7919 + x0)
    v = ((xx // 37 + yy // 37) % 2) * 150 + (xx + yy) % 64 + rng.integers(0, 30, xx.shape)
    return v.astype(np.uint8)


def matrix(side):
    """Source -> destination: a 0.5x shrink with a mild perspective (one edge nearer)."""
    s = 0.5
    return np.array([[s, 0.04, 0], [0.0, s, 0], [0, 0.4 / side, 1.0]])


def peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def local_cluster(workers):
    """A LocalCluster of `workers` one-thread processes limited to 2 GB each, and its client."""
    cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                       processes=True, memory_limit="2GB", host="127.0.0.1",
                                       dashboard_address=None)
    return cluster, distributed.Client(cluster)


def run(workers, src_path, out_path, side):
    cluster, client = local_cluster(workers)
    try:
        src = da.from_zarr(str(src_path))
        out_side = side // 2
        out = ewa.dask.warpPerspective(src, matrix(side), (out_side, out_side), chunks=2048)
        shutil.rmtree(out_path, ignore_errors=True)
        t0 = time.perf_counter()
        da.to_zarr(out, str(out_path), overwrite=True)
        wall = time.perf_counter() - t0
        peaks = client.run(peak_rss_mb)
        mpx = out_side * out_side / 1e6
        print(f"{workers} worker(s): {wall:.1f} s, {mpx / wall:.1f} Mpx/s of output, peak RSS "
              f"per worker {', '.join(f'{p:.0f}' for p in peaks.values())} MB (limit 2048)")
        return wall
    finally:
        client.close()
        cluster.close()


def horizon(src_path, side, workers=2):
    """The raster as a ground plane seen to its horizon (8000x4000 output, the horizon at row
    500, the source's far edge 9 rows below it): the chunks across the horizon warp from the
    whole image's level 4 (25 MB, built once), not from the 1.6 GB source."""
    width, height, yh = 8000, 4000, 500
    b = (height - 1 - yh) * 100.0  # the bottom row sees source row 100
    a = side / 2 * (height - 1 - yh) / (width / 2)  # ... and the source's whole width
    N = np.array([[a, side / 2, -(a * (width - 1) / 2 + side / 2 * yh)], [0, 0, b],
                  [0, 1, -yh]])
    cluster, client = local_cluster(workers)
    try:
        src = da.from_zarr(str(src_path))
        out = ewa.dask.warpPerspective(src, N, (width, height), chunks=2048,
                                       flags=ewa.WARP_INVERSE_MAP)
        t0 = time.perf_counter()
        img = client.compute(out).result()
        wall = time.perf_counter() - t0
        peaks = client.run(peak_rss_mb)
        level = ewa.dask._coarse_level(side, side, 1, ewa.BORDER_CONSTANT)
        if level is None:
            source = "the whole source (small enough)"
        else:
            lw, lh = ewa.pyramidLevelSize((side, side), level)
            source = f"level {level} ({lw}x{lh} float, {lw * lh * 4 / 1e6:.0f} MB)"
        print(f"horizon, {workers} worker(s): {width}x{height} in {wall:.1f} s "
              f"({width * height / 1e6 / wall:.1f} Mpx/s), horizon chunks from {source}, "
              f"peak RSS per worker "
              f"{', '.join(f'{p:.0f}' for p in peaks.values())} MB (limit 2048)")
        # The rows around the horizon, downsampled, for a look.
        import cv2
        cv2.imwrite(str(Path(src_path).parent / "horizon.png"), img[::4, ::4])
    finally:
        client.close()
        cluster.close()


def overhead():
    img = da.map_blocks(pattern, dtype=np.uint8,
                        chunks=((2048,) * 4, (2048,) * 4)).compute(scheduler="threads")
    M = np.array([[0.9, 0.05, 40], [-0.03, 0.9, 60], [2e-5, 1e-5, 1]])
    ewa.warpPerspective(img, M)  # kernels built
    times = {"one call": [], "dask": []}
    for _ in range(3):
        t0 = time.perf_counter()
        want = ewa.warpPerspective(img, M)
        times["one call"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        got = ewa.dask.warpPerspective(da.from_array(img, chunks=2048), M, (8192, 8192),
                                       chunks=2048).compute(scheduler="threads")
        times["dask"].append(time.perf_counter() - t0)
    assert np.abs(got.astype(int) - want).max() <= 1
    one, dsk = sorted(times["one call"])[1], sorted(times["dask"])[1]
    print(f"8192x8192, in memory: one call {one:.2f} s, dask (threads, 2048 chunks) {dsk:.2f} s:"
          f" {dsk / one:.2f}x")


def main(workdir=None, side="40000", only=None):
    side = int(side)
    work = Path(workdir or tempfile.mkdtemp(prefix="ewa_dask_"))
    src_path, out_path = work / "src.zarr", work / "out.zarr"
    if not src_path.exists():
        t0 = time.perf_counter()
        chunks = ((CHUNK,) * (side // CHUNK) + ((side % CHUNK,) if side % CHUNK else ()),) * 2
        da.map_blocks(pattern, dtype=np.uint8, chunks=chunks).to_zarr(str(src_path))
        print(f"made {side}x{side} uint8 ({side * side / 2**30:.2f} GiB) as zarr in "
              f"{time.perf_counter() - t0:.0f} s")
    print(f"device: {ewa.deviceName()}")
    if only == "horizon":
        horizon(src_path, side)
        return
    w1 = run(1, src_path, out_path, side)
    w2 = run(2, src_path, out_path, side)
    print(f"scaling: 2 workers take {w2 / w1:.2f}x the time of 1")
    overhead()
    if workdir is None:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main(*sys.argv[1:])
