#!/usr/bin/env bash
# End-to-end tests of the ewa-warp binary: success paths write valid images, every error
# exits 2 with a one-line message and writes nothing.
# usage: cli_test.sh PATH/TO/ewa-warp [PATH/TO/libewa_test_png_crash.so]
set -u
BIN="$1"
CRASH="${2:-}"
source "$(dirname "$0")/../support/checks.sh"

is_png() { [ "$(head -c 8 "$1" 2>/dev/null | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; }

# expect_ok NAME ARGS...: exit 0.
expect_ok() {
    local name="$1"; shift
    if "$BIN" "$@" >"$WORK/out.txt" 2>"$WORK/err.txt"; then ok; else
        bad "$name: exit $? ($(cat "$WORK/err.txt"))"; fi
}

# expect_error NAME NEEDLE OUTPUT ARGS...: exit 2, one line on stderr containing NEEDLE,
# OUTPUT not created, no temporary file left beside it.
expect_error() {
    local name="$1" needle="$2" output="$3"; shift 3
    "$BIN" "$@" >"$WORK/out.txt" 2>"$WORK/err.txt"
    local rc=$?
    local lines
    lines=$(wc -l <"$WORK/err.txt")
    if [ $rc -ne 2 ]; then bad "$name: exit $rc, expected 2"; return; fi
    if [ "$lines" -ne 1 ]; then bad "$name: $lines lines on stderr"; return; fi
    if ! grep -qi -- "$needle" "$WORK/err.txt"; then
        bad "$name: message '$(cat "$WORK/err.txt")' lacks '$needle'"; return; fi
    if [ -n "$output" ] && [ -e "$output" ]; then bad "$name: $output was written"; return; fi
    if ls -a "$(dirname "${output:-$WORK/x}")" | grep -q '^\.ewa-'; then
        bad "$name: temporary file left behind"; return; fi
    ok
}

expect_ok help --help
expect_ok version --version
grep -q "ewa-warp 0" "$WORK/out.txt" || bad "version: $(cat "$WORK/out.txt")"

# The demo writes its three images.
expect_ok demo --demo "$WORK/demo"
for f in demo_ewa.png demo_bilinear.png demo_side_by_side.png; do
    is_png "$WORK/demo/$f" || bad "demo: $f missing or not a PNG"
done
grep -q "cv::warpPerspective" "$WORK/out.txt" || bad "demo: timings not printed"

IN="$WORK/demo/demo_ewa.png"
ID="1,0,0,0,1,0,0,0,1"
ROT="0.866,-0.5,300,0.5,0.866,-200,0,0,1"
PERSP="0.8,0.1,40,-0.05,0.9,30,0.0002,0.0004,1"
expect_ok warp "$IN" "$WORK/a.png" --matrix "$PERSP" --size 320x200 --time
is_png "$WORK/a.png" || bad "warp: output not a PNG"
grep -q "read .* ms" "$WORK/out.txt" || bad "warp --time: no stage times"
for border in constant replicate reflect reflect101 wrap transparent; do
    expect_ok "border $border" "$IN" "$WORK/b_$border.png" --matrix "$ROT" --border "$border" \
        --border-value 10,20,30 --size 160x90
    is_png "$WORK/b_$border.png" || bad "border $border: no PNG"
done
expect_ok tiff "$IN" "$WORK/c.tiff" --matrix "$ID" --no-pyramid --sigma-r 0.6 --sigma-h 0.4 \
    --cutoff 2.5 --size 64x48
expect_ok quiet "$IN" "$WORK/d.png" --matrix "$ID" --quiet --size 8x8
[ -s "$WORK/out.txt" ] && bad "--quiet printed: $(cat "$WORK/out.txt")"

# Errors: exit 2, one line, nothing written.
O="$WORK/never.png"
expect_error "unknown option" "unknown option" "$O" "$IN" "$O" --matrix "$ID" --frobnicate
expect_error "no warp" "no warp given" "$O" "$IN" "$O"
expect_error "missing value" "needs a value" "$O" "$IN" "$O" --matrix
expect_error "8 numbers" "9 comma-separated" "$O" "$IN" "$O" --matrix "1,0,0,0,1,0,0,0"
expect_error "not a number" "not a decimal number" "$O" "$IN" "$O" --matrix "1,0,0,0,x,0,0,0,1"
expect_error "nan" "not a decimal number" "$O" "$IN" "$O" --matrix "1,0,0,0,nan,0,0,0,1"
expect_error "inf" "not a decimal number" "$O" "$IN" "$O" --matrix "1,0,0,0,inf,0,0,0,1"
expect_error "singular" "singular" "$O" "$IN" "$O" --matrix "1,2,3,2,4,6,0,0,1"
expect_error "bad size" "WxH" "$O" "$IN" "$O" --matrix "$ID" --size 100
expect_error "zero size" "positive" "$O" "$IN" "$O" --matrix "$ID" --size 0x10
expect_error "huge size" "above the limit" "$O" "$IN" "$O" --matrix "$ID" --size 40000x40000
expect_error "bad border" "unknown mode" "$O" "$IN" "$O" --matrix "$ID" --border mirror
expect_error "bad sigma" "sigma_h" "$O" "$IN" "$O" --matrix "$ID" --sigma-h -1
expect_error "bad cutoff" "cutoff" "$O" "$IN" "$O" --matrix "$ID" --cutoff 0
expect_error "bad codec time limit" "codec-timeout" "$O" "$IN" "$O" --matrix "$ID" \
    --codec-timeout -1
expect_error "missing input" "cannot read" "$O" "$WORK/nope.png" "$O" --matrix "$ID"
printf 'not an image at all' >"$WORK/corrupt.png"
expect_error "corrupt input" "cannot read" "$O" "$WORK/corrupt.png" "$O" --matrix "$ID"
expect_error "unknown extension" "no image encoder" "$WORK/out.xyz" "$IN" "$WORK/out.xyz" \
    --matrix "$ID"
expect_error "unwritable" "cannot write" "" "$IN" "/nonexistent-dir/out.png" --matrix "$ID"
# The output's folder is checked before any work (no homography fitted, nothing printed).
expect_error "output folder missing" "folder '/nonexistent-dir' does not exist" "" "$IN" \
    "/nonexistent-dir/out.png" --points "0,0 0,0 90,0 90,0 90,60 90,60 0,60 0,60"
[ -s "$WORK/out.txt" ] && bad "output folder missing: work before the error: $(cat "$WORK/out.txt")"
expect_error "output folder a file" "is not a folder" "" "$IN" "$IN/out.png" --matrix "$ID"
expect_error "one file" "expected INPUT and OUTPUT" "" "$IN" --matrix "$ID"

# Runtime: no OpenCL platform at all, and an EWA_DEVICE that matches nothing.
mkdir -p "$WORK/no_vendors"
OCL_ICD_VENDORS="$WORK/no_vendors" expect_error "no platform" "install an OpenCL runtime" "$O" \
    "$IN" "$O" --matrix "$ID"
EWA_DEVICE=no-such-device expect_error "bad device" "no OpenCL device name contains" "$O" \
    "$IN" "$O" --matrix "$ID"
EWA_DEVICE=7 expect_error "bad device index" "OpenCL devices" "$O" "$IN" "$O" --matrix "$ID"
# The tool without its modules (a copy outside the build tree, no install beside it): it
# still answers --version, and names the missing module for an image or a video.
mkdir -p "$WORK/lone"
cp "$BIN" "$WORK/lone/ewa-warp"
printf junk >"$WORK/lone/in.mp4"
LONE_BIN="$WORK/lone/ewa-warp"
"$LONE_BIN" --version >/dev/null && ok || bad "lone: --version failed"
BIN="$LONE_BIN" expect_error "no image module" "libewa_imgcodecs.so, installed beside ewa-warp) is missing" \
    "$WORK/lone/o.png" "$IN" "$WORK/lone/o.png" --matrix "$ID"
BIN="$LONE_BIN" expect_error "no video module" "libewa_videoio.so, installed beside ewa-warp) is missing" \
    "$WORK/lone/o.mp4" "$WORK/lone/in.mp4" "$WORK/lone/o.mp4" --matrix "$ID"
touch "$WORK/not_a_folder"
POCL_CACHE_DIR="$WORK/not_a_folder" expect_error "pocl cache a file" \
    "kernel cache '$WORK/not_a_folder' (POCL_CACHE_DIR) is not a directory" "$O" \
    "$IN" "$O" --matrix "$ID"
expect_ok reference "$IN" "$WORK/r.png" --matrix "$ROT" --size 40x30 --reference

# Point correspondences.
SQ="0,0 0,0  639,0 639,0  639,359 639,359  0,359 0,359"
KEYS="0,0 40,30  639,0 600,10  639,359 630,350  0,359 20,340"
expect_ok "4 points" "$IN" "$WORK/p4.png" --points "$KEYS" --size 320x180
grep -q "exact): 4 inliers" "$WORK/out.txt" || bad "4 points: $(cat "$WORK/out.txt")"
# 50 noisy pairs, every third an outlier, from a file with comments and both syntaxes.
awk 'BEGIN { srand(7); print "# u v x y";
  for (i = 0; i < 50; i++) { u = rand() * 600; v = rand() * 340;
    w = 0.0004 * u + 0.0002 * v + 1; x = (0.9 * u + 0.1 * v + 20) / w; y = (-0.05 * u + v + 5) / w;
    if (i % 3 == 0) { x = rand() * 600; y = rand() * 340 }
    if (i % 2) printf "%.4f %.4f %.4f %.4f\n", u, v, x, y;
    else printf "%.4f,%.4f %.4f,%.4f  # pair %d\n", u, v, x, y, i } }' >"$WORK/pairs.txt"
for est in ransac magsac lmeds rho; do
    expect_ok "points-file $est" "$IN" "$WORK/pf_$est.png" --points-file "$WORK/pairs.txt" \
        --estimator "$est" --size 200x120
done
expect_ok "points-file ransac" "$IN" "$WORK/pf.png" --points-file "$WORK/pairs.txt" --size 200x120
grep -Eq "from 50 pairs \(RANSAC\): 3[3-4] inliers" "$WORK/out.txt" \
    || bad "ransac inliers: $(cat "$WORK/out.txt")"
# ImageMagick coordinates: the same points shifted by 0.5 give the same output, byte for byte.
KEYS_IM="0.5,0.5 40.5,30.5  639.5,0.5 600.5,10.5  639.5,359.5 630.5,350.5  0.5,359.5 20.5,340.5"
expect_ok "coords opencv" "$IN" "$WORK/cv.png" --points "$KEYS" --size 160x90
expect_ok "coords imagemagick" "$IN" "$WORK/im.png" --points "$KEYS_IM" --coords imagemagick \
    --size 160x90
cmp -s "$WORK/cv.png" "$WORK/im.png" || bad "--coords imagemagick differs from opencv"
# A PNG is planned ahead from its header while the codecs load; a TIFF (type not read from
# its header) takes the one-shot call: the same pixels give the same bytes either way, for
# RGB and RGBA, backward and forward.
/usr/bin/python3 - "$IN" "$WORK/ahead" <<'PY'  # Debian's, with python3-opencv
import sys, cv2, numpy as np
img = cv2.imread(sys.argv[1], cv2.IMREAD_UNCHANGED)
rgba = np.dstack([img, (np.arange(img.shape[1]) % 256).astype(np.uint8)[None, :].repeat(img.shape[0], 0)])
for name, a in (("rgb", img), ("rgba", rgba)):
    assert cv2.imwrite(f"{sys.argv[2]}_{name}.png", a) and cv2.imwrite(f"{sys.argv[2]}_{name}.tif", a)
PY
for kind in rgb rgba; do
    for mode in backward forward; do
        for ext in png tif; do
            expect_ok "ahead $kind $mode $ext" "$WORK/ahead_$kind.$ext" "$WORK/ahead_${kind}_${mode}_$ext.png" \
                --points "$KEYS" --size 300x200 --mode "$mode"
        done
        cmp -s "$WORK/ahead_${kind}_${mode}_png.png" "$WORK/ahead_${kind}_${mode}_tif.png" \
            || bad "planned ahead ($kind, $mode) differs from the one-shot call"
    done
done
# --fit: a 0.5x shrink of the 1280x720 demo image gives 640x360.
expect_ok fit "$IN" "$WORK/fit.png" --matrix "0.5,0,-300,0,0.5,900,0,0,1" --fit
grep -q "(640x360)" "$WORK/out.txt" || bad "--fit size: $(cat "$WORK/out.txt")"
expect_ok compare "$IN" "$WORK/c.png" --points "$KEYS" --size 100x60 --compare "$WORK/side.png"
is_png "$WORK/side.png" || bad "--compare: no side-by-side PNG"
expect_ok "time stages" "$IN" "$WORK/t.png" --points "$KEYS" --size 64x36 --time
grep -q "estimate .* kernel .* write" "$WORK/out.txt" || bad "--time: $(cat "$WORK/out.txt")"
expect_ok device "$IN" "$WORK/dev.png" --matrix "$ID" --size 32x18 --device 0

# Correspondence errors.
expect_error "3 pairs" "at least 4" "$O" "$IN" "$O" --points "0,0 1,1 5,0 6,1 0,5 1,6"
expect_error "odd numbers" "needs 4 numbers" "$O" "$IN" "$O" --points "0,0 1,1 5,0 6,1 0"
expect_error "bad number" "not a decimal number" "$O" "$IN" "$O" --points "0,0 1,x 5,0 6,1 0,5 1,6 5,5 6,6"
expect_error "nan point" "not a decimal number" "$O" "$IN" "$O" --points "0,0 1,nan 5,0 6,1 0,5 1,6 5,5 6,6"
expect_error "duplicate" "same point" "$O" "$IN" "$O" --points "0,0 1,1 5,0 6,1 0,0 1,6 5,5 6,6"
expect_error "collinear" "on one line" "$O" "$IN" "$O" --points "0,0 1,1 5,5 6,1 9,9 1,6 2,2 6,6"
awk 'BEGIN { srand(3); for (i = 0; i < 12; i++) printf "%f %f %f %f\n", rand()*500, rand()*500, rand()*500, rand()*500 }' >"$WORK/junk.txt"
expect_error "few inliers" "inliers" "$O" "$IN" "$O" --points-file "$WORK/junk.txt" --ransac-threshold 0.5
printf '1 2 3\n' >"$WORK/short.txt"
expect_error "file line" "line 1" "$O" "$IN" "$O" --points-file "$WORK/short.txt"
expect_error "missing file" "cannot read" "$O" "$IN" "$O" --points-file "$WORK/none.txt"
expect_error "both warps" "not both" "$O" "$IN" "$O" --points "$KEYS" --matrix "$ID"
expect_error "size and fit" "not both" "$O" "$IN" "$O" --points "$KEYS" --fit --size 10x10
# Forward mode: the splat, with its coverage (16-bit PNG, float TIFF).
expect_ok forward "$IN" "$WORK/f.png" --points "$KEYS" --mode forward --coverage "$WORK/f_cov.png" --time
is_png "$WORK/f.png" || bad "forward: output not a PNG"
is_png "$WORK/f_cov.png" || bad "forward: coverage not a PNG"
grep -q "kernel" "$WORK/out.txt" || bad "forward --time: no stage times"
expect_ok "forward tiff coverage" "$IN" "$WORK/g.png" --matrix "$PERSP" --size 320x200 \
    --mode forward --border transparent --coverage "$WORK/g_cov.tiff" --min-coverage 0.2
[ -s "$WORK/g_cov.tiff" ] || bad "forward: no TIFF coverage"
for border in constant replicate reflect reflect101 wrap transparent; do
    expect_ok "forward border $border" "$IN" "$WORK/fb_$border.png" --matrix "$ROT" \
        --border "$border" --border-value 10,20,30 --size 160x90 --mode forward
done
expect_ok "forward reference" "$IN" "$WORK/fr.png" --matrix "0.25,0,0,0,0.25,0,0,0,1" \
    --size 64x48 --mode forward --reference
expect_error "coverage backward" "only --mode forward" "$O" "$IN" "$O" --points "$KEYS" --coverage "$WORK/c.png"
expect_error "coverage ext" "no image encoder" "$O" "$IN" "$O" --points "$KEYS" --mode forward --coverage "$WORK/x.qqq"
expect_error "min coverage" "min_coverage" "$O" "$IN" "$O" --points "$KEYS" --mode forward --min-coverage 0 --coverage "$WORK/never_cov.png"
[ -e "$WORK/never_cov.png" ] && bad "min coverage: coverage written"
expect_error "max footprint" "max_footprint" "$O" "$IN" "$O" --points "$KEYS" --mode forward --max-footprint 0.5
expect_error "bad mode" "unknown mode" "$O" "$IN" "$O" --points "$KEYS" --mode sideways
expect_error "bad estimator" "unknown estimator" "$O" "$IN" "$O" --points-file "$WORK/pairs.txt" --estimator best
expect_error "bad coords" "unknown convention" "$O" "$IN" "$O" --points "$KEYS" --coords gl
expect_error "bad threshold" "must be > 0" "$O" "$IN" "$O" --points "$KEYS" --ransac-threshold 0
expect_error "fit unbounded" "unbounded" "$O" "$IN" "$O" --matrix "1,0,0,0,1,0,0,0.002,-0.5" --fit
expect_error "fit too large" "above the" "$O" "$IN" "$O" --matrix "100,0,0,0,100,0,0,0,1" --fit
expect_error "compare ext" "no image encoder" "$O" "$IN" "$O" --points "$KEYS" --compare "$WORK/x.qqq"

# Numbers: decimal only, within a double's range; each warp option once; splat settings only
# with the splat.
expect_error "hex number" "not a decimal number" "$O" "$IN" "$O" --matrix "$ID" --sigma-r 0x10
expect_error "hex float" "not a decimal number" "$O" "$IN" "$O" --matrix "$ID" --cutoff 0x1p-1
expect_error "leading space" "not a decimal number" "$O" "$IN" "$O" --matrix "$ID" --sigma-h " 0.4"
expect_error "bare exponent" "not a decimal number" "$O" "$IN" "$O" --matrix "$ID" --cutoff 2e
expect_error "underflow" "too close to zero" "$O" "$IN" "$O" --matrix "$ID" --sigma-r 1e-320
expect_error "overflow" "beyond a double's range" "$O" "$IN" "$O" --matrix "$ID" --sigma-r 1e400
expect_ok "signed exponent" "$IN" "$WORK/num.png" --matrix "+1.0,0,0,0,1E0,0,0,0,1.e0" \
    --sigma-r 5.5e-1 --size 32x18
expect_error "matrix twice" "--matrix given twice" "$O" "$IN" "$O" --matrix "$ID" --matrix "$ROT"
expect_error "points twice" "given twice" "$O" "$IN" "$O" --points "$KEYS" --points "$KEYS"
expect_error "points and file" "given twice" "$O" "$IN" "$O" --points "$KEYS" \
    --points-file "$WORK/pairs.txt"
expect_error "min-coverage backward" "add --mode forward" "$O" "$IN" "$O" --matrix "$ID" \
    --min-coverage 0.3
expect_error "max-footprint backward" "add --mode forward" "$O" "$IN" "$O" --matrix "$ID" \
    --max-footprint 10

# Point files: regular files of sane size only; a UTF-8 byte-order mark is accepted.
expect_error "points-file dev zero" "not a regular file" "$O" "$IN" "$O" --points-file /dev/zero
expect_error "points-file directory" "is a directory" "$O" "$IN" "$O" --points-file "$WORK"
truncate -s 65M "$WORK/huge.txt"
expect_error "points-file huge" "above the limit" "$O" "$IN" "$O" --points-file "$WORK/huge.txt"
printf '\xEF\xBB\xBF0 0 40 30\n639 0 600 10\n639 359 630 350\n0 359 20 340\n' >"$WORK/bom.txt"
expect_ok "points-file bom" "$IN" "$WORK/bom.png" --points-file "$WORK/bom.txt" --size 64x36
expect_ok "points-file plain" "$IN" "$WORK/plain.png" --points "$KEYS" --size 64x36
cmp -s "$WORK/bom.png" "$WORK/plain.png" || bad "points-file with BOM differs from --points"

# Inputs: what is not a regular image file is named as such; a decompression bomb is refused
# from its header, before decoding; a truncated JPEG is refused.
expect_error "input directory" "a directory" "$O" "$WORK" "$O" --matrix "$ID"
expect_error "input dev zero" "not a regular file" "$O" /dev/zero "$O" --matrix "$ID"
# A FIFO with no writer: refused at once, never opened (opening it would wait for a writer).
mkfifo "$WORK/fifo.png"
timeout 20 "$BIN" "$WORK/fifo.png" "$O" --matrix "$ID" >"$WORK/out.txt" 2>"$WORK/err.txt"
rc=$?
[ "$rc" -eq 2 ] && grep -q "not a regular file" "$WORK/err.txt" && ok \
    || bad "input fifo: exit $rc ($(cat "$WORK/err.txt"))"
python3 - "$WORK/bomb.png" <<'PY'
import struct, sys, zlib
def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d))
ihdr = struct.pack('>IIBBBBB', 32767, 32767, 8, 0, 0, 0, 0)
open(sys.argv[1], 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', ihdr) +
                              chunk(b'IDAT', zlib.compress(b'\0' * 4096)) + chunk(b'IEND', b''))
