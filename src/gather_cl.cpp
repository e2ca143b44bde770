// OpenCL launcher of the gather: upload, optional pyramid, ewa_gather, download.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "colour.hpp"
#include "filters.hpp"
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
    ColourSpace cs = colourSpace(spec.params, type);
    return pixelOptions(float_levels ? std::string("float") : elementTypeName(depth), depth,
                        CV_MAT_CN(type), spec.border) +
           " -DMAP_KIND=" + std::to_string(spec.homography ? EWA_MAP_HOMOGRAPHY : EWA_MAP_REMAP) +
           " -DPYRAMID=" + std::to_string(pyramid ? 1 : 0) +
           " -DCOUNT_TEXELS=" + std::to_string(count ? 1 : 0) + " -DFILTER=" +
           std::to_string(spec.params.filter == Filter::Gaussian ? EWA_FILTER_GAUSSIAN
                                                                 : EWA_FILTER_TABLE) +
           " -DANTI_RINGING=" + std::to_string(spec.params.anti_ringing ? 1 : 0) +
           colourOptions(cs, depth);
}

ewa_gather_args gatherArgs(const GatherSpec& spec, cv::Size dsize, int type) {
    ewa_gather_args args{};
    for (int i = 0; i < 9; ++i) args.N[i] = static_cast<float>(spec.N.val[i]);
    // The border value in the levels' colour space, as the pyramid's.
    cv::Scalar border = toWorkingSpace(spec.border_value, colourSpace(spec.params, type),
                                       CV_MAT_DEPTH(type), CV_MAT_CN(type));
    for (int c = 0; c < 4; ++c) args.border[c] = static_cast<float>(border[c]);
    const Params& p = spec.params;
    args.sigma_r2 = static_cast<float>(p.sigma_r * p.sigma_r);
    args.sigma_h2 = static_cast<float>(p.sigma_h * p.sigma_h);
    args.max_aniso2 = static_cast<float>(p.max_anisotropy * p.max_anisotropy);
    const double support = filterSupport(p.filter, p);
    args.cutoff2 = static_cast<float>(support * support);
    args.table_scale = static_cast<float>((EWA_FILTER_TABLE_SIZE - 1) / (support * support));
    args.prefilter_scale = static_cast<float>(filterPrefilterScale(p.filter));
    args.level_target = static_cast<float>(filterLevelTarget(p.filter));
    args.level_floor = static_cast<float>(filterLevelFloor(p.filter, p));
    args.dst_rows = dsize.height;
    args.dst_cols = dsize.width;
    args.band_rows = dsize.height;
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

// Float levels the warp reads: the pyramid's, or level 0 alone when only the colour space
// needs converting (the exact filter, or no minification); 0 when it reads the source as it is.
int floatLevels(const GatherSpec& spec, int type) {
    if (spec.params.pyramid && spec.num_levels > 1) return spec.num_levels;
    return colourSpace(spec.params, type).active() ? 1 : 0;
}

// Builds the float levels of `in` into in.levels when the warp needs them and none are there.
void ensureLevels(Context::Impl& ctx, DeviceSource& in, cv::Size size, int type,
                  const GatherSpec& spec, std::vector<cl::Event>* events) {
    const int levels = floatLevels(spec, type);
    if (levels == 0 || in.layout) return;
    in.fresh_layout = pyramidLayout(size, CV_MAT_CN(type), levels, spec.border);
    in.levels =
        buildPyramid(ctx, in.buffer, type, in.step_elems, in.offset_elems, in.fresh_layout,
                     spec.border, spec.border_value, colourSpace(spec.params, type), events);
    in.layout = &in.fresh_layout;
}

// ewa_gather ready to launch on `in`: the level geometry filled into args, the map uploaded
// (remap), the program built. Launch it per band with enqueueBand.
struct GatherKernel {
    cl::Kernel kernel;
    cl::Buffer map;
    cl::Buffer table;  // the filter's weight table (the Gaussian's for its cutoff)
};

GatherKernel prepareGather(Context::Impl& ctx, const DeviceSource& in, cv::Size src_size, int type,
                           const GatherSpec& spec, ewa_gather_args& args, bool count,
                           std::vector<cl::Event>* uploads) {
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
            args.level_origin[L] = in.layout->origins[L];
        }
    } else {
        args.num_levels = 1;
        args.level_rows[0] = src_size.height;
        args.level_cols[0] = src_size.width;
        args.level_step[0] = static_cast<int>(in.step_elems);
        args.level_offset[0] = static_cast<int>(in.offset_elems);
    }
    GatherKernel g;
    if (spec.homography) {
        g.map = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, sizeof(cl_float2));
    } else {
        size_t map_bytes = spec.map.total() * spec.map.elemSize();
        g.map = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, map_bytes);
        ctx.queue.enqueueWriteBuffer(g.map, CL_FALSE, 0, map_bytes, spec.map.data, nullptr,
                                     ctx.newEvent(uploads));
    }
    const std::vector<float> table = spec.params.filter == Filter::Gaussian
                                         ? gaussianTable(spec.params.cutoff, EWA_FILTER_TABLE_SIZE)
                                         : filterTable(spec.params.filter);
    g.table = cl::Buffer(ctx.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                         table.size() * sizeof(float), const_cast<float*>(table.data()));
    cl::Program program = ctx.program(
        ewa_kernel_gather, gatherOptions(type, spec, spec.params.pyramid, float_levels, count));
    g.kernel = cl::Kernel(program, "ewa_gather");
    g.kernel.setArg(0, float_levels ? in.levels : in.buffer);
    g.kernel.setArg(2, g.map);
    g.kernel.setArg(5, g.table);
    return g;
}

