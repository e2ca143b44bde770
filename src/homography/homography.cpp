#include "ewa/homography.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace ewa {

namespace {

// Points closer than this (pixels) count as the same point.
constexpr double kDuplicateDistance = 1e-6;
// Three points whose triangle has less area than this fraction of the square of their
// spread count as collinear.
constexpr double kCollinearRel = 1e-9;
// Fewest inliers accepted when more than 4 pairs are given.
constexpr int kMinInliersOverdetermined = 5;
// Largest condition number of an accepted H (see validate.cpp, which refuses the same).
constexpr double kMaxCondition = 1e12;

void checkFinite(const std::vector<cv::Point2d>& pts, const char* which) {
    for (size_t i = 0; i < pts.size(); ++i) {
        if (!std::isfinite(pts[i].x) || !std::isfinite(pts[i].y)) {
            CV_Error(cv::Error::StsBadArg,
                     cv::format("ewa: %s point %zu is NaN or infinite", which, i + 1));
        }
    }
}

// O(n log n): points sorted into square cells of side kDuplicateDistance; two points within
// that distance lie in the same or neighbouring cells.
void checkDuplicates(const std::vector<cv::Point2d>& pts, const char* which) {
    auto cell = [](double c) { return std::floor(c / kDuplicateDistance); };
    std::vector<std::pair<cv::Vec2d, size_t>> cells(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) cells[i] = {{cell(pts[i].x), cell(pts[i].y)}, i};
    auto less = [](const std::pair<cv::Vec2d, size_t>& a, const std::pair<cv::Vec2d, size_t>& b) {
        return a.first[0] != b.first[0] ? a.first[0] < b.first[0] : a.first[1] < b.first[1];
    };
    std::sort(cells.begin(), cells.end(), less);
    // The cells beside c: c -+ 1, or the neighbouring doubles where c is too large for +-1.
    auto around = [](double c) {
        return std::vector<double>{c - 1, c, c + 1, std::nextafter(c, -HUGE_VAL),
                                   std::nextafter(c, HUGE_VAL)};
    };
    size_t first = pts.size(), second = pts.size();
    for (size_t i = 0; i < pts.size(); ++i) {
        for (double cx : around(cell(pts[i].x))) {
            for (double cy : around(cell(pts[i].y))) {
                auto range = std::equal_range(cells.begin(), cells.end(),
                                              std::make_pair(cv::Vec2d(cx, cy), size_t(0)), less);
                for (auto it = range.first; it != range.second; ++it) {
                    size_t j = it->second;
                    if (j > i && cv::norm(pts[i] - pts[j]) <= kDuplicateDistance &&
                        (i < first || (i == first && j < second))) {
                        first = i;
                        second = j;
                    }
                }
            }
        }
        if (first < pts.size()) break;  // the lowest i with a twin, and its lowest twin
    }
    if (first < pts.size()) {
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: %s points %zu and %zu are the same point (%g, %g)", which,
                            first + 1, second + 1, pts[first].x, pts[first].y));
    }
}

bool collinear(const cv::Point2d& a, const cv::Point2d& b, const cv::Point2d& c) {
    double area2 = std::abs((b - a).cross(c - a));
    double spread = std::max({cv::norm(b - a), cv::norm(c - a), cv::norm(c - b)});
    return area2 <= kCollinearRel * spread * spread;
}

void checkCollinear(const std::vector<cv::Point2d>& pts, const char* which) {
    if (pts.size() == 4) {
        // Exact solve: any three collinear points make it degenerate.
        for (int skip = 0; skip < 4; ++skip) {
            std::vector<cv::Point2d> t;
            for (int k = 0; k < 4; ++k) {
                if (k != skip) t.push_back(pts[k]);
            }
            if (collinear(t[0], t[1], t[2])) {
                CV_Error(cv::Error::StsBadArg,
                         cv::format("ewa: %s points: three of the four lie on one line; a "
                                    "homography needs four points in general position",
                                    which));
            }
        }
        return;
    }
    // More points: refuse when all of them lie on one line.
    cv::Point2d far = pts[0];
    for (const auto& p : pts) {
        if (cv::norm(p - pts[0]) > cv::norm(far - pts[0])) far = p;
    }
    for (const auto& p : pts) {
        if (!collinear(pts[0], far, p)) return;
    }
    CV_Error(cv::Error::StsBadArg, cv::format("ewa: all %s points lie on one line", which));
}

int cvMethod(Estimator e) {
    switch (e) {
        case Estimator::LeastSquares:
            return 0;
        case Estimator::Ransac:
            return cv::RANSAC;
        case Estimator::Lmeds:
            return cv::LMEDS;
        case Estimator::Rho:
            return cv::RHO;
        case Estimator::Magsac:
            return cv::USAC_MAGSAC;
    }
    CV_Error(cv::Error::StsBadArg, "ewa: unknown Estimator");
}

