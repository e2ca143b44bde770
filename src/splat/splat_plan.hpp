// What one splat call will do, decided once after validation (DESIGN.md 8): the OpenCL
// launcher (splat_cl.cpp) and the CPU reference (src/reference/) both execute a SplatPlan
// and read nothing else of the call's arguments.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "api/call_shape.hpp"
#include "ewa/params.hpp"
#include "runtime/cl_runtime.hpp"
#include "runtime/kernels.hpp"

namespace ewa {
namespace detail {

// Widest ring: past it, a footprint at the edge of a strongly minified source reaches
// further than the ring, and the edge pixels' normalisation sees part of the border.
constexpr int kMaxRing = 64;

// The footprint every sample of a call shares (DESIGN.md 4), in double (the kernel arguments
// are their float copies).
struct SplatFootprint {
    double sigma_r2 = 0, sigma_h2 = 0;
    double cutoff2 = 0;       // r^2
    double weight_scale = 0;  // 1 / (2 pi m(r)), m(r) the shifted, cut Gaussian's mass
    double max_footprint = 0;
    double min_coverage = 0;
};

struct SplatPlan : CallShape {
    // The warp.
    bool homography = true;  // false: forward map `map`
    cv::Matx33d M;           // source -> destination, scaled and signed so visible <=> w > 0
    cv::Mat map;             // forward map: CV_32FC2, the source's size, continuous
    bool reference = false;  // Backend::Reference

    // Samples added beyond each side of the source by the border mode (0 for TRANSPARENT
    // and forward maps): as far as a footprint over the image's edge reaches back into the
    // source, at most kMaxRing.
    int ring = 0;
    SplatFootprint footprint;
    std::string options;    // build options of kernels/splat.cl
    ewa_splat_args args{};  // the whole destination as one band

    // Device memory (OpenCL only): the limits, what stays whole (source, map, footprints and
    // boxes, chunks) and what a launch needs per destination row (the row, its coverage and
    // its scratch planes); the rows per launch (a multiple of EWA_SPLAT_BAND, or all).
    DeviceMemoryLimits limits;
    std::vector<NamedBytes> whole;
    size_t whole_bytes = 0;
    size_t row_bytes = 0;
    size_t scratch_row_bytes = 0;
    int band_rows = 0;
};

// The plans of splatPerspective (a homography, normalised) and splat (a CV_32FC2 forward map
// of the source's size), from validated arguments; throw cv::Exception when the call is
// beyond the limits (samples, device memory).
SplatPlan planHomographySplat(cv::Size src_size, int src_type, const cv::Matx33d& M, cv::Size dsize,
                              int border, const cv::Scalar& border_value, const Params& params);
SplatPlan planMapSplat(cv::Size src_size, int src_type, const cv::Mat& map, cv::Size dsize,
                       const cv::Scalar& border_value, const Params& params);

// Sets the launch's rows [y0, y0 + rows) of the destination in args.
void setSplatBand(ewa_splat_args& args, int y0, int rows);

// Bytes of every sample's footprint, box and value index on the device.
size_t splatFootprintBytes(const ewa_splat_args& args);

// Scratch planes per destination pixel of ewa_splat_accumulate: the channels' sums, the total
// weight and, where the border mode adds a ring, the source's own weight.
int splatPlanes(const SplatPlan& plan);

}  // namespace detail
}  // namespace ewa
