#include "geometry/geometry.hpp"

#include <algorithm>
#include <cmath>

#include "runtime/kernels.hpp"

namespace ewa {
namespace detail {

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

bool ewa_projective_map(const cv::Matx33d& H, double x, double y, double p[2], double J[4]) {
    const double* h = H.val;
    double p2 = h[6] * x + h[7] * y + h[8];
    if (!(p2 > EWA_HORIZON_EPS * (std::abs(h[6] * x) + std::abs(h[7] * y) + std::abs(h[8])))) {
        return false;
    }
    p[0] = (h[0] * x + h[1] * y + h[2]) / p2;
    p[1] = (h[3] * x + h[4] * y + h[5]) / p2;
    if (!(std::abs(p[0]) < EWA_COORD_LIMIT && std::abs(p[1]) < EWA_COORD_LIMIT)) return false;
    J[0] = (h[0] - p[0] * h[6]) / p2;
    J[1] = (h[1] - p[0] * h[7]) / p2;
    J[2] = (h[3] - p[1] * h[6]) / p2;
    J[3] = (h[4] - p[1] * h[7]) / p2;
    return true;
}

double ewa_fold_period(double p, double n) { return p - n * std::floor((p + 0.5) / n); }

double ewa_fold_position(double p, int n, int border) {
    if (border == EWA_BORDER_WRAP) return ewa_fold_period(p, n);
    if (border == EWA_BORDER_REFLECT) return ewa_fold_period(p, 2.0 * n);
    if (border == EWA_BORDER_REFLECT_101) return ewa_fold_period(p, n > 1 ? 2.0 * n - 2.0 : 1.0);
    double hi = (n - 1) + EWA_REPLICATE_REACH, lo = -EWA_REPLICATE_REACH;
    return p > hi ? hi + (p - std::floor(p)) : p < lo ? lo - (std::ceil(p) - p) : p;
}

bool ewa_projective_map_folded(const cv::Matx33d& H, double x, double y, int cols, int rows,
                               int border, double p[2], double J[4]) {
    const double* h = H.val;
    double p2 = h[6] * x + h[7] * y + h[8];
    if (!(p2 > EWA_HORIZON_EPS * (std::abs(h[6] * x) + std::abs(h[7] * y) + std::abs(h[8])))) {
        return false;
    }
    double px = (h[0] * x + h[1] * y + h[2]) / p2;
    double py = (h[3] * x + h[4] * y + h[5]) / p2;
    if (!(std::isfinite(px) && std::isfinite(py))) return false;
    J[0] = (h[0] - px * h[6]) / p2;
    J[1] = (h[1] - px * h[7]) / p2;
    J[2] = (h[3] - py * h[6]) / p2;
    J[3] = (h[4] - py * h[7]) / p2;
    p[0] = std::abs(px) >= EWA_FOLD_FROM ? ewa_fold_position(px, cols, border) : px;
    p[1] = std::abs(py) >= EWA_FOLD_FROM ? ewa_fold_position(py, rows, border) : py;
    return true;
}

bool ewa_map_valid(const cv::Vec2f& m) {
    return std::abs(m[0]) < EWA_COORD_LIMIT && std::abs(m[1]) < EWA_COORD_LIMIT;
}

cv::Vec2d ewa_map_derivative(const cv::Vec2f* map, int idx, int pos, int n, int stride,
                             const cv::Vec2d& centre) {
    bool has_prev = pos > 0 && ewa_map_valid(map[idx - stride]);
    bool has_next = pos + 1 < n && ewa_map_valid(map[idx + stride]);
    if (has_prev && has_next)
        return 0.5 * (cv::Vec2d(map[idx + stride]) - cv::Vec2d(map[idx - stride]));
    if (has_next) return cv::Vec2d(map[idx + stride]) - centre;
    if (has_prev) return centre - cv::Vec2d(map[idx - stride]);
    return cv::Vec2d(0, 0);
}

bool ewa_map_at(const cv::Vec2f* map, int x, int y, int cols, int rows, int step, double m[2],
                double J[4]) {
    int idx = y * step + x;
    cv::Vec2f c = map[idx];
    if (!ewa_map_valid(c)) return false;
    m[0] = c[0];
    m[1] = c[1];
    cv::Vec2d d_dx = ewa_map_derivative(map, idx, x, cols, 1, cv::Vec2d(c));
    cv::Vec2d d_dy = ewa_map_derivative(map, idx, y, rows, step, cv::Vec2d(c));
    J[0] = d_dx[0];
    J[1] = d_dy[0];
    J[2] = d_dx[1];
    J[3] = d_dy[1];
    return true;
}

double ewa_max_eigenvalue(double V00, double V01, double V11) {
    return 0.5 * (V00 + V11) + std::hypot(0.5 * (V00 - V11), V01);
}

double ewa_min_eigenvalue(double V00, double V01, double V11) {
    return 0.5 * (V00 + V11) - std::hypot(0.5 * (V00 - V11), V01);
}

void ewa_set_eigenvalues(double* V00, double* V01, double* V11, double l1, double l2, double c1,
                         double c2) {
    double s = l1 > l2 ? (c1 - c2) / (l1 - l2) : 0;
    *V00 = c2 + s * (*V00 - l2);
    *V01 = s * *V01;
    *V11 = c2 + s * (*V11 - l2);
}

void ewa_gaussian_variance(const double J[4], double s2, double t2, double* V00, double* V01,
                           double* V11, double* detV) {
    *V00 = s2 * (J[0] * J[0] + J[1] * J[1]) + t2;
    *V01 = s2 * (J[0] * J[2] + J[1] * J[3]);
    *V11 = s2 * (J[2] * J[2] + J[3] * J[3]) + t2;
    double detJ = J[0] * J[3] - J[1] * J[2];
    *detV = s2 * s2 * detJ * detJ + t2 * (*V00 + *V11 - t2);
}

bool ewa_source_variance(int filter, const double K[4], double sigma_h2, double sigma_r2,
                         double* V00, double* V01, double* V11, double* detV) {
    if (filter == EWA_FILTER_TABLE) {
        *V00 = K[0] * K[0] + K[1] * K[1];
        *V01 = K[0] * K[2] + K[1] * K[3];
        *V11 = K[2] * K[2] + K[3] * K[3];
        double detK = K[0] * K[3] - K[1] * K[2];
        double l1 = ewa_max_eigenvalue(*V00, *V01, *V11);
        double l2 = l1 > 0 ? detK * detK / l1 : 0;  // without cancellation
        double c1 = std::max(l1, 1.0), c2 = std::max(l2, 1.0);
        ewa_set_eigenvalues(V00, V01, V11, l1, l2, c1, c2);
        *detV = c1 * c2;
    } else {
        ewa_gaussian_variance(K, sigma_h2, sigma_r2, V00, V01, V11, detV);
    }
    return std::isfinite(*V00 + *V11 + *detV);
}

double ewa_clamp_anisotropy(double* V00, double* V01, double* V11, double* detV, double max_aniso2,
                            double* lmin0) {
    const double lmax = ewa_max_eigenvalue(*V00, *V01, *V11);
    double lmin = *detV / lmax;
    *lmin0 = lmin;
    if (lmax > max_aniso2 * lmin) {
        const double lmin_new = lmax / max_aniso2;
        ewa_set_eigenvalues(V00, V01, V11, lmax, lmin, lmax, lmin_new);
        lmin = lmin_new;
        *detV = lmax * lmin_new;
    }
    return lmin;
}

double ewa_pyramid_level(double lmin, double lmin_c, double target) {
    const double aim =
        std::max(target * (lmin / lmin_c), std::min<double>(EWA_LEVEL_TARGET_MIN, target));
    return 0.5 * std::log2(lmin_c / aim);
}

void ewa_level_variance(double V00, double V01, double V11, int L, double prefilter_scale,
                        double level_floor, double* v00, double* v01, double* v11) {
    const double scale = std::ldexp(1.0, -2 * L);
    const double prefiltered = (1 - scale) / 3 * prefilter_scale;
    *v00 = V00 * scale - prefiltered;
    *v01 = V01 * scale;
    *v11 = V11 * scale - prefiltered;
    const double lift = std::max(level_floor - ewa_min_eigenvalue(*v00, *v01, *v11), 0.0);
    *v00 += lift;
    *v11 += lift;
}

double ewa_half_extent(double cutoff2, double Vaa) { return std::sqrt(cutoff2 * Vaa); }

bool ewa_beyond_image(double u, double v, double hx, double hy, int cols, int rows) {
    return u + hx < -1 || u - hx > cols || v + hy < -1 || v - hy > rows;
}

void ewa_line_interval(double dj, double q, double b_over_a, double a_r2, double inv_det,
                       double inv_a, int* i0, int* i1) {
    // Roots di = (-b dj +- sqrt(a r^2 - dj^2 / |V|)) / a, since ac - b^2 = 1 / |V|.
    double disc = a_r2 - dj * dj * inv_det;
    double centre = q - b_over_a * dj, half_w = std::sqrt(std::max(disc, 0.0)) * inv_a;
    // Into int's range first (a degenerate ellipse can put its roots anywhere, or make them
    // NaN): converting a double int cannot hold is undefined.
    auto to_index = [](double t) {
        return static_cast<int>(std::fmin(std::fmax(t, -2147483000.0), 2147483000.0));
    };
    *i0 = to_index(std::ceil(centre - half_w));
    *i1 = disc < 0 ? *i0 - 1 : to_index(std::floor(centre + half_w));
}

double ewa_table_weight(const float* table, double table_scale, int last, double q) {
    double t = std::min(std::max(q * table_scale, 0.0), static_cast<double>(last));
    int k = static_cast<int>(t);
    return table[k] + (t - k) * (table[k + 1] - table[k]);
}

std::vector<float> gaussianTable(double cutoff, int size) {
    const double r2 = cutoff * cutoff, w_cut = std::exp(-0.5 * r2);
    std::vector<float> table(size + 1, 0.f);
    for (int k = 0; k < size - 1; ++k) {
        double q = k * r2 / (size - 1);
        table[k] = static_cast<float>(std::max(std::exp(-0.5 * q) - w_cut, 0.0));
    }
    return table;
}

}  // namespace detail
}  // namespace ewa
