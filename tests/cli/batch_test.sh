#!/usr/bin/env bash
# ewa-warp INPUT... --out-dir DIR: every file through one warp in one process, each output
# the same bytes as a one-file run, failures reported one line each while the others go on,
# progress on stderr unless --quiet (a bar on a terminal); and one large image's progress.
# usage: batch_test.sh PATH/TO/ewa-warp
set -u
BIN="$1"
source "$(dirname "$0")/../support/checks.sh"

"$BIN" --demo "$WORK/demo" --quiet || { echo "FAIL: demo"; exit 1; }
mkdir -p "$WORK/in" "$WORK/out"
cp "$WORK/demo/demo_checkerboard.png" "$WORK/in/plane.png"
cp "$WORK/demo/demo_page_photo.png" "$WORK/in/page.png"
cp "$WORK/demo/demo_ewa.png" "$WORK/in/view.jpg"
printf 'not an image' >"$WORK/in/corrupt.png"
cp "$WORK/in/page.png" "$WORK/in/blocked.png"
mkdir "$WORK/out/blocked.png"  # a folder where that output would go: it cannot be written
PERSP="0.8,0.1,40,-0.05,0.9,30,0.0002,0.0004,1"

# One corrupt input and one unwritable output: the others are written, both are reported,
# exit status 2.
"$BIN" "$WORK/in/plane.png" "$WORK/in/corrupt.png" "$WORK/in/page.png" "$WORK/in/blocked.png" \
    "$WORK/in/view.jpg" --out-dir "$WORK/out" --matrix "$PERSP" --size 320x240 \
    >"$WORK/stdout.txt" 2>"$WORK/first.txt"
rc=$?
check "batch: exit 2 when a file failed" [ "$rc" -eq 2 ]
for f in plane.png page.png view.jpg; do
    check "batch: $f written" [ -s "$WORK/out/$f" ]
done
check "batch: corrupt input not written" [ ! -e "$WORK/out/corrupt.png" ]
check "batch: corrupt input reported" grep -q "corrupt.png: cannot read image" "$WORK/first.txt"
check "batch: unwritable output reported" grep -q "blocked.png: cannot write .*folder" \
    "$WORK/first.txt"
check "batch: one line per failure" [ "$(grep -c 'ewa-warp: .*/in/' "$WORK/first.txt")" -eq 2 ]
check "batch: summary" grep -q "wrote 3 of 5 files" "$WORK/stdout.txt"
check "batch: progress's last line" grep -q "ewa-warp: 5 files in" "$WORK/first.txt"
check "batch: no temporary left" [ -z "$(ls -a "$WORK/out" | grep '^\.ewa-')" ]

# Each output is the one-file run's, byte for byte (PNG; JPEG is lossy but deterministic).
for f in plane.png page.png view.jpg; do
    "$BIN" "$WORK/in/$f" "$WORK/single_$f" --matrix "$PERSP" --size 320x240 --quiet
    check "batch: $f as a one-file run" cmp -s "$WORK/out/$f" "$WORK/single_$f"
done

# An existing output is replaced, and only by a complete file.
printf 'old' >"$WORK/out/plane.png"
"$BIN" "$WORK/in/plane.png" --out-dir "$WORK/out" --matrix "$PERSP" --size 320x240 --quiet \
    2>"$WORK/stderr.txt"
check "batch: existing output replaced" cmp -s "$WORK/out/plane.png" "$WORK/single_plane.png"
check "batch: --quiet prints no progress" [ ! -s "$WORK/stderr.txt" ]

# --format; the same output name twice.
"$BIN" "$WORK/in/plane.png" "$WORK/in/page.png" --out-dir "$WORK/out" --format .tif \
    --matrix "$PERSP" --quiet
