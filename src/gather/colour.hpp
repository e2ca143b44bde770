// The gather's working colour space (Params::linear_light, Params::alpha): the source is
// converted into it once, on the way to its float level 0 (kernels/pyramid.cl), and each
// output pixel is converted back at its store (kernels/gather.cl).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "ewa/params.hpp"

namespace ewa {
namespace detail {

struct ColourSpace {
    bool linear = false;         // sRGB decoded to linear light (8/16-bit colour channels)
    bool premultiplied = false;  // colour weighted by alpha (4 channels)
    bool active() const { return linear || premultiplied; }
};

// The colour space of a gather with these params on a source of this type.
ColourSpace colourSpace(const Params& p, int type);

// The depth's full scale: 255, 65535, or 1 for float.
double fullScale(int depth);

// sRGB transfer functions on [0, 1].
double srgbDecode(double v);
double srgbEncode(double l);

// Linear light for every code value of the depth (256 or 65536 entries, in the depth's
// range); one unused entry for float.
std::vector<float> srgbDecodeTable(int depth);

// Build options LINEAR, PREMULTIPLY and ONE for the pyramid and gather programs.
std::string colourOptions(const ColourSpace& cs, int depth);

// A pixel value (e.g. the border value) into / out of the working colour space.
cv::Scalar toWorkingSpace(const cv::Scalar& v, const ColourSpace& cs, int depth, int cn);
cv::Scalar fromWorkingSpace(const cv::Scalar& v, const ColourSpace& cs, int depth, int cn);

}  // namespace detail
}  // namespace ewa
