// ewa::WarpPlan: apply() gives the one-shot call's bits for every kind of warp, border and
// filter, from several threads at once, recorded or not; its checks and its memory bound.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/core/ocl.hpp>
#include <thread>
#include <vector>

#include "ewa/ewa.hpp"
#include "test_util.hpp"

namespace {

using ewa_test::bitIdentical;
using ewa_test::expectRefused;

class WarpPlanTest : public ewa_test::DeviceTest {};

const cv::Matx33d kM(0.7, 0.15, 10, -0.1, 0.8, 6, 0.0008, 0.0004, 1);
const int kBorders[] = {cv::BORDER_CONSTANT,    cv::BORDER_REPLICATE, cv::BORDER_REFLECT,
                        cv::BORDER_REFLECT_101, cv::BORDER_WRAP,      cv::BORDER_TRANSPARENT};

// A destination TRANSPARENT leaves partly as it was.
cv::Mat startingDst(int type) { return cv::Mat(cv::Size(100, 80), type, cv::Scalar::all(77)); }

TEST_F(WarpPlanTest, PerspectiveEqualsTheOneShotCallForEveryBorderAndFilter) {
    cv::Mat img = ewa_test::randomImage(cv::Size(120, 90), CV_8UC3, 1);
    for (ewa::Filter filter :
         {ewa::Filter::Gaussian, ewa::Filter::Robidoux, ewa::Filter::Lanczos}) {
        ewa::Params params;
        params.filter = filter;
        for (int border : kBorders) {
            SCOPED_TRACE(cv::format("filter %d, border %d", static_cast<int>(filter), border));
            ewa::WarpPlan plan =
                ewa::WarpPlan::perspective(img.size(), img.type(), kM, cv::Size(100, 80), 0, border,
                                           cv::Scalar(9, 200), params);
            cv::Mat want = startingDst(img.type()), got = want.clone();
            ewa::warpPerspective(img, want, kM, cv::Size(100, 80), 0, border, cv::Scalar(9, 200),
                                 params);
            plan.apply(img, got);
            EXPECT_TRUE(bitIdentical(got, want));
            // And again: nothing in the plan is used up by an apply.
            cv::Mat again = startingDst(img.type());
            plan.apply(img, again);
            EXPECT_TRUE(bitIdentical(again, want));
        }
    }
}

// A plan records its gather's filter calls over its second and third applies and replays
// them from the fourth on (a homography, the Gaussian on the pyramid, not TRANSPARENT): every
// apply gives the one-shot call's bits, for every border, and one, three and four channels of
// each depth, on warps that take every path of the set-up (the standard warps: windows, tall
// windows, lines, the sky beyond a horizon and the pixels next to it, levels past the top),
// and the record shows in memoryBytes() once made, where the geometry allows one. (Each
// border and type is a program of its own, and its record another: six, not the whole
// matrix, keep the test's first run short.)
TEST_F(WarpPlanTest, RecordedPlansGiveTheOneShotCallsBitsOnEveryApply) {
    const cv::Size size(96, 72);
    const std::pair<int, int> cases[] = {
        {cv::BORDER_CONSTANT, CV_8UC3}, {cv::BORDER_REPLICATE, CV_8UC1},
        {cv::BORDER_REFLECT, CV_16UC4}, {cv::BORDER_REFLECT_101, CV_32FC3},
        {cv::BORDER_WRAP, CV_8UC4},     {cv::BORDER_TRANSPARENT, CV_8UC3}};
    for (const ewa_test::Warp& warp : ewa_test::standardWarps(size)) {
        for (const auto& [border, type] : cases) {
            cv::Mat img = ewa_test::randomImage(size, type, 11);
            {
                SCOPED_TRACE(cv::format("%s, %s, border %d", warp.name.c_str(),
                                        cv::typeToString(type).c_str(), border));
                ewa::WarpPlan plan = ewa::WarpPlan::perspective(
                    img.size(), img.type(), warp.M, size, warp.flags, border, cv::Scalar(9, 200));
                cv::Mat want = cv::Mat(size, type, cv::Scalar::all(77));
                ewa::warpPerspective(img, want, warp.M, size, warp.flags, border,
                                     cv::Scalar(9, 200));
                const size_t before = plan.memoryBytes();
                for (int apply = 1; apply <= 5; ++apply) {
                    cv::Mat got(size, type, cv::Scalar::all(77));
                    plan.apply(img, got);
                    EXPECT_TRUE(bitIdentical(got, want)) << "apply " << apply;
                }
                // The record, where one is made: not for TRANSPARENT, nor for an affine warp
                // (one ellipse for every pixel, planned on the host).
                const bool affine = warp.M(2, 0) == 0 && warp.M(2, 1) == 0;
                if (border == cv::BORDER_TRANSPARENT || affine) {
                    EXPECT_EQ(plan.memoryBytes(), before);
                } else {
                    EXPECT_GT(plan.memoryBytes(), before);
                }
            }
        }
    }
}

// Another image through a recorded plan: the replay reads only the geometry from its record.
TEST_F(WarpPlanTest, RecordedPlanWarpsOtherImagesAsTheOneShotCall) {
    const cv::Size size(120, 90);
    const ewa_test::Warp plane = ewa_test::standardWarps(size).back();
    ewa::WarpPlan plan = ewa::WarpPlan::perspective(size, CV_8UC3, plane.M, size, plane.flags,
                                                    cv::BORDER_REFLECT_101);
    for (uint64_t seed = 1; seed <= 6; ++seed) {
        cv::Mat img = ewa_test::randomImage(size, CV_8UC3, seed), want, got;
        ewa::warpPerspective(img, want, plane.M, size, plane.flags, cv::BORDER_REFLECT_101);
        plan.apply(img, got);
        EXPECT_TRUE(bitIdentical(got, want)) << seed;
    }
}

TEST_F(WarpPlanTest, PerspectiveEqualsTheOneShotCallForOtherParams) {
    cv::Mat img = ewa_test::randomImage(cv::Size(90, 70), CV_16UC4, 2);
    std::vector<ewa::Params> cases(4);
    cases[0].pyramid = false;
    cases[1].linear_light = true;
    cases[2].alpha = ewa::Alpha::Premultiplied;
    cases[3].backend = ewa::Backend::Reference;
    for (const ewa::Params& params : cases) {
        cv::Mat want, got;
        ewa::warpPerspective(img, want, kM.inv(), cv::Size(60, 50), cv::WARP_INVERSE_MAP,
                             cv::BORDER_REFLECT, cv::Scalar(), params);
        ewa::WarpPlan::perspective(img.size(), img.type(), kM.inv(), cv::Size(60, 50),
                                   cv::WARP_INVERSE_MAP, cv::BORDER_REFLECT, cv::Scalar(), params)
            .apply(img, got);
        EXPECT_TRUE(bitIdentical(got, want));
    }
}

TEST_F(WarpPlanTest, RemapEqualsTheOneShotCallAndKeepsItsMap) {
    cv::Mat img = ewa_test::randomImage(cv::Size(64, 48), CV_32FC1, 3);
    cv::Mat mx(40, 50, CV_32FC1), my(40, 50, CV_32FC1);
    for (int y = 0; y < mx.rows; ++y) {
        for (int x = 0; x < mx.cols; ++x) {
            mx.at<float>(y, x) = 1.2f * x + 3 * std::sin(y * 0.2f);
            my.at<float>(y, x) = 1.1f * y + 0.01f * x * y;
        }
    }
    cv::Mat packed;
    cv::merge(std::vector<cv::Mat>{mx, my}, packed);
    for (int border : {cv::BORDER_CONSTANT, cv::BORDER_WRAP}) {
        cv::Mat want, got_pair, got_packed;
        ewa::remap(img, want, mx, my, cv::INTER_LINEAR, border, cv::Scalar(0.5));
        ewa::WarpPlan pair = ewa::WarpPlan::remap(img.size(), img.type(), mx, my, cv::INTER_LINEAR,
                                                  border, cv::Scalar(0.5));
        ewa::WarpPlan one = ewa::WarpPlan::remap(img.size(), img.type(), packed, cv::noArray(),
                                                 cv::INTER_AREA, border, cv::Scalar(0.5));
        pair.apply(img, got_pair);
        one.apply(img, got_packed);
        EXPECT_TRUE(bitIdentical(got_pair, want));
        EXPECT_TRUE(bitIdentical(got_packed, want));
        EXPECT_EQ(pair.dstSize(), mx.size());
        // The packed map lives on the device with the plan.
        EXPECT_GE(pair.memoryBytes(), packed.total() * packed.elemSize());
    }
}

TEST_F(WarpPlanTest, SplatPerspectiveEqualsTheOneShotCallForEveryBorder) {
    cv::Mat img = ewa_test::randomImage(cv::Size(80, 60), CV_8UC4, 4);
    for (int border : kBorders) {
        SCOPED_TRACE(cv::format("border %d", border));
        ewa::WarpPlan plan = ewa::WarpPlan::splatPerspective(
            img.size(), img.type(), kM, cv::Size(100, 80), 0, border, cv::Scalar(1, 2, 3));
        EXPECT_TRUE(plan.isSplat());
        EXPECT_GT(plan.memoryBytes(), 0u);
        cv::Mat want = startingDst(img.type()), got = want.clone(), want_cov, got_cov;
        ewa::splatPerspective(img, want, kM, cv::Size(100, 80), 0, border, cv::Scalar(1, 2, 3), {},
                              want_cov);
        plan.apply(img, got, got_cov);
        EXPECT_TRUE(bitIdentical(got, want));
        EXPECT_TRUE(bitIdentical(got_cov, want_cov));
        // A second image through the same geometry.
        cv::Mat other = ewa_test::randomImage(img.size(), img.type(), 5), want2, got2;
        ewa::splatPerspective(other, want2, kM, cv::Size(100, 80), 0, border, cv::Scalar(1, 2, 3));
        plan.apply(other, got2);
        if (border != cv::BORDER_TRANSPARENT) EXPECT_TRUE(bitIdentical(got2, want2));
    }
}

TEST_F(WarpPlanTest, SplatMapEqualsTheOneShotCall) {
    cv::Mat img = ewa_test::randomImage(cv::Size(50, 40), CV_32FC3, 6);
    cv::Mat mx(img.size(), CV_32FC1), my(img.size(), CV_32FC1);
    for (int y = 0; y < img.rows; ++y) {
        for (int x = 0; x < img.cols; ++x) {
            mx.at<float>(y, x) = 0.8f * x + 3 + std::sin(y * 0.25f);
            my.at<float>(y, x) = 0.7f * y + 2;
        }
    }
    mx.at<float>(5, 5) = NAN;
    for (ewa::Backend backend : {ewa::Backend::OpenCL, ewa::Backend::Reference}) {
        ewa::Params params;
        params.backend = backend;
        cv::Mat want, got, want_cov, got_cov;
        ewa::splat(img, want, mx, my, cv::Size(45, 32), cv::Scalar(0.25), params, want_cov);
        ewa::WarpPlan::splat(img.size(), img.type(), mx, my, cv::Size(45, 32), cv::Scalar(0.25),
                             params)
            .apply(img, got, got_cov);
        EXPECT_TRUE(bitIdentical(got, want));
        EXPECT_TRUE(bitIdentical(got_cov, want_cov));
    }
}

TEST_F(WarpPlanTest, AppliesFromSeveralThreadsAtOnce) {
    cv::Mat img = ewa_test::randomImage(cv::Size(160, 120), CV_8UC4, 7);
    ewa::WarpPlan gather = ewa::WarpPlan::perspective(img.size(), img.type(), kM,
                                                      cv::Size(150, 100), 0, cv::BORDER_WRAP);
    ewa::WarpPlan splat =
        ewa::WarpPlan::splatPerspective(img.size(), img.type(), kM, cv::Size(150, 100));
    cv::Mat want_gather, want_splat;
    ewa::warpPerspective(img, want_gather, kM, cv::Size(150, 100), 0, cv::BORDER_WRAP);
    splat.apply(img, want_splat);
    constexpr int kThreads = 4, kRounds = 4;  // the record made while other applies run
    std::vector<cv::Mat> got(kThreads * kRounds * 2);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
        threads.emplace_back([&, t] {
            for (int r = 0; r < kRounds; ++r) {
                gather.apply(img, got[(t * kRounds + r) * 2]);
                splat.apply(img, got[(t * kRounds + r) * 2 + 1]);
            }
        });
    }
    for (std::thread& th : threads) th.join();
    for (size_t i = 0; i < got.size(); ++i) {
        EXPECT_TRUE(bitIdentical(got[i], i % 2 ? want_splat : want_gather)) << i;
    }
}

