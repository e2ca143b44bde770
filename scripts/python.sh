#!/usr/bin/env bash
# Builds and installs the Python package `ewa` (pyproject.toml) into the virtual environment
# build/venv, made with Debian's python3 and its system packages visible (Debian's cv2 and
# numpy, which the package runs beside). Idempotent: the environment and the build tools are
# made once, the CMake build in build/python is kept, so a second run only relinks what
# changed. Needs the Debian packages of scripts/setup.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON="${PYTHON:-/usr/bin/python3}"
VENV=build/venv
if [ ! -x "$VENV/bin/python" ]; then
    echo "python: creating $VENV"
    "$PYTHON" -m venv --system-site-packages "$VENV"
fi
if ! "$VENV/bin/python" -c "import scikit_build_core, nanobind" 2>/dev/null; then
    "$VENV/bin/pip" install -q "scikit-build-core>=0.10" "nanobind>=2.0"
fi
CMAKE_BUILD_PARALLEL_LEVEL="${CMAKE_BUILD_PARALLEL_LEVEL:-2}" \
    "$VENV/bin/pip" install -q --no-build-isolation --no-deps .
"$VENV/bin/python" -c "import ewa, cv2; print('python: ewa', ewa.__version__, 'beside cv2', cv2.__version__)"
