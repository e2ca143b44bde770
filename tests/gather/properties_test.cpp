// Properties the gather must have whatever the implementation: constants stay constant,
// remap with a homography's maps equals warpPerspective, WARP_INVERSE_MAP with N equals M,
// the horizon gets the border value and never NaN.
#include <gtest/gtest.h>

#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "api/validate.hpp"
#include "ewa/ewa.hpp"
#include "gather/gather_plan.hpp"
#include "gather/texel_counts.hpp"
#include "reference/reference.hpp"
#include "runtime/kernels.hpp"
#include "scenes.hpp"
#include "test_util.hpp"

namespace {

using ewa_test::imagesNear;

using GatherProperties = ewa_test::DeviceTest;

// The maps of homography N (destination -> source) over dsize.
void homographyMaps(const cv::Matx33d& N, cv::Size dsize, cv::Mat& map_x, cv::Mat& map_y) {
    map_x.create(dsize, CV_32FC1);
    map_y.create(dsize, CV_32FC1);
    for (int y = 0; y < dsize.height; ++y) {
        for (int x = 0; x < dsize.width; ++x) {
            cv::Vec3d p = N * cv::Vec3d(x, y, 1);
            map_x.at<float>(y, x) = static_cast<float>(p[0] / p[2]);
            map_y.at<float>(y, x) = static_cast<float>(p[1] / p[2]);
        }
    }
}

TEST_F(GatherProperties, ConstantImageStaysConstant) {
    // REPLICATE: every texel fetched is the constant, so every visible pixel is too, at any
    // minification, with the pyramid on and off. Tolerance: 1 LSB for 8-bit (rounding of a
    // float weighted mean), 1e-4 relative for float.
    cv::Size size(97, 61);
    for (const auto& warp : ewa_test::standardWarps(size)) {
        for (bool pyramid : {true, false}) {
            if (!pyramid && warp.has_horizon) continue;  // unbounded cost; covered below
            ewa::Params params;
            params.pyramid = pyramid;
            cv::Mat src(size, CV_8UC3, cv::Scalar(17, 128, 254)), dst;
            ewa::warpPerspective(src, dst, warp.M, size, warp.flags, cv::BORDER_REPLICATE,
                                 cv::Scalar(17, 128, 254), params);
            cv::Mat want(size, CV_8UC3, cv::Scalar(17, 128, 254));
            EXPECT_TRUE(imagesNear(dst, want, 1.0, warp.name));
            cv::Mat srcf(size, CV_32FC1, cv::Scalar(0.37)), dstf;
            ewa::warpPerspective(srcf, dstf, warp.M, size, warp.flags, cv::BORDER_REPLICATE,
                                 cv::Scalar(0.37), params);
            EXPECT_TRUE(imagesNear(dstf, cv::Mat(size, CV_32FC1, cv::Scalar(0.37)), 0.37e-4,
                                   warp.name + " float"));
        }
    }
}

TEST_F(GatherProperties, ConstantImageInteriorUnderConstantBorder) {
    // CONSTANT with a different border value: pixels whose ellipse stays inside the image
    // (here: the middle of a 0.7x shrink) keep the constant exactly to 1 LSB.
    cv::Size size(120, 80);
    cv::Mat src(size, CV_8UC1, cv::Scalar(100)), dst;
    cv::Matx33d M(0.7, 0, 18, 0, 0.7, 12, 0, 0, 1);
    ewa::warpPerspective(src, dst, M, size, 0, cv::BORDER_CONSTANT, cv::Scalar(250));
    cv::Rect inner(30, 22, 60, 36);  // maps well inside the source
    EXPECT_TRUE(
        imagesNear(dst(inner), cv::Mat(inner.size(), CV_8UC1, cv::Scalar(100)), 1.0, "interior"));
    // And the silhouette edge is antialiased: a pixel on it is strictly between.
    int edge = dst.at<uchar>(40, 18);
    EXPECT_GT(edge, 100);
    EXPECT_LT(edge, 250);
}

TEST_F(GatherProperties, FootprintsBeyondAConstantImageGetTheBorderValueExactly) {
    // A float image seen from beyond its edge, shifted by 300 texels and tilted: every
    // footprint lies past the image, so every pixel is the border value itself, for each
    // filter, pyramid and exact (a weighted sum of border texels would be within a few ulp).
    cv::Mat src(64, 64, CV_32FC3);
    cv::randu(src, 0.f, 1.f);
    const cv::Scalar border(0.1, 0.7, 0.3);
    cv::Matx33d N(1.2, 0.3, 300, -0.2, 0.9, 20, 0.0005, 0.0002, 1);  // destination -> source
    for (ewa::Filter filter :
         {ewa::Filter::Gaussian, ewa::Filter::Robidoux, ewa::Filter::Lanczos}) {
        for (bool pyramid : {true, false}) {
            ewa::Params p;
            p.filter = filter;
            p.pyramid = pyramid;
            cv::Mat dst;
            ewa::warpPerspective(src, dst, N, cv::Size(96, 64), cv::WARP_INVERSE_MAP,
                                 cv::BORDER_CONSTANT, border, p);
            cv::Mat expected(dst.size(), dst.type(), border);
            EXPECT_EQ(cv::norm(dst, expected, cv::NORM_INF), 0)
                << "filter " << static_cast<int>(filter) << ", pyramid " << pyramid;
        }
    }
}

TEST_F(GatherProperties, RemapWithHomographyMapsEqualsWarpPerspective) {
    // Central differences of a homography's maps differ from its exact Jacobian by
    // O(h^2 * second derivative): tiny for this mild perspective. Tolerance 1 LSB.
    cv::Size size(160, 120);
    cv::Mat src = ewa_scenes::photo(size), a, b, map_x, map_y;
    cv::Matx33d M(0.8, 0.2, 10, -0.1, 0.9, 8, 0.0004, 0.0003, 1);
    for (int border : {cv::BORDER_CONSTANT, cv::BORDER_REFLECT_101}) {
        ewa::warpPerspective(src, a, M, size, 0, border);
        homographyMaps(M.inv(), size, map_x, map_y);
        ewa::remap(src, b, map_x, map_y, cv::INTER_LINEAR, border);
        EXPECT_TRUE(imagesNear(a, b, 1.0, "remap CV_32FC1 pair"));
        cv::Mat map2;
        cv::merge(std::vector<cv::Mat>{map_x, map_y}, map2);
        cv::Mat c;
        ewa::remap(src, c, map2, cv::noArray(), cv::INTER_LINEAR, border);
        EXPECT_TRUE(imagesNear(a, c, 1.0, "remap CV_32FC2"));
    }
}

TEST_F(GatherProperties, RemapMatchesReferenceWithHoles) {
    // A smooth non-projective map (a swirl) with NaN holes: OpenCL against the reference,
    // every border mode, pyramid on and off; NaN entries get the border value. 1 LSB.
    cv::Size size(90, 70);
    cv::Mat src = ewa_test::randomImage(cv::Size(80, 60), CV_8UC3, 31);
    cv::Mat map(size, CV_32FC2);
    for (int y = 0; y < size.height; ++y) {
        for (int x = 0; x < size.width; ++x) {
            double dx = x - 45, dy = y - 35, r = std::sqrt(dx * dx + dy * dy);
            double a = 0.02 * r, c = std::cos(a), s = std::sin(a);
            bool hole = (x / 7 + y / 5) % 11 == 0;
            float nan = std::numeric_limits<float>::quiet_NaN();
            map.at<cv::Vec2f>(y, x) =
                hole ? cv::Vec2f(nan, nan)
                     : cv::Vec2f(static_cast<float>(40 + 1.3 * (c * dx - s * dy)),
                                 static_cast<float>(30 + 0.7 * (s * dx + c * dy)));
        }
    }
    for (int border : {cv::BORDER_CONSTANT, cv::BORDER_REPLICATE, cv::BORDER_REFLECT,
                       cv::BORDER_WRAP, cv::BORDER_REFLECT_101, cv::BORDER_TRANSPARENT}) {
        for (bool pyramid : {true, false}) {
            ewa::Params params;
            params.pyramid = pyramid;
            cv::Mat got(size, src.type(), cv::Scalar(1, 2, 3)), want = got.clone();
            ewa::remap(src, got, map, cv::noArray(), cv::INTER_LINEAR, border, cv::Scalar(9, 8, 7),
                       params);
            params.backend = ewa::Backend::Reference;
            ewa::remap(src, want, map, cv::noArray(), cv::INTER_LINEAR, border, cv::Scalar(9, 8, 7),
                       params);
            EXPECT_TRUE(
                imagesNear(got, want, 1.0, cv::format("border %d pyramid %d", border, pyramid)));
            cv::Vec3b hole = got.at<cv::Vec3b>(0, 0);  // (0, 0) is a hole
            EXPECT_EQ(hole,
                      border == cv::BORDER_TRANSPARENT ? cv::Vec3b(1, 2, 3) : cv::Vec3b(9, 8, 7));
        }
    }
}

TEST_F(GatherProperties, InverseMapFlagWithNEqualsM) {
    cv::Size size(101, 77);
    cv::Mat src = ewa_test::randomImage(size, CV_8UC4, 5), a, b;
    cv::Matx33d M(0.6, -0.3, 40, 0.25, 0.7, 5, 0.001, -0.0005, 1);
    ewa::warpPerspective(src, a, M, size);
    ewa::warpPerspective(src, b, M.inv(), size, cv::WARP_INVERSE_MAP);
    EXPECT_TRUE(imagesNear(a, b, 0.0, "M vs N with WARP_INVERSE_MAP"));
    // Scaling M (also by a negative number) is the same homography.
    ewa::warpPerspective(src, b, M * -3.0, size);
    EXPECT_TRUE(imagesNear(a, b, 1.0, "M vs -3 M"));
}

// A view of a road from above: the destination's corners map to a trapezoid in the lower
// part of a 320x180 camera image, below the camera's horizon (row 94.4), which the image's
// centre lies above.
cv::Matx33d roadFromAbove() {
    const std::vector<cv::Point2f> dst = {{0, 0}, {200, 0}, {200, 200}, {0, 200}};
    const std::vector<cv::Point2f> src = {{140, 105}, {180, 105}, {320, 179}, {0, 179}};
    return cv::getPerspectiveTransform(dst, src);  // destination -> source
}

TEST_F(GatherProperties, TheVisibleSideIsWhereTheDestinationSeesTheSource) {
    // The side of the horizon that is warped is the one on which the destination sees the
    // source image, not the side of the image's centre: every pixel of the road from above
    // is the flat source's value, for M and -M, one-shot and plan, as cv::warpPerspective
    // gives it.
    const cv::Size size(200, 200);
    const cv::Mat src(180, 320, CV_8UC4, cv::Scalar(200, 150, 100, 255));
    const cv::Matx33d N = roadFromAbove();
    const cv::Rect inner(2, 2, 196, 196);
    cv::Mat want;
    cv::warpPerspective(src, want, N, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP);
    ASSERT_TRUE(imagesNear(want(inner), cv::Mat(inner.size(), CV_8UC4, src.at<cv::Vec4b>(0, 0)),
                           0.0, "cv::warpPerspective"));
    for (double k : {1.0, -1.0}) {
        cv::Mat got;
        ewa::warpPerspective(src, got, N * k, size, cv::WARP_INVERSE_MAP);
        EXPECT_TRUE(imagesNear(got(inner), want(inner), 1.0, cv::format("M times %g", k)));
        ewa::WarpPlan plan =
            ewa::WarpPlan::perspective(src.size(), src.type(), N * k, size, cv::WARP_INVERSE_MAP);
        cv::Mat planned;
        plan.apply(src, planned);
        EXPECT_TRUE(ewa_test::bitIdentical(planned, got));
    }
}

TEST_F(GatherProperties, ResultDoesNotDependOnTheMatrixScale) {
    // M and any nonzero multiple of it are the same warp, however small or large the factor:
    // the same bits for powers of two (exact in binary), 1 LSB for powers of ten, for the
    // gather and the splat, both directions.
    cv::Size size(90, 70);
    cv::Mat src = ewa_test::randomImage(size, CV_8UC3, 15), want, got;
    const cv::Matx33d M(0.6, -0.3, 40, 0.25, 0.7, 5, 0.001, -0.0005, 1);
    for (int flags : {0, static_cast<int>(cv::WARP_INVERSE_MAP)}) {
        ewa::warpPerspective(src, want, M, size, flags);
        for (double k : {std::ldexp(1.0, -340), std::ldexp(1.0, 340), -std::ldexp(1.0, -700)}) {
            ewa::warpPerspective(src, got, M * k, size, flags);
            EXPECT_TRUE(ewa_test::bitIdentical(got, want)) << "scale " << k;
        }
        for (double k : {1e-103, 1e103, 1e-200, 1e200, -1e-300}) {
            ewa::warpPerspective(src, got, M * k, size, flags);
            EXPECT_TRUE(imagesNear(got, want, 1.0, cv::format("scale %g", k)));
        }
        ewa::splatPerspective(src, want, M, size, flags);
        ewa::splatPerspective(src, got, M * 1e-200, size, flags);
        EXPECT_TRUE(imagesNear(got, want, 1.0, "splat, scale 1e-200"));
    }
}

TEST_F(GatherProperties, HorizonOnAPixelRowGetsBorderAndNoNaN) {
    // Horizon exactly on row 20: that row and all above get the border value; nothing
    // anywhere is NaN or Inf, for the pyramid and the exact filter, float output.
    cv::Size size(64, 48);
    cv::Mat src = ewa_test::randomImage(cv::Size(32, 32), CV_32FC1, 3);
    cv::Matx33d N = ewa_scenes::groundPlane(size, 20.0, 40.0, 4.0);
    for (bool pyramid : {true, false}) {
        ewa::Params params;
        params.pyramid = pyramid;
        cv::Mat dst;
        ewa::warpPerspective(src, dst, N, size, cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                             cv::Scalar(-7), params);
        EXPECT_TRUE(ewa_test::allFinite(dst));
        EXPECT_TRUE(imagesNear(dst.rowRange(0, 21), cv::Mat(21, 64, CV_32FC1, cv::Scalar(-7)), 0,
                               "beyond the horizon"));
        // Below the horizon, CONSTANT fades to the border as the plane recedes: every row is
        // the filter's value, as the double-precision reference computes it (not a fill), and
        // the bottom row is source content, far from the border value.
        ewa::Params reference = params;
        reference.backend = ewa::Backend::Reference;
        cv::Mat want;
        ewa::warpPerspective(src, want, N, size, cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                             cv::Scalar(-7), reference);
        EXPECT_TRUE(imagesNear(dst.rowRange(21, 48), want.rowRange(21, 48),
                               ewa_test::referenceTolerance(CV_32F), "below the horizon"));
        EXPECT_GT(dst.at<float>(47, 32), 50.f);
    }
    // The same with WRAP (the infinite plane) and 8-bit, where the far rows see many texels.
    cv::Mat src8 = ewa_scenes::checkerboard(64, 8), dst8;
    ewa::warpPerspective(src8, dst8, N, size, cv::WARP_INVERSE_MAP, cv::BORDER_WRAP,
                         cv::Scalar(1, 2, 3));
    EXPECT_TRUE(imagesNear(dst8.rowRange(0, 21), cv::Mat(21, 64, CV_8UC3, cv::Scalar(1, 2, 3)), 0,
                           "beyond the horizon, WRAP"));
}

TEST_F(GatherProperties, ExtremeMatricesNeverProduceNaN) {
    // Nearly singular projective rows, huge translations, horizon through the image centre.
    cv::Size size(33, 21);
    cv::Mat src = ewa_test::randomImage(size, CV_32FC3, 11);
    const cv::Matx33d cases[] = {
        {1, 0, 0, 0, 1, 0, 0, 1, -10},            // horizon on row 10
        {1, 0, 0, 0, 1, 0, 1, 0, -16},            // horizon on column 16
        {1, 0, 1e5, 0, 1, -1e5, 0, 0, 1},         // far outside the source
        {1e-3, 0, 0, 0, 1e-3, 0, 1e-9, 0, 1e-3},  // tiny entries
        {1, 0, 0, 0, 1, 0, 0.3, 0.3, -1e-6},      // horizon through the origin
    };
    for (const auto& N : cases) {
        for (int border : {cv::BORDER_CONSTANT, cv::BORDER_WRAP, cv::BORDER_REFLECT}) {
            cv::Mat dst;
            ewa::warpPerspective(src, dst, N, size, cv::WARP_INVERSE_MAP, border);
            EXPECT_TRUE(ewa_test::allFinite(dst)) << N;
        }
    }
}

TEST_F(GatherProperties, DstRoiAndInPlace) {
    cv::Size size(64, 40);
    cv::Mat src = ewa_test::randomImage(size, CV_8UC3, 21), want;
    cv::Matx33d M(0.9, 0.1, 3, -0.1, 0.9, 4, 0, 0, 1);
    ewa::warpPerspective(src, want, M, size);
    // Source as a ROI of a bigger image, destination as a ROI too.
    cv::Mat big_src(100, 120, CV_8UC3, cv::Scalar::all(0));
    src.copyTo(big_src(cv::Rect(7, 9, 64, 40)));
    cv::Mat big_dst(60, 90, CV_8UC3, cv::Scalar::all(1));
    cv::Mat roi = big_dst(cv::Rect(11, 13, 64, 40));
    ewa::warpPerspective(big_src(cv::Rect(7, 9, 64, 40)), roi, M, size);
    EXPECT_TRUE(imagesNear(roi, want, 0, "ROI"));
    EXPECT_EQ(big_dst.at<cv::Vec3b>(0, 0), cv::Vec3b(1, 1, 1));  // outside the ROI untouched
    // In place.
    cv::Mat inplace = src.clone();
    ewa::warpPerspective(inplace, inplace, M, size);
    EXPECT_TRUE(imagesNear(inplace, want, 0, "in place"));
    // Headers over overlapping memory, one row apart (not one image's ROIs: their datastart
    // differ), the source's rows as src, written over them shifted.
    std::vector<uchar> shared((size.height + 1) * size.width * 3);
    cv::Mat over_src(size, CV_8UC3, shared.data() + size.width * 3);
    cv::Mat over_dst(size, CV_8UC3, shared.data());
    src.copyTo(over_src);
    ewa::warpPerspective(over_src, over_dst, M, size);
    EXPECT_TRUE(imagesNear(over_dst, want, 0, "overlapping headers"));
    // remap: ROI source and destination, and in place.
    cv::Mat map(size, CV_32FC2);
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x)
            map.at<cv::Vec2f>(y, x) = cv::Vec2f(0.9f * x + 2, 0.8f * y + 3);
    cv::Mat r_want, r_inplace = src.clone();
    ewa::remap(src, r_want, map, cv::noArray(), cv::INTER_LINEAR);
    cv::Mat r_roi = big_dst(cv::Rect(20, 5, 64, 40));
    ewa::remap(big_src(cv::Rect(7, 9, 64, 40)), r_roi, map, cv::noArray(), cv::INTER_LINEAR);
    EXPECT_TRUE(imagesNear(r_roi, r_want, 0, "remap ROI"));
    ewa::remap(r_inplace, r_inplace, map, cv::noArray(), cv::INTER_LINEAR);
    EXPECT_TRUE(imagesNear(r_inplace, r_want, 0, "remap in place"));
    // A prepared source into a ROI.
    ewa::Source prepared(big_src(cv::Rect(7, 9, 64, 40)));
    cv::Mat s_roi = big_dst(cv::Rect(0, 0, 64, 40));
    ewa::warpPerspective(prepared, s_roi, M, size);
    EXPECT_TRUE(imagesNear(s_roi, want, 0, "Source into a ROI"));
}

