// ewa::Source's state: the host copy, its device buffer and the pyramids built so far.
#pragma once

#include <map>
#include <mutex>
#include <tuple>
#include <vector>

#include "ewa/source.hpp"
#include "gather/gather_plan.hpp"
#include "runtime/cl_runtime.hpp"

namespace ewa {

struct Source::Impl {
    cv::Mat image;  // continuous copy

    struct Pyramid {
        detail::PyramidLayout layout;  // the full depth
        cl::Buffer levels;
    };

    // The image on the device, uploaded at first use (the upload's event appended then).
    cl::Buffer deviceImage(Context::Impl& ctx, std::vector<cl::Event>* events);

    // The full pyramid for the plan's border mode (and value, for CONSTANT) and colour space,
    // built at first use; its first levels are laid out as the plan's.
    const Pyramid& pyramid(Context::Impl& ctx, const detail::GatherPlan& plan,
                           std::vector<cl::Event>* events);

  private:
    std::mutex mutex_;
    cl::Buffer device_;
    bool uploaded_ = false;
    std::map<std::tuple<int, double, double, double, double, bool, bool>, Pyramid> pyramids_;
};

namespace detail {

struct SourceAccess {
    static Source::Impl& impl(const Source& s) { return *s.impl_; }
};

}  // namespace detail
}  // namespace ewa
