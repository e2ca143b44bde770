// OpenCL plumbing behind ewa::Context: error translation and the program cache.
#pragma once

#define CL_HPP_TARGET_OPENCL_VERSION 120
#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#define CL_HPP_ENABLE_EXCEPTIONS
#include <CL/opencl.hpp>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "ewa/context.hpp"

namespace ewa {

struct Context::Impl {
    cl::Platform platform;
    cl::Device device;
    cl::Context context;
    cl::CommandQueue queue;
    bool profiling = true;  // whether the queue records profiling information
    // Whether the device works in host memory (a CPU device: PoCL): a buffer can then wrap a
    // host image (CL_MEM_USE_HOST_PTR) instead of holding a copy of it.
    bool host_memory = false;
    // Whether the device is a CPU (PoCL): the gather then picks its own work-group shape
    // (gatherLocalSize).
    bool cpu_device = false;

    // Where an enqueue should put its event: a new slot in events when the queue profiles
    // (for ewa::lastCallTimings), nullptr otherwise.
    cl::Event* newEvent(std::vector<cl::Event>* events) {
        if (!profiling || events == nullptr) return nullptr;
        events->emplace_back();
        return &events->back();
    }

    // A read-only buffer of the bytes at data, for the commands of one call: the host memory
    // itself where the device works in it, else a copy uploaded by an enqueued write (its
    // event in *uploads when profiling). data must stay unchanged until those commands end.
    cl::Buffer inputBuffer(const void* data, size_t bytes, std::vector<cl::Event>* uploads);

    // A read-write buffer for one band of a call's output at data (bytes long): the host
    // memory itself where the device works in it, else *staging (created at capacity bytes on
    // first use), with the band's current bytes uploaded first when upload (its event in
    // *uploads). readBack makes the band's bytes current at data again, blocking (the next
    // band may reuse *staging): a map and unmap (a copy only if the runtime shadows the host
    // memory), or a read.
    cl::Buffer outputBuffer(void* data, size_t bytes, size_t capacity, bool upload,
                            cl::Buffer* staging, std::vector<cl::Event>* uploads);
    void readBack(const cl::Buffer& buffer, void* data, size_t bytes,
                  std::vector<cl::Event>* downloads);

    // A read-write buffer of bytes that only the kernels use (a call's footprints, pyramid
    // levels, sums): where the device works in host memory and the buffer is large, a block
    // of the scratch pool (runtime/scratch.hpp), back in the pool when the runtime frees the
    // buffer; elsewhere a plain device buffer.
    cl::Buffer scratchBuffer(size_t bytes);

    // The program for (source, build options), built at first use and kept. Thread-safe.
    cl::Program program(const char* source, const std::string& options);

  private:
    std::mutex mutex_;
    std::map<std::pair<const char*, std::string>, cl::Program> programs_;
};

namespace detail {

// The library's way to the state behind the public handle.
struct ContextAccess {
    static Context::Impl& impl(Context& c) { return *c.impl_; }
};

// The process-wide context's state (Context::instance()).
inline Context::Impl& defaultContext() { return ContextAccess::impl(Context::instance()); }

// ewa's view of OpenCV's current default OpenCL context, device and queue (cv::ocl), for
// UMat calls: kernels then run on OpenCV's in-order queue, reading and writing the UMats'
// own buffers. Requires cv::ocl::useOpenCL().
Context::Impl& openCVContext();

// Device time of a profiled command, and of several, in milliseconds.
double eventMs(const cl::Event& e);
double eventsMs(const std::vector<cl::Event>& events);

// Device memory one call may use: all of it (Params::device_memory_budget, or else the
// device's CL_DEVICE_GLOBAL_MEM_SIZE), and the largest single buffer
// (CL_DEVICE_MAX_MEM_ALLOC_SIZE, or the budget when smaller).
struct DeviceMemoryLimits {
    size_t total_bytes = 0;
    size_t buffer_bytes = 0;
    bool from_budget = false;  // total_bytes is the caller's budget, not the device's size
};
DeviceMemoryLimits deviceMemoryLimits(const Context::Impl& ctx, size_t budget_bytes);

// A buffer a call needs whole, by name (for the error message).
struct NamedBytes {
    const char* what;
    size_t bytes;
};

// Rows of output per launch so that the whole buffers plus one band of band_row_bytes per row
// (its largest buffer buffer_row_bytes per row) fit the limits: rows when everything fits.
// Throws cv::Exception (StsNoMem) naming the buffer and the limit when not even one row fits,
// before anything is allocated.
int bandRows(const DeviceMemoryLimits& limits, const std::vector<NamedBytes>& whole,
             size_t band_row_bytes, size_t buffer_row_bytes, int rows);

// Throws as bandRows does when the buffers in `whole` together do not fit the limits.
void checkDeviceMemory(const DeviceMemoryLimits& limits, const std::vector<NamedBytes>& whole);

// Sets what ewa::lastCallTimings returns on the calling thread.
void setLastCallTimings(const Timings& t);

// The calling thread's progress report (ewa::setCallProgress): rows per band for a
// destination of `rows` (at most `planned`), and the report after a band.
struct CallProgress {
    std::function<void(int, int)> fn;
    int bands = 1;
    int bandRows(int planned, int rows, int multiple = 1) const;
    void report(int done, int total) const {
        if (fn) fn(done, total);
    }
};
const CallProgress& callProgress();

// "CL_INVALID_VALUE" for -30, and so on; "unknown OpenCL error" otherwise.
const char* clErrorName(cl_int code);

// Runs fn, turning cl::Error into cv::Exception(OpenCLApiCallError) that names the call and
// the error code.
template <typename Fn>
auto withClErrors(Fn&& fn) -> decltype(fn());

[[noreturn]] void rethrowClError(const cl::Error& e);

template <typename Fn>
auto withClErrors(Fn&& fn) -> decltype(fn()) {
    try {
        return fn();
    } catch (const cl::Error& e) {
        rethrowClError(e);
    }
}

}  // namespace detail
}  // namespace ewa