PY
expect_error "decompression bomb" "32767x32767 pixels, above the input budget" "$O" \
    "$WORK/bomb.png" "$O" --matrix "$ID"
expect_error "input budget" "above the input budget of 1000" "$O" "$IN" "$O" --matrix "$ID" \
    --max-input-pixels 1000
expect_ok "input budget raised" "$IN" "$WORK/budget.png" --matrix "$ID" --size 32x18 \
    --max-input-pixels 921600
expect_ok "jpeg" "$IN" "$WORK/full.jpg" --matrix "$ID"
head -c 40000 "$WORK/full.jpg" >"$WORK/half.jpg"
expect_error "truncated jpeg" "truncated" "$O" "$WORK/half.jpg" "$O" --matrix "$ID"
# A malformed DICOM file (found by fuzz_image): GDCM would abort the process; refused.
{ head -c 128 /dev/zero; printf 'DICM\x10\x7d'; } >"$WORK/bad.dcm"
expect_error "dicom" "DICOM" "$O" "$WORK/bad.dcm" "$O" --matrix "$ID"
expect_ok "whole jpeg" "$WORK/full.jpg" "$WORK/from_jpg.png" --matrix "$ID" --size 32x18

# Outputs: the files the user named keep what they had when a write fails, keep their
# permission bits when replaced, and may not collide; long names work.
expect_ok "keep compare" "$IN" "$WORK/k.png" --matrix "$ID" --size 32x18 --compare "$WORK/k_side.png"
cp "$WORK/k_side.png" "$WORK/k_side.before"
expect_error "output unwritable" "cannot write" "" "$IN" "/nonexistent-dir/k.png" --matrix "$ID" \
    --size 32x18 --compare "$WORK/k_side.png"
