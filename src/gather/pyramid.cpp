#include "gather/pyramid.hpp"

#include <algorithm>

#include "gather/gather_plan.hpp"
#include "runtime/kernels.hpp"

namespace ewa {
namespace detail {

int pyramidMargin(int level, int border) {
    return level >= 1 && border == cv::BORDER_CONSTANT ? kPyramidMargin : 0;
}

PyramidLayout pyramidLayout(cv::Size size, int channels, int max_levels, int border) {
    PyramidLayout layout;
    for (;;) {
        int margin = pyramidMargin(static_cast<int>(layout.sizes.size()), border);
        cv::Size stored(size.width + 2 * margin, size.height + 2 * margin);
        const bool first = layout.sizes.empty();
        const auto align = [first](size_t floats) {
            return first ? floats : (floats + kLevelRowAlign - 1) / kLevelRowAlign * kLevelRowAlign;
        };
        const int step = static_cast<int>(align(static_cast<size_t>(stored.width) * channels));
        layout.sizes.push_back(stored);
        layout.origins.push_back(margin);
        layout.steps.push_back(step);
        layout.total_floats = align(layout.total_floats);
        layout.offsets.push_back(layout.total_floats);
        layout.total_floats += static_cast<size_t>(step) * stored.height;
        if ((size.width == 1 && size.height == 1) ||
            static_cast<int>(layout.sizes.size()) >= std::min(max_levels, EWA_MAX_LEVELS)) {
            break;
        }
        size = cv::Size((size.width + 1) / 2, (size.height + 1) / 2);
    }
    return layout;
}

namespace {

// Work-items across a work-group of the levels' kernels on a CPU device: 64, or the power of
// two that holds a narrower level's row. PoCL 3.1 otherwise divides the global size by its
// own choice, which for a row of a prime count of work-items (257 for a 1028-texel level) is
// one work-item per group: 2.4x the time of ewa_pyr_down on a 1028x1028 source against
// 1024x1024. The work-items past the level's width return at once.
size_t levelGroupWidth(size_t items) {
    size_t w = 1;
    while (w < items && w < 64) w *= 2;
    return w;
}

// The launch of ewa_pyr_convert and ewa_pyr_down over a level of that size: EWA_PYR_OUT
// texels of a row per work-item, in groups of levelGroupWidth on a CPU device (elsewhere, the
// runtime's choice).
void enqueueLevel(Context::Impl& ctx, const cl::Kernel& kernel, cv::Size level,
                  std::vector<cl::Event>* events) {
    size_t across = (level.width + EWA_PYR_OUT - 1) / EWA_PYR_OUT;
    cl::NDRange local = cl::NullRange;
    if (ctx.cpu_device) {
        const size_t w = levelGroupWidth(across);
        across = (across + w - 1) / w * w;
        local = cl::NDRange(w, 1);
    }
    ctx.queue.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(across, level.height), local,
                                   nullptr, ctx.newEvent(events));
}

// ewa_pyr_down's arguments for level L of the layout from level L - 1, stored at offsets[L-1]
// - base floats with its layout step (the caller changes them where level L - 1 is the
// source).
ewa_pyr_args downArgs(const GatherPlan& plan, const PyramidLayout& layout, size_t L, size_t base) {
    ewa_pyr_args args{};
    for (int c = 0; c < 4; ++c) args.border[c] = static_cast<float>(plan.working_border[c]);
    cv::Size s = layout.sizes[L - 1], d = layout.sizes[L];
    args.src_rows = s.height;
    args.src_cols = s.width;
    args.src_step = layout.steps[L - 1];
    args.src_offset = static_cast<int>(layout.offsets[L - 1] - base);
    args.dst_rows = d.height;
    args.dst_cols = d.width;
    args.dst_step = layout.steps[L];
    args.dst_offset = static_cast<int>(layout.offsets[L] - base);
    args.src_origin = layout.origins[L - 1];
    args.dst_origin = layout.origins[L];
    return args;
}

// Levels from + 1 to the layout's last, each from the one below, in `levels` (which holds the
// layout's level L at offsets[L] - base floats).
void reduceLevels(Context::Impl& ctx, const cl::Program& program, const GatherPlan& plan,
                  const cl::Buffer& levels, const PyramidLayout& layout, size_t from, size_t base,
                  std::vector<cl::Event>* events) {
    for (size_t L = from + 1; L < layout.sizes.size(); ++L) {
        const ewa_pyr_args args = downArgs(plan, layout, L, base);
        cl::Kernel down(program, "ewa_pyr_down");
        down.setArg(0, levels);
        down.setArg(1, levels);
        down.setArg(2, sizeof(args), &args);
        enqueueLevel(ctx, down, layout.sizes[L], events);
    }
}

}  // namespace

cl::Buffer buildPyramid(Context::Impl& ctx, const GatherPlan& plan, const cl::Buffer& src_buf,
                        size_t src_step_elems, size_t src_offset_elems, const PyramidLayout& layout,
                        std::vector<cl::Event>* events) {
    const int depth = CV_MAT_DEPTH(plan.src_type);
    cl::Program program = ctx.program(ewa_kernel_pyramid, plan.pyramid_options);
    cl::Buffer levels = ctx.scratchBuffer(layout.total_floats * sizeof(float));

    cv::Size s0 = layout.sizes[0];
    cl::Kernel convert(program, "ewa_pyr_convert");
    convert.setArg(0, src_buf);
    convert.setArg(1, static_cast<cl_int>(src_step_elems));
    convert.setArg(2, static_cast<cl_int>(src_offset_elems));
    convert.setArg(3, static_cast<cl_int>(s0.height));
    convert.setArg(4, static_cast<cl_int>(s0.width));
    convert.setArg(5, levels);
    std::vector<float> decode =
        plan.colour.linear ? srgbDecodeTable(depth) : std::vector<float>(1, 0.f);
    cl::Buffer decode_buf(ctx.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                          decode.size() * sizeof(float), decode.data());
    convert.setArg(6, decode_buf);
    enqueueLevel(ctx, convert, s0, events);
    size_t reduced = 0;  // the last level made
    if (!plan.colour.active() && layout.sizes.size() > 1) {
        // Level 0 is the source's values as they are: level 1 reads the source's elements (a
        // quarter of level 0's bytes for 8-bit images), with the same sums.
        ewa_pyr_args args = downArgs(plan, layout, 1, 0);
        args.src_step = static_cast<int>(src_step_elems);
        args.src_offset = static_cast<int>(src_offset_elems);
        cl::Kernel down(program, "ewa_pyr_down_source");
        down.setArg(0, src_buf);
        down.setArg(1, levels);
        down.setArg(2, sizeof(args), &args);
        enqueueLevel(ctx, down, layout.sizes[1], events);
        reduced = 1;
    }
    reduceLevels(ctx, program, plan, levels, layout, reduced, 0, events);
    return levels;
}

cl::Buffer buildPyramidFromLevel(Context::Impl& ctx, const GatherPlan& plan, const cv::Mat& level,
                                 std::vector<cl::Event>* uploads, std::vector<cl::Event>* events) {
    const PyramidLayout& layout = plan.layout;
    const size_t first = static_cast<size_t>(plan.first_level);
    const size_t base = layout.offsets[first];
    cl::Program program = ctx.program(ewa_kernel_pyramid, plan.pyramid_options);
    cl::Buffer levels(ctx.context, CL_MEM_READ_WRITE, (layout.total_floats - base) * sizeof(float));
    // The level's rows at the layout's step (uploaded before the call returns: blocking).
    cv::Mat stored(level.rows, layout.steps[first], CV_32F);
    level.reshape(1).copyTo(stored.colRange(0, level.cols * level.channels()));
    ctx.queue.enqueueWriteBuffer(levels, CL_TRUE, 0, stored.total() * stored.elemSize(),
                                 stored.data, nullptr, ctx.newEvent(uploads));
    reduceLevels(ctx, program, plan, levels, layout, first, base, events);
    return levels;
}

}  // namespace detail
}  // namespace ewa
