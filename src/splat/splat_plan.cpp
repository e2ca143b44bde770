// Planning a splat: every decision of the call, made once on the host before any work.
#include "splat/splat_plan.hpp"

#include <algorithm>
#include <cmath>

#include "ewa/splat.hpp"
#include "geometry/geometry.hpp"
#include "runtime/build_options.hpp"

namespace ewa {
namespace detail {

namespace {

// Points per source edge at which the ring's reach is measured.
constexpr int kRingProbes = 65;

size_t ceilDiv(size_t n, size_t d) { return (n + d - 1) / d; }

// 1 / (2 pi m(r)), m(r) = 1 - exp(-r^2/2) (1 + r^2/2): the mass of the unit Gaussian shifted
// to zero at Mahalanobis radius r and cut there, so that coverage is ~1 inside the image.
double weightScale(double cutoff) {
    double r2 = cutoff * cutoff;
    double mass = 1 - std::exp(-0.5 * r2) * (1 + 0.5 * r2);
    return 1 / (2 * CV_PI * mass);
}

SplatFootprint footprintOf(const Params& p) {
    SplatFootprint f;
    f.sigma_r2 = p.sigma_r * p.sigma_r;
    f.sigma_h2 = p.sigma_h * p.sigma_h;
    f.cutoff2 = p.cutoff * p.cutoff;
    f.weight_scale = weightScale(p.cutoff);
    f.max_footprint = p.max_footprint;
    f.min_coverage = p.min_coverage;
    return f;
}

// The ring for this homography and border mode: a footprint centred on an edge sample
// reaches r sqrt(lmax) texels back into the source, lmax the largest eigenvalue of
// J^-1 V J^-T = R + sigma_h^2 (J^T J)^-1.
int ringOf(const SplatPlan& plan, double cutoff) {
    if (plan.border == cv::BORDER_TRANSPARENT) return 0;
    const SplatFootprint& f = plan.footprint;
    double reach2 = f.sigma_r2;
    const double w = plan.src_size.width - 1.0, h = plan.src_size.height - 1.0;
    for (int n = 0; n < kRingProbes; ++n) {
        double t = n / (kRingProbes - 1.0);
        const double probes[4][2] = {{t * w, 0}, {t * w, h}, {0, t * h}, {w, t * h}};
        for (const auto& p : probes) {
            double x[2], J[4];
            if (!ewa_projective_map(plan.M, p[0], p[1], x, J)) continue;  // behind
            // J^T J's eigenvalues: the squared singular values of J.
            double a = J[0] * J[0] + J[2] * J[2], b = J[0] * J[1] + J[2] * J[3];
            double c = J[1] * J[1] + J[3] * J[3];
            double smax2 = ewa_max_eigenvalue(a, b, c);
            double detJ = J[0] * J[3] - J[1] * J[2];
            double smin2 = smax2 > 0 ? detJ * detJ / smax2 : 0;
            reach2 = smin2 > 0 ? std::max(reach2, f.sigma_r2 + f.sigma_h2 / smin2) : HUGE_VAL;
        }
    }
    double ring = std::ceil(cutoff * std::sqrt(reach2));
    return static_cast<int>(std::min(std::max(ring, 1.0), static_cast<double>(kMaxRing)));
}

ewa_splat_args splatArgs(const SplatPlan& plan) {
    ewa_splat_args args{};
    for (int i = 0; i < 9; ++i) args.M[i] = static_cast<float>(plan.M.val[i]);
    for (int c = 0; c < 4; ++c) args.border[c] = static_cast<float>(plan.border_value[c]);
    const SplatFootprint& f = plan.footprint;
    args.sigma_r2 = static_cast<float>(f.sigma_r2);
    args.sigma_h2 = static_cast<float>(f.sigma_h2);
    args.cutoff2 = static_cast<float>(f.cutoff2);
    args.weight_scale = static_cast<float>(f.weight_scale);
    args.max_footprint = static_cast<float>(f.max_footprint);
    args.min_coverage = static_cast<float>(f.min_coverage);
    args.gauss_cut = static_cast<float>(std::exp(-0.5 * f.cutoff2));
    const int cn = CV_MAT_CN(plan.src_type);
    args.src_rows = plan.src_size.height;
    args.src_cols = plan.src_size.width;
    args.src_step = plan.src_size.width * cn;
    args.ring = plan.ring;
    args.ext_rows = plan.src_size.height + 2 * plan.ring;
    args.ext_cols = plan.src_size.width + 2 * plan.ring;
    args.dst_rows = plan.dsize.height;
    args.dst_cols = plan.dsize.width;
    args.dst_step = plan.dsize.width * cn;
    args.scratch_stride =
        static_cast<int>(ceilDiv(plan.dsize.width, EWA_SPLAT_LANES) + 1) * EWA_SPLAT_LANES;
    args.map_step = plan.map.empty() ? 0 : plan.map.cols;
    args.sample_stride = static_cast<int>(
        ceilDiv(static_cast<size_t>(args.ext_rows) * args.ext_cols, EWA_SPLAT_LANES) *
        EWA_SPLAT_LANES);
    setSplatBand(args, 0, plan.dsize.height);
    return args;
}

// Device memory, checked before anything is allocated: the source, map and footprints
// whole, the destination (and coverage) in launches of whole bands of rows, each band with
// its scratch planes.
void planMemory(SplatPlan& plan, size_t budget_bytes) {
    const size_t samples = static_cast<size_t>(plan.args.ext_rows) * plan.args.ext_cols;
    const size_t elem = CV_ELEM_SIZE(plan.src_type);
    const size_t src_bytes = static_cast<size_t>(plan.src_size.width) * plan.src_size.height * elem;
    const size_t map_bytes = plan.map.total() * plan.map.elemSize();
    const size_t footprint_bytes = splatFootprintBytes(plan.args);
    const size_t chunk_bytes =
        ceilDiv(samples, EWA_SPLAT_CHUNK) * (sizeof(cl_int2) + sizeof(cl_ulong));
    plan.limits = deviceMemoryLimits(defaultContext(), budget_bytes);
    plan.whole = {{"the source", src_bytes},
                  {"the forward map", map_bytes},
                  {"the footprints and their boxes", footprint_bytes},
                  {"the chunks' rows and costs", chunk_bytes}};
    plan.whole_bytes = src_bytes + map_bytes + footprint_bytes + chunk_bytes;
    plan.scratch_row_bytes = splatPlanes(plan) * plan.args.scratch_stride * sizeof(cl_float);
    plan.row_bytes = plan.dsize.width * (elem + sizeof(cl_float)) + plan.scratch_row_bytes;
    // Whole bands: a launch of fewer rows than the destination's is a multiple of them.
    const int band_rows = EWA_SPLAT_BAND;
    const int padded_rows = static_cast<int>(ceilDiv(plan.dsize.height, band_rows)) * band_rows;
    int rows =
        bandRows(plan.limits, plan.whole, plan.row_bytes, plan.scratch_row_bytes, padded_rows);
    if (rows < padded_rows) {
        rows = rows / band_rows * band_rows;
        if (rows == 0) {
            std::vector<NamedBytes> need = plan.whole;
            need.push_back({"one band of rows and its scratch", band_rows * plan.row_bytes});
            checkDeviceMemory(plan.limits, need);
            rows = band_rows;
        }
    }
    plan.band_rows = std::min(rows, plan.dsize.height);
}

void decide(SplatPlan& plan, const Params& params) {
    plan.reference = params.backend == Backend::Reference;
    plan.footprint = footprintOf(params);
    plan.ring = plan.homography ? ringOf(plan, params.cutoff) : 0;
    long long samples = static_cast<long long>(plan.src_size.height + 2 * plan.ring) *
                        (plan.src_size.width + 2 * plan.ring);
    if (samples > kMaxSplatSamples) {
        CV_Error(cv::Error::StsBadSize,
                 cv::format("ewa: splatting %lld samples (src %dx%d and a %d-texel border ring) "
                            "is above the limit of %lld",
                            samples, plan.src_size.width, plan.src_size.height, plan.ring,
                            kMaxSplatSamples));
    }
    const int depth = CV_MAT_DEPTH(plan.src_type);
    plan.options =
        pixelOptions(elementTypeName(depth), depth, CV_MAT_CN(plan.src_type), plan.border) +
        " -DMAP_KIND=" + std::to_string(plan.homography ? EWA_MAP_HOMOGRAPHY : EWA_MAP_REMAP) +
        " -DSPLAT_RING=" + (plan.ring > 0 ? "1" : "0");
    plan.args = splatArgs(plan);
    if (!plan.reference) planMemory(plan, params.device_memory_budget);
}

SplatPlan basePlan(cv::Size src_size, int src_type, cv::Size dsize, int border,
                   const cv::Scalar& border_value) {
    SplatPlan plan;
    static_cast<CallShape&>(plan) = {src_size, src_type, dsize, border, border_value};
    return plan;
}

}  // namespace

SplatPlan planHomographySplat(cv::Size src_size, int src_type, const cv::Matx33d& M, cv::Size dsize,
                              int border, const cv::Scalar& border_value, const Params& params) {
    SplatPlan plan = basePlan(src_size, src_type, dsize, border, border_value);
    plan.homography = true;
    plan.M = M;
    decide(plan, params);
    return plan;
}

SplatPlan planMapSplat(cv::Size src_size, int src_type, const cv::Mat& map, cv::Size dsize,
                       const cv::Scalar& border_value, const Params& params) {
    // No ring: the maps say nothing beyond the source.
    SplatPlan plan = basePlan(src_size, src_type, dsize, cv::BORDER_CONSTANT, border_value);
    plan.homography = false;
    plan.map = map;
    decide(plan, params);
    return plan;
}

void setSplatBand(ewa_splat_args& args, int y0, int rows) {
    args.band_y0 = y0;
    args.band_rows = rows;
}

size_t splatFootprintBytes(const ewa_splat_args& args) {
    // ewa_splat_setup's arrays: the footprints' quantities, the boxes' four and the value
    // indices, 4 bytes each per sample.
    return static_cast<size_t>(args.sample_stride) * (EWA_SPLAT_FP_COUNT + 4 + 1) * 4;
}

int splatPlanes(const SplatPlan& plan) { return CV_MAT_CN(plan.src_type) + 1 + (plan.ring > 0); }

}  // namespace detail
}  // namespace ewa
