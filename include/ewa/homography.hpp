// Homography from point correspondences (DESIGN.md 6), validated: OpenCV's estimators
// return garbage rather than an error for degenerate input, so every estimate here is
// checked before it is returned.
#pragma once

#include <opencv2/calib3d.hpp>
#include <vector>

namespace ewa {

enum class Estimator {
    LeastSquares,  // all pairs, no outlier rejection (cv::findHomography method 0)
    Ransac,        // cv::RANSAC (default)
    Lmeds,         // cv::LMEDS: no threshold, needs more than half inliers
    Rho,           // cv::RHO (PROSAC-based)
    Magsac,        // cv::USAC_MAGSAC
};

struct HomographyOptions {
    Estimator estimator = Estimator::Ransac;
    // Largest reprojection error of an inlier, destination pixels (RANSAC, RHO, MAGSAC).
    double ransac_threshold = 3.0;
    // Fewer inliers than this fraction of the pairs is refused as an unreliable fit, and so
    // is a fit of more than 4 pairs that only its minimal sample of 4 supports.
    double min_inlier_fraction = 0.3;
};

struct HomographyFit {
    cv::Matx33d H;               // source -> destination, H(2, 2) = 1
    std::vector<uchar> inliers;  // per pair: 1 when used by the fit
    int inlier_count = 0;
    double rms_error = 0;  // reprojection error of the inliers, destination pixels
    double max_error = 0;
};

// Fits H with H * src[i] ~ dst[i]. Exactly 4 pairs: the exact solution
// (cv::getPerspectiveTransform); more: options.estimator. Throws cv::Exception
// (StsBadArg) naming the problem: fewer than 4 pairs, counts that differ, NaN/Inf,
// duplicate points, 4 (or all) points collinear, an estimate that fails, is degenerate or
// badly conditioned, or has too few inliers.
HomographyFit fitHomography(const std::vector<cv::Point2d>& src,
                            const std::vector<cv::Point2d>& dst,
                            const HomographyOptions& options = {});

}  // namespace ewa
