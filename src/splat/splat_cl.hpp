// The splat's OpenCL launcher: executes a SplatPlan on ewa's context.
#pragma once

#include <opencv2/core.hpp>

#include "splat/splat_plan.hpp"

namespace ewa {
namespace detail {

// dst must already have plan.dsize and src's type (TRANSPARENT keeps its pixels). coverage,
// when non-null, receives the coverage (CV_32FC1, dsize).
void splatOpenCL(const SplatPlan& plan, const cv::Mat& src, cv::Mat& dst, cv::Mat* coverage);

}  // namespace detail
}  // namespace ewa
