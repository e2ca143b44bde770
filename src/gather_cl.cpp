// OpenCL launcher of the gather: upload, optional pyramid, ewa_gather, download.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "gather_spec.hpp"
#include "kernels.hpp"
#include "pyramid.hpp"
#include "source_impl.hpp"

namespace ewa {
namespace detail {

namespace {

thread_local Timings t_last_timings;

double eventMs(const cl::Event& e) {
    cl_ulong start = e.getProfilingInfo<CL_PROFILING_COMMAND_START>();
    cl_ulong end = e.getProfilingInfo<CL_PROFILING_COMMAND_END>();
    return (end - start) * 1e-6;
}

double eventsMs(const std::vector<cl::Event>& events) {
    double ms = 0;
    for (const cl::Event& e : events) ms += eventMs(e);
    return ms;
}

std::string convertName(int depth) {
    switch (depth) {
        case CV_8U:
            return "convert_uchar_sat_rte";
        case CV_16U:
            return "convert_ushort_sat_rte";
        default:
            return "";  // float: identity
    }
}

std::string gatherOptions(int type, const GatherSpec& spec, bool pyramid, bool float_levels,
                          bool count) {
    int depth = CV_MAT_DEPTH(type);
    return "-cl-std=CL1.2 -DSRC_T=" +
           (float_levels ? std::string("float") : elementTypeName(depth)) +
           " -DDST_T=" + elementTypeName(depth) + " -DCONVERT_DST=" + convertName(depth) +
           " -DCN=" + std::to_string(CV_MAT_CN(type)) + " -DBORDER=" + std::to_string(spec.border) +
           " -DMAP_KIND=" + std::to_string(spec.homography ? EWA_MAP_HOMOGRAPHY : EWA_MAP_REMAP) +
           " -DPYRAMID=" + std::to_string(pyramid ? 1 : 0) +
           " -DCOUNT_TEXELS=" + std::to_string(count ? 1 : 0);
}

ewa_gather_args gatherArgs(const GatherSpec& spec, const cv::Mat& dst) {
    ewa_gather_args args{};
    for (int i = 0; i < 9; ++i) args.N[i] = static_cast<float>(spec.N.val[i]);
    for (int c = 0; c < 4; ++c) args.border[c] = static_cast<float>(spec.border_value[c]);
    const Params& p = spec.params;
    args.sigma_r2 = static_cast<float>(p.sigma_r * p.sigma_r);
    args.sigma_h2 = static_cast<float>(p.sigma_h * p.sigma_h);
    args.cutoff2 = static_cast<float>(p.cutoff * p.cutoff);
    args.max_aniso2 = static_cast<float>(p.max_anisotropy * p.max_anisotropy);
    args.w_cut = static_cast<float>(std::exp(-0.5 * p.cutoff * p.cutoff));
    args.dst_rows = dst.rows;
    args.dst_cols = dst.cols;
    args.dst_step = dst.cols * dst.channels();
    args.dst_offset = 0;
    args.map_step = spec.map.empty() ? 0 : spec.map.cols;
    return args;
}

void gatherImpl(const cv::Mat& src_in, cv::Mat& dst, const GatherSpec& spec, cv::Mat* counts,
                Source::Impl* prepared) {
    Context::Impl& ctx = Context::instance().impl();
    cl::CommandQueue& queue = ctx.queue;
    const cv::Mat src = src_in.isContinuous() ? src_in : src_in.clone();
    const int cn = src.channels();
    // The kernel's pyramid path (level selection, anisotropy clamp) runs whenever the
    // pyramid is on; float levels are built only when some pixel needs level 1 or above.
    const bool pyramid = spec.params.pyramid;
    const bool build_levels = pyramid && spec.num_levels > 1;

    std::vector<cl::Event> uploads, pyramid_events;
    cl::Buffer src_buf, levels;
    const PyramidLayout* layout = nullptr;
    PyramidLayout fresh_layout;
    if (prepared) {
        src_buf = prepared->deviceImage(ctx, &uploads);
        if (build_levels) {
            const Source::Impl::Pyramid& pyr =
                prepared->pyramid(ctx, spec.border, spec.border_value, &pyramid_events);
            levels = pyr.levels;
            layout = &pyr.layout;
        }
    } else {
        uploads.emplace_back();
        src_buf = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, src.total() * src.elemSize());
        queue.enqueueWriteBuffer(src_buf, CL_FALSE, 0, src.total() * src.elemSize(), src.data,
                                 nullptr, &uploads.back());
        if (build_levels) {
            fresh_layout = pyramidLayout(src.size(), cn, spec.num_levels);
            levels = buildPyramid(ctx, src_buf, src.type(), src.cols * cn, fresh_layout,
                                  spec.border, spec.border_value, &pyramid_events);
            layout = &fresh_layout;
        }
    }

