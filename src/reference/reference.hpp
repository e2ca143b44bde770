// The CPU reference: the kernels' algorithms in plain C++ double precision, executing the
// same plans as the OpenCL launchers (Backend::Reference). The tests' oracle. Its helpers are
// twins of the kernels' of the same names (kernels/gather.cl, pyramid.cl, splat.cl); the
// ellipse maths both share is src/geometry/.
#pragma once

#include <opencv2/core.hpp>

namespace ewa {
namespace detail {

struct GatherPlan;
struct SplatPlan;

// dst must already have plan.dsize and src's type (TRANSPARENT keeps its pixels). counts,
// when non-null, receives the texels visited per pixel (CV_32SC1).
void gatherReference(const GatherPlan& plan, const cv::Mat& src, cv::Mat& dst, cv::Mat* counts);

// As gatherReference; coverage, when non-null, receives the coverage (CV_32FC1, dsize).
void splatReference(const SplatPlan& plan, const cv::Mat& src, cv::Mat& dst, cv::Mat* coverage);

// Writes the first dst.channels() of f to pixel (x, y), rounded and saturated to dst's depth.
void ewa_store(cv::Mat& dst, int x, int y, const double f[4]);

}  // namespace detail
}  // namespace ewa
