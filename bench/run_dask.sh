#!/usr/bin/env bash
# ewa.dask on a raster larger than a worker's memory (bench/dask_zarr.py): a 40000x40000
# uint8 zarr warped to 20000x20000 on 1 and 2 workers limited to 2 GB, and the dask path's
# overhead on an 8192x8192 image. Needs the Python package (scripts/test.sh installs it) and
# ~2 GB of disk for the generated input.
# usage: bench/run_dask.sh [BUILD_DIR] [WORKDIR] [SIDE] [horizon]   (horizon: that run alone)
set -euo pipefail
BUILD="$(cd "${1:-build}" && pwd)"
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$BUILD/pocl_cache}"
export EWA_KERNEL_CACHE="${EWA_KERNEL_CACHE-$BUILD/ewa_kernel_cache}"
lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print "CPU: " $2}'
"$BUILD/venv/bin/python" "$(dirname "$0")/dask_zarr.py" "${2:-}" "${3:-40000}" ${4:-}
