#include "runtime/cl_runtime.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/core/ocl.hpp>
#include <vector>

#include "runtime/binary_cache.hpp"
#include "runtime/scratch.hpp"

namespace ewa {
namespace detail {

const char* clErrorName(cl_int code) {
    switch (code) {
#define EWA_CL_ERROR(name) \
    case name:             \
        return #name;
        EWA_CL_ERROR(CL_DEVICE_NOT_FOUND)
        EWA_CL_ERROR(CL_DEVICE_NOT_AVAILABLE)
        EWA_CL_ERROR(CL_COMPILER_NOT_AVAILABLE)
        EWA_CL_ERROR(CL_MEM_OBJECT_ALLOCATION_FAILURE)
        EWA_CL_ERROR(CL_OUT_OF_RESOURCES)
        EWA_CL_ERROR(CL_OUT_OF_HOST_MEMORY)
        EWA_CL_ERROR(CL_PROFILING_INFO_NOT_AVAILABLE)
        EWA_CL_ERROR(CL_MEM_COPY_OVERLAP)
        EWA_CL_ERROR(CL_IMAGE_FORMAT_MISMATCH)
        EWA_CL_ERROR(CL_IMAGE_FORMAT_NOT_SUPPORTED)
        EWA_CL_ERROR(CL_BUILD_PROGRAM_FAILURE)
        EWA_CL_ERROR(CL_MAP_FAILURE)
        EWA_CL_ERROR(CL_MISALIGNED_SUB_BUFFER_OFFSET)
        EWA_CL_ERROR(CL_COMPILE_PROGRAM_FAILURE)
        EWA_CL_ERROR(CL_LINK_PROGRAM_FAILURE)
        EWA_CL_ERROR(CL_INVALID_VALUE)
        EWA_CL_ERROR(CL_INVALID_DEVICE_TYPE)
        EWA_CL_ERROR(CL_INVALID_PLATFORM)
        EWA_CL_ERROR(CL_INVALID_DEVICE)
        EWA_CL_ERROR(CL_INVALID_CONTEXT)
        EWA_CL_ERROR(CL_INVALID_QUEUE_PROPERTIES)
        EWA_CL_ERROR(CL_INVALID_COMMAND_QUEUE)
        EWA_CL_ERROR(CL_INVALID_HOST_PTR)
        EWA_CL_ERROR(CL_INVALID_MEM_OBJECT)
        EWA_CL_ERROR(CL_INVALID_BINARY)
        EWA_CL_ERROR(CL_INVALID_BUILD_OPTIONS)
        EWA_CL_ERROR(CL_INVALID_PROGRAM)
        EWA_CL_ERROR(CL_INVALID_PROGRAM_EXECUTABLE)
        EWA_CL_ERROR(CL_INVALID_KERNEL_NAME)
        EWA_CL_ERROR(CL_INVALID_KERNEL_DEFINITION)
        EWA_CL_ERROR(CL_INVALID_KERNEL)
        EWA_CL_ERROR(CL_INVALID_ARG_INDEX)
        EWA_CL_ERROR(CL_INVALID_ARG_VALUE)
        EWA_CL_ERROR(CL_INVALID_ARG_SIZE)
        EWA_CL_ERROR(CL_INVALID_KERNEL_ARGS)
        EWA_CL_ERROR(CL_INVALID_WORK_DIMENSION)
        EWA_CL_ERROR(CL_INVALID_WORK_GROUP_SIZE)
        EWA_CL_ERROR(CL_INVALID_WORK_ITEM_SIZE)
        EWA_CL_ERROR(CL_INVALID_GLOBAL_OFFSET)
        EWA_CL_ERROR(CL_INVALID_EVENT_WAIT_LIST)
        EWA_CL_ERROR(CL_INVALID_EVENT)
        EWA_CL_ERROR(CL_INVALID_OPERATION)
        EWA_CL_ERROR(CL_INVALID_BUFFER_SIZE)
        EWA_CL_ERROR(CL_INVALID_GLOBAL_WORK_SIZE)
        EWA_CL_ERROR(CL_PLATFORM_NOT_FOUND_KHR)
#undef EWA_CL_ERROR
        default:
            return "unknown OpenCL error";
    }
}

namespace {
thread_local Timings t_last_timings;
}  // namespace

double eventMs(const cl::Event& e) {
    cl_ulong start = e.getProfilingInfo<CL_PROFILING_COMMAND_START>();
    cl_ulong end = e.getProfilingInfo<CL_PROFILING_COMMAND_END>();
    return (end - start) * 1e-6;
}

double eventsMs(const std::vector<cl::Event>& events) {
    double ms = 0;
    for (const cl::Event& e : events) ms += eventMs(e);
    return ms;
}

void setLastCallTimings(const Timings& t) { t_last_timings = t; }

thread_local CallProgress t_progress;

const CallProgress& callProgress() { return t_progress; }

int CallProgress::bandRows(int planned, int rows, int multiple) const {
    if (!fn || bands <= 1) return planned;
    int want = (rows + bands - 1) / bands;
    want = (want + multiple - 1) / multiple * multiple;
    return std::max(multiple, std::min(planned, want));
}

DeviceMemoryLimits deviceMemoryLimits(const Context::Impl& ctx, size_t budget_bytes) {
    DeviceMemoryLimits limits;
    limits.total_bytes = ctx.device.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
    limits.buffer_bytes = ctx.device.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
    if (budget_bytes > 0 && budget_bytes < limits.total_bytes) {
        limits.total_bytes = budget_bytes;
        limits.from_budget = true;
    }
    limits.buffer_bytes = std::min(limits.buffer_bytes, limits.total_bytes);
    return limits;
}

void checkDeviceMemory(const DeviceMemoryLimits& limits, const std::vector<NamedBytes>& whole) {
    bandRows(limits, whole, 1, 0, 1);
}

int bandRows(const DeviceMemoryLimits& limits, const std::vector<NamedBytes>& whole,
             size_t band_row_bytes, size_t buffer_row_bytes, int rows) {
    constexpr double kMiB = 1024.0 * 1024.0;
    const char* source =
        limits.from_budget ? "Params::device_memory_budget" : "the OpenCL device's memory";
    size_t fixed = 0;
    for (const NamedBytes& b : whole) {
        if (b.bytes > limits.buffer_bytes) {
            CV_Error(cv::Error::StsNoMem,
                     cv::format("ewa: %s needs %.1f MiB of device memory in one buffer, above "
                                "the largest buffer %s allows (%.1f MiB)",
                                b.what, b.bytes / kMiB, source, limits.buffer_bytes / kMiB));
        }
        fixed += b.bytes;
    }
    if (fixed + band_row_bytes > limits.total_bytes || buffer_row_bytes > limits.buffer_bytes) {
        CV_Error(
            cv::Error::StsNoMem,
            cv::format("ewa: the call needs %.1f MiB of device memory for its inputs and "
                       "%.3f MiB per output row, above %s (%.1f MiB)",
                       fixed / kMiB, band_row_bytes / kMiB, source, limits.total_bytes / kMiB));
    }
    size_t band = (limits.total_bytes - fixed) / band_row_bytes;
    if (buffer_row_bytes > 0) band = std::min(band, limits.buffer_bytes / buffer_row_bytes);
    return static_cast<int>(std::min<size_t>(band, static_cast<size_t>(rows)));
}

void rethrowClError(const cl::Error& e) {
    bool memory = e.err() == CL_MEM_OBJECT_ALLOCATION_FAILURE || e.err() == CL_OUT_OF_RESOURCES ||
                  e.err() == CL_OUT_OF_HOST_MEMORY || e.err() == CL_INVALID_BUFFER_SIZE;
    CV_Error(
        cv::Error::OpenCLApiCallError,
        cv::format("ewa: OpenCL call %s failed: %s (%d)%s", e.what(), clErrorName(e.err()), e.err(),
                   memory ? ": the device is out of memory for this call; use a smaller "
                            "image or set Params::device_memory_budget"
                          : ""));
}

}  // namespace detail

Timings lastCallTimings() { return detail::t_last_timings; }

void setCallProgress(std::function<void(int, int)> fn, int bands) {
    detail::t_progress.fn = std::move(fn);
    detail::t_progress.bands = std::max(1, bands);
}

namespace {

const char* const kNoPlatformHelp =
    "ewa: no OpenCL platform found. Install an OpenCL runtime, for example PoCL on the CPU "
    "(Debian/Ubuntu: apt-get install pocl-opencl-icd ocl-icd-libopencl1), or run "
    "scripts/setup.sh";

// All devices of all platforms, in platform order.
std::vector<std::pair<cl::Platform, cl::Device>> allDevices() {
    std::vector<cl::Platform> platforms;
    try {
        cl::Platform::get(&platforms);
    } catch (const cl::Error&) {
        platforms.clear();  // the ICD loader found no platform (CL_PLATFORM_NOT_FOUND_KHR)
    }
    if (platforms.empty()) {
        CV_Error(cv::Error::OpenCLInitError, kNoPlatformHelp);
    }
    std::vector<std::pair<cl::Platform, cl::Device>> out;
    for (const cl::Platform& p : platforms) {
        std::vector<cl::Device> devices;
        try {
            p.getDevices(CL_DEVICE_TYPE_ALL, &devices);
        } catch (const cl::Error& e) {
            if (e.err() != CL_DEVICE_NOT_FOUND) throw;
        }
        for (const cl::Device& d : devices) out.emplace_back(p, d);
    }
    if (out.empty()) CV_Error(cv::Error::OpenCLInitError, kNoPlatformHelp);
    return out;
}

// EWA_DEVICE: a global index ("1") or a substring of the device name ("skylake").
std::pair<cl::Platform, cl::Device> chooseDevice() {
    auto devices = allDevices();
    const char* want = std::getenv("EWA_DEVICE");
    if (want == nullptr || *want == '\0') return devices.front();
    std::string wanted(want);
    char* end = nullptr;
    long index = std::strtol(want, &end, 10);
    if (end != want && *end == '\0') {
        if (index < 0 || index >= static_cast<long>(devices.size())) {
            CV_Error(cv::Error::OpenCLInitError,
                     cv::format("ewa: EWA_DEVICE=%s but there are %zu OpenCL devices", want,
                                devices.size()));
        }
        return devices[index];
    }
    std::string names;
    for (const auto& pd : devices) {
        std::string name = pd.second.getInfo<CL_DEVICE_NAME>();
        if (name.find(wanted) != std::string::npos) return pd;
        names += (names.empty() ? " " : "; ") + name;
    }
    CV_Error(cv::Error::OpenCLInitError, "ewa: no OpenCL device name contains EWA_DEVICE=" +
                                             wanted + " (devices:" + names + ")");
}

// When PoCL's kernel cache cannot be used, PoCL fails the build with an empty log: name the
// cache instead. Returns "" when the cache looks usable (or the platform is not PoCL).
std::string poclCacheProblem(const cl::Platform& platform) {
    if (platform.getInfo<CL_PLATFORM_NAME>().find("Portable Computing Language") ==
        std::string::npos) {
        return "";
    }
    std::string dir;
    if (const char* env = std::getenv("POCL_CACHE_DIR")) {
        dir = env;
    } else if (const char* xdg = std::getenv("XDG_CACHE_HOME")) {
        dir = std::string(xdg) + "/pocl";
    } else if (const char* home = std::getenv("HOME")) {
        dir = std::string(home) + "/.cache/pocl";
    }
    if (dir.empty()) return "";
    std::error_code ec;
    std::filesystem::path p(dir);
    if (std::filesystem::exists(p, ec) && !std::filesystem::is_directory(p, ec)) {
        return "PoCL's kernel cache '" + dir + "' (POCL_CACHE_DIR) is not a directory";
    }
    // The folder, or the nearest one above it that exists, must be writable.
    while (!p.empty() && !std::filesystem::exists(p, ec)) p = p.parent_path();
    if (!p.empty() && ::access(p.c_str(), W_OK | X_OK) != 0) {
        return "PoCL's kernel cache '" + dir + "' (POCL_CACHE_DIR) is not writable";
    }
    return "";
}

}  // namespace

cl::Buffer Context::Impl::inputBuffer(const void* data, size_t bytes,
                                      std::vector<cl::Event>* uploads) {
    if (host_memory) {
        // Read only: the kernels never write through it, so the const is kept.
        return cl::Buffer(context, CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR, bytes,
                          const_cast<void*>(data));
    }
    cl::Buffer buffer(context, CL_MEM_READ_ONLY, bytes);
    queue.enqueueWriteBuffer(buffer, CL_FALSE, 0, bytes, data, nullptr, newEvent(uploads));
    return buffer;
}

cl::Buffer Context::Impl::outputBuffer(void* data, size_t bytes, size_t capacity, bool upload,
                                       cl::Buffer* staging, std::vector<cl::Event>* uploads) {
    if (host_memory) {
        return cl::Buffer(context, CL_MEM_READ_WRITE | CL_MEM_USE_HOST_PTR, bytes, data);
    }
    if ((*staging)() == nullptr) *staging = cl::Buffer(context, CL_MEM_READ_WRITE, capacity);
    if (upload) {
        queue.enqueueWriteBuffer(*staging, CL_FALSE, 0, bytes, data, nullptr, newEvent(uploads));
    }
    return *staging;
}

namespace {

void CL_CALLBACK returnScratch(cl_mem, void* user_data) {
    std::unique_ptr<detail::ScratchBlock> block(static_cast<detail::ScratchBlock*>(user_data));
    detail::giveScratch(*block);
}

}  // namespace

cl::Buffer Context::Impl::scratchBuffer(size_t bytes) {
    if (host_memory && bytes > detail::kScratchMapFrom) {
        auto block = std::make_unique<detail::ScratchBlock>(detail::takeScratch(bytes));
        if (block->data != nullptr) {
            try {
                cl::Buffer buffer(context, CL_MEM_READ_WRITE | CL_MEM_USE_HOST_PTR, bytes,
                                  block->data);
                buffer.setDestructorCallback(returnScratch, block.get());
                block.release();  // now the callback's
                return buffer;
            } catch (...) {
                detail::giveScratch(*block);
                throw;
            }
        }
        // No mapping (address space or memory short): the runtime's own allocation, which
        // reports a failure as it does for any buffer.
    }
    return cl::Buffer(context, CL_MEM_READ_WRITE, bytes);
}

void Context::Impl::readBack(const cl::Buffer& buffer, void* data, size_t bytes,
                             std::vector<cl::Event>* downloads) {
    if (host_memory) {
        void* p = queue.enqueueMapBuffer(buffer, CL_TRUE, CL_MAP_READ, 0, bytes, nullptr,
                                         newEvent(downloads));
        queue.enqueueUnmapMemObject(buffer, p);
    } else {
        queue.enqueueReadBuffer(buffer, CL_TRUE, 0, bytes, data, nullptr, newEvent(downloads));
    }
}

cl::Program Context::Impl::program(const char* source, const std::string& options) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto key = std::make_pair(source, options);
    auto it = programs_.find(key);
    if (it != programs_.end()) return it->second;
    cl::Program program = detail::buildCachedProgram(context, device, source, options);
    programs_.emplace(key, program);
    return program;
}

