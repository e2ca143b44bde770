#!/usr/bin/env bash
# The Python module's call overhead against the same call from C++ (bench/python_overhead.py),
# same run, alternating. Needs the C++ build and the Python package (scripts/test.sh makes both).
# usage: bench/run_python.sh [BUILD_DIR] [ROUNDS] [CALLS]
set -euo pipefail
BUILD="${1:-build}"
shift || true
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$BUILD/pocl_cache}"
export EWA_KERNEL_CACHE="${EWA_KERNEL_CACHE-$BUILD/ewa_kernel_cache}"
"$BUILD/venv/bin/python" "$(dirname "$0")/python_overhead.py" "$BUILD/tests/ewa_py_oracle" "$@"
