// The ellipse maths (src/geometry), checked against first principles: finite differences,
// direct determinants and eigenvalues, the ellipse's own inequality, OpenCV's border rules and
// the exact filter weights.
#include "geometry/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>

#include "gather/filters.hpp"
#include "runtime/kernels.hpp"

namespace {

using namespace ewa::detail;

TEST(Geometry, BorderIndexFollowsOpenCV) {
    for (int border :
         {cv::BORDER_REPLICATE, cv::BORDER_REFLECT, cv::BORDER_REFLECT_101, cv::BORDER_WRAP}) {
        for (int n : {1, 2, 5}) {
            for (int i = -13; i < 13 + n; ++i) {
                if (border == cv::BORDER_REFLECT_101 && n == 1) continue;  // OpenCV asserts
                EXPECT_EQ(ewa_border_index(i, n, border), cv::borderInterpolate(i, n, border))
                    << "border " << border << " n " << n << " i " << i;
            }
        }
    }
    EXPECT_EQ(ewa_border_index(-1, 5, cv::BORDER_CONSTANT), -1);
    EXPECT_EQ(ewa_border_index(5, 5, cv::BORDER_TRANSPARENT), -1);
    EXPECT_EQ(ewa_border_index(3, 5, cv::BORDER_CONSTANT), 3);
}

TEST(Geometry, ProjectiveJacobianMatchesFiniteDifferences) {
    const cv::Matx33d H(0.9, 0.2, 3, -0.1, 1.1, -2, 0.001, 0.002, 1);
    double p[2], J[4];
    for (double x : {0.0, 17.5, 120.0}) {
        for (double y : {0.0, 33.0, 90.0}) {
            ASSERT_TRUE(ewa_projective_map(H, x, y, p, J));
            const double h = 1e-4;
            double pxp[2], pxm[2], pyp[2], pym[2], Jd[4];
            ewa_projective_map(H, x + h, y, pxp, Jd);
            ewa_projective_map(H, x - h, y, pxm, Jd);
            ewa_projective_map(H, x, y + h, pyp, Jd);
            ewa_projective_map(H, x, y - h, pym, Jd);
            EXPECT_NEAR(J[0], (pxp[0] - pxm[0]) / (2 * h), 1e-7);
            EXPECT_NEAR(J[1], (pyp[0] - pym[0]) / (2 * h), 1e-7);
            EXPECT_NEAR(J[2], (pxp[1] - pxm[1]) / (2 * h), 1e-7);
            EXPECT_NEAR(J[3], (pyp[1] - pym[1]) / (2 * h), 1e-7);
        }
    }
    // Beyond the horizon (p2 < 0) and past the coordinate limit: no point.
    EXPECT_FALSE(ewa_projective_map(H, -3000, 0, p, J));
    EXPECT_FALSE(ewa_projective_map(cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0, 1e-9), 1e3, 1e3, p, J));
}

TEST(Geometry, FoldedPositionsShowTheSameTexels) {
    // A position moved by ewa_fold_position lands where the border mode shows the same texel
    // (a whole number of texels away, in whole periods), near the image, for any distance.
    for (int border :
         {cv::BORDER_REPLICATE, cv::BORDER_REFLECT, cv::BORDER_REFLECT_101, cv::BORDER_WRAP}) {
        for (int n : {1, 2, 5, 1000}) {
            for (double p : {-1e12 + 0.25, -3e7 - 0.5, -7.0, -0.5, 0.0, 3.75, 1e5 + 0.5, 9e9}) {
                double f = ewa_fold_position(p, n, border);
                EXPECT_EQ(f - std::floor(f), p - std::floor(p)) << "fraction kept, p " << p;
                EXPECT_LE(std::abs(f), n + EWA_REPLICATE_REACH + 1) << "near the image, p " << p;
                // The texel under the position: the same one, folded or not (exact in double
                // while |p| < 2^53; the border index of a far integer reduces it exactly).
                long long i = static_cast<long long>(std::floor(p)), k = std::floor(f);
                int period = border == cv::BORDER_WRAP      ? n
                             : border == cv::BORDER_REFLECT ? 2 * n
                                                            : std::max(2 * n - 2, 1);
                int i_red = border == cv::BORDER_REPLICATE
                                ? static_cast<int>(std::max(-2LL, std::min(i, n + 1LL)))
                                : static_cast<int>(((i % period) + period) % period);
                int k_red = border == cv::BORDER_REPLICATE
                                ? static_cast<int>(std::max(-2LL, std::min(k, n + 1LL)))
                                : static_cast<int>(k);
                EXPECT_EQ(ewa_border_index(k_red, n, border), ewa_border_index(i_red, n, border))
                    << "border " << border << " n " << n << " p " << p;
            }
        }
    }
    // The folded map: a far translation of a WRAP image is the one by its remainder.
    double p[2], J[4];
    ASSERT_TRUE(ewa_projective_map_folded(cv::Matx33d(1, 0, 64e8 + 3.5, 0, 1, -48e7, 0, 0, 1), 2, 5,
                                          64, 48, cv::BORDER_WRAP, p, J));
    EXPECT_DOUBLE_EQ(p[0], 5.5);
    EXPECT_DOUBLE_EQ(p[1], 5.0);
    EXPECT_EQ(J[0], 1.0);
    EXPECT_EQ(J[3], 1.0);
}