Context::Context(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Context::~Context() = default;

Context& Context::instance() {
    static Context* ctx = detail::withClErrors([] {
        auto impl = std::make_unique<Impl>();
        auto pd = chooseDevice();
        // PoCL fails kernel builds, and crashes at exit after one, when its cache is unusable:
        // refuse here, naming the cache, before any build.
        const std::string cache = poclCacheProblem(pd.first);
        if (!cache.empty()) {
            CV_Error(cv::Error::OpenCLInitError,
                     "ewa: " + cache + "; point POCL_CACHE_DIR at a writable folder");
        }
        impl->platform = pd.first;
        impl->device = pd.second;
        impl->context = cl::Context(impl->device);
        impl->queue = cl::CommandQueue(impl->context, impl->device, CL_QUEUE_PROFILING_ENABLE);
        // EWA_HOST_BUFFERS=0 keeps device copies there too (the path of other devices).
        const char* host_buffers = std::getenv("EWA_HOST_BUFFERS");
        impl->cpu_device = impl->device.getInfo<CL_DEVICE_TYPE>() == CL_DEVICE_TYPE_CPU;
        impl->host_memory = impl->device.getInfo<CL_DEVICE_HOST_UNIFIED_MEMORY>() == CL_TRUE &&
                            impl->cpu_device && !(host_buffers && std::string(host_buffers) == "0");
        return new Context(std::move(impl));  // lives until exit, like OpenCV's default context
    });
    return *ctx;
}

namespace detail {

Context::Impl& openCVContext() {
    static std::mutex mutex;
    static std::map<void*, std::unique_ptr<Context::Impl>> impls;  // by cl_context
    std::lock_guard<std::mutex> lock(mutex);
    cv::ocl::Context& cv_ctx = cv::ocl::Context::getDefault();
    void* key = cv_ctx.ptr();
    if (key == nullptr) {
        CV_Error(cv::Error::OpenCLInitError, "ewa: OpenCV has no OpenCL context for a UMat call");
    }
    auto& impl = impls[key];
    if (!impl) {
        impl = std::make_unique<Context::Impl>();
        impl->context = cl::Context(static_cast<cl_context>(key), true);
        impl->device =
            cl::Device(static_cast<cl_device_id>(cv::ocl::Device::getDefault().ptr()), true);
        impl->platform = cl::Platform(impl->device.getInfo<CL_DEVICE_PLATFORM>(), true);
        impl->cpu_device = impl->device.getInfo<CL_DEVICE_TYPE>() == CL_DEVICE_TYPE_CPU;
        impl->queue = cl::CommandQueue(
            static_cast<cl_command_queue>(cv::ocl::Queue::getDefault().ptr()), true);
        impl->profiling =
            (impl->queue.getInfo<CL_QUEUE_PROPERTIES>() & CL_QUEUE_PROFILING_ENABLE) != 0;
    }
    return *impl;
}

}  // namespace detail

std::string Context::deviceName() const { return impl_->device.getInfo<CL_DEVICE_NAME>(); }
std::string Context::platformName() const { return impl_->platform.getInfo<CL_PLATFORM_NAME>(); }

}  // namespace ewa
