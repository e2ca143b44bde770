// A decoder that crashes: preloaded into ewa-warp by cli_test.sh, its png_read_info (the first
// libpng call of OpenCV's PNG decoder) aborts the process that decodes a PNG.
#include <cstdlib>

extern "C" void png_read_info(void*, void*) { std::abort(); }
