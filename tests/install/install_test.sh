#!/usr/bin/env bash
# Installs the built ewa into a temporary prefix, builds tests/install/consumer against it with
# find_package(ewa), and runs the consumer.
# usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD="$1"
SRC="$2"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
cmake --install "$BUILD" --prefix "$WORK/prefix" >/dev/null
cmake -S "$SRC/tests/install/consumer" -B "$WORK/build" -DCMAKE_PREFIX_PATH="$WORK/prefix" \
    -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$WORK/build" -j2 >/dev/null
"$WORK/build/consumer"
# The installed tool finds its image module: it warps an image.
"$WORK/prefix/bin/ewa-warp" --demo "$WORK/demo" --quiet
"$WORK/prefix/bin/ewa-warp" "$WORK/demo/demo_checkerboard.png" "$WORK/w.png" \
    --matrix 0.5,0,0,0,0.5,0,0,0,1 --quiet || {
    echo "installed ewa-warp did not warp an image"
    exit 1
}
[ -s "$WORK/w.png" ] || { echo "installed ewa-warp wrote no image"; exit 1; }
# The installed tool finds its video module (a file that is no video reaches the decoder).
printf 'junk' >"$WORK/bad.mp4"
if "$WORK/prefix/bin/ewa-warp" "$WORK/bad.mp4" "$WORK/o.mp4" --matrix 1,0,0,0,1,0,0,0,1 \
    2>"$WORK/err.txt"; then
    echo "installed ewa-warp took a bad video"
    exit 1
fi
grep -q "not a video OpenCV's FFmpeg back-end can decode" "$WORK/err.txt" || {
    echo "installed ewa-warp: $(cat "$WORK/err.txt")"
    exit 1
}
