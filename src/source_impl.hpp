// ewa::Source's state: the host copy, its device buffer and the pyramids built so far.
#pragma once

#include <map>
#include <mutex>
#include <tuple>
#include <vector>

#include "cl_runtime.hpp"
#include "ewa/source.hpp"
#include "pyramid.hpp"

namespace ewa {

struct Source::Impl {
    cv::Mat image;  // continuous copy

    struct Pyramid {
        detail::PyramidLayout layout;  // the full depth
        cl::Buffer levels;
    };

    // The image on the device, uploaded at first use (the upload's event appended then).
    cl::Buffer deviceImage(Context::Impl& ctx, std::vector<cl::Event>* events);

    // The full pyramid for this border mode (and value, for CONSTANT) and colour space,
    // built at first use.
    const Pyramid& pyramid(Context::Impl& ctx, int border, const cv::Scalar& border_value,
                           const detail::ColourSpace& cs, std::vector<cl::Event>* events);

  private:
    std::mutex mutex_;
    cl::Buffer device_;
    bool uploaded_ = false;
    std::map<std::tuple<int, double, double, double, double, bool, bool>, Pyramid> pyramids_;
};

}  // namespace ewa