TEST_F(WarpPlanTest, UMatApplyEqualsTheOneShotUMatCall) {
    setenv("OPENCV_OPENCL_DEVICE", ":CPU:", 0);
    ASSERT_TRUE(cv::ocl::useOpenCL()) << "OpenCV's OpenCL is off on this machine";
    cv::Mat img = ewa_test::randomImage(cv::Size(120, 90), CV_8UC4, 8);
    cv::UMat src = img.getUMat(cv::ACCESS_READ).clone(), want, got;
    ewa::warpPerspective(src, want, kM, cv::Size(100, 80), 0, cv::BORDER_REFLECT_101);
    ewa::WarpPlan::perspective(img.size(), img.type(), kM, cv::Size(100, 80), 0,
                               cv::BORDER_REFLECT_101)
        .apply(src, got);
    EXPECT_TRUE(bitIdentical(got.getMat(cv::ACCESS_READ), want.getMat(cv::ACCESS_READ)));
}

TEST_F(WarpPlanTest, RefusesWhatTheOneShotCallRefusesWhenBuilt) {
    const cv::Size size(64, 48);
    expectRefused([&] { ewa::WarpPlan::perspective(size, CV_8UC3, cv::Matx33d::zeros()); },
                  cv::Error::StsBadArg, "singular");
    expectRefused([&] { ewa::WarpPlan::perspective(size, CV_64FC3, kM); },
                  cv::Error::StsUnsupportedFormat, "src depth");
    expectRefused([&] { ewa::WarpPlan::perspective(cv::Size(), CV_8UC3, kM); },
                  cv::Error::StsBadArg, "src is empty");
    expectRefused([&] { ewa::WarpPlan::perspective(cv::Size(-4, -3), CV_8UC3, kM); },
                  cv::Error::StsBadArg, "src is empty (-4x-3)");
    // Sides whose product is beyond int: refused by size, computed without overflow.
    expectRefused([&] { ewa::WarpPlan::perspective(cv::Size(100000, 100000), CV_8UC3, kM); },
                  cv::Error::StsBadSize, "too large");
    expectRefused(
        [&] {
            ewa::WarpPlan::perspective(size, CV_8UC3, kM, cv::Size(), 0, cv::BORDER_CONSTANT,
                                       cv::Scalar(), [] {
                                           ewa::Params p;
                                           p.sigma_h = -1;
                                           return p;
                                       }());
        },
        cv::Error::StsOutOfRange, "sigma_h");
    cv::Mat map(10, 10, CV_32FC1, cv::Scalar(1));
    expectRefused([&] { ewa::WarpPlan::remap(size, CV_8UC3, map, map, cv::INTER_NEAREST); },
                  cv::Error::StsBadFlag, "interpolation 0");
    ewa::Params table;
    table.filter = ewa::Filter::Robidoux;
    expectRefused(
        [&] {
            ewa::WarpPlan::splatPerspective(size, CV_8UC3, kM, cv::Size(), 0, cv::BORDER_CONSTANT,
                                            cv::Scalar(), table);
        },
        cv::Error::StsBadArg, "Gaussian");
}

