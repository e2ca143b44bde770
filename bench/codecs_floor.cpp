// The image codecs' share of a small image's process: what a program pays that only opens the
// tool's codecs module (libewa_imgcodecs.so, which brings Debian's OpenCV imgcodecs and its
// ~140 libraries), reads one image and writes it back, with no OpenCL at all. bench/run_many.sh
// times this process beside ewa-warp's and ImageMagick's on the same file.
// usage: ewa_codecs_floor IN OUT   (prints the module's load, the read and the write, in ms)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <string>

#include "codecs_helper.hpp"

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
    ewa_cli::Codecs codecs;  // as the tool opens them in its own process
    const std::string problem = ewa_cli::openCodecs(&codecs);
    if (!problem.empty()) {
        std::fprintf(stderr, "ewa_codecs_floor: %s\n", problem.c_str());
        return 1;
    }
    const double load_ms = msSince(t0);
    t0 = std::chrono::steady_clock::now();
    cv::Mat img;
    if (!codecs.read(argv[1], &img)) {
        std::fprintf(stderr, "ewa_codecs_floor: cannot read %s\n", argv[1]);
        return 1;
    }
    const double read_ms = msSince(t0);
    t0 = std::chrono::steady_clock::now();
    if (!codecs.write(argv[2], &img, nullptr, 0)) {
        std::fprintf(stderr, "ewa_codecs_floor: cannot write %s\n", argv[2]);
        return 1;
    }
    std::printf("load %.1f ms, read %.1f ms, write %.1f ms\n", load_ms, read_ms, msSince(t0));
    std::fflush(stdout);
    std::_Exit(0);  // as the tool: the libraries' static destructors not run
}
