#!/usr/bin/env bash
# README command 2: set up, build, and run the test suite: ctest, then the Python package's
# pytest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
(cd build && ctest --output-on-failure -j2 --timeout 600)
bash scripts/python.sh
EWA_PY_ORACLE="$PWD/build/tests/ewa_py_oracle" POCL_CACHE_DIR="$PWD/build/pocl_cache" \
    EWA_KERNEL_CACHE="$PWD/build/ewa_kernel_cache" \
    build/venv/bin/python -m pytest -q tests/python
