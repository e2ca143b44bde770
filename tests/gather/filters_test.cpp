// The gather's sharper filters (Robidoux, Lanczos): OpenCL against the reference, their
// ellipse (interpolating when magnifying), the anti-ringing clamp, and the pyramid's bound.
#include "gather/filters.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <tuple>
#include <vector>

#include "ewa/ewa.hpp"
#include "gather/texel_counts.hpp"
#include "geometry/geometry.hpp"
#include "runtime/kernels.hpp"
#include "scenes.hpp"
#include "test_util.hpp"

namespace {

using ewa_test::imagesNear;

using Filters = ewa_test::DeviceTest;

const char* filterName(ewa::Filter f) {
    return f == ewa::Filter::Robidoux ? "robidoux" : "lanczos";
}

// Values of a and b (same size and type) that differ by more than tol.
int countDifferent(const cv::Mat& a, const cv::Mat& b, double tol) {
    cv::Mat d;
    cv::absdiff(a, b, d);
    d = d.reshape(1);
    cv::Mat over = d > tol;
    return cv::countNonZero(over);
}

using FilterCase = std::tuple<ewa::Filter, int>;  // filter, border

using FilterVsReference = ewa_test::DeviceTestWithParam<FilterCase>;

TEST_P(FilterVsReference, MatchesReference) {
    // As GatherVsReference, on smoothed noise (the weights' table interpolation and float
    // sums stay within 1 LSB of the exact weights in double). Without anti-ringing every value
    // must match. With it, a texel whose weight is within float rounding of 0 may count for
    // the clamp's range in one and not the other, so a few values (at most 0.2%) may differ.
    auto [filter, border] = GetParam();
    const cv::Scalar border_value(200, 30, 90, 255);
    for (int type : {CV_8UC3, CV_32FC1}) {
        for (cv::Size size : {cv::Size(17, 3), cv::Size(97, 61)}) {
            cv::Mat src = ewa_test::randomImage(size, type, 77 + size.area());
            cv::GaussianBlur(src, src, cv::Size(), 1.0, 1.0, cv::BORDER_REFLECT);
            for (const ewa_test::Warp& warp : ewa_test::standardWarps(size)) {
                for (bool pyramid : {true, false}) {
                    if (!pyramid && warp.has_horizon && size.area() > 64) continue;
                    for (bool anti_ringing : {false, true}) {
                        ewa::Params params;
                        params.filter = filter;
                        params.pyramid = pyramid;
                        params.anti_ringing = anti_ringing;
                        cv::Mat prior = ewa_test::randomImage(size, type, 99);
                        cv::Mat got = prior.clone(), want = prior.clone();
                        ewa::warpPerspective(src, got, warp.M, size, warp.flags, border,
                                             border_value, params);
                        params.backend = ewa::Backend::Reference;
                        ewa::warpPerspective(src, want, warp.M, size, warp.flags, border,
                                             border_value, params);
                        ewa_test::maskUndecidable(warp, size, border, got, want);
                        double tol = CV_MAT_DEPTH(type) == CV_32F ? 0.05 : 1.0;
                        std::string what = cv::format("%s type %d %dx%d pyramid=%d anti_ringing=%d",
                                                      warp.name.c_str(), type, size.width,
                                                      size.height, pyramid, anti_ringing);
                        if (!anti_ringing) {
                            EXPECT_TRUE(imagesNear(got, want, tol, what));
                        } else {
                            EXPECT_LE(countDifferent(got, want, tol), 0.002 * got.total() + 1)
                                << what;
                        }
                    }
                }
            }
        }
    }
}

std::string filterCaseName(const ::testing::TestParamInfo<FilterCase>& info) {
    static const char* borders[] = {"constant", "replicate",  "reflect",
                                    "wrap",     "reflect101", "transparent"};
    return std::string(filterName(std::get<0>(info.param))) + "_" +
           borders[std::get<1>(info.param)];
}

INSTANTIATE_TEST_SUITE_P(All, FilterVsReference,
                         ::testing::Combine(::testing::Values(ewa::Filter::Robidoux,
                                                              ewa::Filter::Lanczos),
                                            ::testing::Values(0, 1, 2, 3, 4, 5)),
                         filterCaseName);

// Affine warps whose eight lanes of a work-item sit at one fraction of a texel, one or two
// texels apart (the identity, an integer shift, an exact halving), or whose even and odd
// lanes sit at one fraction each (an exact doubling), where the kernel weighs the eight
// windows with one set of weights per fraction (ewa_table_window_lanes): against the
// reference for every channel count, with and without anti-ringing, as FilterVsReference.
TEST_F(Filters, LanesSharingAWindowMatchTheReference) {
    const cv::Size size(61, 37);
    struct Shared {
        const char* name;
        cv::Matx33d M;
        cv::Size src_size;
    };
    const Shared warps[] = {
        {"identity", cv::Matx33d::eye(), size},
        {"shift", cv::Matx33d(1, 0, 3, 0, 1, -2, 0, 0, 1), size},
        {"halve", cv::Matx33d(2, 0, 0.5, 0, 2, 0.5, 0, 0, 1), cv::Size(122, 74)},
        {"double", cv::Matx33d(0.5, 0, -0.25, 0, 0.5, -0.25, 0, 0, 1), cv::Size(31, 19)},
    };
    for (ewa::Filter f : {ewa::Filter::Robidoux, ewa::Filter::Lanczos}) {
        for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_32FC1}) {
            for (const Shared& warp : warps) {
                cv::Mat src = ewa_test::randomImage(warp.src_size, type, 31 + type);
                cv::GaussianBlur(src, src, cv::Size(), 1.0, 1.0, cv::BORDER_REFLECT);
                for (bool anti_ringing : {false, true}) {
                    ewa::Params params;
                    params.filter = f;
                    params.anti_ringing = anti_ringing;
                    cv::Mat got, want;
                    ewa::warpPerspective(src, got, warp.M, size, cv::WARP_INVERSE_MAP,
                                         cv::BORDER_REFLECT_101, cv::Scalar(), params);
                    params.backend = ewa::Backend::Reference;
                    ewa::warpPerspective(src, want, warp.M, size, cv::WARP_INVERSE_MAP,
                                         cv::BORDER_REFLECT_101, cv::Scalar(), params);
                    double tol = CV_MAT_DEPTH(type) == CV_32F ? 0.05 : 1.0;
                    std::string what = cv::format("%s %s type %d anti_ringing=%d", filterName(f),
                                                  warp.name, type, anti_ringing);
                    if (!anti_ringing) {
                        EXPECT_TRUE(imagesNear(got, want, tol, what));
                    } else {
                        EXPECT_LE(countDifferent(got, want, tol), 0.002 * got.total() + 1) << what;
                    }
                }
            }
        }
    }
}

