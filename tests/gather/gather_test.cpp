// The OpenCL gather against the C++ double-precision reference, over depth x channels x
// border mode x warp x size, with the pyramid on and off.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <tuple>

#include "ewa/ewa.hpp"
#include "test_util.hpp"

namespace {

using ewa_test::imagesNear;

// Tolerances, per depth, for OpenCL (float) vs the reference (double). The inputs are
// uniform noise, the worst case for position errors: the kernel's float N carries a relative
// error of ~6e-8, so a source position |u| ~ 1000 texels is off by up to ~1e-4 texel, and
// noise filtered at sigma ~0.7 has gradients up to ~150 per texel (of a 255 range):
// 0.015 of 255. Float accumulation adds ~1e-5 relative.
// 8U: 1 LSB (that error, plus float sums landing on the other side of a .5 boundary).
// 16U: 6 LSB (the same 0.015/255 of range, 4 LSB, plus rounding).
// 32F: 0.02 on [0, 255] data.
double tolerance(int depth) { return depth == CV_32F ? 0.02 : depth == CV_16U ? 6.0 : 1.0; }

using Case = ewa_test::TypeBorderCase;

class GatherVsReference : public ::testing::TestWithParam<Case> {
  protected:
    void SetUp() override { ewa_test::announceDevice(); }
};

TEST_P(GatherVsReference, MatchesReference) {
    auto [depth, cn, border] = GetParam();
    const int type = CV_MAKETYPE(depth, cn);
    const cv::Scalar border_value(200, 30, 90, 255);
    for (cv::Size size : {cv::Size(1, 1), cv::Size(17, 3), cv::Size(257, 129)}) {
        cv::Mat src = ewa_test::randomImage(size, type, 1234 + size.area());
        for (const ewa_test::Warp& warp : ewa_test::standardWarps(size)) {
            for (bool pyramid : {true, false}) {
                // The exact filter near a horizon is unbounded in cost; keep it to small sizes.
                if (!pyramid && warp.has_horizon && size.area() > 64) continue;
                ewa::Params params;
                params.pyramid = pyramid;
                cv::Mat prior = ewa_test::randomImage(size, type, 99);  // TRANSPARENT keeps it
                cv::Mat got = prior.clone(), want = prior.clone();
                ewa::warpPerspective(src, got, warp.M, size, warp.flags, border, border_value,
                                     params);
                params.backend = ewa::Backend::Reference;
                ewa::warpPerspective(src, want, warp.M, size, warp.flags, border, border_value,
                                     params);
                ewa_test::maskUndecidable(warp, size, border, got, want);
                EXPECT_TRUE(imagesNear(got, want, tolerance(depth),
                                       cv::format("%s %dx%d pyramid=%d", warp.name.c_str(),
                                                  size.width, size.height, pyramid)));
            }
        }
    }
}

INSTANTIATE_TEST_SUITE_P(All, GatherVsReference, ewa_test::allTypesAndBorders(),
                         ewa_test::typeBorderName);

}  // namespace
