// Device-side source pyramid (DESIGN.md 5): float levels, CN channels, in one buffer.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "runtime/cl_runtime.hpp"

namespace ewa {
namespace detail {

// Texels a CONSTANT pyramid keeps beyond each side of a level (L >= 1): the level's texels
// whose binomial support still reaches the image, so that none of the image's mass near its
// edge is replaced by the border value (with 2, every texel not equal to the border value is
// kept, from any level to the next).
constexpr int kPyramidMargin = 2;

// The texels level L keeps beyond each side: kPyramidMargin for L >= 1 under CONSTANT, else 0.
int pyramidMargin(int level, int border);

// Levels from 1 on start, and their rows are padded, to a multiple of this many floats (64
// bytes, a cache line): a row's vector reads then cross no more lines than they must (a
// 1024x1024 RGBA source under CONSTANT, whose level 1 is 516 texels wide with its margins,
// built its pyramid in 13-20 ms with rows of 516 texels, 3.9 ms at 512).
constexpr int kLevelRowAlign = 16;

struct PyramidLayout {
    std::vector<cv::Size> sizes;  // level L's stored size, margins included; level 0: the source
    std::vector<int> origins;     // stored index of level L's texel 0 (its margin)
    std::vector<size_t> offsets;  // first float of level L in the buffer
    std::vector<int> steps;       // floats per stored row of level L (level 0: width * channels)
    size_t total_floats = 0;
};

// Levels halve (rounding up) until both sides are 1: level L+1 texel i sits on level-L texel
// 2i, so level-L texel i is at source position i * 2^L, stored at index i + origins[L]. Under
// CONSTANT, levels L >= 1 carry kPyramidMargin texels beyond each side. At most max_levels.
// Rows of levels L >= 1 are padded to kLevelRowAlign floats (the padding is never read).
PyramidLayout pyramidLayout(cv::Size size, int channels, int max_levels, int border);

struct GatherPlan;

// Builds the levels of `layout` (the plan's, or a deeper one of the same source) from src_buf
// (the plan's source, at step and offset in elements) into a new float buffer, in the plan's
// colour space and border mode; appends one profiling event per kernel to events.
cl::Buffer buildPyramid(Context::Impl& ctx, const GatherPlan& plan, const cl::Buffer& src_buf,
                        size_t src_step_elems, size_t src_offset_elems, const PyramidLayout& layout,
                        std::vector<cl::Event>* events);

// The levels a plan that starts at plan.first_level reads (ewa::warpPerspectiveFromLevel):
// `level` (that level as stored, CV_32FC(channels), continuous or not) uploaded, the coarser
// ones built from it, in a buffer that holds level L at plan.layout.offsets[L] less
// offsets[first_level]; appends one event per upload and per kernel.
cl::Buffer buildPyramidFromLevel(Context::Impl& ctx, const GatherPlan& plan, const cv::Mat& level,
                                 std::vector<cl::Event>* uploads, std::vector<cl::Event>* events);

}  // namespace detail
}  // namespace ewa