TEST(Geometry, MapJacobianByCentralDifferences) {
    // A 4x3 map of u = 2x + y^2, v = 3y - x: central inside, one-sided at the edges, zero
    // where both neighbours are invalid.
    const int cols = 4, rows = 3;
    std::vector<cv::Vec2f> map(cols * rows);
    for (int y = 0; y < rows; ++y)
        for (int x = 0; x < cols; ++x) map[y * cols + x] = cv::Vec2f(2 * x + y * y, 3 * y - x);
    double m[2], J[4];
    ASSERT_TRUE(ewa_map_at(map.data(), 1, 1, cols, rows, cols, m, J));
    EXPECT_DOUBLE_EQ(J[0], 2);
    EXPECT_DOUBLE_EQ(J[1], 2);  // (4 - 0) / 2
    EXPECT_DOUBLE_EQ(J[2], -1);
    EXPECT_DOUBLE_EQ(J[3], 3);
    ASSERT_TRUE(ewa_map_at(map.data(), 0, 2, cols, rows, cols, m, J));
    EXPECT_DOUBLE_EQ(J[1], 3);  // one-sided: 4 - 1
    map[1 * cols + 0] = cv::Vec2f(std::numeric_limits<float>::quiet_NaN(), 0);
    map[1 * cols + 2] = cv::Vec2f(2e7f, 0);  // beyond EWA_COORD_LIMIT
    EXPECT_FALSE(ewa_map_at(map.data(), 0, 1, cols, rows, cols, m, J));
    ASSERT_TRUE(ewa_map_at(map.data(), 1, 1, cols, rows, cols, m, J));
    EXPECT_DOUBLE_EQ(J[0], 0);  // both x neighbours invalid
}

TEST(Geometry, VarianceDeterminantAndEigenvalues) {
    const double J[4] = {0.7, -0.4, 0.2, 1.9};
    double V00, V01, V11, detV;
    ewa_gaussian_variance(J, 0.16, 0.3025, &V00, &V01, &V11, &detV);
    EXPECT_NEAR(detV, V00 * V11 - V01 * V01, 1e-12);
    const double lmax = ewa_max_eigenvalue(V00, V01, V11);
    const double lmin = ewa_min_eigenvalue(V00, V01, V11);
    EXPECT_NEAR(lmax + lmin, V00 + V11, 1e-12);
    EXPECT_NEAR(lmax * lmin, detV, 1e-12);
    // The eigenvalues replaced, the eigenvectors kept.
    double W00 = V00, W01 = V01, W11 = V11;
    ewa_set_eigenvalues(&W00, &W01, &W11, lmax, lmin, 5.0, 2.0);
    EXPECT_NEAR(ewa_max_eigenvalue(W00, W01, W11), 5.0, 1e-12);
    EXPECT_NEAR(ewa_min_eigenvalue(W00, W01, W11), 2.0, 1e-12);
    EXPECT_NEAR(W01 / (W00 - W11), V01 / (V00 - V11), 1e-12);
    // A table filter's ellipse never gets narrower than one texel.
    const double K[4] = {0.2, 0.0, 0.0, 3.0};
    ASSERT_TRUE(ewa_source_variance(EWA_FILTER_TABLE, K, 0, 0, &V00, &V01, &V11, &detV));
    EXPECT_NEAR(V00, 1.0, 1e-12);
    EXPECT_NEAR(V11, 9.0, 1e-12);
    EXPECT_NEAR(detV, 9.0, 1e-12);
    const double inf_K[4] = {HUGE_VAL, 0, 0, 1};
    EXPECT_FALSE(
        ewa_source_variance(EWA_FILTER_GAUSSIAN, inf_K, 0.16, 0.3, &V00, &V01, &V11, &detV));
}

