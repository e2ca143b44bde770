// Properties the splat must have whatever the implementation (DESIGN.md 4): the same bits
// every run, gather == splat for affine maps, a flat field stays flat, coverage ~1 inside and
// ~0.5 on the edge, no holes under magnification, no aliasing under minification, samples
// behind the camera skipped, forward maps equal to the homography's.
#include <gtest/gtest.h>

#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "ewa/ewa.hpp"
#include "scenes.hpp"
#include "test_util.hpp"

namespace {

using ewa_test::bitIdentical;

using ewa_test::imagesNear;

// Coverage ripple: footprints are Gaussians cut and shifted to zero at the cut-off, whose sum
// over the sample lattice is 1 only on average: with sigma_r 0.55 and cutoff 2 it ranges over
// 0.92..1.08 under magnification (0.97..1.04 at unit scale); measured, and computed directly.
constexpr double kCoverageRipple = 0.085;

using SplatProperties = ewa_test::DeviceTest;

// The forward maps of homography M (source -> destination) over the source's size.
void forwardMaps(const cv::Matx33d& M, cv::Size src_size, cv::Mat& map_x, cv::Mat& map_y) {
    map_x.create(src_size, CV_32FC1);
    map_y.create(src_size, CV_32FC1);
    for (int v = 0; v < src_size.height; ++v) {
        for (int u = 0; u < src_size.width; ++u) {
            cv::Vec3d p = M * cv::Vec3d(u, v, 1);
            map_x.at<float>(v, u) = static_cast<float>(p[0] / p[2]);
            map_y.at<float>(v, u) = static_cast<float>(p[1] / p[2]);
        }
    }
}

cv::Matx33d scaleAbout(double s, cv::Point2d centre) {
    return cv::Matx33d(s, 0, centre.x * (1 - s), 0, s, centre.y * (1 - s), 0, 0, 1);
}

TEST_F(SplatProperties, BitIdenticalFromRunToRun) {
    // Many footprints overlap each pixel, summed in sample order by the band that holds it:
    // any race or order dependence would change low bits of the float sums.
    cv::Size size(300, 200);
    cv::Mat src = ewa_test::randomImage(size, CV_32FC4, 7);
    for (const auto& warp : ewa_test::standardWarps(size)) {
        cv::Mat first, first_cov;
        ewa::splatPerspective(src, first, warp.M, size, warp.flags, cv::BORDER_REFLECT,
                              cv::Scalar(), {}, first_cov);
        for (int run = 0; run < 3; ++run) {
            cv::Mat again, again_cov;
            ewa::splatPerspective(src, again, warp.M, size, warp.flags, cv::BORDER_REFLECT,
                                  cv::Scalar(), {}, again_cov);
            EXPECT_TRUE(bitIdentical(first, again)) << warp.name << " run " << run;
            EXPECT_TRUE(bitIdentical(first_cov, again_cov)) << warp.name << " coverage";
        }
    }
}

TEST_F(SplatProperties, AffineSplatEqualsExactGather) {
    // DESIGN.md 4: for an affine map the splat's destination-space weights equal the gather's
    // source-space ones (V_src = J^-1 V_k J^-T), and the border ring stands in for the
    // gather's out-of-image texels. Compared where the coverage is >= 0.5 (TRANSPARENT:
    // where both wrote). Tolerance 0.02 on [0, 255] float noise: the two sum the same
    // weights in float, in different orders and from differently rounded positions.
    cv::Size size(90, 70);
    cv::Mat src = ewa_test::randomImage(size, CV_32FC3, 11);
    cv::Point2d c(44.5, 34.5);
    double co = std::cos(0.4), si = std::sin(0.4);
    const std::pair<const char*, cv::Matx33d> warps[] = {
        {"identity", cv::Matx33d::eye()},
        {"shrink0.5", scaleAbout(0.5, c)},
        {"magnify2.5", scaleAbout(2.5, c)},
        {"rotate", cv::Matx33d(co, -si, c.x - co * c.x + si * c.y, si, co,
                               c.y - si * c.x - co * c.y, 0, 0, 1)},
        {"shear", cv::Matx33d(1, 0.8, -25, 0.1, 0.6, 12, 0, 0, 1)},
        {"mirror", cv::Matx33d(-1.3, 0, 110, 0, 0.9, 5, 0, 0, 1)},
    };
    ewa::Params exact;
    exact.pyramid = false;
    for (int border : {cv::BORDER_CONSTANT, cv::BORDER_REPLICATE, cv::BORDER_WRAP,
                       cv::BORDER_REFLECT_101, cv::BORDER_TRANSPARENT}) {
        for (const auto& [name, M] : warps) {
            const cv::Scalar bval(40, 200, 90);
            cv::Mat gathered(size, CV_32FC3, cv::Scalar::all(-1)), splatted = gathered.clone();
            cv::Mat coverage;
            ewa::warpPerspective(src, gathered, M, size, 0, border, bval, exact);
            ewa::splatPerspective(src, splatted, M, size, 0, border, bval, {}, coverage);
            cv::Mat skip = coverage < 0.5;
            if (border == cv::BORDER_TRANSPARENT) {
                std::vector<cv::Mat> g, s;
                cv::split(gathered, g);
                cv::split(splatted, s);
                skip |= (g[0] == -1) | (s[0] == -1);
            }
            gathered.setTo(0, skip);
            splatted.setTo(0, skip);
            EXPECT_LT(cv::countNonZero(skip), size.area() * 0.9) << name << ": nothing compared";
            EXPECT_TRUE(
                imagesNear(splatted, gathered, 0.02, cv::format("%s border %d", name, border)));
        }
    }
}

TEST_F(SplatProperties, FlatFieldStaysFlatWhereCovered) {
    // A constant image splatted by any warp is that constant wherever coverage >=
    // min_coverage: normalisation removes the ripple of overlapping footprints (seed eq. 6).
    // Tolerance 1e-4 relative (float weighted mean of equal values).
    cv::Size size(120, 90);
    cv::Mat src(size, CV_32FC1, cv::Scalar(0.37));
    std::vector<ewa_test::Warp> warps = ewa_test::standardWarps(size);
    warps.push_back({"magnify4", scaleAbout(4, cv::Point2d(60, 45)), 0, false});
    warps.push_back({"shrink0.1", scaleAbout(0.1, cv::Point2d(60, 45)), 0, false});
    for (int border : {cv::BORDER_REPLICATE, cv::BORDER_WRAP, cv::BORDER_TRANSPARENT}) {
        for (const auto& warp : warps) {
            ewa::Params params;
            cv::Mat dst(size, CV_32FC1, cv::Scalar(0.37)), coverage;
            ewa::splatPerspective(src, dst, warp.M, size, warp.flags, border, cv::Scalar(0.37),
                                  params, coverage);
            cv::Mat covered = coverage >= params.min_coverage;
            cv::Mat want(size, CV_32FC1, cv::Scalar(0.37));
            dst.setTo(0, ~covered);
            want.setTo(0, ~covered);
            EXPECT_GT(cv::countNonZero(covered), 0) << warp.name;
            EXPECT_TRUE(imagesNear(dst, want, 0.37e-4, warp.name));
            double lo, hi;
            cv::minMaxLoc(coverage, &lo, &hi);
            EXPECT_GE(lo, 0.0) << warp.name;
            // The coverage is a sum of cut Gaussians: within kCoverageRipple of 1 for affine
            // maps; under strong perspective J varies across a footprint and it strays further
            // (up to 1.4 on the horizon warp), which the normalisation of dst removes.
            if (!warp.has_horizon) EXPECT_LE(hi, 1 + kCoverageRipple) << warp.name;
        }
    }
}

TEST_F(SplatProperties, CoverageIsOneInsideAndHalfOnTheEdge) {
    // Magnified 4x with the source's left and top edges (u = -0.5, v = -0.5) landing on pixel
    // centres x = 10, y = 10: coverage ~0.5 there (half of every footprint across the edge
    // line falls outside), ~1 well inside, 0 far outside; no holes between the samples.
    cv::Size src_size(20, 15), dsize(100, 80);
    cv::Mat src = ewa_test::randomImage(src_size, CV_8UC1, 3);
    cv::Matx33d M(4, 0, 12, 0, 4, 12, 0, 0, 1);  // u = -0.5 -> x = 10
    for (int border : {cv::BORDER_CONSTANT, cv::BORDER_TRANSPARENT}) {
        cv::Mat dst, coverage;
        ewa::splatPerspective(src, dst, M, dsize, 0, border, cv::Scalar(), {}, coverage);
        // Inside: pixel centres >= 2 source texels from every edge.
        cv::Rect inside(20, 20, 4 * src_size.width - 20, 4 * src_size.height - 20);
        double lo, hi;
        cv::minMaxLoc(coverage(inside), &lo, &hi);
        EXPECT_GT(lo, 1 - kCoverageRipple) << "a hole inside";
        EXPECT_LT(hi, 1 + kCoverageRipple);
        // The edge: the ripple's share of half a footprint.
        for (int y = 20; y < 60; y += 7) EXPECT_NEAR(coverage.at<float>(y, 10), 0.5, 0.05);
        for (int x = 20; x < 80; x += 7) EXPECT_NEAR(coverage.at<float>(10, x), 0.5, 0.05);
        EXPECT_EQ(coverage.at<float>(2, 2), 0.f);
        EXPECT_EQ(coverage.at<float>(40, 2), 0.f);
    }
}

TEST_F(SplatProperties, MinificationDoesNotAlias) {
    // A 1-texel black/white checkerboard shrunk 10x: the Gaussian prefilter H in the
    // destination averages ~100 samples per pixel to the mean grey. Point-sampled bilinear
    // warping (cv::warpPerspective, checked to fail the same test) keeps full-contrast moire.
    cv::Mat board(400, 400, CV_8UC1);
    for (int y = 0; y < board.rows; ++y) {
        for (int x = 0; x < board.cols; ++x) board.at<uchar>(y, x) = (x + y) % 2 ? 255 : 0;
    }
    cv::Matx33d M(0.1, 0.013, 0.5, -0.011, 0.1, 4, 0, 0, 1);
    cv::Size dsize(50, 50);
    cv::Mat dst, coverage, bilinear;
    ewa::splatPerspective(board, dst, M, dsize, 0, cv::BORDER_REFLECT, cv::Scalar(), {}, coverage);
    cv::warpPerspective(board, bilinear, M, dsize, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    cv::Rect inside(5, 8, 35, 30);
    cv::Scalar mean, stddev;
    cv::meanStdDev(dst(inside), mean, stddev);
    EXPECT_NEAR(mean[0], 127.5, 2.0);
    EXPECT_LT(stddev[0], 2.0);
    cv::meanStdDev(bilinear(inside), mean, stddev);
    EXPECT_GT(stddev[0], 20.0) << "the test scene does not alias under point sampling";
}

TEST_F(SplatProperties, TransparentLeavesUncoveredPixelsAlone) {
    cv::Size size(64, 48);
    cv::Mat src = ewa_test::randomImage(size, CV_8UC4, 5);
    cv::Mat prior = ewa_test::randomImage(size, CV_8UC4, 6);
    cv::Mat dst = prior.clone(), coverage;
    cv::Matx33d M = scaleAbout(0.5, cv::Point2d(20, 20));
    ewa::splatPerspective(src, dst, M, size, 0, cv::BORDER_TRANSPARENT, cv::Scalar(), {}, coverage);
    cv::Mat uncovered = coverage < 0.5;
    ASSERT_GT(cv::countNonZero(uncovered), size.area() / 2);
    cv::Mat a = dst.clone(), b = prior.clone();
    a.setTo(0, ~uncovered);
    b.setTo(0, ~uncovered);
    EXPECT_TRUE(bitIdentical(a, b));
    EXPECT_FALSE(bitIdentical(dst, prior));
}

TEST_F(SplatProperties, SamplesBehindTheCameraAreSkipped) {
    // M's line w = 0 crosses the source at u = 40: samples with u > 40 are behind the
    // camera. Changing them must change nothing, and the output stays finite.
    cv::Size size(80, 60);
    cv::Matx33d M(1, 0, 0, 0, 1, 0, -1.0 / 40, 0, 1);
    cv::Mat src = ewa_test::randomImage(size, CV_32FC1, 8), other = src.clone();
    other.colRange(41, 80).setTo(1e6);
    cv::Mat a, b, cov_a, cov_b;
    ewa::splatPerspective(src, a, M, size, 0, cv::BORDER_CONSTANT, cv::Scalar(), {}, cov_a);
    ewa::splatPerspective(other, b, M, size, 0, cv::BORDER_CONSTANT, cv::Scalar(), {}, cov_b);
    EXPECT_TRUE(ewa_test::allFinite(a));
    EXPECT_TRUE(ewa_test::allFinite(cov_a));
    EXPECT_TRUE(bitIdentical(a, b));
    EXPECT_GT(cv::countNonZero(cov_a > 0.5), 100);
}

TEST_F(SplatProperties, TheVisibleSideIsWhereTheDestinationSeesTheSource) {
    // A view of a road from above (the destination's corners on a trapezoid in the lower
    // part of a 320x180 camera image, below its horizon at row 94.4, the image's centre above
    // it): the samples splatted are the road's, the ones beyond the horizon are skipped, so
    // the flat source fills the view with its value, for M and -M.
    const std::vector<cv::Point2f> dst_pts = {{0, 0}, {200, 0}, {200, 200}, {0, 200}};
    const std::vector<cv::Point2f> src_pts = {{140, 105}, {180, 105}, {320, 179}, {0, 179}};
    const cv::Matx33d M = cv::getPerspectiveTransform(src_pts, dst_pts);  // source -> dst
    const cv::Size size(200, 200);
    const cv::Mat src(180, 320, CV_32FC1, cv::Scalar(0.75));
    for (double k : {1.0, -1.0}) {
        cv::Mat dst, coverage;
        ewa::splatPerspective(src, dst, M * k, size, 0, cv::BORDER_CONSTANT, cv::Scalar(), {},
                              coverage);
        const cv::Rect inner(4, 4, 192, 192);
        EXPECT_EQ(cv::countNonZero(coverage(inner) > 0.5), inner.area()) << "M times " << k;
        double lo, hi;
        cv::minMaxLoc(dst(inner), &lo, &hi);
        EXPECT_NEAR(lo, 0.75, 1e-5) << "M times " << k;
        EXPECT_NEAR(hi, 0.75, 1e-5) << "M times " << k;
    }
}

TEST_F(SplatProperties, ForwardMapsEqualTheHomography) {
    // Maps sampled from an affine M have exact central (and one-sided) differences, so
    // splat(maps) equals splatPerspective with TRANSPARENT (no ring) onto a dst filled with
    // the border value. Tolerance 0.02: the maps hold float positions, the kernel's M floats.
    cv::Size size(70, 50);
    cv::Mat src = ewa_test::randomImage(size, CV_32FC3, 9);
    cv::Matx33d M(1.7, 0.3, 4, -0.2, 1.4, 6, 0, 0, 1);
    cv::Mat map_x, map_y;
    forwardMaps(M, size, map_x, map_y);
    cv::Size dsize(130, 90);
    const cv::Scalar bval(10, 20, 30);
    cv::Mat by_maps, by_matrix(dsize, CV_32FC3, bval), cov_maps, cov_matrix;
    ewa::splat(src, by_maps, map_x, map_y, dsize, bval, {}, cov_maps);
    ewa::splatPerspective(src, by_matrix, M, dsize, 0, cv::BORDER_TRANSPARENT, bval, {},
                          cov_matrix);
    EXPECT_TRUE(imagesNear(by_maps, by_matrix, 0.02, "maps vs matrix"));
    EXPECT_TRUE(imagesNear(cov_maps, cov_matrix, 1e-4, "coverage"));
}

TEST_F(SplatProperties, NaNPositionsAreNoSample) {
    cv::Size size(40, 30);
    cv::Mat src = ewa_test::randomImage(size, CV_8UC1, 10);
    cv::Mat map_x, map_y;
    forwardMaps(cv::Matx33d::eye(), size, map_x, map_y);
    cv::Mat dst, coverage;
    ewa::splat(src, dst, map_x, map_y, size, cv::Scalar(77), {}, coverage);
    EXPECT_GT(coverage.at<float>(15, 20), 1 - kCoverageRipple);
    map_x(cv::Rect(10, 10, 20, 10)).setTo(std::numeric_limits<float>::quiet_NaN());
    ewa::splat(src, dst, map_x, map_y, size, cv::Scalar(77), {}, coverage);
    EXPECT_LT(coverage.at<float>(15, 20), 1e-6) << "a NaN sample still splatted";
    EXPECT_EQ(dst.at<uchar>(15, 20), 77);
    EXPECT_GT(coverage.at<float>(5, 5), 1 - kCoverageRipple) << "valid samples must still splat";
}

TEST_F(SplatProperties, ReferenceBackendAndRoisAndInPlace) {
    // A source ROI, a destination ROI and an in-place call give the same bits as a plain call,
    // on the OpenCL path and on the reference backend; the two backends agree within 1 LSB.
    cv::Size size(50, 40);
    cv::Mat big = ewa_test::randomImage(cv::Size(80, 70), CV_8UC3, 12);
    cv::Mat src = big(cv::Rect(7, 9, size.width, size.height));
    cv::Matx33d M(0.9, 0.2, 3, -0.1, 1.1, 2, 0.001, -0.0005, 1);
    ewa::Params reference;
    reference.backend = ewa::Backend::Reference;
    cv::Mat opencl_want;
    for (const ewa::Params& params : {ewa::Params(), reference}) {
        const std::string backend =
            params.backend == ewa::Backend::Reference ? "reference" : "OpenCL";
        cv::Mat want;
        ewa::splatPerspective(src.clone(), want, M, size, 0, cv::BORDER_REFLECT, {}, params);
        cv::Mat got;
        ewa::splatPerspective(src, got, M, size, 0, cv::BORDER_REFLECT, {}, params);  // src a ROI
        EXPECT_TRUE(bitIdentical(got, want)) << backend;
        cv::Mat canvas(90, 90, CV_8UC3, cv::Scalar::all(0));
        cv::Mat roi = canvas(cv::Rect(20, 30, size.width, size.height));
        ewa::splatPerspective(src, roi, M, size, 0, cv::BORDER_REFLECT, {}, params);  // dst a ROI
        EXPECT_TRUE(bitIdentical(roi, want)) << backend;
        cv::Mat in_place = src.clone();
        ewa::splatPerspective(in_place, in_place, M, size, 0, cv::BORDER_REFLECT, {}, params);
        EXPECT_TRUE(bitIdentical(in_place, want)) << backend;
        if (opencl_want.empty()) {
            opencl_want = want;
        } else {
            EXPECT_TRUE(imagesNear(opencl_want, want, 1.0, "OpenCL vs reference"));
        }
    }
}

}  // namespace