cmp -s "$WORK/k_side.png" "$WORK/k_side.before" || bad "failed write changed --compare's file"
chmod 600 "$WORK/k.png"
expect_ok "replace keeps mode" "$IN" "$WORK/k.png" --matrix "$ROT" --size 32x18
[ "$(stat -c %a "$WORK/k.png")" = 600 ] || bad "replaced OUTPUT mode $(stat -c %a "$WORK/k.png")"
expect_error "compare is input" "name the same file" "" "$IN" "$WORK/k2.png" --matrix "$ID" \
    --compare "$IN"
expect_error "coverage is output" "name the same file" "$WORK/k3.png" "$IN" "$WORK/k3.png" \
    --matrix "$ID" --mode forward --coverage "$WORK/k3.png"
# A name no folder takes, or a folder at OUTPUT: refused before anything is written, so
# --compare's file is not created either.
TOO_LONG="$WORK/$(printf 'n%.0s' $(seq 300)).png"
expect_error "output name too long" "more than the" "$WORK/tl_side.png" "$IN" "$TOO_LONG" \
    --matrix "$ID" --size 32x18 --compare "$WORK/tl_side.png"
mkdir -p "$WORK/dir.png"
expect_error "output is a folder" "a folder of that name" "$WORK/df_side.png" "$IN" \
    "$WORK/dir.png" --matrix "$ID" --size 32x18 --compare "$WORK/df_side.png"
