// ewa-warp's whole run, from its arguments to its exit status (tool.hpp).
#include "tool.hpp"

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "demo.hpp"
#include "ewa/ewa.hpp"
#include "image_io.hpp"
#include "options.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using ewa_cli::UsageError;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

const char* estimatorName(ewa::Estimator e) {
    switch (e) {
        case ewa::Estimator::LeastSquares:
            return "least squares";
        case ewa::Estimator::Ransac:
            return "RANSAC";
        case ewa::Estimator::Lmeds:
            return "LMedS";
        case ewa::Estimator::Rho:
            return "RHO";
        case ewa::Estimator::Magsac:
            return "MAGSAC";
    }
    return "?";
}

// --fit: the output size that holds the warped source, and M shifted into view. The image
// of a rectangle under a homography is bounded only when all of it lies on the visible side
// (all corners' w of one sign); then its bounding box is the corners'.
cv::Size fitOutput(cv::Matx33d& M, cv::Size src_size) {
    double xs[4], ys[4], ws[4];
    const double cu[4] = {-0.5, src_size.width - 0.5, src_size.width - 0.5, -0.5};
    const double cv_[4] = {-0.5, -0.5, src_size.height - 0.5, src_size.height - 0.5};
    for (int k = 0; k < 4; ++k) {
        cv::Vec3d p = M * cv::Vec3d(cu[k], cv_[k], 1);
        ws[k] = p[2];
        xs[k] = p[0] / p[2];
        ys[k] = p[1] / p[2];
    }
    for (int k = 1; k < 4; ++k) {
        if (!(ws[k] * ws[0] > 0)) {
            throw UsageError(
                "--fit: the warped image is unbounded (the horizon crosses it); "
                "give --size instead");
        }
    }
    double x0 = *std::min_element(xs, xs + 4), x1 = *std::max_element(xs, xs + 4);
    double y0 = *std::min_element(ys, ys + 4), y1 = *std::max_element(ys, ys + 4);
    double w = std::ceil(x1 - x0), h = std::ceil(y1 - y0);
    if (!(w <= ewa::kMaxSide && h <= ewa::kMaxSide && w * h <= double(ewa::kMaxPixels))) {
        throw UsageError(
            cv::format("--fit: the output would be %.0fx%.0f pixels, above the "
                       "limit (%d per side, %lld in all)",
                       w, h, ewa::kMaxSide, ewa::kMaxPixels));
    }
    // Pixel centres: the box [x0, x1] of pixel edges starts half a pixel before centre 0.
    M = cv::Matx33d(1, 0, -x0 - 0.5, 0, 1, -y0 - 0.5, 0, 0, 1) * M;
    return cv::Size(std::max(1, static_cast<int>(w)), std::max(1, static_cast<int>(h)));
}

// All or nothing: OUTPUT, and --compare / --coverage beside it, or none of them.
void writeOutputs(const ewa_cli::Options& o, const cv::Mat& dst, const cv::Mat& side,
                  const cv::Mat& coverage) {
    ewa_cli::AtomicWriter writer;
    if (!o.compare.empty()) writer.add(o.compare, side);
    if (!o.coverage.empty()) writer.add(o.coverage, ewa_cli::coverageImage(coverage, o.coverage));
    writer.add(o.output, dst);
    writer.commit();
}