// The homography through four pairs, from the 8x8 linear system with h22 = 1 (as
// cv::getPerspectiveTransform, but in double: that one takes float points). Empty when the
// system is singular.
cv::Mat exactHomography(const std::vector<cv::Point2d>& src, const std::vector<cv::Point2d>& dst) {
    cv::Matx<double, 8, 8> A;
    cv::Vec<double, 8> b;
    for (int i = 0; i < 4; ++i) {
        double u = src[i].x, v = src[i].y, x = dst[i].x, y = dst[i].y;
        double rx[8] = {u, v, 1, 0, 0, 0, -u * x, -v * x};
        double ry[8] = {0, 0, 0, u, v, 1, -u * y, -v * y};
        for (int k = 0; k < 8; ++k) {
            A(2 * i, k) = rx[k];
            A(2 * i + 1, k) = ry[k];
        }
        b[2 * i] = x;
        b[2 * i + 1] = y;
    }
    cv::Vec<double, 8> h;
    if (!cv::solve(A, b, h, cv::DECOMP_LU)) return cv::Mat();
    return (cv::Mat_<double>(3, 3) << h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], 1.0);
}

double reprojectionError(const cv::Matx33d& H, const cv::Point2d& u, const cv::Point2d& x) {
    cv::Vec3d p = H * cv::Vec3d(u.x, u.y, 1);
    if (!(std::abs(p[2]) > 0)) return HUGE_VAL;
    return cv::norm(cv::Point2d(p[0] / p[2], p[1] / p[2]) - x);
}

}  // namespace

HomographyFit fitHomography(const std::vector<cv::Point2d>& src,
                            const std::vector<cv::Point2d>& dst, const HomographyOptions& options) {
    if (src.size() != dst.size()) {
        CV_Error(cv::Error::StsBadArg, cv::format("ewa: %zu source points but %zu destination "
                                                  "points",
                                                  src.size(), dst.size()));
    }
    if (src.size() < 4) {
        CV_Error(
            cv::Error::StsBadArg,
            cv::format("ewa: %zu point pairs given; a homography needs at least 4", src.size()));
    }
    if (!(options.ransac_threshold > 0 && std::isfinite(options.ransac_threshold))) {
        CV_Error(cv::Error::StsOutOfRange, "ewa: ransac_threshold must be finite and > 0");
    }
    checkFinite(src, "source");
    checkFinite(dst, "destination");
    checkDuplicates(src, "source");
    checkDuplicates(dst, "destination");
    checkCollinear(src, "source");
    checkCollinear(dst, "destination");

    HomographyFit fit;
    cv::Mat H;
    if (src.size() == 4) {
        H = exactHomography(src, dst);
        fit.inliers.assign(4, 1);
    } else {
        cv::Mat mask;
        H = cv::findHomography(src, dst, cvMethod(options.estimator), options.ransac_threshold,
                               mask);
        if (!H.empty()) fit.inliers.assign(mask.begin<uchar>(), mask.end<uchar>());
    }
    if (H.empty()) {
        CV_Error(cv::Error::StsBadArg,
                 "ewa: the homography estimate failed: the points admit no consistent "
                 "perspective map");
    }
    H.convertTo(cv::Mat(fit.H, false), CV_64F);
    for (double v : fit.H.val) {
        if (!std::isfinite(v)) {
            CV_Error(cv::Error::StsBadArg, "ewa: the homography estimate has NaN or Inf entries");
        }
    }
    cv::Vec3d sv;
    cv::SVD::compute(cv::Mat(fit.H), sv, cv::SVD::NO_UV);
    if (!(sv[2] > 0 && sv[0] / sv[2] < kMaxCondition)) {
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: the homography estimate is degenerate or badly conditioned "
                            "(condition number %.3g)",
                            sv[2] > 0 ? sv[0] / sv[2] : HUGE_VAL));
    }
    double sum2 = 0;
    for (size_t i = 0; i < src.size(); ++i) {
        if (!fit.inliers[i]) continue;
        double e = reprojectionError(fit.H, src[i], dst[i]);
        ++fit.inlier_count;
        sum2 += e * e;
        fit.max_error = std::max(fit.max_error, e);
    }
    // Any 4 pairs fit exactly, so with more pairs a fit must be supported by more than its
    // minimal sample.
    int floor_count = src.size() == 4 ? 4 : kMinInliersOverdetermined;
    int needed = std::max(
        floor_count,
        static_cast<int>(std::ceil(options.min_inlier_fraction * static_cast<double>(src.size()))));
    if (fit.inlier_count < needed) {
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: only %d of %zu pairs are inliers (at least %d needed): the "
                            "correspondences do not agree on one homography",
                            fit.inlier_count, src.size(), needed));
    }
    fit.rms_error = std::sqrt(sum2 / fit.inlier_count);
    return fit;
}

}  // namespace ewa
