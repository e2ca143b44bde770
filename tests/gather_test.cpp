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

// Pixels next to the horizon are the one place where float and double legitimately part:
// p2 there is a difference of nearly equal terms, so the float source position (and the
// pyramid level chosen from it) carries a relative error of ~1e-7 / p2. The comparison
// skips destination rows within kHorizonGuardRows of the horizon row; the tests of the
// horizon itself (finite output, border value beyond it) cover those rows.
constexpr int kHorizonGuardRows = 2;

// TRANSPARENT leaves a pixel alone when its source point lies outside the image's area; a
// float and a double position on that boundary may decide differently. Pixels whose
// (double) source point lies within kEdgeSlack texels of the boundary are not compared.
constexpr double kEdgeSlack = 1e-3;

// Zeroes, in both images, the pixels the comparison must skip (see above).
void maskUndecidable(const ewa_test::Warp& warp, cv::Size src_size, int border, cv::Mat& a,
                     cv::Mat& b) {
    if (warp.has_horizon) {
        int h = static_cast<int>(0.25 * a.rows);
        cv::Range guard(std::max(0, h - kHorizonGuardRows),
                        std::min(a.rows, h + kHorizonGuardRows + 1));
        a.rowRange(guard).setTo(0);
        b.rowRange(guard).setTo(0);
    }
    if (border != cv::BORDER_TRANSPARENT) return;
    cv::Matx33d N = warp.flags & cv::WARP_INVERSE_MAP ? warp.M : warp.M.inv();
    auto near = [](double u, double edge) { return std::abs(u - edge) < kEdgeSlack; };
    for (int y = 0; y < a.rows; ++y) {
        for (int x = 0; x < a.cols; ++x) {
            cv::Vec3d p = N * cv::Vec3d(x, y, 1);
            double u = p[0] / p[2], v = p[1] / p[2];
            if (near(u, -0.5) || near(v, -0.5) || near(u, src_size.width - 0.5) ||
                near(v, src_size.height - 0.5)) {
                a(cv::Rect(x, y, 1, 1)).setTo(0);
                b(cv::Rect(x, y, 1, 1)).setTo(0);
            }
        }
    }
}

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
                maskUndecidable(warp, size, border, got, want);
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
