// What one gather call computes, after validation: shared by the OpenCL launcher and the
// CPU reference.
#pragma once

#include <opencv2/core.hpp>

#include "ewa/params.hpp"
#include "ewa/source.hpp"

namespace ewa {
namespace detail {

struct GatherSpec {
    bool homography = true;  // false: remap with `map`
    cv::Matx33d N;           // destination -> source, scaled and signed so visible <=> p2 > 0
    cv::Mat map;             // remap: CV_32FC2, dsize, continuous
    cv::Size dsize;
    int border = cv::BORDER_CONSTANT;
    cv::Scalar border_value;
    Params params;
    // Pyramid levels to build, level 0 (the source) included: 1 without the pyramid, or when
    // no pixel minifies; fewer than the full depth when the warp never needs the coarsest.
    int num_levels = 1;
};

// The most texel visits one call of the exact filter (pyramid off) may make: near a
// horizon its cost is unbounded, and a call past this would run for many minutes.
constexpr double kMaxExactTexelVisits = 2e10;

// Throws cv::Exception (StsOutOfRange) when the exact filter would exceed
// kMaxExactTexelVisits on this homography (estimated pixel by pixel on the host). No-op with
// the pyramid on, and for remap (whose cost the caller's map decides).
void checkExactCost(const GatherSpec& spec);

// Number of levels of the full pyramid of a source of that size (down to 1x1).
int fullPyramidDepth(cv::Size src_size);

// Levels the gather of `spec` can use (see GatherSpec::num_levels), from the warp's
// minification at a grid of destination points plus a margin; the full depth for remap or
// when a sample is at or beyond the horizon.
int pyramidLevelsNeeded(const GatherSpec& spec, cv::Size src_size);

// Checks src and params; throws cv::Exception naming the problem.
void checkSource(const cv::Mat& src);
void checkSourceShape(cv::Size size, int type, int dims);
void checkParams(const Params& p);
// The gather's colour options against the source type: premultiplied alpha needs 4 channels,
// linear light an 8- or 16-bit source.
void checkColourParams(const Params& p, int type);
// What the splat does not support: the table filters, premultiplied alpha, linear light.
void checkSplatParams(const Params& p);
void checkBorder(int borderMode, const cv::Scalar& borderValue);
void checkDstSize(cv::Size dsize);

// N from M (source -> destination, or destination -> source with WARP_INVERSE_MAP),
// validated (3x3, float, finite, not singular) and normalised for the kernels.
cv::Matx33d inverseHomography(cv::InputArray M, int flags, cv::Size src_size);

// dst.create(size, type); under TRANSPARENT a dst this allocates (it was empty or of another
// size or type) is filled with border_value, so no pixel holds uninitialised memory.
void createDestination(cv::OutputArray dst, cv::Size size, int type, int border,
                       const cv::Scalar& border_value);

// src, or a copy of it when it aliases dst (in place calls read the source from the copy).
cv::Mat sourceCopyIfAliased(const cv::Mat& src, cv::OutputArray dst);

// One CV_32FC2 map from remap's (map1, map2) pair; validated against each other.
cv::Mat packMap(cv::InputArray map1, cv::InputArray map2);

// Runs the gather: spec.params.backend picks OpenCL or the reference. dst must already
// have dsize and src's type (TRANSPARENT keeps its pixels). counts, when non-null, receives
// the texels visited per pixel (CV_32SC1).
// prepared, when non-null, supplies the source's device buffer and cached pyramid.
void gatherOpenCL(const cv::Mat& src, cv::Mat& dst, const GatherSpec& spec, cv::Mat* counts,
                  Source::Impl* prepared = nullptr);
void gatherReference(const cv::Mat& src, cv::Mat& dst, const GatherSpec& spec, cv::Mat* counts);

// The UMat path: src and dst on OpenCV's OpenCL context (cv::ocl::useOpenCL() must be
// true); dst already has dsize and src's type.
void gatherUMat(const cv::UMat& src, cv::UMat& dst, const GatherSpec& spec);

// Pieces of the reference (src/reference.cpp) that the host's planning reuses, so it
// decides exactly as the filter does. K = (du/dx, du/dy, dv/dx, dv/dy).
// u and K of homography N at (x, y), given p2 = (N (x, y, 1))_2.
void ewa_homography_jacobian(const cv::Matx33d& N, double x, double y, double p2, double u[2],
                             double K[4]);
// As ewa_gather: false beyond the horizon or past EWA_COORD_LIMIT.
bool ewa_inverse_map_homography(const cv::Matx33d& N, double x, double y, double u[2], double K[4]);
// The larger eigenvalue of the symmetric (V00 V01; V01 V11).
double ewa_max_eigenvalue(double V00, double V01, double V11);
// V = K H K^T + R (table filters: K K^T with its eigenvalues raised to at least 1) and |V|
// (without cancellation); false when not finite.
bool ewa_source_variance(const Params& p, const double K[4], double* V00, double* V01, double* V11,
                         double* detV);

// Test hook: the cl_mem handles the calling thread's last UMat call read and wrote.
struct BufferHandles {
    void* src = nullptr;
    void* dst = nullptr;
};
BufferHandles lastUMatBuffers();

}  // namespace detail
}  // namespace ewa
