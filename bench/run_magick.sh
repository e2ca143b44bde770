#!/usr/bin/env bash
# ewa-warp against ImageMagick's EWA distort (convert -distort Perspective) on the ground
# plane, end to end from PNG in to PNG out, both timed in this run. ImageMagick 6 aborts
# ("Memory allocation failed") when the horizon is inside its viewport, so both render the
# 1280x500 part of the demo's 1280x720 view that starts 4 rows below the horizon.
# usage: bench/run_magick.sh [BUILD_DIR]
set -euo pipefail
BUILD="${1:-build}"
source "$(dirname "$0")/magick_setup.sh"
"$BUILD/ewa-warp" --demo "$WORK" --quiet
IN="$WORK/demo_checkerboard.png"
source "$(dirname "$0")/plane_view.sh"
now() { date +%s.%N; }
# One warm-up run (kernel build into the PoCL cache), then the timed one.
"$BUILD/ewa-warp" "$IN" "$WORK/ewa.png" --points "$(plane_pairs 0 220)" --size 1280x500 --border wrap --quiet
t0=$(now)
"$BUILD/ewa-warp" "$IN" "$WORK/ewa.png" --points "$(plane_pairs 0 220)" --size 1280x500 --border wrap --quiet
t1=$(now)
convert "$IN" -virtual-pixel tile -define distort:viewport=1280x500+0+220 \
    -distort Perspective "$(plane_pairs 0.5 0)" "$WORK/magick.png"
t2=$(now)
python3 - "$t0" "$t1" "$t2" <<'PY'
import sys
t0, t1, t2 = map(float, sys.argv[1:])
e, m = t1 - t0, t2 - t1
print(f"ewa-warp (EWA Gaussian, OpenCL):          {e:8.3f} s")
print(f"convert -distort Perspective (EWA):       {m:8.3f} s")
print(f"ewa-warp is {m / e:.0f}x faster, end to end, PNG in to PNG out")
PY
