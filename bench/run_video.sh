#!/usr/bin/env bash
# A FRAMES-frame (default 300) 1280x720 video through ewa-warp (the demo's photo scrolling),
# decoded, warped in perspective and encoded in one process. Prints
# the frames per second and the share of each frame's time spent outside the warp (decoding
# and encoding run on their own threads, overlapped with the warp). The input is made with
# Debian's python3-opencv (MPEG-4 part 2, as the tool writes .mp4).
# usage: bench/run_video.sh [BUILD_DIR] [FRAMES]
set -euo pipefail
BUILD="$(cd "${1:-build}" && pwd)"
FRAMES="${2:-300}"
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$BUILD/pocl_cache}"
export EWA_KERNEL_CACHE="${EWA_KERNEL_CACHE-$BUILD/ewa_kernel_cache}"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
"$BUILD/ewa-warp" --demo "$WORK/demo" --quiet
/usr/bin/python3 - "$WORK/demo/demo_page_photo.png" "$WORK/in.mp4" "$FRAMES" <<'PY'
import sys, cv2, numpy as np
photo = cv2.imread(sys.argv[1])
w = cv2.VideoWriter(sys.argv[2], cv2.VideoWriter_fourcc(*"mp4v"), 30, (1280, 720))
wide = np.hstack([photo, photo])
for i in range(int(sys.argv[3])):
    x = (4 * i) % photo.shape[1]
    w.write(np.ascontiguousarray(wide[:, x:x + 1280]))
w.release()
PY
lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print "CPU: " $2}'
# A frame seen at an angle (a moderate perspective, as in rectification); MATRIX overrides,
# e.g. MATRIX=1.0,0.8,-200,0,2.2,-300,0,0.0028,1 for a road running to near the horizon.
M="${MATRIX:-0.9,0.15,40,-0.05,0.95,30,0.0002,0.0003,1}"
"$BUILD/ewa-warp" "$WORK/in.mp4" "$WORK/out.mp4" --matrix "$M" --size 1280x720 --time --quiet |
    tee "$WORK/time.txt"
python3 - "$WORK/time.txt" <<'PY'
import re, sys
t = open(sys.argv[1]).read()
n, wall, fps = re.search(r"(\d+) frames in ([\d.]+) s \(([\d.]+) frames/s\)", t).groups()
warp = float(re.search(r"warp ([\d.]+) ms", t).group(1))
per_frame = 1000 * float(wall) / int(n)
print(f"{n} frames of 1280x720: {fps} frames/s, {per_frame:.1f} ms a frame, of which the warp "
      f"{warp:.1f} ms: {100 * (1 - warp / per_frame):.0f}% of the time outside the warp")
PY
