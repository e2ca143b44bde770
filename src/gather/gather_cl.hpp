// The gather's OpenCL launcher: executes a GatherPlan on ewa's context (cv::Mat) or on
// OpenCV's (cv::UMat).
#pragma once

#include <opencv2/core.hpp>

#include "ewa/source.hpp"
#include "gather/gather_plan.hpp"
#include "runtime/cl_runtime.hpp"

namespace ewa {
namespace detail {

// What a gather plan keeps on ewa's device between calls (ewa::WarpPlan): the map (remap)
// and the filter's weight table, read-only; uploadGatherData also builds the plan's programs.
struct GatherDeviceData {
    cl::Buffer map, table;
    size_t bytes = 0;
};
GatherDeviceData uploadGatherData(const GatherPlan& plan);

// dst must already have plan.dsize and the source's type (TRANSPARENT keeps its pixels).
// counts, when non-null (a plan with count_texels), receives the texels visited per pixel
// (CV_32SC1). prepared, when non-null, supplies the source's device buffer and cached pyramid;
// kept, when non-null, the plan's map and table (else they are uploaded for this call).
void gatherOpenCL(const GatherPlan& plan, const cv::Mat& src, cv::Mat& dst, cv::Mat* counts,
                  Source::Impl* prepared = nullptr, const GatherDeviceData* kept = nullptr);

// The UMat path: src and dst on OpenCV's OpenCL context (cv::ocl::useOpenCL() must be
// true); dst already has plan.dsize and src's type.
void gatherUMat(const GatherPlan& plan, const cv::UMat& src, cv::UMat& dst);

// Test hook: the cl_mem handles the calling thread's last UMat call read and wrote.
struct BufferHandles {
    void* src = nullptr;
    void* dst = nullptr;
};
BufferHandles lastUMatBuffers();

}  // namespace detail
}  // namespace ewa
