# Sourced by bench/run_magick.sh and bench/run_many.sh: the demo's ground plane, u = 64 (x -
# 639.5) / (y - 216), v = 65536 / (y - 216), as four destination points of the cropped view
# (rows 220.. of the full 1280x720 one) and their source points, for --points and for
# ImageMagick's -distort Perspective.
# plane_pairs OFFSET CROP: OFFSET added to every coordinate (0.5 for ImageMagick's pixel
# centres), CROP rows taken off the destination's y.
plane_pairs() {
    awk -v o="$1" -v top="$2" 'BEGIN { n = split("100 300 1180 300 1180 700 100 700", a, " ");
        for (k = 0; k < 4; k++) { x = a[2*k+1]; y = a[2*k+2]; w = y - 216;
            printf "%.6f,%.6f %.6f,%.6f  ", 64*(x-639.5)/w + o, 65536/w + o, x + o, y - top + o } }'
}