TEST_F(WarpPlanTest, ApplyRefusesAnImageOfAnotherSizeOrType) {
    ewa::WarpPlan plan = ewa::WarpPlan::perspective(cv::Size(64, 48), CV_8UC3, kM);
    EXPECT_EQ(plan.srcSize(), cv::Size(64, 48));
    EXPECT_EQ(plan.srcType(), CV_8UC3);
    EXPECT_EQ(plan.dstSize(), cv::Size(64, 48));
    EXPECT_FALSE(plan.isSplat());
    cv::Mat dst;
    expectRefused([&] { plan.apply(cv::Mat(48, 65, CV_8UC3), dst); }, cv::Error::StsBadArg,
                  "src is 65x48 CV_8UC3; the plan is for 64x48 CV_8UC3");
    expectRefused([&] { plan.apply(cv::Mat(48, 64, CV_8UC4), dst); }, cv::Error::StsBadArg, "8UC4");
    expectRefused([&] { plan.apply(cv::Mat(), dst); }, cv::Error::StsBadArg, "src is 0x0");
    cv::Mat cov;
    expectRefused([&] { plan.apply(cv::Mat(48, 64, CV_8UC3, cv::Scalar(1)), dst, cov); },
                  cv::Error::StsBadArg, "coverage is for splat plans");
}

