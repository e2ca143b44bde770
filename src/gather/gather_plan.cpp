// Planning a gather: every decision of the call, made once on the host before any work.
#include "gather/gather_plan.hpp"

#include <algorithm>
#include <cmath>

#include "gather/filters.hpp"
#include "geometry/geometry.hpp"
#include "runtime/build_options.hpp"
#include "runtime/cl_runtime.hpp"

namespace ewa {
namespace detail {

namespace {

// Destination grid sampled per axis, edges included. A homography's minification varies
// smoothly away from its horizon, so a grid this fine plus kLevelMargin covers every pixel.
constexpr int kGridPoints = 33;
// Levels added above the coarsest one the samples ask for (a table filter's blend reads level
// L0 + 1).
constexpr int kLevelMargin = 2;
// Below this fractional level at every sample, no pixel minifies enough to leave level 0.
constexpr double kNoPyramidLevel = -0.5;

GatherFilter gatherFilter(const Params& p) {
    GatherFilter f;
    f.filter = p.filter;
    f.kind = p.filter == Filter::Gaussian ? EWA_FILTER_GAUSSIAN : EWA_FILTER_TABLE;
    f.anti_ringing = p.anti_ringing;
    f.sigma_r2 = p.sigma_r * p.sigma_r;
    f.sigma_h2 = p.sigma_h * p.sigma_h;
    const double support = filterSupport(p.filter, p);
    f.cutoff2 = support * support;
    f.max_aniso2 = p.max_anisotropy * p.max_anisotropy;
    f.prefilter_scale = filterPrefilterScale(p.filter);
    f.level_target = filterLevelTarget(p.filter);
    f.level_floor = filterLevelFloor(p.filter, p);
    // The table filters' kernels compute their weights (filterWeightOptions): their table
    // argument holds one entry, never read.
    f.table = p.filter == Filter::Gaussian ? gaussianTable(p.cutoff, EWA_FILTER_TABLE_SIZE)
                                           : std::vector<float>(1, 0.f);
    return f;
}

// The fractional level of ewa_gather at (x, y), or +inf when the point is at or near the
// horizon (where every level may be needed).
double levelAt(const GatherPlan& plan, double x, double y) {
    const cv::Matx33d& N = plan.N;
    double p2 = N(2, 0) * x + N(2, 1) * y + N(2, 2);
    double scale = std::abs(N(2, 0) * x) + std::abs(N(2, 1) * y) + std::abs(N(2, 2));
    double u[2], K[4], V00, V01, V11, detV;
    if (!(p2 > 10 * EWA_HORIZON_EPS * scale) || !ewa_projective_map(N, x, y, u, K)) {
        return HUGE_VAL;
    }
    const GatherFilter& f = plan.filter;
    ewa_source_variance(f.kind, K, f.sigma_h2, f.sigma_r2, &V00, &V01, &V11, &detV);
    double lmin;
    const double lmin_c = ewa_clamp_anisotropy(&V00, &V01, &V11, &detV, f.max_aniso2, &lmin);
    if (!std::isfinite(lmin_c) || !std::isfinite(lmin)) return HUGE_VAL;
    return ewa_pyramid_level(lmin, lmin_c, f.level_target);
}

// Levels the gather can use (GatherPlan::num_levels), from the warp's minification at a grid
// of destination points plus a margin; the full depth for remap or when a sample is at or
// beyond the horizon.
int levelsNeeded(const GatherPlan& plan) {
    if (!plan.pyramid) return 1;
    int full = fullPyramidDepth(plan.src_size);
    if (!plan.homography) return full;
    double worst = -HUGE_VAL;
    for (int gy = 0; gy < kGridPoints; ++gy) {
        for (int gx = 0; gx < kGridPoints; ++gx) {
            double x = (plan.dsize.width - 1) * gx / double(kGridPoints - 1);
            double y = (plan.dsize.height - 1) * gy / double(kGridPoints - 1);
            worst = std::max(worst, levelAt(plan, x, y));
        }
    }
    if (worst < kNoPyramidLevel) return 1;
    if (!(worst < full)) return full;
    return std::min(full, static_cast<int>(std::ceil(std::max(worst, 0.0))) + kLevelMargin);
}

// Texels the exact filter visits at (x, y): the ellipse area pi r^2 sqrt|V| (0 beyond the
// horizon, where nothing is sampled).
double exactTexelsAt(const GatherPlan& plan, double x, double y) {
    double u[2], K[4], V00, V01, V11, detV;
    bool mapped = borderDefinesEverywhere(plan.border)
                      ? ewa_projective_map_folded(plan.N, x, y, plan.src_size.width,
                                                  plan.src_size.height, plan.border, u, K)
                      : ewa_projective_map(plan.N, x, y, u, K);
    if (!mapped) return 0;
    const GatherFilter& f = plan.filter;
    ewa_source_variance(f.kind, K, f.sigma_h2, f.sigma_r2, &V00, &V01, &V11, &detV);
    // The kernel gives the border value, visiting nothing, where the ellipse reaches past
    // EWA_COORD_LIMIT.
    const double hx = ewa_half_extent(f.cutoff2, V00), hy = ewa_half_extent(f.cutoff2, V11);
    if (!(hx < EWA_COORD_LIMIT && hy < EWA_COORD_LIMIT)) return 0;
    // Nor under CONSTANT where the whole ellipse lies beyond the image by more than a texel
    // (ewa_filter_level gives the border value at once).
    if (plan.border == cv::BORDER_CONSTANT &&
        ewa_beyond_image(u[0], u[1], hx, hy, plan.src_size.width, plan.src_size.height)) {
        return 0;
    }
    return CV_PI * f.cutoff2 * std::sqrt(detV) + 2 * std::sqrt(f.cutoff2);
}

// Throws cv::Exception (StsOutOfRange) when the exact filter would exceed
// kMaxExactTexelVisits on this homography (estimated pixel by pixel). No-op with the pyramid
// on, and for remap (whose cost the caller's map decides).
void checkExactCost(const GatherPlan& plan) {
    if (plan.pyramid || !plan.homography) return;
    double total = 0;
    for (int y = 0; y < plan.dsize.height; ++y) {
        for (int x = 0; x < plan.dsize.width; ++x) total += exactTexelsAt(plan, x, y);
    }
    if (!(total <= kMaxExactTexelVisits)) {
        CV_Error(cv::Error::StsOutOfRange,
                 cv::format("ewa: the exact filter (Params::pyramid = false) would visit about "
                            "%.3g texels for this warp, above the limit of %.3g (10-20 s of "
                            "work on two cores); turn the pyramid on",
                            total, kMaxExactTexelVisits));
    }
}

std::string gatherOptions(const GatherPlan& plan) {
    const int depth = CV_MAT_DEPTH(plan.src_type), cn = CV_MAT_CN(plan.src_type);
    const bool float_levels = plan.float_levels > 0;
    return pixelOptions(float_levels ? std::string("float") : elementTypeName(depth), depth, cn,
                        plan.border) +
           " -DMAP_KIND=" + std::to_string(plan.homography ? EWA_MAP_HOMOGRAPHY : EWA_MAP_REMAP) +
           " -DPYRAMID=" + std::to_string(plan.pyramid ? 1 : 0) +
           " -DCOUNT_TEXELS=" + std::to_string(plan.count_texels ? 1 : 0) +
           " -DFILTER=" + std::to_string(plan.filter.kind) +
           " -DANTI_RINGING=" + std::to_string(plan.filter.anti_ringing ? 1 : 0) +
           filterWeightOptions(plan.filter.filter) + colourOptions(plan.colour, depth);
}

std::string pyramidOptions(const GatherPlan& plan) {
    const int depth = CV_MAT_DEPTH(plan.src_type);
    return "-cl-std=CL1.2 -DSRC_T=" + elementTypeName(depth) +
           " -DCN=" + std::to_string(CV_MAT_CN(plan.src_type)) +
           " -DBORDER=" + std::to_string(plan.border) + colourOptions(plan.colour, depth);
}

// An affine warp's ellipse, the same at every pixel (ewa_gather_args.uniform), planned once in
// double as the kernel's lanes derive it per pixel (ewa_gather_lanes, ewa_level_ellipse8;
// ewa_table_lanes), for every filter on the pyramid. Leaves args.uniform 0 for other warps,
// and where the lanes would hand every pixel to the general path (past the top level).
void setUniformEllipse(const GatherPlan& plan, ewa_gather_args& args) {
    args.uniform = 0;
    const cv::Matx33d& N = plan.N;
    if (!plan.homography || !plan.pyramid) return;
    // Affine: the map's denominator does not vary over the destination.
    if (!(N(2, 2) > 0) ||
        std::abs(N(2, 0)) * plan.dsize.width + std::abs(N(2, 1)) * plan.dsize.height >
            1e-12 * N(2, 2)) {
        return;
    }
    const double K[4] = {N(0, 0) / N(2, 2), N(0, 1) / N(2, 2), N(1, 0) / N(2, 2),
                         N(1, 1) / N(2, 2)};
    const GatherFilter& f = plan.filter;
    double V00, V01, V11, detV;
    if (!ewa_source_variance(f.kind, K, f.sigma_h2, f.sigma_r2, &V00, &V01, &V11, &detV)) return;
    double lmin;
    const double lmin_c = ewa_clamp_anisotropy(&V00, &V01, &V11, &detV, f.max_aniso2, &lmin);
    const int top = args.num_levels - 1;
    const double level = std::max(ewa_pyramid_level(lmin, lmin_c, f.level_target), 0.0);
    if (!(level <= top)) return;
    if (f.kind == EWA_FILTER_TABLE) {
        // The table filters' lanes take V on level 0 and the fractional level: each pixel's
        // one or two levels then go as ewa_sample_levels filters them (uniform_level unused).
        static_assert(EWA_UNIFORM_TABLE_FIELDS <= EWA_UNIFORM_FIELDS, "the fields must fit");
        const double e[EWA_UNIFORM_TABLE_FIELDS] = {V00, V01, V11, detV, level};
        for (int i = 0; i < EWA_UNIFORM_TABLE_FIELDS; ++i) {
            args.uniform_ellipse[i] = static_cast<float>(e[i]);
        }
        args.uniform = 1;
        return;
    }
    // The Gaussian filters one level, the finer (EWA_BLENDS_LEVELS), as the lanes do.
    const int L0 = std::min(static_cast<int>(std::floor(level)), top);
    double v00 = V00, v01 = V01, v11 = V11, det = detV;  // level 0 keeps V as it is
    if (L0 > 0) {
        ewa_level_variance(V00, V01, V11, L0, f.prefilter_scale, f.level_floor, &v00, &v01, &v11);
        det = v00 * v11 - v01 * v01;
    }
    const double e[EWA_UNIFORM_FIELDS] = {v11 / det,
                                          -2 * v01 / det,
                                          v00 / det,
                                          ewa_half_extent(f.cutoff2, v00),
                                          ewa_half_extent(f.cutoff2, v11),
                                          v00,
                                          v01,
                                          v11,
                                          det,
                                          std::ldexp(1.0, -L0),
                                          static_cast<double>(args.level_origin[L0])};
    for (int i = 0; i < EWA_UNIFORM_FIELDS; ++i) {
        args.uniform_ellipse[i] = static_cast<float>(e[i]);
    }
    args.uniform_level = L0;
    args.uniform = 1;
}

ewa_gather_args gatherArgs(const GatherPlan& plan) {
    ewa_gather_args args{};
    for (int i = 0; i < 9; ++i) {
        args.N[i] = static_cast<float>(plan.N.val[i]);
        args.N_lo[i] = static_cast<float>(plan.N.val[i] - static_cast<double>(args.N[i]));
    }
    args.src_rows = plan.src_size.height;
    args.src_cols = plan.src_size.width;
    for (int c = 0; c < 4; ++c) args.border[c] = static_cast<float>(plan.working_border[c]);
    const GatherFilter& f = plan.filter;
    args.sigma_r2 = static_cast<float>(f.sigma_r2);
    args.sigma_h2 = static_cast<float>(f.sigma_h2);
    args.max_aniso2 = static_cast<float>(f.max_aniso2);
    args.cutoff2 = static_cast<float>(f.cutoff2);
    args.table_scale = static_cast<float>((EWA_FILTER_TABLE_SIZE - 1) / f.cutoff2);
    args.prefilter_scale = static_cast<float>(f.prefilter_scale);
    args.level_target = static_cast<float>(f.level_target);
    args.level_floor = static_cast<float>(f.level_floor);
    args.gauss_cut = static_cast<float>(std::exp(-0.5 * f.cutoff2));
    args.dst_rows = plan.dsize.height;
    args.dst_cols = plan.dsize.width;
    args.band_rows = plan.dsize.height;
    args.map_step = plan.map.empty() ? 0 : plan.map.cols;
    const int cn = CV_MAT_CN(plan.src_type);
    if (plan.float_levels > 0) {
        args.num_levels = static_cast<int>(plan.layout.sizes.size());
        args.first_level = plan.first_level;
        const size_t base = plan.layout.offsets[plan.first_level];  // where the buffer starts
        for (int L = plan.first_level; L < args.num_levels; ++L) {
            args.level_rows[L] = plan.layout.sizes[L].height;
            args.level_cols[L] = plan.layout.sizes[L].width;
            args.level_step[L] = plan.layout.steps[L];
            args.level_offset[L] = static_cast<int>(plan.layout.offsets[L] - base);
            args.level_origin[L] = plan.layout.origins[L];
        }
    } else {
        args.num_levels = 1;
        args.level_rows[0] = plan.src_size.height;
        args.level_cols[0] = plan.src_size.width;
        bindSource(args, static_cast<size_t>(plan.src_size.width) * cn, 0);
    }
    setUniformEllipse(plan, args);
    return args;
}

// Rows per launch on ewa's context: the source, its levels and the map stay whole, the
// destination (and the texel counts) go in bands of rows that fit (docs/reliability.md, "Limits").
int bandRows(const GatherPlan& plan, size_t budget_bytes) {
    Context::Impl& ctx = defaultContext();
    const size_t elem = CV_ELEM_SIZE(plan.src_type);
    // From a level on (startAtLevel), the source is not on the device, nor the finer levels.
    const size_t src_bytes = plan.first_level > 0 ? 0
                                                  : static_cast<size_t>(plan.src_size.width) *
                                                        plan.src_size.height * elem;
    const size_t levels_bytes =
        plan.layout.sizes.empty()
            ? 0
            : (plan.layout.total_floats - plan.layout.offsets[plan.first_level]) * sizeof(float);
    const size_t map_bytes = plan.map.total() * plan.map.elemSize();
    const size_t row_bytes = plan.dsize.width * elem;
    const size_t count_bytes = plan.count_texels ? plan.dsize.width * sizeof(cl_int) : 0;
    return bandRows(
        deviceMemoryLimits(ctx, budget_bytes),
        {{"the source", src_bytes}, {"its pyramid", levels_bytes}, {"the map", map_bytes}},
        row_bytes + count_bytes, row_bytes, plan.dsize.height);
}

// The decisions every gather plan shares, once the warp is set.
void decide(GatherPlan& plan, const Params& params) {
    plan.colour = colourSpace(params, plan.src_type);
    plan.working_border = toWorkingSpace(plan.border_value, plan.colour,
                                         CV_MAT_DEPTH(plan.src_type), CV_MAT_CN(plan.src_type));
    plan.filter = gatherFilter(params);
    plan.pyramid = params.pyramid;
    plan.num_levels = levelsNeeded(plan);
    checkExactCost(plan);
    plan.float_levels = plan.pyramid && plan.num_levels > 1 ? plan.num_levels
                        : plan.colour.active()              ? 1
                                                            : 0;
    if (plan.float_levels > 0) {
        plan.layout =
            pyramidLayout(plan.src_size, CV_MAT_CN(plan.src_type), plan.float_levels, plan.border);
    }
    plan.gather_options = gatherOptions(plan);
    plan.pyramid_options = pyramidOptions(plan);
    plan.args = gatherArgs(plan);
    plan.band_rows = plan.target == Target::Device ? bandRows(plan, params.device_memory_budget)
                                                   : plan.dsize.height;
}

GatherPlan basePlan(cv::Size src_size, int src_type, cv::Size dsize, int border,
                    const cv::Scalar& border_value, Target target) {
    GatherPlan plan;
    static_cast<CallShape&>(plan) = {src_size, src_type, dsize, border, border_value};
    plan.target = target;
    return plan;
}

}  // namespace

GatherPlan planHomographyGather(cv::Size src_size, int src_type, const cv::Matx33d& N,
                                cv::Size dsize, int border, const cv::Scalar& border_value,
                                const Params& params, Target target, bool count_texels) {
    GatherPlan plan = basePlan(src_size, src_type, dsize, border, border_value, target);
    plan.homography = true;
    plan.N = N;
    plan.count_texels = count_texels;
    decide(plan, params);
    return plan;
}

GatherPlan planRemapGather(cv::Size src_size, int src_type, const cv::Mat& map, int border,
                           const cv::Scalar& border_value, const Params& params, Target target) {
    GatherPlan plan = basePlan(src_size, src_type, map.size(), border, border_value, target);
    plan.homography = false;
    plan.map = map;
    decide(plan, params);
    return plan;
}

void startAtLevel(GatherPlan& plan, int level, size_t device_memory_budget) {
    CV_Assert(plan.pyramid && level >= 1 && level < plan.float_levels);
    plan.first_level = level;
    plan.args = gatherArgs(plan);
    plan.band_rows =
        plan.target == Target::Device ? bandRows(plan, device_memory_budget) : plan.dsize.height;
}

int fullPyramidDepth(cv::Size size) {
    return static_cast<int>(
        pyramidLayout(size, 1, EWA_MAX_LEVELS, cv::BORDER_REPLICATE).sizes.size());
}

void bindSource(ewa_gather_args& args, size_t step_elems, size_t offset_elems) {
    args.level_step[0] = static_cast<int>(step_elems);
    args.level_offset[0] = static_cast<int>(offset_elems);
}

}  // namespace detail
}  // namespace ewa
