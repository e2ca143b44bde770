#!/usr/bin/env bash
# Installs every Debian 12 package ewa needs to build, test and run, and any further
# packages named as arguments (scripts/fuzz.sh adds clang for libFuzzer).
# Idempotent: packages already present are skipped; apt-get runs only when
# something is missing. Must run as root (or with sudo available).
set -euo pipefail

PACKAGES=(
    build-essential cmake pkg-config
    ocl-icd-libopencl1 ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers
    pocl-opencl-icd clinfo
    libopencv-dev
    libgtest-dev libgmock-dev libbenchmark-dev
    python3-dev python3-venv python3-numpy python3-opencv python3-pytest ninja-build
    python3-dask python3-distributed python3-zarr
    "$@"
)

missing=()
for pkg in "${PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$pkg")
    fi
done

if [ ${#missing[@]} -eq 0 ]; then
    echo "setup: all ${#PACKAGES[@]} packages already installed"
    exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then
        SUDO="sudo"
    else
        echo "setup: need root to install: ${missing[*]}" >&2
        exit 1
    fi
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
