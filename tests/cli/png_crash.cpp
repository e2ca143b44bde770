// A decoder that crashes: preloaded into ewa-warp by cli_test.sh, its png_read_info (the first
// libpng call of OpenCV's PNG decoder) aborts the process that decodes a PNG, or, with
// EWA_TEST_PNG_HANG set, never returns (a decoder that hangs on a file).
#include <unistd.h>

#include <cstdlib>

extern "C" void png_read_info(void*, void*) {
    if (std::getenv("EWA_TEST_PNG_HANG")) {
        for (;;) ::pause();
    }
    std::abort();
}
