#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang-14, ASan + UBSan; build-fuzz/) and runs each
# for FUZZ_SECONDS (default 60) from the committed seed corpus (tests/fuzz/corpus/TARGET).
# New coverage goes to build-fuzz/corpus/TARGET; an input that crashes, hangs (30 s) or
# leaks is written to build-fuzz/crashes/TARGET/ and fails the run: fix the bug, then add the
# input to tests/fuzz/regressions/TARGET/, which every build replays (ctest *_regressions).
# FUZZ_STRICT=0 (as .ci/run sets it) reports a finding on a line starting "FUZZ FINDING"
# and keeps its input, but exits 0: the merge gate is the deterministic replay of the corpus
# and regressions; a new finding of a random minute of fuzzing is a bug report, not a
# reason to refuse unrelated work.
# usage: FUZZ_SECONDS=60 [FUZZ_STRICT=0] bash scripts/fuzz.sh [TARGET ...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh clang-14 libclang-rt-14-dev
CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DEWA_FUZZ=ON -DEWA_BUILD_BENCH=OFF >/dev/null
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(fuzz_points fuzz_matrix fuzz_api fuzz_image fuzz_cli)
cmake --build build-fuzz -j2 --target "${TARGETS[@]}"
# Kernel builds: the test build's cache when there is one (same sources, same options).
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl_cache}"
export EWA_KERNEL_CACHE="${EWA_KERNEL_CACHE-$PWD/build/ewa_kernel_cache}"
mkdir -p "$POCL_CACHE_DIR"
# intercept_tls_get_addr=0, use_sigaltstack=0: see scripts/sanitize.sh (LeakSanitizer's tracer
# crash at exit; LLVM's alternate signal stack in a compiling thread).
export ASAN_OPTIONS="detect_leaks=1:intercept_tls_get_addr=0:use_sigaltstack=0"
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0"
status=0
for t in "${TARGETS[@]}"; do
    mkdir -p "build-fuzz/corpus/$t" "build-fuzz/crashes/$t"
    log="build-fuzz/$t.log"
    if ! "build-fuzz/tests/fuzz/$t" -max_total_time="${FUZZ_SECONDS:-60}" -timeout=30 \
        -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$PWD/build-fuzz/crashes/$t/" \
        "$PWD/build-fuzz/corpus/$t" "$PWD/tests/fuzz/corpus/$t" >"$log" 2>&1; then
        echo "FUZZ FINDING: $t; input in build-fuzz/crashes/$t/, log $log" >&2
        tail -40 "$log" >&2
        for f in build-fuzz/crashes/"$t"/*; do
            [ -f "$f" ] && echo "FUZZ FINDING input (base64): $(base64 -w0 "$f")" >&2
        done
        status=1
    fi
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    corpus=$(ls "build-fuzz/corpus/$t" "tests/fuzz/corpus/$t" | grep -vc ':$' || true)
    echo "fuzz: $t: $runs executions in ${FUZZ_SECONDS:-60} s, corpus $corpus inputs"
done
if [ "${FUZZ_STRICT:-1}" = "0" ] && [ $status -ne 0 ]; then
    echo "fuzz: findings above (FUZZ_STRICT=0: reported, not failed)" >&2
    exit 0
fi
exit $status
