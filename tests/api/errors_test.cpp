// Every bad input is refused with a cv::Exception that names the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "ewa/ewa.hpp"
#include "test_util.hpp"

namespace {

using ewa_test::expectRefused;

const cv::Matx33d kIdentity = cv::Matx33d::eye();
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

cv::Mat smallImage(int type = CV_8UC1) {
    cv::Mat img(8, 8, type);
    img.reshape(1).setTo(1);  // per element: also for more than 4 channels
    return img;
}

void warp(const cv::Mat& src, cv::InputArray M, cv::Size dsize = {}, const ewa::Params& p = {},
          int border = cv::BORDER_CONSTANT, cv::Scalar bv = {}) {
    cv::Mat dst;
    ewa::warpPerspective(src, dst, M, dsize, 0, border, bv, p);
}

TEST(GatherErrors, EmptySource) {
    expectRefused([] { warp(cv::Mat(), kIdentity); }, cv::Error::StsBadArg, "src is empty");
}

TEST(GatherErrors, MatrixShapeAndType) {
    expectRefused([] { warp(smallImage(), cv::Mat()); }, cv::Error::StsBadArg, "M is empty");
    expectRefused([] { warp(smallImage(), cv::Mat::eye(2, 3, CV_64F)); }, cv::Error::StsBadSize,
                  "M must be 3x3");
    expectRefused([] { warp(smallImage(), cv::Mat::eye(3, 3, CV_32S)); },
                  cv::Error::StsUnsupportedFormat, "CV_32F or CV_64F");
    expectRefused([] { warp(smallImage(), cv::Mat(3, 3, CV_64FC2, cv::Scalar(1))); },
                  cv::Error::StsBadSize, "single-channel");
}

TEST(GatherErrors, MatrixValues) {
    cv::Matx33d nan = kIdentity, inf = kIdentity;
    nan(0, 1) = kNaN;
    inf(2, 2) = kInf;
    expectRefused([&] { warp(smallImage(), nan); }, cv::Error::StsBadArg, "NaN or Inf");
    expectRefused([&] { warp(smallImage(), inf); }, cv::Error::StsBadArg, "NaN or Inf");
    expectRefused([] { warp(smallImage(), cv::Matx33d::zeros()); }, cv::Error::StsBadArg,
                  "singular");
    // Rank 2: maps the plane onto a line.
    expectRefused([] { warp(smallImage(), cv::Matx33d(1, 2, 3, 2, 4, 6, 0, 0, 1)); },
                  cv::Error::StsBadArg, "singular");
    // Nearly rank 2.
    expectRefused([] { warp(smallImage(), cv::Matx33d(1, 2, 3, 1, 2 + 1e-14, 3, 0, 0, 1)); },
                  cv::Error::StsBadArg, "singular");
}

TEST(GatherErrors, DestinationSize) {
    expectRefused([] { warp(smallImage(), kIdentity, cv::Size(-1, 5)); }, cv::Error::StsBadSize,
                  "must be positive");
    expectRefused([] { warp(smallImage(), kIdentity, cv::Size(ewa::kMaxSide + 1, 2)); },
                  cv::Error::StsBadSize, "above the limit");
    expectRefused([] { warp(smallImage(), kIdentity, cv::Size(30000, 30000)); },
                  cv::Error::StsBadSize, "above the limit");
    // The limit is one number everywhere: 32767 per side is accepted, 32768 refused.
    EXPECT_EQ(ewa::kMaxSide, 32767);
    EXPECT_NO_THROW(warp(smallImage(), kIdentity, cv::Size(ewa::kMaxSide, 1)));
    expectRefused([] { warp(smallImage(), kIdentity, cv::Size(1, 32768)); }, cv::Error::StsBadSize,
                  "32767 per side");
}

TEST(GatherErrors, DepthAndChannels) {
    expectRefused([] { warp(smallImage(CV_64FC1), kIdentity); }, cv::Error::StsUnsupportedFormat,
                  "depth");
    expectRefused([] { warp(smallImage(CV_8SC1), kIdentity); }, cv::Error::StsUnsupportedFormat,
                  "depth");
    expectRefused([] { warp(smallImage(CV_8UC(5)), kIdentity); }, cv::Error::StsUnsupportedFormat,
                  "5 channels");
    expectRefused([] { warp(smallImage(CV_8UC2), kIdentity); }, cv::Error::StsUnsupportedFormat,
                  "2 channels");
}

TEST(GatherErrors, Params) {
    auto with = [](auto set) {
        ewa::Params p;
        set(p);
        return p;
    };
    expectRefused([&] { warp(smallImage(), kIdentity, {}, with([](auto& p) { p.sigma_r = 0; })); },
                  cv::Error::StsOutOfRange, "sigma_r");
    expectRefused([&] { warp(smallImage(), kIdentity, {}, with([](auto& p) { p.sigma_h = -1; })); },
                  cv::Error::StsOutOfRange, "sigma_h");
    expectRefused(
        [&] { warp(smallImage(), kIdentity, {}, with([](auto& p) { p.sigma_h = kNaN; })); },
        cv::Error::StsOutOfRange, "sigma_h");
    expectRefused([&] { warp(smallImage(), kIdentity, {}, with([](auto& p) { p.cutoff = 0; })); },
                  cv::Error::StsOutOfRange, "cutoff");
    expectRefused(
        [&] { warp(smallImage(), kIdentity, {}, with([](auto& p) { p.cutoff = kInf; })); },
        cv::Error::StsOutOfRange, "cutoff");
    expectRefused(
        [&] { warp(smallImage(), kIdentity, {}, with([](auto& p) { p.max_anisotropy = 0.5; })); },
        cv::Error::StsOutOfRange, "max_anisotropy");
    // Upper bounds: past them the cost per pixel (r^2 A texels) would not be bounded.
    expectRefused([&] { warp(smallImage(), kIdentity, {}, with([](auto& p) { p.cutoff = 9; })); },
                  cv::Error::StsOutOfRange, "[0.5, 8]");
    expectRefused(
        [&] { warp(smallImage(), kIdentity, {}, with([](auto& p) { p.max_anisotropy = 65; })); },
        cv::Error::StsOutOfRange, "[1, 64]");
    expectRefused(
        [&] { warp(smallImage(), kIdentity, {}, with([](auto& p) { p.sigma_r = 1e4; })); },
        cv::Error::StsOutOfRange, "sigma_r");
    expectRefused(
        [&] { warp(smallImage(), kIdentity, {}, with([](auto& p) { p.sigma_h = 1e-4; })); },
        cv::Error::StsOutOfRange, "sigma_h");
}

TEST(GatherErrors, ExactFilterCostBounded) {
    // A ground plane whose horizon lies just above row 0 of a large output: the exact
    // filter's footprints there are enormous, so the call is refused up front (the pyramid
    // does the same warp at a bounded cost).
    cv::Mat src(64, 64, CV_8UC1, cv::Scalar(5));
    cv::Matx33d N(1e4, 0, -1e4 * 1000, 0, 0, 1e4 * 800, 0, 1, 0.5);
    ewa::Params exact;
    exact.pyramid = false;
    expectRefused(
        [&] {
            cv::Mat dst;
            ewa::warpPerspective(src, dst, N, cv::Size(2000, 1000), cv::WARP_INVERSE_MAP,
                                 cv::BORDER_WRAP, cv::Scalar(), exact);
        },
        cv::Error::StsOutOfRange, "exact filter");
    cv::Mat dst;  // the pyramid takes it
    ewa::warpPerspective(src, dst, N, cv::Size(2000, 1000), cv::WARP_INVERSE_MAP, cv::BORDER_WRAP);
    EXPECT_EQ(dst.size(), cv::Size(2000, 1000));
}

// A rotated ground plane seen close to its horizon, 160x160 from a 64x64 image, with the
// exact filter, under `border`.
void warpNearHorizonExactly(int border, const cv::Scalar& value, cv::Mat& dst) {
    cv::Mat src(64, 64, CV_8UC4, cv::Scalar(5, 6, 7, 255));
    cv::Matx33d N(-30.0701639, -25.7489614, 6098.85599, -10.9446446, 18.0296169, -8896.59013, 0,
                  -0.125, 1);
    ewa::Params exact;
    exact.pyramid = false;
    ewa::warpPerspective(src, dst, N, cv::Size(160, 160), cv::WARP_INVERSE_MAP, border, value,
                         exact);
}

TEST(GatherErrors, ExactFilterRefusedPastItsTimeBound) {
    // Under WRAP: about 8e9 texel visits, twice the limit, which the kernels would take 20-40 s
    // to do on two cores.
    expectRefused(
        [] {
            cv::Mat dst;
            warpNearHorizonExactly(cv::BORDER_WRAP, cv::Scalar(), dst);
        },
        cv::Error::StsOutOfRange, "10-20 s");
}

TEST(GatherErrors, ExactFilterCostLeavesOutFootprintsBeyondAConstantImage) {
    // The same view under CONSTANT: every footprint lies beyond the 64x64 image, where the
    // kernel gives the border value without visiting a texel, so the call is not refused.
    const cv::Scalar border(1, 2, 3, 4);
    cv::Mat dst;
    ASSERT_NO_THROW(warpNearHorizonExactly(cv::BORDER_CONSTANT, border, dst));
    EXPECT_EQ(cv::norm(dst, cv::Mat(dst.size(), dst.type(), border), cv::NORM_INF), 0);
}

TEST(GatherErrors, SourceRefusesBadImages) {
    expectRefused([] { ewa::Source s{cv::Mat()}; }, cv::Error::StsBadArg, "src is empty");
    expectRefused([] { ewa::Source s{smallImage(CV_64FC1)}; }, cv::Error::StsUnsupportedFormat,
                  "depth");
}

TEST(GatherErrors, BorderModeAndValue) {
    expectRefused([] { warp(smallImage(), kIdentity, {}, {}, cv::BORDER_ISOLATED); },
                  cv::Error::StsBadFlag, "borderMode");
    expectRefused([] { warp(smallImage(), kIdentity, {}, {}, 42); }, cv::Error::StsBadFlag,
                  "borderMode");
    expectRefused(
        [] { warp(smallImage(), kIdentity, {}, {}, cv::BORDER_CONSTANT, cv::Scalar(kNaN)); },
        cv::Error::StsBadArg, "borderValue");
    // A finite double beyond float's range would become -inf in a float dst.
    expectRefused(
        [] { warp(smallImage(), kIdentity, {}, {}, cv::BORDER_CONSTANT, cv::Scalar(1, -6e104)); },
        cv::Error::StsBadArg, "outside +-1e30");
}

TEST(GatherErrors, FloatSourcesMustBeFiniteAndBounded) {
    // One NaN or Inf texel would spread to every pixel whose ellipse holds it, and values near
    // FLT_MAX overflow the float sums: refused, naming the pixel, for the gather, the splat
    // and a prepared Source; a border value near FLT_MAX likewise.
    for (double bad : {kNaN, kInf, 3e38, -1e31}) {
        cv::Mat src(6, 5, CV_32FC3, cv::Scalar::all(0.5));
        src.at<cv::Vec3f>(4, 3)[2] = static_cast<float>(bad);
        cv::Mat dst;
        expectRefused([&] { ewa::warpPerspective(src, dst, kIdentity); }, cv::Error::StsBadArg,
                      "at pixel (3, 4)");
        expectRefused([&] { ewa::splatPerspective(src, dst, kIdentity); }, cv::Error::StsBadArg,
                      "must be finite and within");
        expectRefused([&] { ewa::Source s(src); }, cv::Error::StsBadArg, "at pixel (3, 4)");
    }
    cv::Mat ok(6, 5, CV_32FC1, cv::Scalar(9e29)), dst;
    EXPECT_NO_THROW(ewa::warpPerspective(ok, dst, kIdentity));
    EXPECT_TRUE(ewa_test::allFinite(dst));
    expectRefused(
        [&] {
            warp(smallImage(CV_32FC1), kIdentity, {}, {}, cv::BORDER_CONSTANT, cv::Scalar(3e38));
        },
        cv::Error::StsBadArg, "outside +-1e30");
}

TEST(GatherErrors, RemapMaps) {
    cv::Mat src = smallImage(), dst;
    cv::Mat fx(4, 4, CV_32FC1, cv::Scalar(1)), fy(4, 4, CV_32FC1, cv::Scalar(1));
    expectRefused([&] { ewa::remap(src, dst, cv::Mat(), cv::Mat(), cv::INTER_LINEAR); },
                  cv::Error::StsBadArg, "map1 is empty");
    expectRefused([&] { ewa::remap(src, dst, fx, cv::noArray(), cv::INTER_LINEAR); },
                  cv::Error::StsUnsupportedFormat, "CV_32FC2");
    expectRefused([&] { ewa::remap(src, dst, fx, cv::Mat(4, 4, CV_16SC1), cv::INTER_LINEAR); },
                  cv::Error::StsUnsupportedFormat, "two CV_32FC1");
    expectRefused([&] { ewa::remap(src, dst, fx, cv::Mat(5, 4, CV_32FC1), cv::INTER_LINEAR); },
                  cv::Error::StsUnmatchedSizes, "map2 is");
    expectRefused(
        [&] { ewa::remap(src, dst, cv::Mat(4, 4, CV_16SC2), cv::noArray(), cv::INTER_LINEAR); },
        cv::Error::StsUnsupportedFormat, "CV_32FC2");
    expectRefused([&] { ewa::remap(cv::Mat(), dst, fx, fy, cv::INTER_LINEAR); },
                  cv::Error::StsBadArg, "src is empty");
}

TEST(GatherErrors, RemapInterpolation) {
    // cv::remap's interpolation argument: LINEAR, CUBIC and AREA all mean the EWA filter (the
    // same bits); the others are refused, and a border mode in its place (the argument
    // order of cv::remap) is not read as one.
    cv::Mat src = smallImage(), linear, other;
    cv::Mat fx(4, 4, CV_32FC1, cv::Scalar(1.3)), fy(4, 4, CV_32FC1, cv::Scalar(2.2));
    ewa::remap(src, linear, fx, fy, cv::INTER_LINEAR);
    for (int interpolation : {cv::INTER_CUBIC, cv::INTER_AREA}) {
        ewa::remap(src, other, fx, fy, interpolation);
        EXPECT_TRUE(ewa_test::bitIdentical(linear, other)) << interpolation;
    }
    for (int bad : {static_cast<int>(cv::INTER_NEAREST), static_cast<int>(cv::INTER_LANCZOS4),
                    static_cast<int>(cv::INTER_NEAREST_EXACT), 42, -1}) {
        expectRefused([&] { ewa::remap(src, other, fx, fy, bad); }, cv::Error::StsBadFlag,
                      "interpolation");
    }
}

// The splat refuses everything the gather refuses, with the same messages.
void splatWarp(const cv::Mat& src, cv::InputArray M, cv::Size dsize = {}, const ewa::Params& p = {},
               int border = cv::BORDER_CONSTANT, cv::Scalar bv = {}) {
    cv::Mat dst;
    ewa::splatPerspective(src, dst, M, dsize, 0, border, bv, p);
}

TEST(SplatErrors, WhatTheGatherRefuses) {
    expectRefused([] { splatWarp(cv::Mat(), kIdentity); }, cv::Error::StsBadArg, "src is empty");
    expectRefused([] { splatWarp(smallImage(CV_8SC1), kIdentity); },
                  cv::Error::StsUnsupportedFormat, "depth");
    expectRefused([] { splatWarp(smallImage(CV_8UC2), kIdentity); },
                  cv::Error::StsUnsupportedFormat, "2 channels");
    expectRefused([] { splatWarp(smallImage(), cv::Mat()); }, cv::Error::StsBadArg, "M is empty");
    expectRefused([] { splatWarp(smallImage(), cv::Mat::eye(2, 3, CV_64F)); },
                  cv::Error::StsBadSize, "3x3");
    expectRefused([] { splatWarp(smallImage(), cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0, kNaN)); },
                  cv::Error::StsBadArg, "NaN");
    expectRefused([] { splatWarp(smallImage(), cv::Matx33d(1, 2, 3, 2, 4, 6, 0, 0, 1)); },
                  cv::Error::StsBadArg, "singular");
    expectRefused([] { splatWarp(smallImage(), kIdentity, cv::Size(-3, 4)); },
                  cv::Error::StsBadSize, "dsize");
    expectRefused([] { splatWarp(smallImage(), kIdentity, cv::Size(40000, 4)); },
                  cv::Error::StsBadSize, "above the limit");
    expectRefused([] { splatWarp(smallImage(), kIdentity, {}, {}, 42); }, cv::Error::StsBadFlag,
                  "borderMode");
    expectRefused(
        [] { splatWarp(smallImage(), kIdentity, {}, {}, cv::BORDER_CONSTANT, cv::Scalar(kInf)); },
        cv::Error::StsBadArg, "borderValue");
    ewa::Params p;
    p.sigma_r = 0;
    expectRefused([&] { splatWarp(smallImage(), kIdentity, {}, p); }, cv::Error::StsOutOfRange,
                  "sigma_r");
}