    ewa_gather_args args = gatherArgs(spec, dst);
    if (build_levels) {
        // A prepared pyramid may be deeper than this warp needs: the kernel sees num_levels.
        args.num_levels = std::min(spec.num_levels, static_cast<int>(layout->sizes.size()));
        for (int L = 0; L < args.num_levels; ++L) {
            args.level_rows[L] = layout->sizes[L].height;
            args.level_cols[L] = layout->sizes[L].width;
            args.level_step[L] = layout->sizes[L].width * cn;
            args.level_offset[L] = static_cast<int>(layout->offsets[L]);
        }
    } else {
        levels = src_buf;
        args.num_levels = 1;
        args.level_rows[0] = src.rows;
        args.level_cols[0] = src.cols;
        args.level_step[0] = src.cols * cn;
        args.level_offset[0] = 0;
    }

    // dst: continuous staging when dst is a ROI; TRANSPARENT needs its current pixels.
    cv::Mat out = dst.isContinuous() ? dst : cv::Mat(dst.size(), dst.type());
    const size_t dst_bytes = out.total() * out.elemSize();
    cl::Buffer dst_buf(ctx.context, CL_MEM_READ_WRITE, dst_bytes);
    if (spec.border == cv::BORDER_TRANSPARENT) {
        if (out.data != dst.data) dst.copyTo(out);
        uploads.emplace_back();
        queue.enqueueWriteBuffer(dst_buf, CL_FALSE, 0, dst_bytes, out.data, nullptr,
                                 &uploads.back());
    }
    cl::Buffer map_buf;
    if (spec.homography) {
        map_buf = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, sizeof(cl_float2));
    } else {
        size_t map_bytes = spec.map.total() * spec.map.elemSize();
        map_buf = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, map_bytes);
        uploads.emplace_back();
        queue.enqueueWriteBuffer(map_buf, CL_FALSE, 0, map_bytes, spec.map.data, nullptr,
                                 &uploads.back());
    }
    const bool count = counts != nullptr;
    cl::Buffer count_buf(ctx.context, CL_MEM_WRITE_ONLY,
                         count ? dst.total() * sizeof(cl_int) : sizeof(cl_int));

    cl::Program program = ctx.program(
        ewa_kernel_gather, gatherOptions(src.type(), spec, pyramid, build_levels, count));
    cl::Kernel kernel(program, "ewa_gather");
    kernel.setArg(0, levels);
    kernel.setArg(1, dst_buf);
    kernel.setArg(2, map_buf);
    kernel.setArg(3, count_buf);
    kernel.setArg(4, sizeof(args), &args);
    cl::Event gather_done, read_done;
    queue.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(dst.cols, dst.rows),
                               cl::NullRange, nullptr, &gather_done);

    queue.enqueueReadBuffer(dst_buf, CL_TRUE, 0, dst_bytes, out.data, nullptr, &read_done);
    t_last_timings.upload_ms = eventsMs(uploads);
    t_last_timings.pyramid_ms = eventsMs(pyramid_events);
    t_last_timings.kernel_ms = eventMs(gather_done);
    t_last_timings.download_ms = eventMs(read_done);
    if (out.data != dst.data) out.copyTo(dst);
    if (count) {
        counts->create(dst.size(), CV_32SC1);
        queue.enqueueReadBuffer(count_buf, CL_TRUE, 0, dst.total() * sizeof(cl_int), counts->data);
    }
}

}  // namespace

void gatherOpenCL(const cv::Mat& src, cv::Mat& dst, const GatherSpec& spec, cv::Mat* counts,
                  Source::Impl* prepared) {
    withClErrors([&] { gatherImpl(src, dst, spec, counts, prepared); });
}

}  // namespace detail

Timings lastCallTimings() { return detail::t_last_timings; }

}  // namespace ewa