TEST_F(GatherProperties, PyramidBoundsTexelsPerPixel) {
    // A ground plane to the horizon: minification grows without limit toward it. With the
    // pyramid the texels visited per pixel stay under a bound that depends only on the
    // cut-off and the anisotropy limit (pi r^2 A at the finer level, a quarter of that at
    // the coarser, times the 4x range of minor-axis variance within a level), while the
    // exact filter's count grows without bound (checked on a small image).
    cv::Size size(320, 240);
    cv::Mat src = ewa_scenes::checkerboard(256, 16), counts;
    cv::Matx33d N = ewa_scenes::groundPlane(size, 40.0, 200.0, 32.0);
    ewa::Params params;
    ewa::detail::gatherTexelCounts(src, counts, N, size, cv::WARP_INVERSE_MAP, cv::BORDER_WRAP,
                                   params);
    double lo, hi;
    cv::minMaxLoc(counts, &lo, &hi);
    const double r2 = params.cutoff * params.cutoff, A = params.max_anisotropy;
    const double bound = CV_PI * r2 * A * 4 * EWA_LEVEL_TARGET_VAR * 1.25 + 4 * (params.cutoff + 1);
    EXPECT_LE(hi, bound) << "max texels per pixel with the pyramid";
    // The reference counts the same.
    params.backend = ewa::Backend::Reference;
    cv::Mat ref_counts;
    ewa::detail::gatherTexelCounts(src, ref_counts, N, cv::Size(320, 60), cv::WARP_INVERSE_MAP,
                                   cv::BORDER_WRAP, params);
    cv::minMaxLoc(ref_counts, &lo, &hi);
    EXPECT_LE(hi, bound) << "reference";
    // Without the pyramid the rows next to the horizon visit far more.
    params = ewa::Params();
    params.pyramid = false;
    cv::Mat exact_counts;
    ewa::detail::gatherTexelCounts(src, exact_counts, N, cv::Size(320, 48), cv::WARP_INVERSE_MAP,
                                   cv::BORDER_WRAP, params);
    cv::minMaxLoc(exact_counts, &lo, &hi);
    EXPECT_GT(hi, 20 * bound) << "exact filter near the horizon";
}

