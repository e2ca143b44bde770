// Helpers of the CPU reference (src/reference.cpp) that the splat's reference
// (src/splat_reference.cpp) shares; twins of the kernels' helpers of the same names.
#pragma once

#include <opencv2/core.hpp>

namespace ewa {
namespace detail {

// Texel index i mapped into [0, n) by the border mode, or -1 when the mode does not fetch it.
int ewa_border_index(int i, int n, int border);

// Whether a map entry is a position (finite, within EWA_COORD_LIMIT).
bool ewa_map_valid(const cv::Vec2f& m);

// One column of the map's Jacobian at (x, y) by central differences along (dx, dy), one-sided
// where a neighbour is missing or invalid, zero where both are.
cv::Vec2d ewa_map_derivative(const cv::Mat& map, int x, int y, int dx, int dy);

// Map entry (x, y) and its Jacobian by central differences, J = (dmx/dx, dmx/dy, dmy/dx,
// dmy/dy); false when the entry is not valid.
bool ewa_map_at(const cv::Mat& map, int x, int y, double m[2], double J[4]);

// Writes the first dst.channels() of f to pixel (x, y), rounded and saturated to dst's depth.
void ewa_store(cv::Mat& dst, int x, int y, const double f[4]);

}  // namespace detail
}  // namespace ewa
