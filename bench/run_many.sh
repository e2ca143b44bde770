#!/usr/bin/env bash
# Many images through ewa-warp against ImageMagick, whole processes, PNG in and PNG out:
#   1. the tool's fixed cost: `ewa-warp --version`;
#   2. one small image (400x320, four point pairs), ewa-warp and `convert -distort
#      Perspective` alternating, and beside them the floor that OpenCV's codecs set: a process
#      that only loads the tool's codecs module, reads the image and writes it
#      (bench/codecs_floor.cpp, no OpenCL);
#   3. 100 such images: one `ewa-warp ... --out-dir` process against one `mogrify -path ...
#      -distort Perspective` process, per image;
#   4. 100 copies of the demo's ground-plane view (bench/run_magick.sh's 1280x500 crop) in one
#      ewa-warp process, per image, against ImageMagick's time on one of them (minutes).
# Medians of RUNS runs (default 7) where repeated. Needs ImageMagick (apt-get install
# imagemagick); SKIP_PLANE=1 leaves out part 4's ImageMagick run.
# usage: bench/run_many.sh [BUILD_DIR] [RUNS]
set -euo pipefail
BUILD="$(cd "${1:-build}" && pwd)"
RUNS="${2:-7}"
source "$(dirname "$0")/magick_setup.sh"
TOOL="$BUILD/ewa-warp"
"$TOOL" --demo "$WORK/demo" --quiet
convert "$WORK/demo/demo_page_photo.png" -resize '400x320!' "$WORK/small.png"
# The page's corners in the small photo, to a 400x320 page; ImageMagick's coordinates (pixel
# centres at +0.5), which --coords imagemagick takes as they are.
PTS="134.9,27.2 0.5,0.5 266.1,40.5 399.5,0.5 316.1,289.4 399.5,319.5 78.6,284.9 0.5,319.5"
now() { date +%s.%N; }
# median CMD...: the median wall time of RUNS runs, in seconds.
median() {
    local times=()
    for _ in $(seq "$RUNS"); do
        local t0 t1
        t0=$(now); "$@" >/dev/null 2>&1; t1=$(now)
        times+=("$(echo "$t1 - $t0" | bc -l)")
    done
    printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'
}
ewa_small() { "$TOOL" "$WORK/small.png" "$WORK/e.png" --points "$PTS" --coords imagemagick --quiet; }
im_small() { convert "$WORK/small.png" -distort Perspective "$PTS" "$WORK/m.png"; }
ewa_small  # warm: kernels built and cached
lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print "CPU: " $2}'

echo "1. ewa-warp --version: $(median "$TOOL" --version) s (median of $RUNS)"

# Alternating: each round one ewa-warp, one convert and one codecs-only process.
floor_small() { "$BUILD/bench/ewa_codecs_floor" "$WORK/small.png" "$WORK/f.png"; }
e_times=(); m_times=(); f_times=()
for _ in $(seq "$RUNS"); do
    t0=$(now); ewa_small; t1=$(now); im_small; t2=$(now); floor_small >/dev/null; t3=$(now)
    e_times+=("$(echo "$t1 - $t0" | bc -l)"); m_times+=("$(echo "$t2 - $t1" | bc -l)")
    f_times+=("$(echo "$t3 - $t2" | bc -l)")
done
med() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
e=$(med "${e_times[@]}"); m=$(med "${m_times[@]}"); f=$(med "${f_times[@]}")
echo "2. one 400x320 image, whole process: ewa-warp $e s, convert $m s:" \
    "ewa-warp/convert = $(echo "$e / $m" | bc -l | cut -c1-5)"
echo "   the codecs alone (load the module, read, write; $(floor_small)): $f s," \
    "$(echo "$f / $m" | bc -l | cut -c1-5)x convert"

mkdir -p "$WORK/in" "$WORK/out_e" "$WORK/out_m"
for i in $(seq -w 1 100); do cp "$WORK/small.png" "$WORK/in/s$i.png"; done
t0=$(now)
"$TOOL" "$WORK"/in/*.png --out-dir "$WORK/out_e" --points "$PTS" --coords imagemagick --quiet
t1=$(now)
mogrify -path "$WORK/out_m" -distort Perspective "$PTS" "$WORK"/in/*.png
t2=$(now)
e=$(echo "($t1 - $t0) / 100" | bc -l); m=$(echo "($t2 - $t1) / 100" | bc -l)
echo "3. 100 such images in one process: ewa-warp $(echo "$e * 1000" | bc -l | cut -c1-6) ms," \
    "mogrify $(echo "$m * 1000" | bc -l | cut -c1-6) ms per image: ewa-warp is" \
    "$(echo "$m / $e" | bc -l | cut -c1-5)x faster"

# Part 4: the ground plane (the demo's plane, cropped below its horizon as in run_magick.sh).
source "$(dirname "$0")/plane_view.sh"
mkdir -p "$WORK/plane" "$WORK/out_p"
for i in $(seq -w 1 100); do cp "$WORK/demo/demo_checkerboard.png" "$WORK/plane/p$i.png"; done
t0=$(now)
"$TOOL" "$WORK"/plane/*.png --out-dir "$WORK/out_p" --points "$(plane_pairs 0 220)" --size 1280x500 \
    --border wrap --quiet
t1=$(now)
e=$(echo "($t1 - $t0) / 100" | bc -l)
if [ -n "${SKIP_PLANE:-}" ]; then
    echo "4. ground plane, 100 images in one process: ewa-warp $(echo "$e * 1000" | bc -l | cut -c1-6) ms per image"
    exit 0
fi
t2=$(now)
convert "$WORK/demo/demo_checkerboard.png" -virtual-pixel tile \
    -define distort:viewport=1280x500+0+220 -distort Perspective "$(plane_pairs 0.5 0)" "$WORK/mp.png"
t3=$(now)
m=$(echo "$t3 - $t2" | bc -l)
echo "4. ground plane, 100 images in one process: ewa-warp $(echo "$e * 1000" | bc -l | cut -c1-6) ms" \
    "per image, convert $m s for one: ewa-warp is $(echo "$m / $e" | bc -l | cut -c1-6)x faster per image"