TEST_F(WarpPlanTest, SplatPlanRunsInBandsAsTheOneShotCallDoes) {
    // Footprints ~30 pixels wide on a 960x960 destination: 4 MiB holds the source and its
    // footprints but not the whole destination's rows with their scratch planes, so both the
    // one-shot call and the plan's apply run in launches of fewer rows, with the same bits.
    cv::Mat img = ewa_test::randomImage(cv::Size(32, 32), CV_8UC4, 9);
    ewa::Params params;
    params.device_memory_budget = 4 << 20;
    const cv::Matx33d magnify(30, 0, 0, 0, 30, 0, 0, 0, 1);
    cv::Mat dst, planned;
    ewa::splatPerspective(img, dst, magnify, cv::Size(960, 960), 0, cv::BORDER_CONSTANT,
                          cv::Scalar(), params);
    EXPECT_GT(ewa::lastCallTimings().bands, 1);
    ewa::WarpPlan plan =
        ewa::WarpPlan::splatPerspective(img.size(), img.type(), magnify, cv::Size(960, 960), 0,
                                        cv::BORDER_CONSTANT, cv::Scalar(), params);
    plan.apply(img, planned);
    EXPECT_GT(ewa::lastCallTimings().bands, 1);
    EXPECT_TRUE(ewa_test::bitIdentical(planned, dst));
    // A budget below the footprints themselves refuses the plan, naming them.
    params.device_memory_budget = 64 << 10;
    expectRefused(
        [&] {
            ewa::WarpPlan::splatPerspective(img.size(), img.type(), magnify, cv::Size(960, 960), 0,
                                            cv::BORDER_CONSTANT, cv::Scalar(), params);
        },
        cv::Error::StsNoMem, "device memory");
}

}  // namespace
