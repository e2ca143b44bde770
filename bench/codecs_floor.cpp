// The image codecs' share of a small image's process: what a program pays that only opens the
// tool's codecs module (libewa_imgcodecs.so, which brings Debian's OpenCV imgcodecs and its
// ~140 libraries), reads one image and writes it back, with no OpenCL at all. bench/run_many.sh
// times this process beside ewa-warp's and ImageMagick's on the same file.
// usage: ewa_codecs_floor IN OUT   (prints the module's load, the read and the write, in ms)
#include <dlfcn.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <string>

#include "modules.hpp"

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: ewa_codecs_floor IN OUT\n");
        return 2;
    }
    auto t0 = std::chrono::steady_clock::now();
    std::string error;
    void* module = ewa_cli::openModule("libewa_imgcodecs.so", &error);
    if (!module) {
        std::fprintf(stderr, "ewa_codecs_floor: %s\n", error.c_str());
        return 1;
    }
    using Read = int (*)(const char*, cv::Mat*);
    using Write = int (*)(const char*, const cv::Mat*, const int*, int);
    auto read = reinterpret_cast<Read>(dlsym(module, "ewa_codecs_read"));
    auto write = reinterpret_cast<Write>(dlsym(module, "ewa_codecs_write"));
    if (!read || !write) {
        std::fprintf(stderr, "ewa_codecs_floor: the module lacks its entry points\n");
        return 1;
    }
    const double load_ms = msSince(t0);
    t0 = std::chrono::steady_clock::now();
    cv::Mat img;
    if (!read(argv[1], &img)) {
        std::fprintf(stderr, "ewa_codecs_floor: cannot read %s\n", argv[1]);
        return 1;
    }
    const double read_ms = msSince(t0);
    t0 = std::chrono::steady_clock::now();
    if (!write(argv[2], &img, nullptr, 0)) {
        std::fprintf(stderr, "ewa_codecs_floor: cannot write %s\n", argv[2]);
        return 1;
    }
    std::printf("load %.1f ms, read %.1f ms, write %.1f ms\n", load_ms, read_ms, msSince(t0));
    std::fflush(stdout);
    std::_Exit(0);  // as the tool: the libraries' static destructors not run
}