int runWarp(ewa_cli::Options o) {
    // Checked before any work, so a bad OUTPUT costs nothing and leaves nothing behind.
    for (const std::string& out : {o.output, o.compare, o.coverage}) {
        if (out.empty()) continue;
        if (!cv::haveImageWriter(out)) {
            throw UsageError("cannot write '" + out + "': no image encoder for its extension");
        }
        ewa_cli::checkOutputName(out);
    }
    ewa_cli::checkDistinct({{"INPUT", o.input},
                            {"OUTPUT", o.output},
                            {"--compare", o.compare},
                            {"--coverage", o.coverage}},
                           true);
    auto t0 = Clock::now();
    cv::Mat src = ewa_cli::readImage(o.input);
    double read_ms = msSince(t0);
    ewa_cli::checkEncodable(o.output, src.type(), "OUTPUT");
    if (!o.compare.empty()) ewa_cli::checkEncodable(o.compare, src.type(), "--compare");
    if (!o.coverage.empty()) {
        ewa_cli::checkEncodable(o.coverage, ewa_cli::coverageType(o.coverage), "--coverage");
    }

    t0 = Clock::now();
    cv::Matx33d M = o.matrix;
    if (o.have_points) {
        ewa::HomographyFit fit = ewa::fitHomography(o.points_src, o.points_dst, o.estimate);
        M = fit.H;
        if (!o.quiet) {
            std::printf(
                "homography from %zu pairs (%s): %d inliers, RMS error %.3g px, "
                "max %.3g px\n",
                o.points_src.size(),
                o.points_src.size() == 4 ? "exact" : estimatorName(o.estimate.estimator),
                fit.inlier_count, fit.rms_error, fit.max_error);
        }
    }
    cv::Size dsize = o.fit ? fitOutput(M, src.size()) : o.size;
    double estimate_ms = msSince(t0);

    t0 = Clock::now();
    cv::Mat dst, coverage;
    // An image with alpha: premultiplied unless asked otherwise (the splat has no such mode).
    if (!o.alpha_given && !o.forward && src.channels() == 4) {
        o.params.alpha = ewa::Alpha::Premultiplied;
    }
    if (o.forward) {
        if (o.coverage.empty()) {
            ewa::splatPerspective(src, dst, M, dsize, 0, o.border, o.border_value, o.params);
        } else {
            ewa::splatPerspective(src, dst, M, dsize, 0, o.border, o.border_value, o.params,
                                  coverage);
        }
    } else {
        ewa::warpPerspective(src, dst, M, dsize, 0, o.border, o.border_value, o.params);
    }
    double warp_ms = msSince(t0);
    ewa::Timings stages = ewa::lastCallTimings();

    cv::Mat side;
    if (!o.compare.empty()) {
        cv::Mat bilinear;
        cv::warpPerspective(src, bilinear, M, dst.size(), cv::INTER_LINEAR,
                            o.border == cv::BORDER_TRANSPARENT ? cv::BORDER_CONSTANT : o.border,
                            o.border_value);
        cv::hconcat(dst, bilinear, side);
    }
    t0 = Clock::now();
    writeOutputs(o, dst, side, coverage);
    double write_ms = msSince(t0);
    if (o.time) {
        std::printf(
            "read %.1f ms, estimate %.1f ms, warp %.1f ms (upload %.1f, pyramid %.1f, "
            "kernel %.1f, download %.1f; device times), write %.1f ms\n",
            read_ms, estimate_ms, warp_ms, stages.upload_ms, stages.pyramid_ms, stages.kernel_ms,
            stages.download_ms, write_ms);
    }
    if (!o.quiet) std::printf("wrote %s (%dx%d)\n", o.output.c_str(), dst.cols, dst.rows);
    return 0;
}

}  // namespace

namespace ewa_cli {

int runTool(const std::vector<std::string>& args) {
    // Our own one-line messages replace OpenCV's warnings on stderr.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    try {
        ewa_cli::Options o = ewa_cli::parseOptions(args);
        if (o.help) {
            std::fputs(ewa_cli::kUsage, stdout);
            return 0;
        }
        if (o.version) {
            std::printf("ewa-warp %s\n", ewa::kVersion);
            return 0;
        }
        if (!o.device.empty()) setenv("EWA_DEVICE", o.device.c_str(), 1);  // before any OpenCL
        ewa_cli::setInputPixelBudget(o.max_input_pixels);                  // before any read
        return o.demo ? ewa_cli::runDemo(o) : runWarp(o);
    } catch (const ewa_cli::UsageError& e) {
        std::fprintf(stderr, "ewa-warp: %s\n", e.what());
    } catch (const cv::Exception& e) {
        // One line, even for a build log: OpenCV quotes each line of a multi-line message
        // with "> ", which goes, and so does the library's own "ewa: ".
        std::string msg;
        std::istringstream lines(e.err);
        for (std::string line; std::getline(lines, line);) {
            if (line.rfind("> ", 0) == 0) line.erase(0, 2);
            if (line.empty()) continue;
            msg += (msg.empty() ? "" : " ") + line;
        }
        const std::string prefix = "ewa: ";
        if (msg.rfind(prefix, 0) == 0) msg.erase(0, prefix.size());
        std::fprintf(stderr, "ewa-warp: %s\n", msg.c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "ewa-warp: %s\n", e.what());
    }
    return 2;
}

}  // namespace ewa_cli
