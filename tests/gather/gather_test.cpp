// The OpenCL gather against the C++ double-precision reference, over depth x channels x
// border mode x warp x size, with the pyramid on and off.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <tuple>
#include <vector>

#include "ewa/ewa.hpp"
#include "test_util.hpp"

namespace {

using ewa_test::imagesNear;

using ewa_test::referenceTolerance;

using Case = ewa_test::TypeBorderCase;

using GatherVsReference = ewa_test::DeviceTestWithParam<Case>;

TEST_P(GatherVsReference, MatchesReference) {
    auto [depth, cn, border] = GetParam();
    const int type = CV_MAKETYPE(depth, cn);
    const cv::Scalar border_value(200, 30, 90, 255);
    for (cv::Size size : {cv::Size(1, 1), cv::Size(17, 3), cv::Size(257, 129)}) {
        cv::Mat src = ewa_test::randomImage(size, type, 1234 + size.area());
        std::vector<ewa_test::Warp> warps = ewa_test::standardWarps(size);
        // An exact halving: the kernel's lanes sit two texels apart at one fraction of a
        // texel, as the identity's sit one apart (ewa_window_lanes2 and 1).
        warps.push_back(
            {"halve", cv::Matx33d(2, 0, 0.5, 0, 2, 0.5, 0, 0, 1), cv::WARP_INVERSE_MAP, false});
        // An exact doubling: the even lanes at one fraction of a texel, the odd ones at
        // another, each set one texel apart (ewa_window_lanes_split).
        warps.push_back({"double", cv::Matx33d(0.5, 0, -0.25, 0, 0.5, -0.25, 0, 0, 1),
                         cv::WARP_INVERSE_MAP, false});
        for (const ewa_test::Warp& warp : warps) {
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
                EXPECT_TRUE(imagesNear(got, want, referenceTolerance(depth),
                                       cv::format("%s %dx%d pyramid=%d", warp.name.c_str(),
                                                  size.width, size.height, pyramid)));
            }
        }
    }
}

INSTANTIATE_TEST_SUITE_P(All, GatherVsReference, ewa_test::allTypesAndBorders(),
                         ewa_test::typeBorderName);

}  // namespace
