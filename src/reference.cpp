// The CPU reference of the gather: the kernels' algorithm in plain C++ double precision,
// one helper per kernel helper, with the same names and argument order
// (kernels/common.cl, kernels/gather.cl, kernels/pyramid.cl). The tests' oracle.
#include "reference.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "colour.hpp"
#include "filters.hpp"
#include "gather_spec.hpp"
#include "kernels.hpp"
#include "pyramid.hpp"

namespace ewa {
namespace detail {

void ewa_homography_jacobian(const cv::Matx33d& N, double x, double y, double p2, double u[2],
                             double K[4]) {
    const double* n = N.val;
    u[0] = (n[0] * x + n[1] * y + n[2]) / p2;
    u[1] = (n[3] * x + n[4] * y + n[5]) / p2;
    K[0] = (n[0] - u[0] * n[6]) / p2;
    K[1] = (n[1] - u[0] * n[7]) / p2;
    K[2] = (n[3] - u[1] * n[6]) / p2;
    K[3] = (n[4] - u[1] * n[7]) / p2;
}

bool ewa_inverse_map_homography(const cv::Matx33d& N, double x, double y, double u[2],
                                double K[4]) {
    const double* n = N.val;
    double p2 = n[6] * x + n[7] * y + n[8];
    if (!(p2 > EWA_HORIZON_EPS * (std::abs(n[6] * x) + std::abs(n[7] * y) + std::abs(n[8])))) {
        return false;
    }
    ewa_homography_jacobian(N, x, y, p2, u, K);
    return std::abs(u[0]) < EWA_COORD_LIMIT && std::abs(u[1]) < EWA_COORD_LIMIT;
}

double ewa_max_eigenvalue(double V00, double V01, double V11) {
    return 0.5 * (V00 + V11) + std::hypot(0.5 * (V00 - V11), V01);
}

namespace {

// ewa_set_eigenvalues: the eigenvalues l1 >= l2 of V replaced by c1, c2.
void ewa_set_eigenvalues(double* V00, double* V01, double* V11, double l1, double l2, double c1,
                         double c2) {
    double s = l1 > l2 ? (c1 - c2) / (l1 - l2) : 0;
    *V00 = c2 + s * (*V00 - l2);
    *V01 = s * *V01;
    *V11 = c2 + s * (*V11 - l2);
}

}  // namespace

bool ewa_source_variance(const Params& p, const double K[4], double* V00, double* V01, double* V11,
                         double* detV) {
    if (p.filter != Filter::Gaussian) {
        // K K^T with its eigenvalues raised to at least 1 (ImageMagick's clamp).
        *V00 = K[0] * K[0] + K[1] * K[1];
        *V01 = K[0] * K[2] + K[1] * K[3];
        *V11 = K[2] * K[2] + K[3] * K[3];
        double detK = K[0] * K[3] - K[1] * K[2];
        double l1 = ewa_max_eigenvalue(*V00, *V01, *V11);
        double l2 = l1 > 0 ? detK * detK / l1 : 0;
        double c1 = std::max(l1, 1.0), c2 = std::max(l2, 1.0);
        ewa_set_eigenvalues(V00, V01, V11, l1, l2, c1, c2);
        *detV = c1 * c2;
        return std::isfinite(*V00 + *V11 + *detV);
    }
    double sh2 = p.sigma_h * p.sigma_h, sr2 = p.sigma_r * p.sigma_r;
    *V00 = sh2 * (K[0] * K[0] + K[1] * K[1]) + sr2;
    *V01 = sh2 * (K[0] * K[2] + K[1] * K[3]);
    *V11 = sh2 * (K[2] * K[2] + K[3] * K[3]) + sr2;
    double detK = K[0] * K[3] - K[1] * K[2];
    *detV = sh2 * sh2 * detK * detK + sr2 * (*V00 + *V11 - sr2);
    return std::isfinite(*V00 + *V11 + *detV);
}

int ewa_border_index(int i, int n, int border) {
    switch (border) {
        case EWA_BORDER_REPLICATE:
            return std::min(std::max(i, 0), n - 1);
        case EWA_BORDER_REFLECT: {
            int period = 2 * n, k = i % period;
            k = k < 0 ? k + period : k;
            return k < n ? k : period - 1 - k;
        }
        case EWA_BORDER_REFLECT_101: {
            if (n == 1) return 0;
            int period = 2 * n - 2, k = i % period;
            k = k < 0 ? k + period : k;
            return k < n ? k : period - k;
        }
        case EWA_BORDER_WRAP: {
            int k = i % n;
            return k < 0 ? k + n : k;
        }
        default:
            return (i >= 0 && i < n) ? i : -1;
    }
}

bool ewa_map_valid(const cv::Vec2f& m) {
    return std::abs(m[0]) < EWA_COORD_LIMIT && std::abs(m[1]) < EWA_COORD_LIMIT;
}

cv::Vec2d ewa_map_derivative(const cv::Mat& map, int x, int y, int dx, int dy) {
    cv::Vec2d centre = map.at<cv::Vec2f>(y, x);
    int pos = dx ? x : y, n = dx ? map.cols : map.rows;
    bool has_prev = pos > 0 && ewa_map_valid(map.at<cv::Vec2f>(y - dy, x - dx));
    bool has_next = pos + 1 < n && ewa_map_valid(map.at<cv::Vec2f>(y + dy, x + dx));
    cv::Vec2d prev = has_prev ? cv::Vec2d(map.at<cv::Vec2f>(y - dy, x - dx)) : centre;
    cv::Vec2d next = has_next ? cv::Vec2d(map.at<cv::Vec2f>(y + dy, x + dx)) : centre;
    if (has_prev && has_next) return 0.5 * (next - prev);
    return next - prev;  // one-sided, or zero when neither neighbour is valid
}

bool ewa_map_at(const cv::Mat& map, int x, int y, double m[2], double J[4]) {
    cv::Vec2f c = map.at<cv::Vec2f>(y, x);
    if (!ewa_map_valid(c)) return false;
    m[0] = c[0];
    m[1] = c[1];
    cv::Vec2d d_dx = ewa_map_derivative(map, x, y, 1, 0);
    cv::Vec2d d_dy = ewa_map_derivative(map, x, y, 0, 1);
    J[0] = d_dx[0];
    J[1] = d_dy[0];
    J[2] = d_dx[1];
    J[3] = d_dy[1];
    return true;
}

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

bool ewa_inverse_map_remap(const cv::Mat& map, int x, int y, double u[2], double K[4]) {
    return ewa_map_at(map, x, y, u, K);
}

// The weight at squared radius q: the shifted Gaussian, or a table filter's exact weight.
double ewa_weight(Filter filter, double q, double cutoff2) {
    if (filter == Filter::Gaussian)
        return std::max(std::exp(-0.5 * q) - std::exp(-0.5 * cutoff2), 0.0);
    return q >= cutoff2 ? 0.0 : filterWeight(filter, std::sqrt(q));
}

double ewa_filter_level(const Level& level, double u, double v, double V00, double V01, double V11,
                        double det, double cutoff2, Filter filter, int border, const Vec4& bval,
                        Vec4* acc, Vec4* lo, Vec4* hi, int* texels) {
    double a = V11 / det, b = -V01 / det, c = V00 / det;
    for (int ch = 0; ch < 4; ++ch) {
        lo->v[ch] = HUGE_VAL;
        hi->v[ch] = -HUGE_VAL;
    }
    double half_v = std::sqrt(cutoff2 * V11);
    int j0 = static_cast<int>(std::ceil(v - half_v)), j1 = static_cast<int>(std::floor(v + half_v));
    if (border == EWA_BORDER_TRANSPARENT) {
        j0 = std::max(j0, 0);
        j1 = std::min(j1, level.rows - 1);
    }
    double wsum = 0, wneg = 0;
    Vec4 sum, sum_neg;
    for (int j = j0; j <= j1; ++j) {
        double dj = j - v;
        double disc = b * b * dj * dj - a * (c * dj * dj - cutoff2);
        if (disc < 0) continue;
        double s = std::sqrt(disc);
        int i0 = static_cast<int>(std::ceil(u + (-b * dj - s) / a));
        int i1 = static_cast<int>(std::floor(u + (-b * dj + s) / a));
        int row = ewa_border_index(j, level.rows, border);
        if (border == EWA_BORDER_TRANSPARENT) {
            i0 = std::max(i0, 0);
            i1 = std::min(i1, level.cols - 1);
        }
        for (int i = i0; i <= i1; ++i) {
            double di = i - u;
            double q = a * di * di + 2 * b * di * dj + c * dj * dj;
            double w = ewa_weight(filter, q, cutoff2);
            int col = ewa_border_index(i, level.cols, border);
            Vec4 f;
            if (row >= 0 && col >= 0) {
                f = level.at(row, col);
            } else if (border == EWA_BORDER_CONSTANT) {
                f = bval;
            } else {
                continue;
            }
            if (w > 0 || filter == Filter::Gaussian) {
                sum += w * f;
                wsum += w;
                for (int ch = 0; ch < 4; ++ch) {
                    lo->v[ch] = std::min(lo->v[ch], f.v[ch]);
                    hi->v[ch] = std::max(hi->v[ch], f.v[ch]);
                }
            } else {
                sum_neg += w * f;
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

// ewa_filter_normalised: ewa_filter_level on level L, normalised by the weight, clamped to
// the positively weighted texels' range with anti-ringing (table filters).
bool ewa_filter_normalised(const std::vector<Level>& levels, const GatherSpec& spec, int L,
                           double u, double v, double V00, double V01, double V11, double det,
                           const Vec4& bval, Vec4* out, int* texels) {
    const Params& p = spec.params;
    const double support = filterSupport(p.filter, p);
    Vec4 acc, lo, hi;
    double wsum = ewa_filter_level(levels[L], u, v, V00, V01, V11, det, support * support, p.filter,
                                   spec.border, bval, &acc, &lo, &hi, texels);
    if (!(wsum > 0)) return false;
    *out = (1 / wsum) * acc;
    if (p.filter != Filter::Gaussian && p.anti_ringing) {
        for (int ch = 0; ch < 4; ++ch) {
            out->v[ch] = std::min(std::max(out->v[ch], lo.v[ch]), hi.v[ch]);
        }
    }
    return true;
}

bool ewa_sample_level(const std::vector<Level>& levels, const GatherSpec& spec, int L,
                      const double u[2], double V00, double V01, double V11, const Vec4& bval,
                      Vec4* out, int* texels) {
    double scale = std::ldexp(1.0, -2 * L);
    double prefiltered = (1 - scale) / 3 * filterPrefilterScale(spec.params.filter);
    double v00 = V00 * scale - prefiltered, v01 = V01 * scale, v11 = V11 * scale - prefiltered;
    double lmin = 0.5 * (v00 + v11) - std::hypot(0.5 * (v00 - v11), v01);
    double lift = std::max(filterLevelFloor(spec.params.filter, spec.params) - lmin, 0.0);
    v00 += lift;
    v11 += lift;
    double inv = std::ldexp(1.0, -L), origin = levels[L].origin;
    return ewa_filter_normalised(levels, spec, L, u[0] * inv + origin, u[1] * inv + origin, v00,
                                 v01, v11, v00 * v11 - v01 * v01, bval, out, texels);
}

// ewa_pyr_down: level L+1 (of stored size `size`, texel 0 at `origin`) from level L.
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

std::vector<Level> buildLevels(const cv::Mat& src, const GatherSpec& spec, const Vec4& bval) {
    Level base;
    base.rows = src.rows;
    base.cols = src.cols;
    base.cn = src.channels();
    cv::Mat as_double;
    src.convertTo(as_double, CV_64F);
    base.data.assign(as_double.ptr<double>(),
                     as_double.ptr<double>() + as_double.total() * base.cn);
    // Into the working colour space (ewa_pyr_convert), by the exact transfer function.
    const ColourSpace cs = colourSpace(spec.params, src.type());
    if (cs.active()) {
        for (size_t i = 0; i < base.data.size(); i += base.cn) {
            cv::Scalar v;
            for (int c = 0; c < base.cn; ++c) v[c] = base.data[i + c];
            v = toWorkingSpace(v, cs, src.depth(), base.cn);
            for (int c = 0; c < base.cn; ++c) base.data[i + c] = v[c];
        }
    }
    std::vector<Level> levels{base};
    PyramidLayout layout = pyramidLayout(src.size(), base.cn, spec.num_levels, spec.border);
    for (size_t L = 1; L < layout.sizes.size(); ++L) {
        levels.push_back(
            ewa_pyr_down(levels.back(), layout.sizes[L], layout.origins[L], spec.border, bval));
    }
    return levels;
}

// ewa_sample_pyramid: anisotropy clamp, level choice, two levels blended.
bool ewa_sample_pyramid(const std::vector<Level>& levels, const GatherSpec& spec, const double u[2],
                        double V00, double V01, double V11, double detV, const Vec4& bval,
                        Vec4* result, int* texels) {
    const Params& p = spec.params;
    double lmax = ewa_max_eigenvalue(V00, V01, V11);
    double lmin = detV / lmax;
    double max_aniso2 = p.max_anisotropy * p.max_anisotropy;
    if (lmax > max_aniso2 * lmin) {
        double lmin_new = lmax / max_aniso2;
        ewa_set_eigenvalues(&V00, &V01, &V11, lmax, lmin, lmax, lmin_new);
        lmin = lmin_new;
        detV = lmax * lmin_new;
    }
    int top = static_cast<int>(levels.size()) - 1;
    double level = std::max(0.5 * std::log2(lmin / filterLevelTarget(p.filter)), 0.0);
    int L0 = std::min(static_cast<int>(std::floor(level)), top);
    double t = L0 < top ? level - L0 : 0.0;
    if (L0 == top && level > top) {
        double shrink = std::exp2(2 * (top - level));
        V00 *= shrink;
        V01 *= shrink;
        V11 *= shrink;
    }
    if (level == 0) {  // level 0 as it is
        return ewa_filter_normalised(levels, spec, 0, u[0], u[1], V00, V01, V11, detV, bval, result,
                                     texels);
    }
    Vec4 fine, coarse;
    bool has_fine = ewa_sample_level(levels, spec, L0, u, V00, V01, V11, bval, &fine, texels);
    bool has_coarse =
        t > 0 && ewa_sample_level(levels, spec, L0 + 1, u, V00, V01, V11, bval, &coarse, texels);
    if (has_fine && has_coarse) {
        *result = (1 - t) * fine;
        *result += t * coarse;
    } else if (has_fine || has_coarse) {
        *result = has_fine ? fine : coarse;
    }
    return has_fine || has_coarse;
}

// One output pixel, as ewa_gather computes it. Returns false when nothing had weight.
bool gatherPixel(const std::vector<Level>& levels, const GatherSpec& spec, int x, int y,
                 const Vec4& bval, Vec4* result, int* texels) {
    double u[2], K[4];
    bool have = spec.homography ? ewa_inverse_map_homography(spec.N, x, y, u, K)
                                : ewa_inverse_map_remap(spec.map, x, y, u, K);
    if (have && spec.border == cv::BORDER_TRANSPARENT) {
        have = u[0] >= -0.5 && u[1] >= -0.5 && u[0] < levels[0].cols - 0.5 &&
               u[1] < levels[0].rows - 0.5;
    }
    if (!have) return false;
    double V00, V01, V11, detV;
    if (!ewa_source_variance(spec.params, K, &V00, &V01, &V11, &detV)) return false;
    if (!spec.params.pyramid) {
        double support = filterSupport(spec.params.filter, spec.params);
        double cutoff2 = support * support;
        return std::sqrt(cutoff2 * V00) < EWA_COORD_LIMIT &&
               std::sqrt(cutoff2 * V11) < EWA_COORD_LIMIT &&
               ewa_filter_normalised(levels, spec, 0, u[0], u[1], V00, V01, V11, detV, bval, result,
                                     texels);
    }
    return ewa_sample_pyramid(levels, spec, u, V00, V01, V11, detV, bval, result, texels);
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

void gatherReference(const cv::Mat& src, cv::Mat& dst, const GatherSpec& spec, cv::Mat* counts) {
    const ColourSpace cs = colourSpace(spec.params, src.type());
    const cv::Scalar working = toWorkingSpace(spec.border_value, cs, src.depth(), src.channels());
    Vec4 bval;
    for (int c = 0; c < 4; ++c) bval.v[c] = working[c];
    std::vector<Level> levels = buildLevels(src, spec, bval);
    if (counts) counts->create(dst.size(), CV_32SC1);
    for (int y = 0; y < dst.rows; ++y) {
        for (int x = 0; x < dst.cols; ++x) {
            Vec4 result = bval;
            int texels = 0;
            bool hit = gatherPixel(levels, spec, x, y, bval, &result, &texels);
            if (counts) counts->at<int>(y, x) = texels;
            if (!hit && spec.border == cv::BORDER_TRANSPARENT) continue;
            if (cs.active()) {  // ewa_encode_colour
                cv::Scalar f =
                    fromWorkingSpace(cv::Scalar(result.v[0], result.v[1], result.v[2], result.v[3]),
                                     cs, src.depth(), src.channels());
                for (int c = 0; c < 4; ++c) result.v[c] = f[c];
            }
            ewa_store(dst, x, y, result.v);
        }
    }
}

}  // namespace detail
}  // namespace ewa