TEST(SplatErrors, SplatParams) {
    // 1e-170 rounds to 0 in float and would let pixels with no weight through (0 / 0).
    for (double bad : {0.0, -0.1, 1.5, kNaN, 1e-170}) {
        ewa::Params p;
        p.min_coverage = bad;
        expectRefused([&] { splatWarp(smallImage(), kIdentity, {}, p); }, cv::Error::StsOutOfRange,
                      "min_coverage");
    }
    for (double bad : {0.5, -1.0, kInf, kNaN}) {
        ewa::Params p;
        p.max_footprint = bad;
        expectRefused([&] { splatWarp(smallImage(), kIdentity, {}, p); }, cv::Error::StsOutOfRange,
                      "max_footprint");
    }
}

TEST(SplatErrors, ForwardMaps) {
    cv::Mat src = smallImage(), dst;
    cv::Mat mx(8, 8, CV_32FC1, cv::Scalar(1)), my(8, 8, CV_32FC1, cv::Scalar(2));
    expectRefused([&] { ewa::splat(src, dst, cv::Mat(), my); }, cv::Error::StsBadArg,
                  "map_x or map_y is empty");
    expectRefused([&] { ewa::splat(src, dst, mx, cv::Mat(8, 8, CV_64FC1)); },
                  cv::Error::StsUnsupportedFormat, "CV_32FC1");
    expectRefused([&] { ewa::splat(src, dst, cv::Mat(8, 8, CV_32FC2), my); },
                  cv::Error::StsUnsupportedFormat, "CV_32FC1");
    expectRefused([&] { ewa::splat(src, dst, mx, cv::Mat(8, 7, CV_32FC1, cv::Scalar(0))); },
                  cv::Error::StsUnmatchedSizes, "src's size");
    expectRefused([&] { ewa::splat(src, dst, cv::Mat(4, 4, CV_32FC1), cv::Mat(4, 4, CV_32FC1)); },
                  cv::Error::StsUnmatchedSizes, "src's size");
    cv::Mat nan(8, 8, CV_32FC1, cv::Scalar(kNaN));
    expectRefused([&] { ewa::splat(src, dst, nan, my); }, cv::Error::StsBadArg,
                  "no valid position");
    expectRefused([&] { ewa::splat(src, dst, mx, cv::Mat(8, 8, CV_32FC1, cv::Scalar(1e30))); },
                  cv::Error::StsBadArg, "no valid position");
    expectRefused([&] { ewa::splat(cv::Mat(), dst, mx, my); }, cv::Error::StsBadArg,
                  "src is empty");
    expectRefused([&] { ewa::splat(src, dst, mx, my, cv::Size(-1, 5)); }, cv::Error::StsBadSize,
                  "dsize");
}

