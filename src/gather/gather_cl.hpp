// The gather's OpenCL launcher: executes a GatherPlan on ewa's context (cv::Mat) or on
// OpenCV's (cv::UMat).
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>

#include "ewa/source.hpp"
#include "gather/gather_plan.hpp"
#include "runtime/cl_runtime.hpp"

namespace ewa {
namespace detail {

// A plan's record of its gather's filter calls (kernels/gather.cl, ewa_gather_record), made
// by its applies: the first runs ewa_gather as a one-shot call does (a plan applied once pays
// nothing for the record), the second also counts each work-item's words, the third also
// writes them, and from then on each apply replays them (ewa_gather_replay: the same bits,
// without the per-pixel set-up). One apply at a time records; others meanwhile run
// ewa_gather. A record larger than limit_bytes is not made.
struct GatherRecorder {
    std::mutex mutex;    // held by the apply that counts or writes
    int stage = 0;       // 0 to 2: the applies so far, under mutex; 3: done (with records or not)
    cl::Buffer pending;  // the counts (stage 1), then the record being written (stage 2)
    size_t limit_bytes = 0;
    std::shared_ptr<const cl::Buffer> records;  // read and set with std::atomic_load/store
    std::atomic<size_t> bytes{0};               // the record's size once made
};

// What a gather plan keeps on ewa's device between calls (ewa::WarpPlan): the map (remap)
// and the filter's weight table, read-only, and where the plan's geometry allows (a
// homography, the Gaussian on the pyramid, not an affine warp's shared ellipse, any border
// but TRANSPARENT) the recorder of its filter calls. uploadGatherData also builds the plan's
// programs; the record may take at most a quarter of the device memory a call may use
// (Params::device_memory_budget, else the device's) and must fit one buffer.
struct GatherDeviceData {
    cl::Buffer map, table;
    std::shared_ptr<GatherRecorder> recorder;  // null: the plan's calls are not recorded
    size_t bytes = 0;
};
GatherDeviceData uploadGatherData(const GatherPlan& plan, size_t device_memory_budget = 0);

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
