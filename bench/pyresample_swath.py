#!/usr/bin/python3
"""Times pyresample's EWA resampler (fornav) on the swath-to-grid problem that
ewa_splat_bench's swath/SIDE case runs with ewa::splat: the same maps, built by the same
formulas (bench/splat_bench.cpp, swathMaps). Prints one line: side, fornav ms (median of 3).
usage: bench/pyresample_swath.py SIDE"""
import sys
import time

import numpy as np
from pyresample.ewa import fornav
from pyresample.geometry import AreaDefinition

side = int(sys.argv[1])
r, c = np.mgrid[0:side, 0:side].astype(np.float64)
s, t = (c - 0.5 * side) / side, r / side
fan = 0.8 + 0.4 * t
cols = (side * (0.5 + 0.45 * fan * s)).astype(np.float32)
rows = (side * (0.05 + 0.9 * t + 0.08 * (4 * s * s - 1))).astype(np.float32)
data = np.random.default_rng(1).uniform(0, 255, (side, side)).astype(np.float32)
area = AreaDefinition("grid", "grid", "grid", {"proj": "eqc"}, side, side,
                      (0.0, 0.0, float(side), float(side)))
times = []
for _ in range(3):
    t0 = time.perf_counter()
    _, out = fornav(cols, rows, area, data, rows_per_scan=None)
    times.append((time.perf_counter() - t0) * 1e3)
if not np.isfinite(out).any():
    sys.exit("fornav produced no output")
print(f"{side} {sorted(times)[1]:.1f}")
