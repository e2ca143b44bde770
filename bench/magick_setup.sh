# Sourced by bench/run_magick.sh and bench/run_many.sh once BUILD is set: the build's kernel
# caches, ImageMagick's presence (without it: a line saying so, and the script ends with
# status 0), and a scratch folder WORK removed at exit.
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$BUILD/pocl_cache}"
export EWA_KERNEL_CACHE="${EWA_KERNEL_CACHE-$BUILD/ewa_kernel_cache}"
if ! convert -version 2>/dev/null | grep -q ImageMagick; then
    echo "ImageMagick is not installed (apt-get install imagemagick); nothing to compare"
    exit 0
fi
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