// Enqueues rows [args.dst_y0, + args.band_rows) into dst_buf (and count_buf), which hold that
// band at args.dst_offset / dst_step; its event goes to events.
void enqueueBand(Context::Impl& ctx, GatherKernel& g, const ewa_gather_args& args,
                 const cl::Buffer& dst_buf, const cl::Buffer& count_buf,
                 std::vector<cl::Event>* events) {
    g.kernel.setArg(1, dst_buf);
    g.kernel.setArg(3, count_buf);
    g.kernel.setArg(4, sizeof(args), &args);
    ctx.queue.enqueueNDRangeKernel(g.kernel, cl::NullRange,
                                   cl::NDRange(args.dst_cols, args.band_rows), cl::NullRange,
                                   nullptr, ctx.newEvent(events));
}

void recordTimings(const Context::Impl& ctx, const std::vector<cl::Event>& uploads,
                   const std::vector<cl::Event>& pyramid, const std::vector<cl::Event>& kernels,
                   const std::vector<cl::Event>& downloads, int bands) {
    Timings t;
    t.bands = bands;
    if (ctx.profiling) {  // e.g. OpenCV's queue: no profiling information
        t.upload_ms = eventsMs(uploads);
        t.pyramid_ms = eventsMs(pyramid);
        t.kernel_ms = eventsMs(kernels);
        t.download_ms = eventsMs(downloads);
    }
    setLastCallTimings(t);
}