TEST_F(Filters, ConstantImageStaysConstant) {
    // The weights are normalised, negative lobes included: a flat image stays flat.
    cv::Size size(61, 47);
    for (ewa::Filter f : {ewa::Filter::Robidoux, ewa::Filter::Lanczos}) {
        ewa::Params params;
        params.filter = f;
        for (const auto& warp : ewa_test::standardWarps(size)) {
            cv::Mat src(size, CV_8UC3, cv::Scalar(17, 128, 254)), dst;
            ewa::warpPerspective(src, dst, warp.M, size, warp.flags, cv::BORDER_REPLICATE,
                                 cv::Scalar(17, 128, 254), params);  // also beyond a horizon
            EXPECT_TRUE(imagesNear(dst, cv::Mat(size, CV_8UC3, cv::Scalar(17, 128, 254)), 1.0,
                                   warp.name + " " + filterName(f)));
        }
    }
}

// A vertical step from 60 to 190 at column `edge`, float.
cv::Mat stepImage(cv::Size size, int edge) {
    cv::Mat img(size, CV_32FC1, cv::Scalar(60));
    img.colRange(edge, size.width).setTo(190);
    return img;
}

TEST_F(Filters, AntiRingingStopsOvershoot) {
    // Magnified 4x and shrunk 0.45x, the negative lobes overshoot the step (the test first
    // checks they do: at least 2 levels beyond it); the clamp keeps every value within it.
    cv::Mat src = stepImage(cv::Size(40, 20), 20);
    const cv::Matx33d warps[] = {cv::Matx33d(4, 0, 1.5, 0, 4, 1.5, 0, 0, 1),
                                 cv::Matx33d(0.45, 0, 0.3, 0, 0.45, 0.3, 0, 0, 1)};
    for (ewa::Filter f : {ewa::Filter::Robidoux, ewa::Filter::Lanczos}) {
        for (const cv::Matx33d& M : warps) {
            cv::Size dsize(static_cast<int>(40 * M(0, 0)), static_cast<int>(20 * M(1, 1)));
            ewa::Params params;
            params.filter = f;
            params.anti_ringing = false;
            cv::Mat ringing, clamped;
            ewa::warpPerspective(src, ringing, M, dsize, 0, cv::BORDER_REPLICATE, cv::Scalar(),
                                 params);
            params.anti_ringing = true;
            ewa::warpPerspective(src, clamped, M, dsize, 0, cv::BORDER_REPLICATE, cv::Scalar(),
                                 params);
            double lo, hi;
            cv::minMaxLoc(ringing, &lo, &hi);
            std::string what = cv::format("%s scale %g", filterName(f), M(0, 0));
            EXPECT_TRUE(lo < 58 || hi > 192)
                << what << ": no overshoot to clamp (" << lo << ", " << hi << ")";
            cv::minMaxLoc(clamped, &lo, &hi);
            EXPECT_GE(lo, 60 - 1e-3) << what;
            EXPECT_LE(hi, 190 + 1e-3) << what;
        }
    }
}

