// How many pyramid levels a gather needs, decided on the host before any work.
#include <cmath>

#include "filters.hpp"
#include "gather_spec.hpp"
#include "kernels.hpp"
#include "pyramid.hpp"

namespace ewa {
namespace detail {

namespace {

// Destination grid sampled per axis, edges included. A homography's minification varies
// smoothly away from its horizon, so a grid this fine plus kLevelMargin covers every pixel.
constexpr int kGridPoints = 33;
// Levels added above the coarsest one the samples ask for (the blend reads level L0 + 1).
constexpr int kLevelMargin = 2;
// Below this fractional level at every sample, no pixel minifies enough to leave level 0.
constexpr double kNoPyramidLevel = -0.5;

// The fractional level of ewa_gather at (x, y), or +inf when the point is at or beyond the
// horizon (where every level may be needed).
double levelAt(const GatherSpec& spec, double x, double y) {
    const cv::Matx33d& N = spec.N;
    double p2 = N(2, 0) * x + N(2, 1) * y + N(2, 2);
    double scale = std::abs(N(2, 0) * x) + std::abs(N(2, 1) * y) + std::abs(N(2, 2));
    if (!(p2 > 10 * EWA_HORIZON_EPS * scale)) return HUGE_VAL;
    double u[2], K[4], V00, V01, V11, detV;
    ewa_homography_jacobian(N, x, y, p2, u, K);
    ewa_source_variance(spec.params, K, &V00, &V01, &V11, &detV);
    const Params& p = spec.params;
    double lmax = ewa_max_eigenvalue(V00, V01, V11);
    double lmin = std::max(detV / lmax, lmax / (p.max_anisotropy * p.max_anisotropy));
    if (!std::isfinite(lmin)) return HUGE_VAL;
    return 0.5 * std::log2(lmin / filterLevelTarget(p.filter));
}

// Texels the exact filter visits at (x, y): the ellipse area pi r^2 sqrt|V| (0 beyond the
// horizon, where nothing is sampled; +inf where the kernel's own limits would be hit).
double exactTexelsAt(const GatherSpec& spec, double x, double y) {
    double u[2], K[4], V00, V01, V11, detV;
    if (!ewa_inverse_map_homography(spec.N, x, y, u, K)) return 0;
    ewa_source_variance(spec.params, K, &V00, &V01, &V11, &detV);
    const double r = filterSupport(spec.params.filter, spec.params);
    return CV_PI * r * r * std::sqrt(detV) + 2 * r;
}

}  // namespace

void checkExactCost(const GatherSpec& spec) {
    if (spec.params.pyramid || !spec.homography) return;
    double total = 0;
    for (int y = 0; y < spec.dsize.height; ++y) {
        for (int x = 0; x < spec.dsize.width; ++x) total += exactTexelsAt(spec, x, y);
    }
    if (!(total <= kMaxExactTexelVisits)) {
        CV_Error(cv::Error::StsOutOfRange,
                 cv::format("ewa: the exact filter (Params::pyramid = false) would visit about "
                            "%.3g texels for this warp, above the limit of %.3g (minutes of "
                            "work); turn the pyramid on",
                            total, kMaxExactTexelVisits));
    }
}

int fullPyramidDepth(cv::Size size) {
    return static_cast<int>(
        pyramidLayout(size, 1, EWA_MAX_LEVELS, cv::BORDER_REPLICATE).sizes.size());
}

int pyramidLevelsNeeded(const GatherSpec& spec, cv::Size src_size) {
    if (!spec.params.pyramid) return 1;
    int full = fullPyramidDepth(src_size);
    if (!spec.homography) return full;
    double worst = -HUGE_VAL;
    for (int gy = 0; gy < kGridPoints; ++gy) {
        for (int gx = 0; gx < kGridPoints; ++gx) {
            double x = (spec.dsize.width - 1) * gx / double(kGridPoints - 1);
            double y = (spec.dsize.height - 1) * gy / double(kGridPoints - 1);
            worst = std::max(worst, levelAt(spec, x, y));
        }
    }
    if (worst < kNoPyramidLevel) return 1;
    if (!(worst < full)) return full;
    return std::min(full, static_cast<int>(std::ceil(std::max(worst, 0.0))) + kLevelMargin);
}

}  // namespace detail
}  // namespace ewa
