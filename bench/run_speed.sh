#!/usr/bin/env bash
# Runs the speed benchmark and prints, per case, ewa end to end and kernel-only, ewa on
# cv::UMat (zero copy),
# cv::warpPerspective INTER_LINEAR on cv::Mat and cv::UMat, the C++ reference (1280x720
# only), and ewa's time as a ratio to cv::Mat measured in the same run; then, where the run
# has them (1280x720 8-bit colour), the Robidoux and Lanczos filters' times and their ratios
# to ewa's Gaussian in the same run.
# usage: bench/run_speed.sh [BUILD_DIR] [--benchmark_filter=REGEX ...]
set -euo pipefail
BUILD="${1:-build}"
shift || true
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$BUILD/pocl_cache}"
export EWA_KERNEL_CACHE="${EWA_KERNEL_CACHE-$BUILD/ewa_kernel_cache}"
export OPENCV_OPENCL_DEVICE="${OPENCV_OPENCL_DEVICE:-:CPU:}"
OUT="$(mktemp)"
"$BUILD/bench/ewa_gather_bench" --benchmark_format=csv "$@" >"$OUT" 2>/dev/null
python3 - "$OUT" <<'PY'
import csv, sys
rows = {}
with open(sys.argv[1]) as f:
    lines = [l for l in f if l.startswith('name') or l.startswith('"')]
for r in csv.DictReader(lines):
    impl, case = r['name'].split('/', 1)
    case = case.rsplit('/real_time', 1)[0].replace('/iterations:1', '')
    rows.setdefault(case, {})[impl] = r
def time_of(impls, name):
    r = impls.get(name)
    return float(r['real_time']) if r and r['real_time'] and not r.get('error_occurred') == 'true' else float('nan')
print(f"{'case':44} {'ewa ms':>8} {'kernel':>8} {'ewaUMat':>8} {'cv Mat':>8} {'cv UMat':>8} {'ref ms':>9} {'ewa/cvMat':>9}")
for case, impls in rows.items():
    t = lambda name: time_of(impls, name)
    e, m, u, ref, eu = t('ewa'), t('cv_Mat'), t('cv_UMat'), t('reference'), t('ewa_UMat')
    k = float(impls['ewa'].get('kernel_ms') or 'nan') if 'ewa' in impls else float('nan')
    print(f"{case:44} {e:8.2f} {k:8.2f} {eu:8.2f} {m:8.2f} {u:8.2f} {ref:9.0f} {e / m:9.1f}")
sharp = [(c, i) for c, i in rows.items() if 'ewa_robidoux' in i or 'ewa_lanczos' in i]
if sharp:
    print(f"\n{'case':44} {'Gauss ms':>8} {'Robid ms':>8} {'Lancz ms':>8} {'R/G':>6} {'L/G':>6}")
    for case, impls in sharp:
        g, rb, lz = (time_of(impls, n) for n in ('ewa', 'ewa_robidoux', 'ewa_lanczos'))
        print(f"{case:44} {g:8.2f} {rb:8.2f} {lz:8.2f} {rb / g:6.2f} {lz / g:6.2f}")
PY
rm -f "$OUT"
