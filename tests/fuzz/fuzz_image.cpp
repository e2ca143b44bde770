// libFuzzer target: the tool's image reading path (ewa_cli::readImage) on arbitrary file
// contents, with a pixel budget of 2^20: PNG, JPEG, TIFF, BMP, WebP, the PNM family, EXR,
// HDR, JPEG 2000, whatever OpenCV's decoders here recognise. Every input must be read (a
// non-empty image) or refused with UsageError; a crash, a hang, a leak or another exception
// is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <opencv2/core.hpp>
#include <string>

#include "image_io.hpp"
#include "options.hpp"

namespace {

constexpr long long kBudget = 1 << 20;

// One file per process, rewritten for every input.
const std::string& scratchPath() {
    static const std::string path = "/tmp/ewa_fuzz_image_" + std::to_string(::getpid());
    return path;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    ewa_cli::setInputPixelBudget(kBudget);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    FILE* f = std::fopen(scratchPath().c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    try {
        cv::Mat img = ewa_cli::readImage(scratchPath());
        if (img.empty()) __builtin_trap();  // read means an image
    } catch (const ewa_cli::UsageError&) {
    }
    std::remove(scratchPath().c_str());
    return 0;
}
