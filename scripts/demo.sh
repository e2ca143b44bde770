#!/usr/bin/env bash
# README command 1: set up, build, and render the built-in ground-plane scene with ewa and
# with cv::warpPerspective into demo/ (or the folder given); then install the Python package
# and rectify the demo's page photo from Python (scripts/rectify_page.py).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
export POCL_CACHE_DIR="$PWD/build/pocl_cache"
export EWA_KERNEL_CACHE="$PWD/build/ewa_kernel_cache"
OUT="${1:-demo}"
./build/ewa-warp --demo "$OUT"
bash scripts/python.sh
build/venv/bin/python scripts/rectify_page.py "$OUT/demo_page_photo.png" "$OUT/python_rectified.png"
