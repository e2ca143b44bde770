#!/usr/bin/env bash
# Runs the splat benchmark and prints, per case, the splat end to end and its kernels, the
# gather and cv::warpPerspective INTER_LINEAR on the same output, Msplat/s, and the splat's
# time as a ratio to the gather's measured in the same run (the target: <= 2x for the
# 1024x1024 4-channel 8-bit perspective). When Debian's python3-pyresample is installed,
# also times its EWA fornav on the same swath-to-grid problem as ewa::splat's swath case.
# usage: bench/run_splat.sh [BUILD_DIR] [--benchmark_filter=REGEX ...]
set -euo pipefail
BUILD="${1:-build}"
shift || true
HERE="$(cd "$(dirname "$0")" && pwd)"
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$BUILD/pocl_cache}"
export EWA_KERNEL_CACHE="${EWA_KERNEL_CACHE-$BUILD/ewa_kernel_cache}"
OUT="$(mktemp)"
trap 'rm -f "$OUT"' EXIT
"$BUILD/bench/ewa_splat_bench" --benchmark_format=csv "$@" >"$OUT" 2>/dev/null
FORNAV=""
if /usr/bin/python3 -c "import pyresample" 2>/dev/null; then
    for side in $(grep -o '^"swath/[0-9]*' "$OUT" | cut -d/ -f2); do
        FORNAV="$FORNAV $(/usr/bin/python3 "$HERE/pyresample_swath.py" "$side")"
    done
fi
python3 - "$OUT" "$FORNAV" <<'PY'
import csv, sys
rows, swath = {}, {}
with open(sys.argv[1]) as f:
    lines = [l for l in f if l.startswith('name') or l.startswith('"')]
for r in csv.DictReader(lines):
    impl, case = r['name'].split('/', 1)
    case = case.rsplit('/real_time', 1)[0]
    if impl == 'swath':
        swath[case] = r
    else:
        rows.setdefault(case, {})[impl] = r
def t(r):
    return float(r['real_time']) if r and r['real_time'] and r.get('error_occurred') != 'true' else float('nan')
print(f"{'case':32} {'splat ms':>9} {'kernels':>8} {'Msplat/s':>9} {'gather ms':>10} {'cv ms':>8} {'splat/gather':>13}")
for case, impls in rows.items():
    s, g, c = t(impls.get('splat')), t(impls.get('gather')), t(impls.get('cv_Mat'))
    k = float(impls['splat'].get('kernel_ms') or 'nan') if 'splat' in impls else float('nan')
    rate = float(impls['splat'].get('Msplat/s') or 'nan') if 'splat' in impls else float('nan')
    print(f"{case:32} {s:9.1f} {k:8.1f} {rate:9.2f} {g:10.1f} {c:8.2f} {s / g:13.2f}")

vals = sys.argv[2].split()
fornav = {vals[i]: float(vals[i + 1]) for i in range(0, len(vals), 2)}
for side, r in swath.items():
    line = f"swath {side}x{side} -> grid: ewa::splat {t(r):.1f} ms (kernels {float(r['kernel_ms']):.1f})"
    if side in fornav:
        line += f", pyresample fornav {fornav[side]:.1f} ms (ratio ewa/fornav {t(r) / fornav[side]:.2f})"
    else:
        line += ", pyresample not installed (apt-get install python3-pyresample)"
    print(line)
PY