LONG="$WORK/$(printf 'n%.0s' $(seq 245)).png"
expect_ok "long output name" "$IN" "$LONG" --matrix "$ID" --size 32x18
is_png "$LONG" || bad "long output name: not written"
expect_error "coverage jpeg" "JPEG cannot hold 16-bit" "$WORK/cj.png" "$IN" "$WORK/cj.png" \
    --matrix "$ID" --mode forward --coverage "$WORK/cj.jpg"
# A signal while the output is being encoded removes the temporary file and writes nothing:
# SIGTERM is sent as soon as the temporary appears. The photo scaled up to 4000x3000 takes about
# a second to encode; the poll is bash builtins only (a glob, and read -t on a pipe nobody
# writes as its sleep), so a loaded machine cannot starve it past that window, and a run that
# still finishes unseen is tried again.
mkdir -p "$WORK/sig"
exec {nap}<> <(:)
seen=0
for attempt in 1 2 3 4 5; do
    rm -f "$WORK/sig/out.png"
    "$BIN" "$WORK/demo/demo_page_photo.png" "$WORK/sig/out.png" \
        --matrix "3.125,0,0,0,4.1667,0,0,0,1" --size 4000x3000 --quiet >/dev/null 2>&1 &
    pid=$!
    while kill -0 "$pid" 2>/dev/null; do
        temporaries=("$WORK"/sig/.ewa-*)
        if [ -e "${temporaries[0]}" ]; then seen=1; break; fi
        read -t 0.002 -u "$nap"
    done
    kill -TERM "$pid" 2>/dev/null
    wait "$pid"
    rc=$?
    [ "$seen" -eq 1 ] && break