check "batch: --format tif" [ -s "$WORK/out/plane.tif" ] && [ -s "$WORK/out/page.tif" ]
mkdir -p "$WORK/in2"
cp "$WORK/in/plane.png" "$WORK/in2/plane.png"
"$BIN" "$WORK/in/plane.png" "$WORK/in2/plane.png" --out-dir "$WORK/out" --matrix "$PERSP" \
    --quiet 2>"$WORK/stderr.txt"
check "batch: duplicate output name refused" grep -q "also an earlier INPUT's output" \
    "$WORK/stderr.txt"

# Usage errors: one line, exit 2, nothing written.
usage() {  # usage NAME NEEDLE ARGS...
    local name="$1" needle="$2"; shift 2
    "$BIN" "$@" >/dev/null 2>"$WORK/err.txt"
    local rc=$?
    if [ $rc -eq 2 ] && [ "$(wc -l <"$WORK/err.txt")" -eq 1 ] &&
        grep -q -- "$needle" "$WORK/err.txt"; then ok; else
        bad "$name: exit $rc, '$(cat "$WORK/err.txt")'"; fi
}
usage "no such out-dir" "not an existing folder" "$WORK/in/plane.png" --out-dir "$WORK/nope" \
    --matrix "$PERSP"
usage "no input" "no INPUT" --out-dir "$WORK/out" --matrix "$PERSP"
usage "bad format" "no image encoder" "$WORK/in/plane.png" --out-dir "$WORK/out" --format xyz \
    --matrix "$PERSP"
usage "format without out-dir" "only with --out-dir" "$WORK/in/plane.png" "$WORK/o.png" \
    --format png --matrix "$PERSP"
usage "compare in a batch" "not --out-dir" "$WORK/in/plane.png" --out-dir "$WORK/out" \
    --compare "$WORK/c.png" --matrix "$PERSP"

# On a terminal: a bar with the count, the rate and the time left. The tool's stderr is a
# pseudo-terminal here, read to the end by a few lines of Python.
on_terminal() {
    /usr/bin/python3 - "$@" <<'PY'
import os, subprocess, sys
master, slave = os.openpty()
child = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=slave)
os.close(slave)
out = b""
while True:
    try:
        chunk = os.read(master, 4096)
    except OSError:  # EIO: the child closed the terminal
        break
    if not chunk:
        break
    out += chunk
sys.stdout.write(out.decode(errors="replace"))
sys.exit(child.wait())
PY
}
files=()
for i in $(seq 1 12); do cp "$WORK/in/page.png" "$WORK/in/p$i.png"; files+=("$WORK/in/p$i.png"); done
on_terminal "$BIN" "${files[@]}" --out-dir "$WORK/out" --matrix "$PERSP" --size 640x480 \
    >"$WORK/tty.txt"
check "batch: bar on a terminal" grep -q $'\r\033\[K\[#*\.*\] [0-9]*/12 files' "$WORK/tty.txt"
check "batch: bar ends at 12/12" grep -q '\[#*\] 12/12 files, [0-9.]* files/s' "$WORK/tty.txt"
on_terminal "$BIN" "${files[@]}" --out-dir "$WORK/out" --matrix "$PERSP" --quiet >"$WORK/tty.txt"
check "batch: --quiet on a terminal" [ ! -s "$WORK/tty.txt" ]

# One large image (4 Mpx or more out): its rows' progress, the same bytes as without it.
"$BIN" "$WORK/in/page.png" "$WORK/big.png" --matrix "$PERSP" --size 2100x2100 \
    >/dev/null 2>"$WORK/big.txt"
check "large image: progress's last line" grep -q "ewa-warp: 2100 rows in" "$WORK/big.txt"
"$BIN" "$WORK/in/page.png" "$WORK/big_quiet.png" --matrix "$PERSP" --size 2100x2100 --quiet \
    2>"$WORK/big.txt"
check "large image: nothing with --quiet" [ ! -s "$WORK/big.txt" ]
check "large image: progress changes no byte" cmp -s "$WORK/big.png" "$WORK/big_quiet.png"

finish