TEST_F(GatherProperties, PyramidKeepsTheImageEdge) {
    // CONSTANT: a flat image on a black border shrunk 0.07x, so the edge is filtered on coarse
    // levels. The coarse levels must keep all the image's mass near its edge (their margins),
    // so the pyramid's silhouette matches the exact filter's (without margins the right and
    // bottom edges would lose up to 3.5 texels of image at level 3, 28 levels off on this
    // 200-on-0 edge). Even and odd sizes, 8-bit.
    for (cv::Size size : {cv::Size(400, 300), cv::Size(401, 299)}) {
        cv::Mat src(size, CV_8UC1, cv::Scalar(200)), pyr, exact;
        cv::Matx33d M(0.07, 0, 3.3, 0, 0.07, 2.6, 0, 0, 1);
        cv::Size dsize(36, 28);
        ewa::Params params;
        ewa::warpPerspective(src, pyr, M, dsize, 0, cv::BORDER_CONSTANT, cv::Scalar(0), params);
        params.pyramid = false;
        ewa::warpPerspective(src, exact, M, dsize, 0, cv::BORDER_CONSTANT, cv::Scalar(0), params);
        EXPECT_TRUE(imagesNear(pyr, exact, 6.0, cv::format("%dx%d", size.width, size.height)));
    }
}

