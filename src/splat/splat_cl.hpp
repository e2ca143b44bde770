// The splat's OpenCL launcher: executes a SplatPlan on ewa's context.
#pragma once

#include <memory>
#include <opencv2/core.hpp>

#include "splat/splat_plan.hpp"

namespace ewa {
namespace detail {

// What a splat plan keeps on ewa's device between calls (ewa::WarpPlan): every footprint, its
// box and value index, and the chunks' rows; read-only.
struct SplatDeviceGeometry {
    struct State;
    std::shared_ptr<const State> state;
    size_t bytes = 0;
};
// The plan's geometry, computed on the device (the plan's memory checks came first).
SplatDeviceGeometry splatGeometryOpenCL(const SplatPlan& plan);

// dst must already have plan.dsize and src's type (TRANSPARENT keeps its pixels). coverage,
// when non-null, receives the coverage (CV_32FC1, dsize). kept, when non-null, is the plan's
// geometry: the call then uploads the source and accumulates only.
void splatOpenCL(const SplatPlan& plan, const cv::Mat& src, cv::Mat& dst, cv::Mat* coverage,
                 const SplatDeviceGeometry* kept = nullptr);

}  // namespace detail
}  // namespace ewa
