#!/usr/bin/env bash
# The whole test suite built with AddressSanitizer and UndefinedBehaviorSanitizer
# (build-asan/, GCC), leaks included: PoCL's own allocations at exit are suppressed
# (tests/lsan.supp), any UB aborts its test. Left out: install_test, whose consumer project
# links the installed library without the sanitizer runtimes. Run by .ci/run after the
# normal build and tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEWA_SANITIZE=ON -DEWA_BUILD_BENCH=OFF
cmake --build build-asan -j2
# The kernels are the same sources and options as the normal build's: start from its PoCL
# cache when there is one.
if [ -d build/pocl_cache ]; then
    mkdir -p build-asan/pocl_cache
    cp -rn build/pocl_cache/. build-asan/pocl_cache/ 2>/dev/null || true  # a head start only
fi
cd build-asan
# intercept_tls_get_addr=0: GCC 12's sanitizer runtime takes a malloc'd dynamic TLS block
# whose address happens to end in a certain offset for glibc 2.19's layout and reads a bogus
# range from it, and LeakSanitizer's tracer then dies at exit ("Tracer caught signal 11"):
# google/sanitizers#1322. It hit 2 of 195 tests here, every run, once allocation patterns
# shifted. The option only stops ASan from tracking dynamic TLS blocks.
# use_sigaltstack=0: PoCL's LLVM installs a malloc'd alternate signal stack in the thread that
# first compiles a kernel (ewa-warp's planning thread, on a PoCL cache miss), and ASan unmaps
# whatever alternate stack a thread has when it exits: "CHECK failed: sanitizer_posix.cpp:61
# unable to unmap" (google/sanitizers#1152, llvm/llvm-project#179000). The option only stops
# ASan from running its handlers on a stack of its own (stack overflows are reported less well).
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:intercept_tls_get_addr=0:use_sigaltstack=0"
export LSAN_OPTIONS="suppressions=$PWD/../tests/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --output-on-failure -j2 --timeout 1200 -E '^install_test$'
