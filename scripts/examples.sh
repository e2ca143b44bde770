#!/usr/bin/env bash
# The README's worked examples, made by the tool itself: builds (scripts/build.sh), renders
# the demo (which also writes the examples' inputs into demo/), then runs ewa-warp on them
# with point correspondences and writes the results and side-by-sides into docs/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
export POCL_CACHE_DIR="$PWD/build/pocl_cache"
export EWA_KERNEL_CACHE="$PWD/build/ewa_kernel_cache"
./build/ewa-warp --demo demo --quiet
mkdir -p docs

# 1. Rectify a page photographed at an angle: its four corners -> a 450x600 rectangle.
./build/ewa-warp demo/demo_page_photo.png docs/example_rectified.png \
    --points "430,60 0,0  850,90 449,0  1010,650 449,599  250,640 0,599" \
    --size 450x600 --border replicate --compare docs/example_rectified_compare.png --time

# 2. A plane to the horizon: one 512x512 checkerboard tile onto a trapezoid, tiled (wrap).
./build/ewa-warp demo/demo_checkerboard.png docs/example_plane.png \
    --points "0,0 290,120  511,0 350,120  511,511 370,140  0,511 270,140" \
    --size 640x360 --border wrap --compare docs/example_plane_compare.png --time

# 3. Forward (EWA splatting): the checkerboard tile thrown onto a tilted card, with its
# coverage (the antialiased silhouette, usable as alpha).
./build/ewa-warp demo/demo_checkerboard.png docs/example_forward.png \
    --matrix "0.6,0.3,40,-0.05,0.5,60,-0.0004,0.0009,1" --size 640x400 \
    --mode forward --coverage docs/example_forward_coverage.png --time

# 4. The page of example 1 with the sharper Robidoux filter (ImageMagick's EWA default),
# anti-ringing on, in linear light.
./build/ewa-warp demo/demo_page_photo.png docs/example_rectified_robidoux.png \
    --points "430,60 0,0  850,90 449,0  1010,650 449,599  250,640 0,599" \
    --size 450x600 --border replicate --filter robidoux --linear --time
