// libFuzzer target: the correspondence parser (--points and --points-file text) and the
// homography fit of whatever it accepts. Every input must be accepted or refused with
// UsageError / cv::Exception; anything else (a crash, another exception) is a finding.
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "ewa/homography.hpp"
#include "options.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    for (bool one_per_line : {false, true}) {
        std::vector<cv::Point2d> src, dst;
        try {
            ewa_cli::parsePairs(text, "--points", one_per_line, src, dst);
        } catch (const ewa_cli::UsageError&) {
            continue;
        }
        if (src.size() != dst.size()) __builtin_trap();
        if (src.size() > 64) continue;  // RANSAC on thousands of pairs: slow, nothing new
        try {
            ewa::HomographyFit fit = ewa::fitHomography(src, dst);
            for (double h : fit.H.val) {
                if (!cv::checkRange(cv::Mat(1, 1, CV_64F, &h))) __builtin_trap();
            }
        } catch (const cv::Exception&) {
        }
    }
    return 0;
}
