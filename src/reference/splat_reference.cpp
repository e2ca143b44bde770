// The CPU reference of the splat: a direct scatter in double precision, sample by sample,
// with the kernels' footprint, weight, cut-off and gating (kernels/splat.cl), on the ellipse
// maths of src/geometry/. Executes a SplatPlan; no bands, no vectors.
#include <cmath>
#include <vector>

#include "geometry/geometry.hpp"
#include "reference/reference.hpp"
#include "splat/splat_plan.hpp"

namespace ewa {
namespace detail {

namespace {

// Destination position x and Jacobian J = dx/du of sample (u, v).
bool ewa_forward_map(const SplatPlan& plan, int u, int v, double x[2], double J[4]) {
    if (plan.homography) return ewa_projective_map(plan.M, u, v, x, J);
    return ewa_map_at(plan.map.ptr<cv::Vec2f>(), u, v, plan.map.cols, plan.map.rows, plan.map.cols,
                      x, J);
}

// Per-pixel sums: sum rho f (4 channels), sum rho, and the source's own sum rho.
struct Sums {
    std::vector<double> value, weight, coverage;
    explicit Sums(cv::Size size) : Sums(static_cast<size_t>(size.width) * size.height) {}
    explicit Sums(size_t pixels)
        : value(4 * pixels, 0.0), weight(pixels, 0.0), coverage(pixels, 0.0) {}
};

// Value of sample (u, v) (ring samples by the border mode); *real when it is the source's own.
// The kernels' ewa_splat_value_index says where to fetch it.
void ewa_splat_value(const cv::Mat& src, const SplatPlan& plan, int u, int v, double f[4],
                     bool* real) {
    *real = u >= 0 && v >= 0 && u < src.cols && v < src.rows;
    for (int c = 0; c < 4; ++c) f[c] = plan.border_value[c];
    if (!*real && plan.border == cv::BORDER_CONSTANT) return;
    int row = ewa_border_index(v, src.rows, plan.border);
    int col = ewa_border_index(u, src.cols, plan.border);
    for (int c = 0; c < 4; ++c) {
        if (c >= src.channels()) {
            f[c] = 0;
            continue;
        }
        size_t e = static_cast<size_t>(col) * src.channels() + c;
        switch (src.depth()) {
            case CV_8U:
                f[c] = src.ptr<uchar>(row)[e];
                break;
            case CV_16U:
                f[c] = src.ptr<ushort>(row)[e];
                break;
            default:
                f[c] = src.ptr<float>(row)[e];
        }
    }
}

// Splats sample (u, v) into sums.
void splatSample(const cv::Mat& src, const SplatPlan& plan, int u, int v, Sums* sums) {
    const SplatFootprint& fp = plan.footprint;
    double x[2], J[4];
    if (!ewa_forward_map(plan, u, v, x, J)) return;
    double V00, V01, V11, detV;
    ewa_gaussian_variance(J, fp.sigma_r2, fp.sigma_h2, &V00, &V01, &V11, &detV);
    double hx = ewa_half_extent(fp.cutoff2, V00), hy = ewa_half_extent(fp.cutoff2, V11);
    if (!(std::isfinite(detV) && 2 * hx <= fp.max_footprint && 2 * hy <= fp.max_footprint)) {
        return;
    }
    double detJ = J[0] * J[3] - J[1] * J[2];
    double weight = std::abs(detJ) * fp.weight_scale / std::sqrt(detV);
    const double w_cut = std::exp(-0.5 * fp.cutoff2);
    double f[4];
    bool real;
    ewa_splat_value(src, plan, u, v, f, &real);
    // The conic V^-1 = (a b; b c), row by row as ewa_splat_accumulate walks it.
    const double inv_det = 1 / detV;
    const double a = V11 * inv_det, b = -V01 * inv_det, c = V00 * inv_det;
    const double inv_a = 1 / a, b_over_a = b * inv_a, a_r2 = a * fp.cutoff2;
    const cv::Size d = plan.dsize;
    int py0 = std::max(static_cast<int>(std::ceil(x[1] - hy)), 0);
    int py1 = std::min(static_cast<int>(std::floor(x[1] + hy)), d.height - 1);
    for (int py = py0; py <= py1; ++py) {
        double dy = py - x[1];
        int px0, px1;
        ewa_line_interval(dy, x[0], b_over_a, a_r2, inv_det, inv_a, &px0, &px1);
        px0 = std::max(px0, 0);
        px1 = std::min(px1, d.width - 1);
        for (int px = px0; px <= px1; ++px) {
            double dx = px - x[0];
            double q = a * dx * dx + 2 * b * dx * dy + c * dy * dy;
            double w = weight * std::max(std::exp(-0.5 * q) - w_cut, 0.0);
            size_t i = static_cast<size_t>(py) * d.width + px;
            for (int ch = 0; ch < 4; ++ch) sums->value[4 * i + ch] += w * f[ch];
            sums->weight[i] += w;
            if (real) sums->coverage[i] += w;
        }
    }
}

}  // namespace

void splatReference(const SplatPlan& plan, const cv::Mat& src, cv::Mat& dst, cv::Mat* coverage) {
    Sums sums(plan.dsize);
    for (int v = -plan.ring; v < src.rows + plan.ring; ++v) {
        for (int u = -plan.ring; u < src.cols + plan.ring; ++u) splatSample(src, plan, u, v, &sums);
    }
    if (coverage) coverage->create(plan.dsize, CV_32FC1);
    for (int y = 0; y < dst.rows; ++y) {
        for (int x = 0; x < dst.cols; ++x) {
            size_t i = static_cast<size_t>(y) * dst.cols + x;
            if (coverage) coverage->at<float>(y, x) = static_cast<float>(sums.coverage[i]);
            // Gating as ewa_splat_accumulate: CONSTANT on the total weight, others on coverage.
            double gate = plan.border == cv::BORDER_CONSTANT ? sums.weight[i] : sums.coverage[i];
            double out[4];
            if (gate >= plan.footprint.min_coverage && sums.weight[i] > 0) {
                for (int c = 0; c < 4; ++c) out[c] = sums.value[4 * i + c] / sums.weight[i];
            } else if (plan.border == cv::BORDER_TRANSPARENT) {
                continue;
            } else {
                for (int c = 0; c < 4; ++c) out[c] = plan.border_value[c];
            }
            ewa_store(dst, x, y, out);
        }
    }
}

}  // namespace detail
}  // namespace ewa
