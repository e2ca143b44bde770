// fitHomography: recovers a known homography from noisy correspondences with outliers, and
// refuses every degenerate input.
#include <gtest/gtest.h>

#include <limits>

#include "ewa/ewa.hpp"
#include "test_util.hpp"

namespace {

const cv::Matx33d kTrue(0.9, 0.15, 30, -0.1, 1.1, 12, 4e-4, 2e-4, 1);

cv::Point2d apply(const cv::Matx33d& H, const cv::Point2d& p) {
    cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1);
    return {q[0] / q[2], q[1] / q[2]};
}

// 50 pairs over a 640x480 source, Gaussian noise of 0.3 px, 30% replaced by outliers.
void noisyPairs(std::vector<cv::Point2d>& src, std::vector<cv::Point2d>& dst) {
    cv::RNG rng(2024);
    for (int i = 0; i < 50; ++i) {
        cv::Point2d u(rng.uniform(0.0, 640.0), rng.uniform(0.0, 480.0));
        cv::Point2d x = apply(kTrue, u) + cv::Point2d(rng.gaussian(0.3), rng.gaussian(0.3));
        if (i % 10 < 3) x = cv::Point2d(rng.uniform(0.0, 800.0), rng.uniform(0.0, 600.0));
        src.push_back(u);
        dst.push_back(x);
    }
}

// Largest distance between the true and the fitted map over the source rectangle.
double mapError(const cv::Matx33d& H) {
    double worst = 0;
    for (double y = 0; y <= 480; y += 40) {
        for (double x = 0; x <= 640; x += 40) {
            worst = std::max(worst, cv::norm(apply(H, {x, y}) - apply(kTrue, {x, y})));
        }
    }
    return worst;
}

class Homography : public ::testing::TestWithParam<ewa::Estimator> {};

TEST_P(Homography, RecoversFromNoisyPairsWithOutliers) {
    std::vector<cv::Point2d> src, dst;
    noisyPairs(src, dst);
    ewa::HomographyOptions opt;
    opt.estimator = GetParam();
    ewa::HomographyFit fit = ewa::fitHomography(src, dst, opt);
    // Bound: with 35 inliers at 0.3 px noise the fit's error over the image stays well under
    // 1 px (about 3x the noise level at the corners, where the fit extrapolates least well).
    EXPECT_LT(mapError(fit.H), 1.0);
    EXPECT_GE(fit.inlier_count, 33);  // the 35 true inliers, give or take noisy ones
    EXPECT_LE(fit.inlier_count, 37);
    EXPECT_LT(fit.rms_error, 0.6);
    EXPECT_LT(fit.max_error, opt.ransac_threshold);
    // The warp with the fitted matrix matches the warp with the true one.
    ewa_test::announceDevice();
    cv::Mat img = ewa_test::randomImage(cv::Size(64, 48), CV_8UC1, 3), a, b;
    cv::Matx33d S(0.1, 0, 0, 0, 0.1, 0, 0, 0, 1), Si(10, 0, 0, 0, 10, 0, 0, 0, 1);
    // Scaled to a 64x48 image: S H S^-1 maps the small image like H maps the big one.
    ewa::warpPerspective(img, a, S * kTrue * Si, img.size());
    ewa::warpPerspective(img, b, S * fit.H * Si, img.size());
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    EXPECT_LE(cv::mean(diff)[0], 2.0);
}

INSTANTIATE_TEST_SUITE_P(Robust, Homography,
                         ::testing::Values(ewa::Estimator::Ransac, ewa::Estimator::Magsac));

TEST(HomographyExact, FourPairsInterpolate) {
    std::vector<cv::Point2d> src = {{0, 0}, {100, 0}, {100, 80}, {0, 80}}, dst;
    for (const auto& p : src) dst.push_back(apply(kTrue, p));
    ewa::HomographyFit fit = ewa::fitHomography(src, dst);
    EXPECT_LT(mapError(fit.H), 1e-6);
    EXPECT_EQ(fit.inlier_count, 4);
    EXPECT_LT(fit.max_error, 1e-8);
}

// fitHomography(src, dst, opt) refused with StsBadArg and a message naming `needle`.
void expectFitRefused(const std::vector<cv::Point2d>& src, const std::vector<cv::Point2d>& dst,
                      const std::string& needle, ewa::HomographyOptions opt = {}) {
    ewa_test::expectRefused([&] { ewa::fitHomography(src, dst, opt); }, cv::Error::StsBadArg,
                            needle);
}

TEST(HomographyErrors, FindsADuplicateAmongManyPairs) {
    // Duplicate detection sorts the points into cells (n log n): 300k pairs, two of them the
    // same point (within 1e-6), far apart in the list. Pairwise comparison would not finish.
    const size_t n = 300000;
    std::vector<cv::Point2d> src(n), dst(n);
    cv::RNG rng(5);
    for (size_t i = 0; i < n; ++i) {
        src[i] = cv::Point2d(rng.uniform(0.0, 4000.0), rng.uniform(0.0, 3000.0));
        dst[i] = src[i] * 0.5;
    }
    src[n - 1] = src[7] + cv::Point2d(4e-7, -5e-7);
    expectFitRefused(src, dst, "source points 8 and 300000 are the same point");
}

TEST(HomographyErrors, RefusesDegenerateInput) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<cv::Point2d> sq = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
    expectFitRefused({{0, 0}, {1, 0}, {0, 1}}, {{0, 0}, {1, 0}, {0, 1}}, "at least 4");
    expectFitRefused(sq, {{0, 0}, {1, 0}, {0, 1}}, "destination points");
    expectFitRefused({{0, 0}, {10, 0}, {10, nan}, {0, 10}}, sq, "NaN");
    expectFitRefused(sq, {{0, 0}, {10, 0}, {10, 10}, {0, 0}}, "same point");
    expectFitRefused({{0, 0}, {5, 5}, {10, 10}, {0, 10}}, sq, "on one line");
    expectFitRefused(sq, {{0, 0}, {1, 1}, {2, 2}, {3, 3}}, "on one line");
    std::vector<cv::Point2d> line, other;
    for (int i = 0; i < 10; ++i) {
        line.push_back({i * 3.0, i * 2.0});
        other.push_back({i * 1.0, i * i * 0.5});
    }
    expectFitRefused(line, other, "all source points lie on one line");
}

TEST(HomographyErrors, RefusesTooFewInliers) {
    // 12 pairs, no two consistent: random destinations.
    cv::RNG rng(5);
    std::vector<cv::Point2d> src, dst;
    for (int i = 0; i < 12; ++i) {
        src.push_back({rng.uniform(0.0, 500.0), rng.uniform(0.0, 500.0)});
        dst.push_back({rng.uniform(0.0, 500.0), rng.uniform(0.0, 500.0)});
    }
    ewa::HomographyOptions opt;
    opt.ransac_threshold = 0.5;
    opt.min_inlier_fraction = 0.75;
    expectFitRefused(src, dst, "inliers", opt);
}

}  // namespace
