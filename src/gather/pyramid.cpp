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
        layout.sizes.push_back(stored);
        layout.origins.push_back(margin);
        layout.offsets.push_back(layout.total_floats);
        layout.total_floats += static_cast<size_t>(stored.width) * stored.height * channels;
        if ((size.width == 1 && size.height == 1) ||
            static_cast<int>(layout.sizes.size()) >= std::min(max_levels, EWA_MAX_LEVELS)) {
            break;
        }
        size = cv::Size((size.width + 1) / 2, (size.height + 1) / 2);
    }
    return layout;
}

namespace {

// The launch of ewa_pyr_convert and ewa_pyr_down over a level of that size: EWA_PYR_OUT
// texels of a row per work-item.
cl::NDRange levelRange(cv::Size level) {
    return cl::NDRange((level.width + EWA_PYR_OUT - 1) / EWA_PYR_OUT, level.height);
}

// Levels from + 1 to the layout's last, each from the one below, in `levels` (which holds the
// layout's level L at offsets[L] - base floats).
void reduceLevels(Context::Impl& ctx, const cl::Program& program, const GatherPlan& plan,
                  const cl::Buffer& levels, const PyramidLayout& layout, size_t from, size_t base,
                  std::vector<cl::Event>* events) {
    const int cn = CV_MAT_CN(plan.src_type);
    ewa_pyr_args args{};
    for (int c = 0; c < 4; ++c) args.border[c] = static_cast<float>(plan.working_border[c]);
    for (size_t L = from + 1; L < layout.sizes.size(); ++L) {
        cv::Size s = layout.sizes[L - 1], d = layout.sizes[L];
        args.src_rows = s.height;
        args.src_cols = s.width;
        args.src_step = s.width * cn;
        args.src_offset = static_cast<int>(layout.offsets[L - 1] - base);
        args.dst_rows = d.height;
        args.dst_cols = d.width;
        args.dst_step = d.width * cn;
        args.dst_offset = static_cast<int>(layout.offsets[L] - base);
        args.src_origin = layout.origins[L - 1];
        args.dst_origin = layout.origins[L];
        cl::Kernel down(program, "ewa_pyr_down");
        down.setArg(0, levels);
        down.setArg(1, levels);
        down.setArg(2, sizeof(args), &args);
        ctx.queue.enqueueNDRangeKernel(down, cl::NullRange, levelRange(d), cl::NullRange, nullptr,
                                       ctx.newEvent(events));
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
    ctx.queue.enqueueNDRangeKernel(convert, cl::NullRange, levelRange(s0), cl::NullRange, nullptr,
                                   ctx.newEvent(events));
    reduceLevels(ctx, program, plan, levels, layout, 0, 0, events);
    return levels;
}

cl::Buffer buildPyramidFromLevel(Context::Impl& ctx, const GatherPlan& plan, const cv::Mat& level,
                                 std::vector<cl::Event>* uploads, std::vector<cl::Event>* events) {
    const PyramidLayout& layout = plan.layout;
    const size_t first = static_cast<size_t>(plan.first_level);
    const size_t base = layout.offsets[first];
    cl::Program program = ctx.program(ewa_kernel_pyramid, plan.pyramid_options);
    cl::Buffer levels(ctx.context, CL_MEM_READ_WRITE, (layout.total_floats - base) * sizeof(float));
    const cv::Mat stored = level.isContinuous() ? level : level.clone();
    ctx.queue.enqueueWriteBuffer(levels, CL_FALSE, 0, stored.total() * stored.elemSize(),
                                 stored.data, nullptr, ctx.newEvent(uploads));
    reduceLevels(ctx, program, plan, levels, layout, first, base, events);
    return levels;
}

}  // namespace detail
}  // namespace ewa
