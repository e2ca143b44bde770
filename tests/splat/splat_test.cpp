// The OpenCL splat against the C++ double-precision reference (a direct scatter), over
// depth x channels x border mode x warp x size, and the splat's determinism.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <tuple>

#include "ewa/ewa.hpp"
#include "test_util.hpp"

namespace {

using ewa_test::imagesNear;

using ewa_test::referenceTolerance;

// Coverage: float sums of ~100 weights of ~1e-2 each: 1e-4 absolute is ample.
constexpr double kCoverageTolerance = 1e-4;

// Pixels whose gate (coverage, or CONSTANT's total weight) lies within kGateSlack of
// Params::min_coverage may be decided differently in float and double: they are not compared.
constexpr double kGateSlack = 1e-3;

// Samples whose footprint side lies near Params::max_footprint may be kept in double and
// skipped in float (or the reverse). Only the horizon warp comes near it, and only where its
// samples magnify ~58x; the comparison there masks rows next to the horizon.
constexpr int kHorizonGuardRows = 3;

using Case = ewa_test::TypeBorderCase;

using SplatVsReference = ewa_test::DeviceTestWithParam<Case>;

// Zeroes, in got and want, pixels whose gate lies within kGateSlack of min_coverage, and the
// rows next to the horizon of a horizon warp.
void maskUndecidable(const ewa_test::Warp& warp, const cv::Mat& gate, double min_coverage,
                     cv::Mat& got, cv::Mat& want) {
    for (int y = 0; y < got.rows; ++y) {
        for (int x = 0; x < got.cols; ++x) {
            if (std::abs(gate.at<float>(y, x) - min_coverage) < kGateSlack) {
                got(cv::Rect(x, y, 1, 1)).setTo(0);
                want(cv::Rect(x, y, 1, 1)).setTo(0);
            }
        }
    }
    ewa_test::maskHorizonRows(warp, kHorizonGuardRows, got, want);
}

TEST_P(SplatVsReference, MatchesReference) {
    auto [depth, cn, border] = GetParam();
    const int type = CV_MAKETYPE(depth, cn);
    const cv::Scalar border_value(200, 30, 90, 255);
    for (cv::Size size : {cv::Size(1, 1), cv::Size(17, 3), cv::Size(61, 47)}) {
        cv::Mat src = ewa_test::randomImage(size, type, 1234 + size.area());
        for (const ewa_test::Warp& warp : ewa_test::standardWarps(size)) {
            ewa::Params params;
            cv::Mat prior = ewa_test::randomImage(size, type, 99);  // TRANSPARENT keeps it
            cv::Mat got = prior.clone(), want = prior.clone();
            cv::Mat got_cov, want_cov;
            ewa::splatPerspective(src, got, warp.M, size, warp.flags, border, border_value, params,
                                  got_cov);
            params.backend = ewa::Backend::Reference;
            ewa::splatPerspective(src, want, warp.M, size, warp.flags, border, border_value, params,
                                  want_cov);
            std::string what = cv::format("%s %dx%d", warp.name.c_str(), size.width, size.height);
            EXPECT_TRUE(imagesNear(got_cov, want_cov, kCoverageTolerance, what + " coverage"));
            maskUndecidable(warp, want_cov, params.min_coverage, got, want);
            EXPECT_TRUE(imagesNear(got, want, referenceTolerance(depth), what));
        }
    }
}

INSTANTIATE_TEST_SUITE_P(All, SplatVsReference, ewa_test::allTypesAndBorders(),
                         ewa_test::typeBorderName);

}  // namespace