TEST_F(Filters, SharperThanTheGaussianWhenMagnifying) {
    // The singular-value clamp keeps the table filters one texel wide under magnification:
    // the step's 10%-90% rise, magnified 4x, is narrower than the Gaussian's (whose R and H
    // blur it), and no wider than 6 pixels (1.5 texels).
    cv::Mat src = stepImage(cv::Size(40, 8), 20);
    cv::Matx33d M(4, 0, 1.5, 0, 4, 1.5, 0, 0, 1);
    auto rise = [&](ewa::Filter f) {
        ewa::Params params;
        params.filter = f;
        cv::Mat dst;
        ewa::warpPerspective(src, dst, M, cv::Size(160, 32), 0, cv::BORDER_REPLICATE, cv::Scalar(),
                             params);
        const float* row = dst.ptr<float>(16);
        int first = -1, last = -1;
        for (int x = 0; x < dst.cols; ++x) {
            if (first < 0 && row[x] > 60 + 0.1 * 130) first = x;
            if (last < 0 && row[x] > 60 + 0.9 * 130) last = x;
        }
        return last - first;
    };
    int gaussian = rise(ewa::Filter::Gaussian);
    for (ewa::Filter f : {ewa::Filter::Robidoux, ewa::Filter::Lanczos}) {
        EXPECT_LT(rise(f), gaussian) << filterName(f);
        EXPECT_LE(rise(f), 6) << filterName(f);
    }
}

// The texels each pixel of filter f (defaults otherwise) visits on a 256x256 checkerboard
// seen as a ground plane of the given shape (WRAP), with the filter's support S, anisotropy
// limit A and level target T.
struct PlaneCounts {
    cv::Mat counts;
    double S, A, T;
};

PlaneCounts planeTexelCounts(ewa::Filter f, const cv::Matx33d& N, cv::Size size) {
    cv::Mat src = ewa_scenes::checkerboard(256, 16);
    ewa::Params params;
    params.filter = f;
    PlaneCounts c;
    ewa::detail::gatherTexelCounts(src, c.counts, N, size, cv::WARP_INVERSE_MAP, cv::BORDER_WRAP,
                                   params);
    c.S = ewa::detail::filterSupport(f, params);
    c.A = params.max_anisotropy;
    c.T = ewa::detail::filterLevelTarget(f);
    return c;
}