void gatherImpl(const cv::Mat& src_in, cv::Mat& dst, const GatherSpec& spec, cv::Mat* counts,
                Source::Impl* prepared) {
    Context::Impl& ctx = Context::instance().impl();
    cl::CommandQueue& queue = ctx.queue;
    const cv::Mat src = src_in.isContinuous() ? src_in : src_in.clone();
    const int cn = src.channels();
    const int levels = floatLevels(spec, src.type());

    std::vector<cl::Event> uploads, pyramid_events;
    DeviceSource in;
    in.step_elems = src.cols * cn;
    // Device memory: the source, its pyramid and the map stay whole; the destination is
    // produced in bands of rows when all of it would not fit (README: "Limits").
    const bool count = counts != nullptr;
    const size_t src_bytes = src.total() * src.elemSize();
    const size_t pyramid_bytes =
        levels ? pyramidLayout(src.size(), cn, levels, spec.border).total_floats * sizeof(float)
               : 0;
    const size_t map_bytes = spec.homography ? 0 : spec.map.total() * spec.map.elemSize();
    const size_t row_bytes = dst.cols * dst.elemSize();
    const int band_rows = bandRows(
        deviceMemoryLimits(ctx, spec.params.device_memory_budget),
        {{"the source", src_bytes}, {"its pyramid", pyramid_bytes}, {"the map", map_bytes}},
        row_bytes + (count ? dst.cols * sizeof(cl_int) : 0), row_bytes, dst.rows);

    if (prepared) {
        in.buffer = prepared->deviceImage(ctx, &uploads);
        if (levels) {
            const Source::Impl::Pyramid& pyr =
                prepared->pyramid(ctx, spec.border, spec.border_value,
                                  colourSpace(spec.params, src.type()), &pyramid_events);
            in.levels = pyr.levels;
            in.layout = &pyr.layout;
        }
    } else {
        in.buffer = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, src_bytes);
        queue.enqueueWriteBuffer(in.buffer, CL_FALSE, 0, src_bytes, src.data, nullptr,
                                 ctx.newEvent(&uploads));
    }
    ensureLevels(ctx, in, src.size(), src.type(), spec, &pyramid_events);

    // dst: continuous staging when dst is a ROI; TRANSPARENT needs its current pixels.
    cv::Mat out = dst.isContinuous() ? dst : cv::Mat(dst.size(), dst.type());
    if (spec.border == cv::BORDER_TRANSPARENT && out.data != dst.data) dst.copyTo(out);
    if (count) counts->create(dst.size(), CV_32SC1);
    cl::Buffer dst_buf(ctx.context, CL_MEM_READ_WRITE, band_rows * row_bytes);
    cl::Buffer count_buf(ctx.context, CL_MEM_WRITE_ONLY,
                         count ? band_rows * dst.cols * sizeof(cl_int) : sizeof(cl_int));
    ewa_gather_args args = gatherArgs(spec, dst.size(), src.type());
    args.dst_step = dst.cols * cn;
    args.dst_offset = 0;
    GatherKernel gather =
        prepareGather(ctx, in, src.size(), src.type(), spec, args, count, &uploads);
    std::vector<cl::Event> kernels, downloads;
    int bands = 0;
    for (int y0 = 0; y0 < dst.rows; y0 += band_rows, ++bands) {
        args.dst_y0 = y0;
        args.band_rows = std::min(band_rows, dst.rows - y0);
        const size_t band_bytes = args.band_rows * row_bytes;
        if (spec.border == cv::BORDER_TRANSPARENT) {
            queue.enqueueWriteBuffer(dst_buf, CL_FALSE, 0, band_bytes, out.ptr(y0), nullptr,
                                     ctx.newEvent(&uploads));
        }
        enqueueBand(ctx, gather, args, dst_buf, count_buf, &kernels);
        // Blocking: the next band reuses the buffers.
        queue.enqueueReadBuffer(dst_buf, CL_TRUE, 0, band_bytes, out.ptr(y0), nullptr,
                                ctx.newEvent(&downloads));
        if (count) {
            queue.enqueueReadBuffer(count_buf, CL_TRUE, 0,
                                    args.band_rows * dst.cols * sizeof(cl_int), counts->ptr(y0));
        }
    }
    recordTimings(ctx, uploads, pyramid_events, kernels, downloads, bands);
    if (out.data != dst.data) out.copyTo(dst);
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
    ewa_gather_args args = gatherArgs(spec, dst.size(), src.type());
    args.dst_step = static_cast<int>(dst.step / esz);
    args.dst_offset = static_cast<int>(dst.offset / esz);
    GatherKernel gather =
        prepareGather(ctx, in, src.size(), src.type(), spec, args, false, &uploads);
    std::vector<cl::Event> kernels;
    enqueueBand(ctx, gather, args, dst_buf, count_buf, &kernels);  // one band: all of dst
    recordTimings(ctx, uploads, pyramid_events, kernels, {}, 1);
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