TEST(Geometry, ClampedFootprintsAimAtACoarserLevel) {
    // Unclamped: the level where the minor axis variance is the target.
    EXPECT_NEAR(ewa_pyramid_level(72.0, 72.0, 2.0), 0.5 * std::log2(36.0), 1e-12);
    EXPECT_LT(ewa_pyramid_level(1.0, 1.0, 2.0), 0.0);  // magnified: below level 0
    // The clamp widened the minor axis 4x: aimed at target / 4, one level coarser than the
    // clamped footprint alone would choose.
    EXPECT_NEAR(ewa_pyramid_level(18.0, 72.0, 36.0), ewa_pyramid_level(72.0, 72.0, 36.0) + 1.0,
                1e-12);
    // Widened further than target / EWA_LEVEL_TARGET_MIN: aimed at the floor.
    EXPECT_NEAR(ewa_pyramid_level(1.0, 1000.0, 36.0),
                0.5 * std::log2(1000.0 / EWA_LEVEL_TARGET_MIN), 1e-12);
    // A target already under the floor stays the target.
    EXPECT_NEAR(ewa_pyramid_level(1.0, 1000.0, 0.5), 0.5 * std::log2(1000.0 / 0.5), 1e-12);
}

TEST(Geometry, LineIntervalHoldsExactlyTheEllipsesTexels) {
    const double V00 = 7.3, V01 = -2.1, V11 = 3.4, cutoff2 = 4.0;
    const double det = V00 * V11 - V01 * V01, inv_det = 1 / det;
    const double a = V11 * inv_det, b = -V01 * inv_det, c = V00 * inv_det;
    const double u = 10.3, v = 7.6;
    const double half = ewa_half_extent(cutoff2, V11);
    int inside = 0;
    for (int j = static_cast<int>(std::floor(v - half)) - 1; j <= v + half + 1; ++j) {
        int i0, i1;
        ewa_line_interval(j - v, u, b / a, a * cutoff2, inv_det, 1 / a, &i0, &i1);
        for (int i = -5; i < 30; ++i) {
            double di = i - u, dj = j - v;
            double q = a * di * di + 2 * b * di * dj + c * dj * dj;
            bool in = i >= i0 && i <= i1;
            if (std::abs(q - cutoff2) > 1e-9) EXPECT_EQ(in, q <= cutoff2) << i << "," << j;
            inside += in;
        }
    }
    // The ellipse's area, pi r^2 sqrt|V|, in texels.
    EXPECT_NEAR(inside, CV_PI * cutoff2 * std::sqrt(det), 6);
}

TEST(Geometry, WeightTablesInterpolateTheExactWeights) {
    const double cutoff = 2.0, r2 = cutoff * cutoff;
    const std::vector<float> gauss = gaussianTable(cutoff, EWA_FILTER_TABLE_SIZE);
    const double scale = (EWA_FILTER_TABLE_SIZE - 1) / r2;
    for (double q = 0; q < r2; q += 0.0137) {
        double exact = std::exp(-0.5 * q) - std::exp(-0.5 * r2);
        EXPECT_NEAR(ewa_table_weight(gauss.data(), scale, EWA_FILTER_TABLE_SIZE - 1, q), exact,
                    1e-6);
    }
    // 0 from the support on; the last entry is the support's 0.
    EXPECT_EQ(gauss[EWA_FILTER_TABLE_SIZE - 1], 0.f);
    EXPECT_EQ(ewa_table_weight(gauss.data(), scale, EWA_FILTER_TABLE_SIZE - 1, r2), 0.0);
    EXPECT_EQ(ewa_table_weight(gauss.data(), scale, EWA_FILTER_TABLE_SIZE - 1, 1e30), 0.0);
    EXPECT_NEAR(ewa_table_weight(gauss.data(), scale, EWA_FILTER_TABLE_SIZE - 1, -1e-9),
                1 - std::exp(-0.5 * r2), 1e-7);
}

}  // namespace
