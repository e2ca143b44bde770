// ewa-warp: warp an image by a homography with the EWA filter.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include "demo.hpp"
#include "ewa/ewa.hpp"
#include "options.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

int runWarp(const ewa_cli::Options& o) {
    auto t0 = Clock::now();
    // Checked before any work, so a bad OUTPUT costs nothing and leaves nothing behind.
    if (!cv::haveImageWriter(o.output)) {
        throw ewa_cli::UsageError("cannot write '" + o.output +
                                  "': no image encoder for its extension");
    }
    cv::Mat src;
    try {
        src = cv::imread(o.input, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
        src.release();
    }
    if (src.empty()) {
        std::error_code ec;
        bool exists = std::filesystem::is_regular_file(o.input, ec);
        throw ewa_cli::UsageError("cannot read image '" + o.input + "': " +
                                  (exists ? "not an image OpenCV can decode" : "no such file"));
    }
    double read_ms = msSince(t0);

    t0 = Clock::now();
    cv::Mat dst;
    ewa::warpPerspective(src, dst, o.matrix, o.size, 0, o.border, o.border_value, o.params);
    double warp_ms = msSince(t0);

    t0 = Clock::now();
    ewa_cli::writeImageAtomically(o.output, dst);
    double write_ms = msSince(t0);
    if (o.time) {
        std::printf(
            "read %.1f ms, warp %.1f ms (includes kernel build on first use), write %.1f ms\n",
            read_ms, warp_ms, write_ms);
    }
    if (!o.quiet) std::printf("wrote %s (%dx%d)\n", o.output.c_str(), dst.cols, dst.rows);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    // Our own one-line messages replace OpenCV's warnings on stderr.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
    try {
        ewa_cli::Options o = ewa_cli::parseOptions(std::vector<std::string>(argv + 1, argv + argc));
        if (o.help) {
            std::fputs(ewa_cli::kUsage, stdout);
            return 0;
        }
        if (o.version) {
            std::printf("ewa-warp %s\n", ewa::kVersion);
            return 0;
        }
        return o.demo ? ewa_cli::runDemo(o) : runWarp(o);
    } catch (const ewa_cli::UsageError& e) {
        std::fprintf(stderr, "ewa-warp: %s\n", e.what());
    } catch (const cv::Exception& e) {
        const std::string prefix = "ewa: ";
        std::string msg = e.err.rfind(prefix, 0) == 0 ? e.err.substr(prefix.size()) : e.err;
        std::fprintf(stderr, "ewa-warp: %s\n", msg.c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "ewa-warp: %s\n", e.what());
    }
    return 2;
}