done
exec {nap}<&-
[ "$rc" -eq 143 ] || bad "signal: exit $rc, expected 143 (SIGTERM)"
ls -a "$WORK/sig" | grep -q '^\.ewa-' && bad "signal: temporary file left"
[ -e "$WORK/sig/out.png" ] && bad "signal: output written"
[ "$seen" -eq 1 ] && ok || bad "signal: the temporary file never appeared in 5 runs"

# Filters, alpha, linear light.
for filter in gaussian robidoux lanczos; do
    expect_ok "filter $filter" "$IN" "$WORK/f_$filter.png" --matrix "$PERSP" --filter "$filter"
    is_png "$WORK/f_$filter.png" || bad "filter $filter: output not a PNG"
done
expect_ok "no anti-ringing" "$IN" "$WORK/f_ring.png" --matrix "$PERSP" --filter lanczos --no-anti-ringing
expect_ok "linear" "$IN" "$WORK/f_lin.png" --matrix "$PERSP" --linear
cmp -s "$WORK/f_lin.png" "$WORK/f_gaussian.png" && bad "linear: same output as without"
expect_ok "alpha" "$IN" "$WORK/f_alpha.png" --matrix "$PERSP" --alpha independent
expect_error "bad filter" "unknown filter" "$O" "$IN" "$O" --matrix "$ID" --filter box
expect_error "bad alpha" "unknown alpha mode" "$O" "$IN" "$O" --matrix "$ID" --alpha straight
expect_error "alpha on rgb" "4-channel" "$O" "$IN" "$O" --matrix "$ID" --alpha premultiplied
expect_error "forward filter" "Gaussian" "$O" "$IN" "$O" --matrix "$ID" --mode forward --filter robidoux
expect_error "forward linear" "for the gather" "$O" "$IN" "$O" --matrix "$ID" --mode forward --linear

