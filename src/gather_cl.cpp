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

thread_local BufferHandles t_last_buffers;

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

ewa_gather_args gatherArgs(const GatherSpec& spec, cv::Size dsize) {
    ewa_gather_args args{};
    for (int i = 0; i < 9; ++i) args.N[i] = static_cast<float>(spec.N.val[i]);
    for (int c = 0; c < 4; ++c) args.border[c] = static_cast<float>(spec.border_value[c]);
    const Params& p = spec.params;
    args.sigma_r2 = static_cast<float>(p.sigma_r * p.sigma_r);
    args.sigma_h2 = static_cast<float>(p.sigma_h * p.sigma_h);
    args.cutoff2 = static_cast<float>(p.cutoff * p.cutoff);
    args.max_aniso2 = static_cast<float>(p.max_anisotropy * p.max_anisotropy);
    args.w_cut = static_cast<float>(std::exp(-0.5 * p.cutoff * p.cutoff));
    args.dst_rows = dsize.height;
    args.dst_cols = dsize.width;
    args.map_step = spec.map.empty() ? 0 : spec.map.cols;
    return args;
}

// Where the source is: a buffer holding it at (offset, step), both in elements, and, when
// the warp needs levels, the pyramid built from it (the caller's, or fresh).
struct DeviceSource {
    cl::Buffer buffer;
    size_t offset_elems = 0, step_elems = 0;
    cl::Buffer levels;
    const PyramidLayout* layout = nullptr;
    PyramidLayout fresh_layout;
};

// Builds the pyramid of `in` into in.levels when the warp needs one and none is there yet.
void ensureLevels(Context::Impl& ctx, DeviceSource& in, cv::Size size, int type,
                  const GatherSpec& spec, std::vector<cl::Event>* events) {
    if (!spec.params.pyramid || spec.num_levels <= 1 || in.layout) return;
    in.fresh_layout = pyramidLayout(size, CV_MAT_CN(type), spec.num_levels);
    in.levels = buildPyramid(ctx, in.buffer, type, in.step_elems, in.offset_elems, in.fresh_layout,
                             spec.border, spec.border_value, events);
    in.layout = &in.fresh_layout;
}

// Fills the level geometry of args and enqueues ewa_gather; dst_buf holds the destination
// at args.dst_offset / dst_step. Returns the kernel's event slot (or nullptr).
void launchGather(Context::Impl& ctx, const DeviceSource& in, cv::Size src_size, int type,
                  const GatherSpec& spec, ewa_gather_args& args, const cl::Buffer& dst_buf,
                  const cl::Buffer& count_buf, bool count, std::vector<cl::Event>* uploads,
                  cl::Event* done) {
    const int cn = CV_MAT_CN(type);
    const bool float_levels = in.layout != nullptr;
    if (float_levels) {
        // A prepared pyramid may be deeper than this warp needs: the kernel sees num_levels.
        args.num_levels = std::min(spec.num_levels, static_cast<int>(in.layout->sizes.size()));
        for (int L = 0; L < args.num_levels; ++L) {
            args.level_rows[L] = in.layout->sizes[L].height;
            args.level_cols[L] = in.layout->sizes[L].width;
            args.level_step[L] = in.layout->sizes[L].width * cn;
            args.level_offset[L] = static_cast<int>(in.layout->offsets[L]);
        }
    } else {
        args.num_levels = 1;
        args.level_rows[0] = src_size.height;
        args.level_cols[0] = src_size.width;
        args.level_step[0] = static_cast<int>(in.step_elems);
        args.level_offset[0] = static_cast<int>(in.offset_elems);
    }
    cl::Buffer map_buf;
    if (spec.homography) {
        map_buf = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, sizeof(cl_float2));
    } else {
        size_t map_bytes = spec.map.total() * spec.map.elemSize();
        map_buf = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, map_bytes);
        ctx.queue.enqueueWriteBuffer(map_buf, CL_FALSE, 0, map_bytes, spec.map.data, nullptr,
                                     ctx.newEvent(uploads));
    }
    cl::Program program = ctx.program(
        ewa_kernel_gather, gatherOptions(type, spec, spec.params.pyramid, float_levels, count));
    cl::Kernel kernel(program, "ewa_gather");
    kernel.setArg(0, float_levels ? in.levels : in.buffer);
    kernel.setArg(1, dst_buf);
    kernel.setArg(2, map_buf);
    kernel.setArg(3, count_buf);
    kernel.setArg(4, sizeof(args), &args);
    ctx.queue.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(args.dst_cols, args.dst_rows),
                                   cl::NullRange, nullptr, ctx.profiling ? done : nullptr);
}

void recordTimings(const Context::Impl& ctx, const std::vector<cl::Event>& uploads,
                   const std::vector<cl::Event>& pyramid, const cl::Event* kernel,
                   const cl::Event* download) {
    Timings t;
    if (ctx.profiling) {  // e.g. OpenCV's queue: no profiling information
        t.upload_ms = eventsMs(uploads);
        t.pyramid_ms = eventsMs(pyramid);
        if (kernel) t.kernel_ms = eventMs(*kernel);
        if (download) t.download_ms = eventMs(*download);
    }
    setLastCallTimings(t);
}

