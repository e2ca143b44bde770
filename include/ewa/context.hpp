// ewa::Context: the OpenCL platform, device, queue and program cache that calls run on.
#pragma once

#include <functional>
#include <memory>
#include <string>

namespace ewa {

namespace detail {
struct ContextAccess;
}

// Device time of the stages of the calling thread's last OpenCL call, from OpenCL profiling
// events, in milliseconds (the benchmarks' kernel-only numbers).
struct Timings {
    double upload_ms = 0;    // source, map and (TRANSPARENT) destination uploads
    double pyramid_ms = 0;   // building the source pyramid
    double kernel_ms = 0;    // ewa_gather, or all of the splat's kernels
    double download_ms = 0;  // reading the destination back
    int bands = 0;           // gather: destination bands launched (1 unless device memory is tight)
};
Timings lastCallTimings();

// Progress of the calling thread's later calls (a bar for one large image): the OpenCL gather
// and splat then produce the destination in at least `bands` bands of rows (the same bits as
// one launch) and call fn(rows_done, rows_total) after each. An empty fn turns it off.
// (A splat WarpPlan's apply runs as one band, reported once.)
void setCallProgress(std::function<void(int rows_done, int rows_total)> fn, int bands = 16);

class Context {
  public:
    // The process-wide context, created at first use on the device chosen by EWA_DEVICE
    // (a device-name substring or a global index over all platforms' devices) or, without
    // it, the first OpenCL device. Throws cv::Exception when there is no OpenCL platform.
    static Context& instance();

    // Name of the device this context runs on, and of its platform.
    std::string deviceName() const;
    std::string platformName() const;

    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    struct Impl;

  private:
    friend struct detail::ContextAccess;
    explicit Context(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace ewa