TEST_F(GatherProperties, LevelBoundLosesNothing) {
    // The host builds only the levels the warp can use (a grid of samples plus a margin).
    // The result must equal the full pyramid's: OpenCL with the bounded pyramid against the
    // reference with every level, 1 LSB (float vs double).
    cv::Size size(160, 120);
    cv::Mat src = ewa_test::randomImage(cv::Size(200, 150), CV_8UC1, 17);
    std::vector<cv::Point2f> from = {{0, 0}, {199, 0}, {199, 149}, {0, 149}};
    std::vector<cv::Point2f> to = {{60, 10}, {100, 10}, {150, 110}, {10, 110}};
    const cv::Matx33d warps[] = {
        cv::Matx33d(0.3, 0, 20, 0, 0.3, 10, 0, 0, 1),
        cv::Matx33d(0.5 * 0.8, -0.5 * 0.6, 40, 0.5 * 0.6, 0.5 * 0.8, 5, 0, 0, 1),
        cv::getPerspectiveTransform(from, to),
        cv::Matx33d(1.5, 0.2, -10, 0.1, 1.2, -5, 0, 0, 1),
    };
    int fewest = 99, most = 0;
    for (const cv::Matx33d& M : warps) {
        cv::Mat got, want(size, src.type());
        ewa::warpPerspective(src, got, M, size, 0, cv::BORDER_REFLECT);
        ewa::detail::GatherPlan plan = ewa::detail::planHomographyGather(
            src.size(), src.type(), ewa::detail::inverseHomography(M, 0, src.size(), size), size,
            cv::BORDER_REFLECT, cv::Scalar(), ewa::Params(), ewa::detail::Target::Reference);
        const int bounded = plan.num_levels;
        plan.num_levels = ewa::detail::fullPyramidDepth(src.size());  // every level
        ewa::detail::gatherReference(plan, src, want, nullptr);
        fewest = std::min(fewest, bounded);
        most = std::max(most, bounded);
        EXPECT_TRUE(
            imagesNear(got, want, 1.0, cv::format("levels %d of %d", bounded, plan.num_levels)));
    }
    // The cases do exercise the bound: the magnification needs no pyramid at all, and no
    // case needs the full depth.
    EXPECT_EQ(fewest, 1);
    EXPECT_LT(most, ewa::detail::fullPyramidDepth(src.size()));
}

