#!/usr/bin/env bash
# Gather throughput on PoCL: for each scene and output size (720p, 1080p, 4K), 8-bit RGBA,
# the kernel's Mpx/s with 1 and with 2 PoCL threads (POCL_MAX_PTHREAD_COUNT), the ratio of
# the two, and the kernel's ns per output pixel with 2 threads (constant when time grows
# linearly with the output). The splat's Msplat/s with 1 and 2 threads follows, from
# bench/ewa_splat_bench's cases. Medians of 3 repetitions. The table of docs/benchmarks.md
# ("Throughput") comes from here (splat: the 1024x1024 sources).
# usage: bench/run_throughput.sh [BUILD_DIR]
set -euo pipefail
BUILD="${1:-build}"
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$BUILD/pocl_cache}"
export EWA_KERNEL_CACHE="${EWA_KERNEL_CACHE-$BUILD/ewa_kernel_cache}"
DIR="$(mktemp -d)"
trap 'rm -rf "$DIR"' EXIT
for threads in 1 2; do
    POCL_MAX_PTHREAD_COUNT=$threads "$BUILD/bench/ewa_gather_bench" --benchmark_format=csv \
        --benchmark_filter='^ewa/.*/CV_8UC4/real_time$' --benchmark_repetitions=3 \
        >"$DIR/gather$threads.csv" 2>/dev/null
    POCL_MAX_PTHREAD_COUNT=$threads "$BUILD/bench/ewa_splat_bench" --benchmark_format=csv \
        --benchmark_filter='^(splat/[a-z0-9.]+/1024/CV_8UC4|swath/1024)' --benchmark_repetitions=3 >"$DIR/splat$threads.csv" \
        2>/dev/null
done
python3 - "$DIR" <<'PY'
import csv, statistics, sys, os
d = sys.argv[1]
def medians(path, counter):
    vals = {}
    with open(path) as f:
        lines = [l for l in f if l.startswith('name') or l.startswith('"')]
    for r in csv.DictReader(lines):
        name = r['name']
        if name.endswith(('_mean', '_median', '_stddev', '_cv')) or not r.get('kernel_ms'):
            continue
        case = name.split('/', 1)[1].rsplit('/real_time', 1)[0]
        vals.setdefault(case, []).append(float(r['kernel_ms']))
    return {c: statistics.median(v) for c, v in vals.items()}
for kind, unit in (('gather', 'Mpx/s'), ('splat', 'Msplat/s')):
    one, two = medians(f'{d}/{kind}1.csv', unit), medians(f'{d}/{kind}2.csv', unit)
    print(f"{kind:8} {'case':36} {'1 thread':>10} {'2 threads':>10} {'2/1':>6} {'ns/item':>8}  ({unit}, kernel)")
    for case in two:
        parts = case.split('/')
        size = next((p for p in parts if 'x' in p and p.replace('x', '').isdigit()), None)
        if size:
            w, h = map(int, size.split('x'))
            items = w * h
        else:  # the splat's cases name their source side
            side = int(next(p for p in parts if p.isdigit()))
            items = side * side
        r1 = items / one[case] / 1e3 if case in one else float('nan')
        r2 = items / two[case] / 1e3
        print(f"{'':8} {case:36} {r1:10.1f} {r2:10.1f} {r2 / r1:6.2f} {two[case] * 1e6 / items:8.1f}")
PY
