// Build options of the pixel-type family shared by every kernel program (kernels/common.cl).
#pragma once

#include <string>

namespace ewa {
namespace detail {

// OpenCL C element type for a cv depth: uchar, ushort or float.
std::string elementTypeName(int depth);

// The kernels' saturating conversion from float (n = 1) or floatn to that type (float: none,
// ""), applied to whole numbers (the kernels round first where DST_ROUND is defined).
std::string convertName(int depth, int n);

// SRC_T (the element type read), DST_T and CONVERT_DST (CONVERT_DST3, CONVERT_DST4 for
// vectors) for the destination depth, CN and BORDER.
std::string pixelOptions(const std::string& src_t, int depth, int cn, int border);

}  // namespace detail
}  // namespace ewa
