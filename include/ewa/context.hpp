// ewa::Context: the OpenCL platform, device, queue and program cache that calls run on.
#pragma once

#include <memory>
#include <string>

namespace ewa {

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
    Impl& impl() { return *impl_; }

  private:
    explicit Context(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace ewa