TEST_F(GatherProperties, PreparedSourceReusesItsPyramid) {
    // ewa::Source: the same output as the plain call, bit for bit; the second warp of the
    // same source uploads nothing and builds no pyramid; a new border mode builds its own.
    cv::Size size(200, 150);
    cv::Mat img = ewa_test::randomImage(cv::Size(256, 256), CV_8UC3, 41), a, b;
    cv::Matx33d N = ewa_scenes::groundPlane(size, 20.0, 150.0, 16.0);
    ewa::Source source(img);
    for (int border : {cv::BORDER_WRAP, cv::BORDER_CONSTANT, cv::BORDER_WRAP}) {
        ewa::warpPerspective(img, a, N, size, cv::WARP_INVERSE_MAP, border, cv::Scalar(1, 2, 3));
        ewa::warpPerspective(source, b, N, size, cv::WARP_INVERSE_MAP, border, cv::Scalar(1, 2, 3));
        EXPECT_TRUE(imagesNear(a, b, 0, cv::format("border %d", border)));
    }
    ewa::warpPerspective(source, b, N, size, cv::WARP_INVERSE_MAP, cv::BORDER_WRAP);
    ewa::Timings t = ewa::lastCallTimings();
    EXPECT_EQ(t.upload_ms, 0.0);
    EXPECT_EQ(t.pyramid_ms, 0.0);
    EXPECT_GT(t.kernel_ms, 0.0);
    // Different matrices, same pyramid.
    ewa::warpPerspective(img, a, cv::Matx33d(0.3, 0.1, 5, -0.1, 0.3, 9, 0, 0, 1), size, 0,
                         cv::BORDER_WRAP);
    ewa::warpPerspective(source, b, cv::Matx33d(0.3, 0.1, 5, -0.1, 0.3, 9, 0, 0, 1), size, 0,
                         cv::BORDER_WRAP);
    EXPECT_TRUE(imagesNear(a, b, 0, "shrink"));
    EXPECT_EQ(ewa::lastCallTimings().pyramid_ms, 0.0);
    // The reference backend works on a Source too.
    ewa::Params ref;
    ref.backend = ewa::Backend::Reference;
    ewa::warpPerspective(source, b, N, size, cv::WARP_INVERSE_MAP, cv::BORDER_WRAP, cv::Scalar(),
                         ref);
    ewa::warpPerspective(img, a, N, size, cv::WARP_INVERSE_MAP, cv::BORDER_WRAP);
    EXPECT_TRUE(imagesNear(a, b, 1.0, "reference on a Source"));
}