TEST(SplatErrors, TooMuchWorkRefusedBeforeSumming) {
    // 1100x1100 samples, each magnified 50x (footprints ~110 pixels wide: 110 rows of 14
    // vector steps each), folded into a 256x256 destination: ~1.9e9 steps, past
    // kMaxSplatSteps.
    cv::Size size(1100, 1100);
    cv::Mat src(size, CV_8UC1, cv::Scalar(9)), dst;
    cv::Mat mx(size, CV_32FC1), my(size, CV_32FC1);
    for (int v = 0; v < size.height; ++v) {
        for (int u = 0; u < size.width; ++u) {
            mx.at<float>(v, u) = static_cast<float>(std::fmod(50.0 * u, 200.0) + 28);
            my.at<float>(v, u) = static_cast<float>(std::fmod(50.0 * v, 200.0) + 28);
        }
    }
    expectRefused([&] { ewa::splat(src, dst, mx, my, cv::Size(256, 256)); },
                  cv::Error::StsOutOfRange, "vector steps");
}

TEST(SplatErrors, TooManySamples) {
    cv::Mat big(8200, 8200, CV_8UC1, cv::Scalar(0));
    expectRefused([&] { splatWarp(big, kIdentity, cv::Size(16, 16)); }, cv::Error::StsBadSize,
                  "samples");
}

}  // namespace