# The codecs run in a helper process the tool forks (src/cli/codecs_helper.*), for one image
# as for a batch: the same file either way, and no helper or worker of it outlives the tool
# (run through a link of its own name, to find its processes; the pattern does not match the
# grep's own command line).
ln -s "$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")" "$WORK/ewa-warp-own"
mkdir -p "$WORK/one" "$WORK/batch"
check "helper: a small image's run" "$WORK/ewa-warp-own" "$IN" "$WORK/one/demo_ewa.png" \
    --matrix "$PERSP" --size 320x200 --quiet
check "helper: a batch" "$WORK/ewa-warp-own" "$IN" --out-dir "$WORK/batch" --matrix "$PERSP" \
    --size 320x200 --quiet
check "helper: one image and a batch, the same file" \
    cmp -s "$WORK/one/demo_ewa.png" "$WORK/batch/demo_ewa.png"
check "no helper outlives the tool" \
    [ -z "$(grep -las -- "$WORK/ewa-warp-ow[n]" /proc/[0-9]*/cmdline)" ]
# A decoder that crashes (png_crash.cpp, preloaded: every PNG's decoding aborts) ends a worker
# of the helper, not the tool. One image: exit 2, a message naming the file and the signal,
# nothing written. A batch (BMP, PNG, BMP): the PNG fails on its own line, the next file is
# served by a fresh worker. (Not under AddressSanitizer, whose runtime must come first among
# the libraries.)
if [ -n "$CRASH" ] && ! ldd "$BIN" | grep -q libasan; then
    LD_PRELOAD="$CRASH" expect_error "a decoder that crashes" "decoder crashed on it (signal 6" \
        "$WORK/crash.png" "$IN" "$WORK/crash.png" --matrix "$ID" --size 64x48
    mkdir -p "$WORK/crash_in" "$WORK/crash_out"
    "$BIN" "$IN" "$WORK/crash_in/a.bmp" --matrix "$ID" --size 64x48 --quiet
    cp "$WORK/crash_in/a.bmp" "$WORK/crash_in/c.bmp"
    cp "$IN" "$WORK/crash_in/b.png"
    rc=0
    LD_PRELOAD="$CRASH" "$WORK/ewa-warp-own" "$WORK/crash_in/a.bmp" "$WORK/crash_in/b.png" \
        "$WORK/crash_in/c.bmp" --out-dir "$WORK/crash_out" --matrix "$ID" --quiet \
        2>"$WORK/crash_err.txt" || rc=$?
    check "batch, a decoder that crashes: exit 2" [ "$rc" -eq 2 ]
    check "batch, a decoder that crashes: the file before and after written" \
        [ -s "$WORK/crash_out/a.bmp" -a -s "$WORK/crash_out/c.bmp" ]
    check "batch, a decoder that crashes: nothing for it" [ ! -e "$WORK/crash_out/b.png" ]
    check "batch, a decoder that crashes: reported" \
        grep -q "b.png: cannot read image .*decoder crashed on it" "$WORK/crash_err.txt"
    check "batch, a decoder that crashes: no worker outlives the tool" \
        [ -z "$(grep -las -- "$WORK/ewa-warp-ow[n]" /proc/[0-9]*/cmdline)" ]
    # A decoder that hangs (the same library with EWA_TEST_PNG_HANG): past --codec-timeout its
    # worker is killed; one image fails with a message naming the limit, and a batch goes on.
    # The batch's limit also applies to its good files' decodes and encodes, so it is wide
    # enough that a loaded machine's pause cannot make one of them time out.
    t0=$(date +%s)
    EWA_TEST_PNG_HANG=1 LD_PRELOAD="$CRASH" expect_error "a decoder that hangs" \
        "decoder did not finish on it within 0.5 s" "$WORK/hang.png" "$IN" "$WORK/hang.png" \
        --matrix "$ID" --size 64x48 --codec-timeout 0.5
    check "a decoder that hangs: the run ends soon after the limit" [ $(($(date +%s) - t0)) -lt 20 ]
    rm -rf "$WORK/crash_out" && mkdir -p "$WORK/crash_out"
    rc=0
    EWA_TEST_PNG_HANG=1 LD_PRELOAD="$CRASH" "$WORK/ewa-warp-own" "$WORK/crash_in/a.bmp" \
        "$WORK/crash_in/b.png" "$WORK/crash_in/c.bmp" --out-dir "$WORK/crash_out" \
        --matrix "$ID" --quiet --codec-timeout 3 2>"$WORK/hang_err.txt" || rc=$?
    check "batch, a decoder that hangs: exit 2" [ "$rc" -eq 2 ]
    check "batch, a decoder that hangs: the file before and after written" \
        [ -s "$WORK/crash_out/a.bmp" -a -s "$WORK/crash_out/c.bmp" ]
    check "batch, a decoder that hangs: reported" \
        grep -q "b.png: cannot read image .*decoder did not finish on it within 3 s" \
        "$WORK/hang_err.txt"
    check "batch, a decoder that hangs: no worker outlives the tool" \
        [ -z "$(grep -las -- "$WORK/ewa-warp-ow[n]" /proc/[0-9]*/cmdline)" ]
fi

finish