TEST_F(GatherProperties, HorizonRowsConvergeToTheMean) {
    // A checkerboard to the horizon: the rows next to it average to the board's mean grey,
    // with no moire (small spread along the row).
    cv::Size size(320, 240);
    cv::Mat src(256, 256, CV_8UC1);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) src.at<uchar>(y, x) = ((x / 8 + y / 8) % 2) ? 220 : 20;
    cv::Matx33d N = ewa_scenes::groundPlane(size, 40.0, 200.0, 32.0);
    cv::Mat dst;
    ewa::warpPerspective(src, dst, N, size, cv::WARP_INVERSE_MAP, cv::BORDER_WRAP);
    for (int row = 41; row <= 44; ++row) {
        cv::Scalar mean, stddev;
        cv::meanStdDev(dst.row(row), mean, stddev);
        EXPECT_NEAR(mean[0], 120.0, 3.0) << "row " << row;
        EXPECT_LT(stddev[0], 3.0) << "row " << row;
    }
    // Bilinear point sampling, for contrast, aliases there: a wrong mean or a noisy row.
    cv::Mat bilinear;
    cv::warpPerspective(src, bilinear, N, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                        cv::BORDER_WRAP);
    cv::Scalar mean, stddev;
    cv::meanStdDev(bilinear.row(42), mean, stddev);
    EXPECT_GT(std::abs(mean[0] - 120.0) + stddev[0], 30.0);
}

