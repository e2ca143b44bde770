// ewa-warp's per-run decisions (warp_setup.hpp).
#include "warp_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace ewa_cli {

namespace {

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

}  // namespace

cv::Matx33d runHomography(const Options& o) {
    if (!o.have_points) return o.matrix;
    ewa::HomographyFit fit = ewa::fitHomography(o.points_src, o.points_dst, o.estimate);
    if (!o.quiet) {
        std::printf(
            "homography from %zu pairs (%s): %d inliers, RMS error %.3g px, "
            "max %.3g px\n",
            o.points_src.size(),
            o.points_src.size() == 4 ? "exact" : estimatorName(o.estimate.estimator),
            fit.inlier_count, fit.rms_error, fit.max_error);
    }
    return fit.H;
}

// The image of a rectangle under a homography is bounded only when all of it lies on the
// visible side (all corners' w of one sign); then its bounding box is the corners'.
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

cv::Size outputSize(const Options& o, cv::Matx33d& M, cv::Size src_size) {
    return o.fit ? fitOutput(M, src_size) : o.size;
}

ewa::Params imageParams(const Options& o, int src_type) {
    ewa::Params p = o.params;
    if (!o.alpha_given && !o.forward && CV_MAT_CN(src_type) == 4) {
        p.alpha = ewa::Alpha::Premultiplied;
    }
    return p;
}

ewa::WarpPlan makePlan(const Options& o, const cv::Matx33d& M, cv::Size src_size, int src_type) {
    cv::Matx33d shifted = M;
    const cv::Size dsize = outputSize(o, shifted, src_size);
    const ewa::Params params = imageParams(o, src_type);
    if (o.forward) {
        return ewa::WarpPlan::splatPerspective(src_size, src_type, shifted, dsize, 0, o.border,
                                               o.border_value, params);
    }
    return ewa::WarpPlan::perspective(src_size, src_type, shifted, dsize, 0, o.border,
                                      o.border_value, params);
}

std::string oneLine(const std::exception& e) {
    const auto* cv_error = dynamic_cast<const cv::Exception*>(&e);
    if (!cv_error) return e.what();
    // OpenCV quotes each line of a multi-line message (a build log) with "> ": one line, and
    // without the library's own "ewa: ".
    std::string msg;
    std::istringstream lines(cv_error->err);
    for (std::string line; std::getline(lines, line);) {
        if (line.rfind("> ", 0) == 0) line.erase(0, 2);
        if (line.empty()) continue;
        msg += (msg.empty() ? "" : " ") + line;
    }
    const std::string prefix = "ewa: ";
    if (msg.rfind(prefix, 0) == 0) msg.erase(0, prefix.size());
    return msg;
}

}  // namespace ewa_cli
