// What one splat call computes, after validation: shared by the OpenCL launcher and the CPU
// reference.
#pragma once

#include <opencv2/core.hpp>

#include "ewa/params.hpp"

namespace ewa {
namespace detail {

struct SplatSpec {
    bool homography = true;  // false: forward map `map`
    cv::Matx33d M;           // source -> destination, scaled and signed so visible <=> w > 0
    cv::Mat map;             // forward map: CV_32FC2, src's size, continuous
    cv::Size dsize;
    int border = cv::BORDER_CONSTANT;
    cv::Scalar border_value;
    Params params;
    // Samples added beyond each side of the source by the border mode (0 for TRANSPARENT
    // and forward maps): as far as a footprint over the image's edge reaches back into the
    // source, at most kMaxRing.
    int ring = 0;
};

// Widest ring: past it, a footprint at the edge of a strongly minified source reaches
// further than the ring, and the edge pixels' normalisation sees part of the border.
constexpr int kMaxRing = 64;

// The ring splatPerspective uses for this homography, border mode and params.
int splatRing(const cv::Matx33d& M, cv::Size src_size, int border, const Params& params);

// 1 / (2 pi m(r)), m(r) = 1 - exp(-r^2/2) (1 + r^2/2): the mass of the unit Gaussian shifted
// to zero at Mahalanobis radius r and cut there, so that coverage is ~1 inside the image.
double splatWeightScale(double cutoff);

// M (or, with WARP_INVERSE_MAP, M's inverse) validated as for the gather and normalised so
// that w = (M (u, v, 1))_2 > 0 on the source's own points.
cv::Matx33d forwardHomography(cv::InputArray M, int flags, cv::Size src_size);

// Runs the splat: spec.params.backend picks OpenCL or the reference. dst must already have
// dsize and src's type (TRANSPARENT keeps its pixels). coverage, when non-null, receives
// the coverage (CV_32FC1, dsize).
void splatOpenCL(const cv::Mat& src, cv::Mat& dst, const SplatSpec& spec, cv::Mat* coverage);
void splatReference(const cv::Mat& src, cv::Mat& dst, const SplatSpec& spec, cv::Mat* coverage);

}  // namespace detail
}  // namespace ewa