TEST_F(Filters, PyramidBoundsTexelsPerPixel) {
    // As the Gaussian's bound (properties_test), with the filter's support and level target:
    // pi S^2 A (4 T) at the finer level, plus line ends, whatever the minification.
    cv::Size size(320, 240);
    cv::Matx33d N = ewa_scenes::groundPlane(size, 40.0, 200.0, 32.0);
    for (ewa::Filter f : {ewa::Filter::Robidoux, ewa::Filter::Lanczos}) {
        auto [counts, S, A, T] = planeTexelCounts(f, N, size);
        double lo, hi;
        cv::minMaxLoc(counts, &lo, &hi);
        const double bound = CV_PI * S * S * A * 4 * T * 1.25 + 4 * (S + 1);
        EXPECT_LE(hi, bound) << filterName(f);
        EXPECT_GT(hi, 0.1 * bound) << filterName(f) << ": the bound is not a loose guess";
    }
}

TEST_F(Filters, ClampedFootprintsVisitFewerTexels) {
    // Where the anisotropy clamp widens a footprint across by rho >= T / EWA_LEVEL_TARGET_MIN,
    // the level choice aims at EWA_LEVEL_TARGET_MIN (ewa_pyramid_level), so the pixel visits at
    // most pi S^2 A (4 T_min) texels (times 1.25 with the blended coarser level, plus line
    // ends), not the unclamped bound's T / T_min = 16 or 36 times as many.
    cv::Size size(320, 240);
    cv::Matx33d N = ewa_scenes::groundPlane(size, 30.0, 220.0, 48.0);
    for (ewa::Filter f : {ewa::Filter::Robidoux, ewa::Filter::Lanczos}) {
        auto [counts, S, A, T] = planeTexelCounts(f, N, size);
        const double bound = CV_PI * S * S * A * 4 * EWA_LEVEL_TARGET_MIN * 1.25 + 4 * (S + 1);
        int widened = 0;
        for (int y = 0; y < size.height; ++y) {
            for (int x = 0; x < size.width; ++x) {
                double u[2], K[4], V00, V01, V11, detV;
                if (!ewa::detail::ewa_projective_map(N, x, y, u, K)) continue;
                ewa::detail::ewa_source_variance(EWA_FILTER_TABLE, K, 0, 0, &V00, &V01, &V11,
                                                 &detV);
                double lmin;
                const double lmin_c =
                    ewa::detail::ewa_clamp_anisotropy(&V00, &V01, &V11, &detV, A * A, &lmin);
                if (lmin_c < 1.01 * lmin * T / EWA_LEVEL_TARGET_MIN) continue;
                ++widened;
                ASSERT_LE(counts.at<int>(y, x), bound)
                    << filterName(f) << " at (" << x << ", " << y << ")";
            }
        }
        EXPECT_GT(widened, 1000) << filterName(f) << ": the horizon's rows are widened";
    }
}

// The kernels evaluate Lanczos by a polynomial in the squared radius (TABLE_POLY): within
// 2e-7 of the reference's weight over the whole support, and 0 at its end.
TEST(FilterWeights, LanczosPolynomialFollowsTheFilter) {
    const std::vector<double> c = ewa::detail::lanczosPolynomial();
    ASSERT_EQ(c.size(), static_cast<size_t>(EWA_WEIGHT_POLY_DEGREE + 1));
    const double support = ewa::detail::filterSupport(ewa::Filter::Lanczos, ewa::Params());
    const double s2 = support * support;
    double worst = 0;
    for (int i = 0; i <= 20000; ++i) {
        const double q = s2 * i / 20000, x = 2 * q / s2 - 1;
        double p = 0;
        for (size_t k = c.size(); k-- > 0;) p = p * x + c[k];
        worst = std::max(
            worst, std::abs(p - ewa::detail::filterWeight(ewa::Filter::Lanczos, std::sqrt(q))));
    }
    EXPECT_LT(worst, 2e-7);
    EXPECT_EQ(ewa::detail::filterWeight(ewa::Filter::Lanczos, support), 0.0);
}

TEST_F(Filters, TheSplatRefusesThem) {
    cv::Mat src(8, 8, CV_8UC1, cv::Scalar(9)), dst;
    ewa::Params params;
    params.filter = ewa::Filter::Robidoux;
    ewa_test::expectRefused(
        [&] {
            ewa::splatPerspective(src, dst, cv::Matx33d::eye(), cv::Size(8, 8), 0,
                                  cv::BORDER_CONSTANT, cv::Scalar(), params);
        },
        cv::Error::StsBadArg, "Gaussian");
}

}  // namespace