TEST_F(GatherProperties, FarPositionsAreSampledWhereTheBorderDefinesTheImage) {
    // REPLICATE, REFLECT, REFLECT_101 and WRAP define the image everywhere. A plane to the
    // horizon at 1e7 texels per world unit looks at source positions past 2^24 texels (beyond
    // float's integers) in most of its pixels: they are sampled, as the reference samples
    // them, and none gets the border value.
    const cv::Size out(96, 72);
    const cv::Matx33d N = ewa_scenes::groundPlane(out, 12.0, 60.0, 1e7);
    int far = 0, visible = 0;
    for (int y = 13; y < out.height; ++y) {
        for (int x = 0; x < out.width; ++x) {
            cv::Vec3d p = N * cv::Vec3d(x, y, 1);
            ++visible;
            far += std::max(std::abs(p[0] / p[2]), std::abs(p[1] / p[2])) > 16777216.0;
        }
    }
    ASSERT_GT(far, visible / 2);
    cv::Mat src = ewa_test::randomImage(cv::Size(64, 48), CV_8UC4, 7);
    const cv::Scalar border(255, 0, 255, 255);
    for (int mode :
         {cv::BORDER_REPLICATE, cv::BORDER_REFLECT, cv::BORDER_REFLECT_101, cv::BORDER_WRAP}) {
        cv::Mat dst, ref_dst;
        ewa::warpPerspective(src, dst, N, out, cv::WARP_INVERSE_MAP, mode, border);
        ewa::Params ref;
        ref.backend = ewa::Backend::Reference;
        ewa::warpPerspective(src, ref_dst, N, out, cv::WARP_INVERSE_MAP, mode, border, ref);
        const std::string name = "border " + std::to_string(mode);
        cv::Mat plane = dst.rowRange(13, out.height);
        EXPECT_TRUE(imagesNear(plane, ref_dst.rowRange(13, out.height), 1.0, name));
        cv::Mat is_border;
        cv::inRange(plane, border, border, is_border);
        EXPECT_EQ(cv::countNonZero(is_border), 0) << name;
    }
    // A tiled checkerboard there averages to its mean grey.
    cv::Mat board(256, 256, CV_8UC1);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) board.at<uchar>(y, x) = ((x / 8 + y / 8) % 2) ? 220 : 20;
    cv::Mat dst;
    ewa::warpPerspective(board, dst, N, out, cv::WARP_INVERSE_MAP, cv::BORDER_WRAP,
                         cv::Scalar(255));
    cv::Scalar mean, stddev;
    cv::meanStdDev(dst.rowRange(14, out.height), mean, stddev);
    EXPECT_NEAR(mean[0], 120.0, 2.0);
    EXPECT_LT(stddev[0], 3.0);
}