void gatherImpl(const cv::Mat& src_in, cv::Mat& dst, const GatherSpec& spec, cv::Mat* counts,
                Source::Impl* prepared) {
    Context::Impl& ctx = Context::instance().impl();
    cl::CommandQueue& queue = ctx.queue;
    const cv::Mat src = src_in.isContinuous() ? src_in : src_in.clone();
    const int cn = src.channels();
    const bool build_levels = spec.params.pyramid && spec.num_levels > 1;

    std::vector<cl::Event> uploads, pyramid_events;
    DeviceSource in;
    in.step_elems = src.cols * cn;
    if (prepared) {
        in.buffer = prepared->deviceImage(ctx, &uploads);
        if (build_levels) {
            const Source::Impl::Pyramid& pyr =
                prepared->pyramid(ctx, spec.border, spec.border_value, &pyramid_events);
            in.levels = pyr.levels;
            in.layout = &pyr.layout;
        }
    } else {
        in.buffer = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, src.total() * src.elemSize());
        queue.enqueueWriteBuffer(in.buffer, CL_FALSE, 0, src.total() * src.elemSize(), src.data,
                                 nullptr, ctx.newEvent(&uploads));
    }
    ensureLevels(ctx, in, src.size(), src.type(), spec, &pyramid_events);

    // dst: continuous staging when dst is a ROI; TRANSPARENT needs its current pixels.
    cv::Mat out = dst.isContinuous() ? dst : cv::Mat(dst.size(), dst.type());
    const size_t dst_bytes = out.total() * out.elemSize();
    cl::Buffer dst_buf(ctx.context, CL_MEM_READ_WRITE, dst_bytes);
    if (spec.border == cv::BORDER_TRANSPARENT) {
        if (out.data != dst.data) dst.copyTo(out);
        queue.enqueueWriteBuffer(dst_buf, CL_FALSE, 0, dst_bytes, out.data, nullptr,
                                 ctx.newEvent(&uploads));
    }
    const bool count = counts != nullptr;
    cl::Buffer count_buf(ctx.context, CL_MEM_WRITE_ONLY,
                         count ? dst.total() * sizeof(cl_int) : sizeof(cl_int));
    ewa_gather_args args = gatherArgs(spec, dst.size());
    args.dst_step = dst.cols * cn;
    args.dst_offset = 0;
    cl::Event gather_done, read_done;
    launchGather(ctx, in, src.size(), src.type(), spec, args, dst_buf, count_buf, count, &uploads,
                 &gather_done);
    queue.enqueueReadBuffer(dst_buf, CL_TRUE, 0, dst_bytes, out.data, nullptr,
                            ctx.profiling ? &read_done : nullptr);
    recordTimings(ctx, uploads, pyramid_events, &gather_done, &read_done);
    if (out.data != dst.data) out.copyTo(dst);
    if (count) {
        counts->create(dst.size(), CV_32SC1);
        queue.enqueueReadBuffer(count_buf, CL_TRUE, 0, dst.total() * sizeof(cl_int), counts->data);
    }
}

// UMat in, UMat out, on OpenCV's own context and in-order queue: the kernels read and write
// the UMats' buffers at their offsets and steps, with no host copy and no finish (OpenCV's
// next command on that queue runs after them).
void gatherUMatImpl(const cv::UMat& src, cv::UMat& dst, const GatherSpec& spec) {
    Context::Impl& ctx = openCVContext();
    const size_t esz = src.elemSize1();
    if (src.offset % esz || src.step % esz || dst.offset % esz || dst.step % esz) {
        CV_Error(cv::Error::StsBadArg, "ewa: UMat offset or step is not a whole element");
    }
    std::vector<cl::Event> uploads, pyramid_events;
    DeviceSource in;
    in.buffer = cl::Buffer(static_cast<cl_mem>(src.handle(cv::ACCESS_READ)), true);
    in.offset_elems = src.offset / esz;
    in.step_elems = src.step / esz;
    ensureLevels(ctx, in, src.size(), src.type(), spec, &pyramid_events);
    t_last_buffers.src = in.buffer();
    cl::Buffer dst_buf(
        static_cast<cl_mem>(
            dst.handle(spec.border == cv::BORDER_TRANSPARENT ? cv::ACCESS_RW : cv::ACCESS_WRITE)),
        true);
    t_last_buffers.dst = dst_buf();
    cl::Buffer count_buf(ctx.context, CL_MEM_WRITE_ONLY, sizeof(cl_int));
    ewa_gather_args args = gatherArgs(spec, dst.size());
    args.dst_step = static_cast<int>(dst.step / esz);
    args.dst_offset = static_cast<int>(dst.offset / esz);
    cl::Event gather_done;
    launchGather(ctx, in, src.size(), src.type(), spec, args, dst_buf, count_buf, false, &uploads,
                 &gather_done);
    recordTimings(ctx, uploads, pyramid_events, nullptr, nullptr);
}

}  // namespace

void gatherOpenCL(const cv::Mat& src, cv::Mat& dst, const GatherSpec& spec, cv::Mat* counts,
                  Source::Impl* prepared) {
    withClErrors([&] { gatherImpl(src, dst, spec, counts, prepared); });
}

void gatherUMat(const cv::UMat& src, cv::UMat& dst, const GatherSpec& spec) {
    withClErrors([&] { gatherUMatImpl(src, dst, spec); });
}

BufferHandles lastUMatBuffers() { return t_last_buffers; }

}  // namespace detail

}  // namespace ewa
