// The CPU reference of the gather: the kernels' algorithm in plain C++ double precision,
// one helper per kernel helper, with the same names (kernels/gather.cl, kernels/pyramid.cl),
// on the ellipse maths of src/geometry/. Executes a GatherPlan, as the launcher does.
#include <algorithm>
#include <cmath>
#include <vector>

#include "gather/filters.hpp"
#include "gather/gather_plan.hpp"
#include "geometry/geometry.hpp"
#include "reference/reference.hpp"

namespace ewa {
namespace detail {

namespace {

struct Vec4 {
    double v[4] = {0, 0, 0, 0};
    Vec4& operator+=(const Vec4& o) {
        for (int c = 0; c < 4; ++c) v[c] += o.v[c];
        return *this;
    }
};
Vec4 operator*(double w, const Vec4& a) {
    Vec4 r;
    for (int c = 0; c < 4; ++c) r.v[c] = w * a.v[c];
    return r;
}

// A level: CN doubles per texel, continuous; texel i stored at index i + origin (margins as
// pyramidLayout's).
struct Level {
    int rows = 0, cols = 0, cn = 0, origin = 0;  // stored sizes
    std::vector<double> data;
    Vec4 at(int row, int col) const {
        Vec4 f;
        for (int c = 0; c < cn; ++c)
            f.v[c] = data[(static_cast<size_t>(row) * cols + col) * cn + c];
        return f;
    }
};

// The inverse map at output pixel (x, y): source position u and Jacobian K = du/dx.
bool ewa_inverse_map(const GatherPlan& plan, int x, int y, double u[2], double K[4]) {
    if (plan.homography && borderDefinesEverywhere(plan.border)) {
        return ewa_projective_map_folded(plan.N, x, y, plan.src_size.width, plan.src_size.height,
                                         plan.border, u, K);
    }
    if (plan.homography) return ewa_projective_map(plan.N, x, y, u, K);
    return ewa_map_at(plan.map.ptr<cv::Vec2f>(), x, y, plan.map.cols, plan.map.rows, plan.map.cols,
                      u, K);
}

// The filter's exact weight at squared radius q (the kernels read it from the plan's table):
// the Gaussian shifted to zero at the cut-off, or a table filter's radial weight.
double ewa_filter_weight(const GatherFilter& f, double q) {
    if (q >= f.cutoff2) return 0.0;
    if (f.kind == EWA_FILTER_GAUSSIAN) return std::exp(-0.5 * q) - std::exp(-0.5 * f.cutoff2);
    return filterWeight(f.filter, std::sqrt(q));
}

// Sums w * f over the level's texels inside the ellipse q = d^T V^-1 d <= r^2, line by line
// (rows); *lo, *hi get the range of the positively weighted texels. Returns the weight sum.
double ewa_filter_level(const Level& level, const GatherPlan& plan, double u, double v, double V00,
                        double V01, double V11, double det, const Vec4& bval, Vec4* acc, Vec4* lo,
                        Vec4* hi, int* texels) {
    const GatherFilter& f = plan.filter;
    const int border = plan.border;
    const double inv_det = 1 / det;
    const double a = V11 * inv_det, b = -V01 * inv_det, c = V00 * inv_det;
    const double inv_a = 1 / a, b_over_a = b * inv_a, a_r2 = a * f.cutoff2;
    for (int ch = 0; ch < 4; ++ch) {
        lo->v[ch] = HUGE_VAL;
        hi->v[ch] = -HUGE_VAL;
    }
    double half_v = ewa_half_extent(f.cutoff2, V11);
    // An ellipse reaching beyond +-2^30 texels names no texel a level holds: a position that
    // a degenerate map puts beyond what double can fold (past 2^53 periods), or a footprint
    // as wide. It gets no weight, and its bounds are not converted to int (out of range, that
    // is undefined) nor walked.
    constexpr double kMaxReach = 1073741824.0;
    if (!(std::abs(v) + half_v < kMaxReach &&
          std::abs(u) + ewa_half_extent(f.cutoff2, V00) < kMaxReach)) {
        *acc = Vec4();
        return 0;
    }
    int j0 = static_cast<int>(std::ceil(v - half_v)), j1 = static_cast<int>(std::floor(v + half_v));
    if (border == EWA_BORDER_TRANSPARENT) {
        j0 = std::max(j0, 0);
        j1 = std::min(j1, level.rows - 1);
    }
    double wsum = 0, wneg = 0;
    Vec4 sum, sum_neg;
    for (int j = j0; j <= j1; ++j) {
        double dj = j - v;
        int i0, i1;
        ewa_line_interval(dj, u, b_over_a, a_r2, inv_det, inv_a, &i0, &i1);
        if (i1 < i0) continue;
        int row = ewa_border_index(j, level.rows, border);
        if (border == EWA_BORDER_TRANSPARENT) {
            i0 = std::max(i0, 0);
            i1 = std::min(i1, level.cols - 1);
        }
        for (int i = i0; i <= i1; ++i) {
            double di = i - u;
            double q = a * di * di + 2 * b * di * dj + c * dj * dj;
            double w = ewa_filter_weight(f, q);
            int col = ewa_border_index(i, level.cols, border);
            Vec4 t;
            if (row >= 0 && col >= 0) {
                t = level.at(row, col);
            } else if (border == EWA_BORDER_CONSTANT) {
                t = bval;
            } else {
                continue;
            }
            if (w > 0 || f.kind == EWA_FILTER_GAUSSIAN) {
                sum += w * t;
                wsum += w;
                for (int ch = 0; ch < 4; ++ch) {
                    lo->v[ch] = std::min(lo->v[ch], t.v[ch]);
                    hi->v[ch] = std::max(hi->v[ch], t.v[ch]);
                }
            } else {
                sum_neg += w * t;
                wneg += w;
            }
        }
        *texels += std::max(i1 - i0 + 1, 0);
    }
    // The negative lobes weigh at most EWA_MAX_NEGATIVE_SHARE of the positive weight.
    double lambda = wneg < 0 ? std::min(1.0, -EWA_MAX_NEGATIVE_SHARE * wsum / wneg) : 1.0;
    sum += lambda * sum_neg;
    wsum += lambda * wneg;
    *acc = sum;
    return wsum;
}

// ewa_filter_level on level L, normalised by the weight, clamped to the positively weighted
// texels' range with anti-ringing (table filters).
bool ewa_filter_normalised(const std::vector<Level>& levels, const GatherPlan& plan, int L,
                           double u, double v, double V00, double V01, double V11, double det,
                           const Vec4& bval, Vec4* out, int* texels) {
    Vec4 acc, lo, hi;
    double wsum =
        ewa_filter_level(levels[L], plan, u, v, V00, V01, V11, det, bval, &acc, &lo, &hi, texels);
    if (!(wsum > 0)) return false;
    *out = (1 / wsum) * acc;
    if (plan.filter.kind == EWA_FILTER_TABLE && plan.filter.anti_ringing) {
        for (int ch = 0; ch < 4; ++ch) {
            out->v[ch] = std::min(std::max(out->v[ch], lo.v[ch]), hi.v[ch]);
        }
    }
    return true;
}

// Level L with V given in level-0 texels^2: V / 4^L less the level's own blur, floored.
bool ewa_sample_level(const std::vector<Level>& levels, const GatherPlan& plan, int L,
                      const double u[2], double V00, double V01, double V11, const Vec4& bval,
                      Vec4* out, int* texels) {
    const GatherFilter& f = plan.filter;
    double v00, v01, v11;
    ewa_level_variance(V00, V01, V11, L, f.prefilter_scale, f.level_floor, &v00, &v01, &v11);
    double inv = std::ldexp(1.0, -L), origin = levels[L].origin;
    return ewa_filter_normalised(levels, plan, L, u[0] * inv + origin, u[1] * inv + origin, v00,
                                 v01, v11, v00 * v11 - v01 * v01, bval, out, texels);
}

// Level L+1 (of stored size `size`, texel 0 at `origin`) from level L.
Level ewa_pyr_down(const Level& src, cv::Size size, int origin, int border, const Vec4& bval) {
    static const double taps[5] = {1 / 16., 4 / 16., 6 / 16., 4 / 16., 1 / 16.};
    Level dst;
    dst.rows = size.height;
    dst.cols = size.width;
    dst.cn = src.cn;
    dst.origin = origin;
    dst.data.resize(static_cast<size_t>(dst.rows) * dst.cols * dst.cn);
    for (int y = 0; y < dst.rows; ++y) {
        for (int x = 0; x < dst.cols; ++x) {
            int cx = 2 * (x - origin) + src.origin, cy = 2 * (y - origin) + src.origin;
            Vec4 acc;
            double wsum = 0;
            for (int b = 0; b < 5; ++b) {
                int j = ewa_border_index(cy + b - 2, src.rows, border);
                for (int a = 0; a < 5; ++a) {
                    double w = taps[a] * taps[b];
                    int i = ewa_border_index(cx + a - 2, src.cols, border);
                    if (i >= 0 && j >= 0) {
                        acc += w * src.at(j, i);
                        wsum += w;
                    } else if (border == EWA_BORDER_CONSTANT) {
                        acc += w * bval;
                        wsum += w;
                    }
                }
            }
            for (int c = 0; c < dst.cn; ++c) {
                dst.data[(static_cast<size_t>(y) * dst.cols + x) * dst.cn + c] = acc.v[c] / wsum;
            }
        }
    }
    return dst;
}

// Level 0 in the working colour space (ewa_pyr_convert, by the exact transfer function), then
// the levels the plan uses.
std::vector<Level> buildLevels(const GatherPlan& plan, const cv::Mat& src, const Vec4& bval) {
    Level base;
    base.rows = src.rows;
    base.cols = src.cols;
    base.cn = src.channels();
    cv::Mat as_double;
    src.convertTo(as_double, CV_64F);
    base.data.assign(as_double.ptr<double>(),
                     as_double.ptr<double>() + as_double.total() * base.cn);
    if (plan.colour.active()) {
        for (size_t i = 0; i < base.data.size(); i += base.cn) {
            cv::Scalar v;
            for (int c = 0; c < base.cn; ++c) v[c] = base.data[i + c];
            v = toWorkingSpace(v, plan.colour, src.depth(), base.cn);
            for (int c = 0; c < base.cn; ++c) base.data[i + c] = v[c];
        }
    }
    std::vector<Level> levels{base};
    PyramidLayout layout = pyramidLayout(src.size(), base.cn, plan.num_levels, plan.border);
    for (size_t L = 1; L < layout.sizes.size(); ++L) {
        levels.push_back(
            ewa_pyr_down(levels.back(), layout.sizes[L], layout.origins[L], plan.border, bval));
    }
    return levels;
}

// Anisotropy clamp, level choice, two levels blended (EWA_BLENDS_LEVELS; else the finer).
bool ewa_sample_pyramid(const std::vector<Level>& levels, const GatherPlan& plan, const double u[2],
                        double V00, double V01, double V11, double detV, const Vec4& bval,
                        Vec4* result, int* texels) {
    const GatherFilter& f = plan.filter;
    double lmin;
    const double lmin_c = ewa_clamp_anisotropy(&V00, &V01, &V11, &detV, f.max_aniso2, &lmin);
    int top = static_cast<int>(levels.size()) - 1;
    double level = std::max(ewa_pyramid_level(lmin, lmin_c, f.level_target), 0.0);
    int L0 = std::min(static_cast<int>(std::floor(level)), top);
    double t = EWA_BLENDS_LEVELS(f.kind) && L0 < top ? level - L0 : 0.0;
    if (L0 == top && level > top) {
        double shrink = std::exp2(2 * (top - level));
        V00 *= shrink;
        V01 *= shrink;
        V11 *= shrink;
    }
    if (level == 0) {  // level 0 as it is
        return ewa_filter_normalised(levels, plan, 0, u[0], u[1], V00, V01, V11, detV, bval, result,
                                     texels);
    }
    Vec4 fine, coarse;
    bool has_fine = ewa_sample_level(levels, plan, L0, u, V00, V01, V11, bval, &fine, texels);
    bool has_coarse =
        t > 0 && ewa_sample_level(levels, plan, L0 + 1, u, V00, V01, V11, bval, &coarse, texels);
    if (has_fine && has_coarse) {
        *result = (1 - t) * fine;
        *result += t * coarse;
    } else if (has_fine || has_coarse) {
        *result = has_fine ? fine : coarse;
    }
    return has_fine || has_coarse;
}

// One output pixel, as ewa_gather computes it. Returns false when nothing had weight.
bool ewa_gather_pixel(const std::vector<Level>& levels, const GatherPlan& plan, int x, int y,
                      const Vec4& bval, Vec4* result, int* texels) {
    double u[2], K[4];
    bool have = ewa_inverse_map(plan, x, y, u, K);
    if (have && plan.border == cv::BORDER_TRANSPARENT) {
        have = u[0] >= -0.5 && u[1] >= -0.5 && u[0] < levels[0].cols - 0.5 &&
               u[1] < levels[0].rows - 0.5;
    }
    const GatherFilter& f = plan.filter;
    double V00, V01, V11, detV;
    if (!have || !ewa_source_variance(f.kind, K, f.sigma_h2, f.sigma_r2, &V00, &V01, &V11, &detV)) {
        return false;
    }
    if (!plan.pyramid) {
        return ewa_half_extent(f.cutoff2, V00) < EWA_COORD_LIMIT &&
               ewa_half_extent(f.cutoff2, V11) < EWA_COORD_LIMIT &&
               ewa_filter_normalised(levels, plan, 0, u[0], u[1], V00, V01, V11, detV, bval, result,
                                     texels);
    }
    return ewa_sample_pyramid(levels, plan, u, V00, V01, V11, detV, bval, result, texels);
}

// The filtered value back from the working colour space, by the exact transfer function.
Vec4 ewa_encode_colour(const GatherPlan& plan, const Vec4& f) {
    const int depth = CV_MAT_DEPTH(plan.src_type), cn = CV_MAT_CN(plan.src_type);
    cv::Scalar e =
        fromWorkingSpace(cv::Scalar(f.v[0], f.v[1], f.v[2], f.v[3]), plan.colour, depth, cn);
    Vec4 r;
    for (int c = 0; c < 4; ++c) r.v[c] = e[c];
    return r;
}

template <typename T>
void storePixel(cv::Mat& dst, int x, int y, const double f[4]) {
    T* d = dst.ptr<T>(y) + x * dst.channels();
    for (int c = 0; c < dst.channels(); ++c) d[c] = cv::saturate_cast<T>(f[c]);
}

}  // namespace

void ewa_store(cv::Mat& dst, int x, int y, const double f[4]) {
    switch (dst.depth()) {
        case CV_8U:
            storePixel<uchar>(dst, x, y, f);
            break;
        case CV_16U:
            storePixel<ushort>(dst, x, y, f);
            break;
        default:
            storePixel<float>(dst, x, y, f);
    }
}

void gatherReference(const GatherPlan& plan, const cv::Mat& src, cv::Mat& dst, cv::Mat* counts) {
    Vec4 bval;
    for (int c = 0; c < 4; ++c) bval.v[c] = plan.working_border[c];
    std::vector<Level> levels = buildLevels(plan, src, bval);
    if (counts) counts->create(dst.size(), CV_32SC1);
    for (int y = 0; y < dst.rows; ++y) {
        for (int x = 0; x < dst.cols; ++x) {
            Vec4 result = bval;
            int texels = 0;
            bool hit = ewa_gather_pixel(levels, plan, x, y, bval, &result, &texels);
            if (counts) counts->at<int>(y, x) = texels;
            if (!hit && plan.border == cv::BORDER_TRANSPARENT) continue;
            if (plan.colour.active()) result = ewa_encode_colour(plan, result);
            ewa_store(dst, x, y, result.v);
        }
    }
}

}  // namespace detail
}  // namespace ewa
