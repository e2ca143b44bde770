#!/usr/bin/env bash
# README command 1: set up, build, and render the built-in ground-plane scene with ewa and
# with cv::warpPerspective into demo/ (or the folder given).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
export POCL_CACHE_DIR="$PWD/build/pocl_cache"
./build/ewa-warp --demo "${1:-demo}"
