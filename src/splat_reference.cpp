// The CPU reference of the splat: a direct scatter in double precision, sample by sample,
// with the kernels' footprint, weight, cut-off and gating (kernels/splat.cl). The tests'
// oracle; no tiles, no sort.
#include <cmath>
#include <vector>

#include "gather_spec.hpp"
#include "kernels.hpp"
#include "reference.hpp"
#include "splat_spec.hpp"

namespace ewa {
namespace detail {

namespace {

// ewa_forward_map: destination position x and Jacobian J = dx/du of sample (u, v).
bool ewa_forward_map(const SplatSpec& spec, int u, int v, double x[2], double J[4]) {
    if (spec.homography) return ewa_inverse_map_homography(spec.M, u, v, x, J);  // same formulas
    return ewa_map_at(spec.map, u, v, x, J);
}

// Per-pixel sums: sum rho f (4 channels), sum rho, and the source's own sum rho.
struct Sums {
    std::vector<double> value, weight, coverage;
    explicit Sums(cv::Size size)
        : value(4 * size.area(), 0.0), weight(size.area(), 0.0), coverage(size.area(), 0.0) {}
};

// Value of sample (u, v) (ring samples by the border mode); *real when it is the source's own.
void ewa_splat_value(const cv::Mat& src, const SplatSpec& spec, int u, int v, double f[4],
                     bool* real) {
    *real = u >= 0 && v >= 0 && u < src.cols && v < src.rows;
    for (int c = 0; c < 4; ++c) f[c] = spec.border_value[c];
    if (!*real && spec.border == cv::BORDER_CONSTANT) return;
    int row = ewa_border_index(v, src.rows, spec.border);
    int col = ewa_border_index(u, src.cols, spec.border);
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

// What every footprint of a call shares, computed once per call.
struct FootprintConstants {
    double sr2, sh2, r2, w_cut, weight_scale;
    explicit FootprintConstants(const Params& p)
        : sr2(p.sigma_r * p.sigma_r),
          sh2(p.sigma_h * p.sigma_h),
          r2(p.cutoff * p.cutoff),
          w_cut(std::exp(-0.5 * r2)),
          weight_scale(splatWeightScale(p.cutoff)) {}
};

// Splats sample (u, v) into sums.
void splatSample(const cv::Mat& src, const SplatSpec& spec, const FootprintConstants& k, int u,
                 int v, Sums* sums) {
    const Params& p = spec.params;
    double x[2], J[4];
    if (!ewa_forward_map(spec, u, v, x, J)) return;
    const double sr2 = k.sr2, sh2 = k.sh2, r2 = k.r2, w_cut = k.w_cut;
    double V00 = sr2 * (J[0] * J[0] + J[1] * J[1]) + sh2;
    double V01 = sr2 * (J[0] * J[2] + J[1] * J[3]);
    double V11 = sr2 * (J[2] * J[2] + J[3] * J[3]) + sh2;
    double detJ = J[0] * J[3] - J[1] * J[2];
    double detV = sr2 * sr2 * detJ * detJ + sh2 * (V00 + V11 - sh2);
    double hx = std::sqrt(r2 * V00), hy = std::sqrt(r2 * V11);
    if (!(std::isfinite(detV) && 2 * hx <= p.max_footprint && 2 * hy <= p.max_footprint)) return;
    double weight = std::abs(detJ) * k.weight_scale / std::sqrt(detV);
    double f[4];
    bool real;
    ewa_splat_value(src, spec, u, v, f, &real);
    const cv::Size d = spec.dsize;
    int px0 = std::max(static_cast<int>(std::ceil(x[0] - hx)), 0);
    int px1 = std::min(static_cast<int>(std::floor(x[0] + hx)), d.width - 1);
    int py0 = std::max(static_cast<int>(std::ceil(x[1] - hy)), 0);
    int py1 = std::min(static_cast<int>(std::floor(x[1] + hy)), d.height - 1);
    for (int py = py0; py <= py1; ++py) {
        for (int px = px0; px <= px1; ++px) {
            double dx = px - x[0], dy = py - x[1];
            double q = (V11 * dx * dx - 2 * V01 * dx * dy + V00 * dy * dy) / detV;
            if (q > r2) continue;
            double w = weight * std::max(std::exp(-0.5 * q) - w_cut, 0.0);
            size_t i = static_cast<size_t>(py) * d.width + px;
            for (int c = 0; c < 4; ++c) sums->value[4 * i + c] += w * f[c];
            sums->weight[i] += w;
            if (real) sums->coverage[i] += w;
        }
    }
}

}  // namespace

void splatReference(const cv::Mat& src, cv::Mat& dst, const SplatSpec& spec, cv::Mat* coverage) {
    Sums sums(spec.dsize);
    const FootprintConstants k(spec.params);
    for (int v = -spec.ring; v < src.rows + spec.ring; ++v) {
        for (int u = -spec.ring; u < src.cols + spec.ring; ++u)
            splatSample(src, spec, k, u, v, &sums);
    }
    if (coverage) coverage->create(spec.dsize, CV_32FC1);
    for (int y = 0; y < dst.rows; ++y) {
        for (int x = 0; x < dst.cols; ++x) {
            size_t i = static_cast<size_t>(y) * dst.cols + x;
            if (coverage) coverage->at<float>(y, x) = static_cast<float>(sums.coverage[i]);
            // Gating as ewa_splat_accumulate: CONSTANT on the total weight, others on coverage.
            double gate = spec.border == cv::BORDER_CONSTANT ? sums.weight[i] : sums.coverage[i];
            double out[4];
            if (gate >= spec.params.min_coverage && sums.weight[i] > 0) {
                for (int c = 0; c < 4; ++c) out[c] = sums.value[4 * i + c] / sums.weight[i];
            } else if (spec.border == cv::BORDER_TRANSPARENT) {
                continue;
            } else {
                for (int c = 0; c < 4; ++c) out[c] = spec.border_value[c];
            }
            ewa_store(dst, x, y, out);
        }
    }
}

}  // namespace detail
}  // namespace ewa
