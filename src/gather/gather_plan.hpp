// What one gather call will do, decided once after validation (DESIGN.md 8): the OpenCL
// launcher (gather_cl.cpp) and the CPU reference (src/reference/) both execute a GatherPlan
// and read nothing else of the call's arguments.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "api/call_shape.hpp"
#include "ewa/params.hpp"
#include "gather/colour.hpp"
#include "gather/pyramid.hpp"
#include "runtime/kernels.hpp"

namespace ewa {
namespace detail {

// The most texel visits one call of the exact filter (pyramid off) may make: near a
// horizon its cost is unbounded. The kernels visit 2e8 to 4.5e8 texels/s on two cores of
// this project's machines (large footprints, every border mode), so a call at the limit
// takes 10-20 s there.
constexpr double kMaxExactTexelVisits = 4e9;

// Where a plan runs: the CPU reference, ewa's own OpenCL context (cv::Mat in and out), or
// OpenCV's context on UMats (no bands: OpenCV owns the buffers).
enum class Target { Reference, Device, OpenCVDevice };

// The filter as the kernels and the reference evaluate it: the constants of DESIGN.md 3 and 5
// for Params::filter, in double (the kernel arguments are their float copies).
struct GatherFilter {
    Filter filter = Filter::Gaussian;
    int kind = EWA_FILTER_GAUSSIAN;  // EWA_FILTER_GAUSSIAN or EWA_FILTER_TABLE
    bool anti_ringing = true;        // table filters: clamp to the positive core's range
    double sigma_r2 = 0, sigma_h2 = 0;
    double cutoff2 = 0;          // the support^2 (the Gaussian's: cutoff^2)
    double max_aniso2 = 0;       // A^2
    double prefilter_scale = 1;  // share of a level's own blur taken out of V
    double level_target = 0;     // minor-axis variance (level texels^2) the level choice aims at
    double level_floor = 0;      // smallest eigenvalue V keeps on a level
    std::vector<float> table;  // the Gaussian's weights over q (gaussianTable); 1 unused entry else
};

struct GatherPlan : CallShape {
    // The warp.
    bool homography = true;  // false: remap with `map`
    cv::Matx33d N;           // destination -> source, scaled and signed so visible <=> p2 > 0
    cv::Mat map;             // remap: CV_32FC2, dsize, continuous
    Target target = Target::Device;

    // Colour: the working space, and the border value in it.
    ColourSpace colour;
    cv::Scalar working_border;

    GatherFilter filter;
    bool pyramid = true;  // the pyramid path; false: the exact filter on level 0
    // Levels the filter may use, level 0 included: 1 without the pyramid, or when no pixel
    // minifies; fewer than the full depth when the warp never needs the coarsest.
    int num_levels = 1;
    // Float levels the kernel reads: num_levels on the pyramid path, 1 when only the colour
    // space needs converting, 0 when it reads the source as it is.
    int float_levels = 0;
    PyramidLayout layout;  // of the float levels (empty when float_levels == 0)
    // The finest level the kernel reads (ewa::warpPerspectiveFromLevel; 0 otherwise): the
    // levels below it are not stored, and a pixel that needs one keeps dst's value.
    int first_level = 0;

    bool count_texels = false;    // debug: texels visited per pixel (gatherTexelCounts)
    std::string gather_options;   // build options of kernels/gather.cl
    std::string pyramid_options;  // of kernels/pyramid.cl (when float_levels > 0)
    // ewa_gather's arguments: everything but the launch's destination band and, when the
    // kernel reads the source itself, where the source lies (bindSource).
    ewa_gather_args args{};
    int band_rows = 0;  // Target::Device: destination rows per launch (all when they fit)
};

// The plans of warpPerspective (a homography) and remap (a CV_32FC2 map of dsize), from
// validated arguments; throw cv::Exception for what only planning can see (the exact
// filter's cost, the device memory a call needs).
GatherPlan planHomographyGather(cv::Size src_size, int src_type, const cv::Matx33d& N,
                                cv::Size dsize, int border, const cv::Scalar& border_value,
                                const Params& params, Target target, bool count_texels = false);
GatherPlan planRemapGather(cv::Size src_size, int src_type, const cv::Mat& map, int border,
                           const cv::Scalar& border_value, const Params& params, Target target);

// Makes a pyramid plan read its levels from `level` on (level >= 1, below num_levels), as
// buildPyramidFromLevel stores them; re-derives the kernel's arguments and (Target::Device)
// the bands for device_memory_budget.
void startAtLevel(GatherPlan& plan, int level, size_t device_memory_budget);

// Number of levels of the full pyramid of a source of that size (down to 1x1).
int fullPyramidDepth(cv::Size src_size);

// Sets where the kernel reads the source when it reads it as it is (float_levels == 0):
// its step and offset, in elements.
void bindSource(ewa_gather_args& args, size_t step_elems, size_t offset_elems);

}  // namespace detail
}  // namespace ewa
