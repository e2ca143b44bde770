#!/usr/bin/env bash
# ewa's on-disk program binaries (src/runtime/binary_cache.hpp), through the tool in fresh
# processes: a first run stores them, a later run gives the same bytes from them, a corrupt
# or foreign binary is rebuilt from source, and EWA_KERNEL_CACHE= (empty) stores nothing.
# usage: binary_cache_test.sh PATH/TO/ewa-warp
set -u
BIN="$1"
source "$(dirname "$0")/../support/checks.sh"
"$BIN" --demo "$WORK/demo" --quiet || { echo "FAIL: demo"; exit 1; }
IN="$WORK/demo/demo_page_photo.png"
M="0.8,0.1,40,-0.05,0.9,30,0.0002,0.0004,1"
export EWA_KERNEL_CACHE="$WORK/cache"
run() { "$BIN" "$IN" "$1" --matrix "$M" --size 320x240 --quiet; }

run "$WORK/first.png"
check "binaries stored" [ "$(find "$WORK/cache" -name '*.bin' | wc -l)" -ge 1 ]
run "$WORK/second.png"
check "same output from the stored binaries" cmp -s "$WORK/first.png" "$WORK/second.png"

for f in "$WORK"/cache/*.bin; do printf 'not a program binary' >"$f"; done
check "a corrupt binary is rebuilt from source" run "$WORK/third.png"
check "same output after the rebuild" cmp -s "$WORK/first.png" "$WORK/third.png"
check "the corrupt binary was replaced" \
    [ -z "$(grep -l 'not a program binary' "$WORK"/cache/*.bin)" ]

EWA_KERNEL_CACHE="" run "$WORK/fourth.png"
check "no cache: same output" cmp -s "$WORK/first.png" "$WORK/fourth.png"
EWA_KERNEL_CACHE="" HOME="$WORK/home" XDG_CACHE_HOME="" run "$WORK/fifth.png"
check "no cache: nothing stored in the default folder" [ ! -e "$WORK/home/.cache/ewa" ]
(unset EWA_KERNEL_CACHE; HOME="$WORK/home" XDG_CACHE_HOME="" run "$WORK/fifth.png")
check "default folder: \$HOME/.cache/ewa" [ -n "$(ls "$WORK/home/.cache/ewa" 2>/dev/null)" ]

# A folder that cannot be made (below a file): skipped, the warp still right.
EWA_KERNEL_CACHE="$WORK/first.png/cache" run "$WORK/sixth.png"
check "an unusable cache is skipped" cmp -s "$WORK/first.png" "$WORK/sixth.png"

finish
