#!/usr/bin/env bash
# End-to-end tests of the ewa-warp binary: success paths write valid images, every error
# exits 2 with a one-line message and writes nothing.
# usage: cli_test.sh PATH/TO/ewa-warp
set -u
BIN="$1"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
pass=0
fail=0

ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }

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
    if ls -a "$(dirname "${output:-$WORK/x}")" | grep -q '^\.ewa-tmp'; then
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
expect_error "not a number" "not a finite number" "$O" "$IN" "$O" --matrix "1,0,0,0,x,0,0,0,1"
expect_error "nan" "not a finite number" "$O" "$IN" "$O" --matrix "1,0,0,0,nan,0,0,0,1"
expect_error "inf" "not a finite number" "$O" "$IN" "$O" --matrix "1,0,0,0,inf,0,0,0,1"
expect_error "singular" "singular" "$O" "$IN" "$O" --matrix "1,2,3,2,4,6,0,0,1"
expect_error "bad size" "WxH" "$O" "$IN" "$O" --matrix "$ID" --size 100
expect_error "zero size" "positive" "$O" "$IN" "$O" --matrix "$ID" --size 0x10
expect_error "huge size" "above the limit" "$O" "$IN" "$O" --matrix "$ID" --size 40000x40000
expect_error "bad border" "unknown mode" "$O" "$IN" "$O" --matrix "$ID" --border mirror
expect_error "bad sigma" "sigma_h" "$O" "$IN" "$O" --matrix "$ID" --sigma-h -1
expect_error "bad cutoff" "cutoff" "$O" "$IN" "$O" --matrix "$ID" --cutoff 0
expect_error "missing input" "cannot read" "$O" "$WORK/nope.png" "$O" --matrix "$ID"
printf 'not an image at all' >"$WORK/corrupt.png"
expect_error "corrupt input" "cannot read" "$O" "$WORK/corrupt.png" "$O" --matrix "$ID"
expect_error "unknown extension" "no image encoder" "$WORK/out.xyz" "$IN" "$WORK/out.xyz" \
    --matrix "$ID"
expect_error "unwritable" "cannot write" "" "$IN" "/nonexistent-dir/out.png" --matrix "$ID"
expect_error "one file" "expected INPUT and OUTPUT" "" "$IN" --matrix "$ID"

# Runtime: no OpenCL platform at all, and an EWA_DEVICE that matches nothing.
mkdir -p "$WORK/no_vendors"
OCL_ICD_VENDORS="$WORK/no_vendors" expect_error "no platform" "install an OpenCL runtime" "$O" \
    "$IN" "$O" --matrix "$ID"
EWA_DEVICE=no-such-device expect_error "bad device" "no OpenCL device name contains" "$O" \
    "$IN" "$O" --matrix "$ID"
EWA_DEVICE=7 expect_error "bad device index" "OpenCL devices" "$O" "$IN" "$O" --matrix "$ID"
expect_ok reference "$IN" "$WORK/r.png" --matrix "$ROT" --size 40x30 --reference

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