TEST_F(GatherProperties, PixelsBeyondTheHorizonNextToSampledOnesAreSafe) {
    // A warp fitted to four point pairs whose horizon crosses a 32x24 output (found by
    // fuzz_cli): pixels beyond it share a work-item with pixels before it, and their
    // infinite or NaN set-up must not reach the pyramid's level tables.
    cv::Mat src = ewa_test::randomImage(cv::Size(32, 24), CV_8UC3, 5);
    const cv::Matx33d M(7.4010011123470507, 0.13476326352952556, 1, -0.46190211345939969,
                        9.827090487014555, 22.000000000000014, 0.21551724137931028,
                        0.045642501329980163, 1);
    for (int border : {cv::BORDER_CONSTANT, cv::BORDER_REPLICATE, cv::BORDER_REFLECT,
                       cv::BORDER_WRAP, cv::BORDER_REFLECT_101, cv::BORDER_TRANSPARENT}) {
        cv::Mat dst(src.size(), src.type(), cv::Scalar(1, 2, 3)), ref_dst = dst.clone();
        ewa::warpPerspective(src, dst, M, src.size(), 0, border, cv::Scalar(9, 8, 7));
        ewa::Params ref;
        ref.backend = ewa::Backend::Reference;
        ewa::warpPerspective(src, ref_dst, M, src.size(), 0, border, cv::Scalar(9, 8, 7), ref);
        EXPECT_TRUE(imagesNear(dst, ref_dst, 1.0, "border " + std::to_string(border)));
    }
}

TEST_F(GatherProperties, TransparentFillsADestinationItAllocates) {
    // A dst the call allocates has no pixels to keep. It starts as the
    // border value (here: pixels whose source point is outside the image), never as
    // uninitialised memory, for the gather and the splat.
    cv::Mat src = ewa_test::randomImage(cv::Size(17, 17), CV_32FC4, 31);
    cv::Matx33d M(0.5, 0, 2, 0, 0.5, 2, 0, 0, 1);
    const cv::Scalar bv(1.5, 2.5, 3.5, 4.5);
    for (int run = 0; run < 2; ++run) {
        cv::Mat gathered, splatted;
        if (run == 0) {
            ewa::warpPerspective(src, gathered, M, cv::Size(13, 11), 0, cv::BORDER_TRANSPARENT, bv);
            ewa::splatPerspective(src, splatted, M, cv::Size(13, 11), 0, cv::BORDER_TRANSPARENT,
                                  bv);
        } else {  // of another size: reallocated too
            gathered.create(5, 5, CV_32FC4);
            splatted.create(5, 5, CV_8UC1);
            ewa::warpPerspective(src, gathered, M, cv::Size(13, 11), 0, cv::BORDER_TRANSPARENT, bv);
            ewa::splatPerspective(src, splatted, M, cv::Size(13, 11), 0, cv::BORDER_TRANSPARENT,
                                  bv);
        }
        for (const cv::Mat& out : {gathered, splatted}) {
            EXPECT_TRUE(ewa_test::allFinite(out));
            cv::Vec4f corner = out.at<cv::Vec4f>(10, 12);  // maps outside the source
            EXPECT_EQ(corner, cv::Vec4f(1.5f, 2.5f, 3.5f, 4.5f));
        }
    }
}

}  // namespace
