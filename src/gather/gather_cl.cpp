// OpenCL launcher of the gather: upload, optional pyramid, ewa_gather, download.
#include "gather/gather_cl.hpp"

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <memory>
#include <mutex>
#include <vector>

#include "gather/source_impl.hpp"
#include "runtime/kernels.hpp"

namespace ewa {
namespace detail {

namespace {

thread_local BufferHandles t_last_buffers;

// Where the kernel reads: the source (its buffer, for UMats at an offset and step) or, when
// the plan has float levels, those levels (the prepared Source's, or built here).
struct DeviceSource {
    cl::Buffer buffer;
    size_t offset_elems = 0, step_elems = 0;
    cl::Buffer levels;
};

// Builds the plan's float levels from the source into in.levels, unless they are there.
void ensureLevels(Context::Impl& ctx, const GatherPlan& plan, DeviceSource& in,
                  std::vector<cl::Event>* events) {
    if (plan.float_levels == 0 || in.levels()) return;
    in.levels =
        buildPyramid(ctx, plan, in.buffer, in.step_elems, in.offset_elems, plan.layout, events);
}

// ewa_gather ready to launch on `in`: the map uploaded (remap), the weight table too, the
// program built. Launch it per band with enqueueBand.
struct GatherKernel {
    cl::Kernel kernel;
    cl::Buffer map;
    cl::Buffer table;
};

// What one call does with its plan's record (GatherRecorder): nothing (ewa_gather), replay
// it, or (holding the recorder's mutex) count or write it.
struct Recording {
    enum Mode { kNone, kReplay, kCount, kWrite } mode = kNone;
    std::shared_ptr<const cl::Buffer> records;  // kReplay
    std::unique_lock<std::mutex> lock;          // kCount, kWrite
};

// The work-items of the whole destination, EWA_GATHER_LANES pixels of a row each: the
// record's offsets, one per work-item (kernels/gather.cl, ewa_record_index).
size_t recordItems(const GatherPlan& plan) {
    return static_cast<size_t>((plan.dsize.width + EWA_GATHER_LANES - 1) / EWA_GATHER_LANES) *
           plan.dsize.height;
}

Recording beginRecording(const GatherDeviceData* kept) {
    Recording r;
    GatherRecorder* rec = kept ? kept->recorder.get() : nullptr;
    if (!rec) return r;
    r.records = std::atomic_load(&rec->records);
    if (r.records) {
        r.mode = Recording::kReplay;
        return r;
    }
    std::unique_lock<std::mutex> lock(rec->mutex, std::try_to_lock);
    if (!lock.owns_lock() || rec->stage == 3) return r;  // another apply records; or none
    if (rec->stage == 0) {
        rec->stage = 1;  // a plan applied once runs as the one-shot call
        return r;
    }
    r.mode = rec->stage == 1 ? Recording::kCount : Recording::kWrite;
    r.lock = std::move(lock);
    return r;
}

// After the call's kernels have run: the counts become the record's offsets (and its buffer,
// where it fits the limit), or the written record is published for the plan's later calls.
void finishRecording(Context::Impl& ctx, const GatherPlan& plan, GatherRecorder& rec,
                     Recording::Mode mode) {
    if (mode == Recording::kWrite) {
        std::atomic_store(&rec.records, std::make_shared<const cl::Buffer>(rec.pending));
        rec.pending = cl::Buffer();
        rec.stage = 3;
        return;
    }
    const size_t items = recordItems(plan);
    std::vector<cl_uint> offsets(items + 1);
    ctx.queue.enqueueReadBuffer(rec.pending, CL_TRUE, 0, items * sizeof(cl_uint), offsets.data());
    // Offsets from the buffer's start: the items + 1 offsets come first, then the words.
    uint64_t at = items + 1;
    for (size_t i = 0; i <= items; ++i) {
        const uint64_t n = i < items ? offsets[i] : 0;
        offsets[i] = static_cast<cl_uint>(std::min<uint64_t>(at, UINT32_MAX));
        at += n;
    }
    const size_t bytes = at * sizeof(cl_uint);
    rec.pending = cl::Buffer();
    if (at > UINT32_MAX || bytes > rec.limit_bytes) {
        rec.stage = 3;  // too large: the plan's calls go on without a record
        return;
    }
    rec.pending = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, bytes);
    ctx.queue.enqueueWriteBuffer(rec.pending, CL_TRUE, 0, offsets.size() * sizeof(cl_uint),
                                 offsets.data());
    rec.bytes = bytes;
    rec.stage = 2;
}

// ewa_gather's arguments, by name (kernels/gather.cl); ewa_gather_replay's and
// ewa_gather_record's go on with the records (and the latter's pass).
enum GatherArg {
    kArgLevels,
    kArgDst,
    kArgMap,
    kArgCounts,
    kArgArgs,
    kArgTable,
    kArgRecords,
    kArgWrite
};

// The map (remap; a placeholder for homographies) and the weight table, uploaded.
GatherDeviceData uploadData(Context::Impl& ctx, const GatherPlan& plan,
                            std::vector<cl::Event>* uploads) {
    GatherDeviceData d;
    if (plan.homography) {
        d.map = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, sizeof(cl_float2));
    } else {
        size_t map_bytes = plan.map.total() * plan.map.elemSize();
        d.map = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, map_bytes);
        ctx.queue.enqueueWriteBuffer(d.map, CL_FALSE, 0, map_bytes, plan.map.data, nullptr,
                                     ctx.newEvent(uploads));
        d.bytes += map_bytes;
    }
    const std::vector<float>& table = plan.filter.table;
    d.table = cl::Buffer(ctx.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                         table.size() * sizeof(float), const_cast<float*>(table.data()));
    d.bytes += table.size() * sizeof(float);
    return d;
}

GatherKernel prepareGather(Context::Impl& ctx, const GatherPlan& plan, const DeviceSource& in,
                           const GatherDeviceData* kept, std::vector<cl::Event>* uploads,
                           const Recording& recording = {}) {
    GatherKernel g;
    GatherDeviceData data = kept ? *kept : uploadData(ctx, plan, uploads);
    g.map = data.map;
    g.table = data.table;
    switch (recording.mode) {
        case Recording::kNone:
            g.kernel =
                cl::Kernel(ctx.program(ewa_kernel_gather, plan.gather_options), "ewa_gather");
            break;
        case Recording::kReplay:
            g.kernel = cl::Kernel(ctx.program(ewa_kernel_gather, plan.gather_options),
                                  "ewa_gather_replay");
            g.kernel.setArg(kArgRecords, *recording.records);
            break;
        default: {
            GatherRecorder& rec = *data.recorder;
            const bool write = recording.mode == Recording::kWrite;
            if (!write) {  // the counts, one per work-item
                rec.pending =
                    cl::Buffer(ctx.context, CL_MEM_READ_WRITE, recordItems(plan) * sizeof(cl_uint));
            }
            g.kernel =
                cl::Kernel(ctx.program(ewa_kernel_gather, plan.gather_options + " -DRECORD=1"),
                           "ewa_gather_record");
            g.kernel.setArg(kArgRecords, rec.pending);
            g.kernel.setArg(kArgWrite, write ? 1 : 0);
        }
    }
    g.kernel.setArg(kArgLevels, plan.float_levels > 0 ? in.levels : in.buffer);
    g.kernel.setArg(kArgMap, g.map);
    g.kernel.setArg(kArgTable, g.table);
    return g;
}

// The work-items across a work-group of the gather on a CPU device (PoCL), whose rows hold
// one row of work-items each: the first of kGroupWidths that keeps the launch within
// kMaxGroups work-groups. PoCL 3.1's threads take the work-groups in order, in runs (with
// two threads: 64 at a time, 512 while more than 1024 remain, half of what is left at the
// end); its own choice, a whole row per work-group, put 64 destination rows in a run, so the
// run that held a horizon, where each pixel visits hundreds of texels, kept one thread busy
// long after the other had finished. Narrow groups put fewer rows in a run, and the horizon
// is shared; the cap keeps PoCL's cost per work-group (~25 ns) small beside the work in it.
// PoCL builds the kernel once per work-group shape: a fixed few serve every size.
constexpr int kGroupWidths[] = {4, 16, 64};
constexpr size_t kMaxGroups = 32768;

size_t gatherLocalSize(size_t items_across, size_t rows) {
    for (int w : kGroupWidths) {
        if ((items_across + w - 1) / w * rows <= kMaxGroups) return w;
    }
    return kGroupWidths[std::size(kGroupWidths) - 1];
}

// Enqueues rows [args.dst_y0, + args.band_rows) into dst_buf (and count_buf), which hold that
// band at args.dst_offset / dst_step; its event goes to events.
void enqueueBand(Context::Impl& ctx, GatherKernel& g, const ewa_gather_args& args,
                 const cl::Buffer& dst_buf, const cl::Buffer& count_buf,
                 std::vector<cl::Event>* events) {
    g.kernel.setArg(kArgDst, dst_buf);
    g.kernel.setArg(kArgCounts, count_buf);
    g.kernel.setArg(kArgArgs, sizeof(args), &args);
    size_t across = (args.dst_cols + EWA_GATHER_LANES - 1) / EWA_GATHER_LANES;
    const size_t rows = args.band_rows;
    cl::NDRange local = cl::NullRange;  // other devices: the runtime's choice
    if (ctx.cpu_device) {
        const size_t w = gatherLocalSize(across, rows);
        across = (across + w - 1) / w * w;  // the work-items past dst_cols return at once
        local = cl::NDRange(w, 1);
    }
    ctx.queue.enqueueNDRangeKernel(g.kernel, cl::NullRange, cl::NDRange(across, rows), local,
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

void gatherImpl(const GatherPlan& plan, const cv::Mat& src_in, cv::Mat& dst, cv::Mat* counts,
                Source::Impl* prepared, const GatherDeviceData* kept) {
    Context::Impl& ctx = defaultContext();
    cl::CommandQueue& queue = ctx.queue;
    const cv::Mat src = src_in.isContinuous() ? src_in : src_in.clone();
    const size_t src_bytes = src.total() * src.elemSize();

    std::vector<cl::Event> uploads, pyramid_events;
    DeviceSource in;
    in.step_elems = src.cols * src.channels();
    if (plan.first_level > 0) {  // src is that level, as stored
        in.levels = buildPyramidFromLevel(ctx, plan, src, &uploads, &pyramid_events);
    } else if (prepared) {
        in.buffer = prepared->deviceImage(ctx, &uploads);
        if (plan.float_levels > 0) in.levels = prepared->pyramid(ctx, plan, &pyramid_events).levels;
    } else {
        in.buffer = ctx.inputBuffer(src.data, src_bytes, &uploads);
    }
    ensureLevels(ctx, plan, in, &pyramid_events);

    // dst: continuous staging when dst is a ROI; TRANSPARENT, and a plan from a level on,
    // need its current pixels.
    const bool keep = plan.border == cv::BORDER_TRANSPARENT || plan.first_level > 0;
    const bool count = counts != nullptr;
    const CallProgress& progress = callProgress();
    const int band_rows = progress.bandRows(plan.band_rows, dst.rows);
    const size_t row_bytes = dst.cols * dst.elemSize();
    cv::Mat out = dst.isContinuous() ? dst : cv::Mat(dst.size(), dst.type());
    if (keep && out.data != dst.data) dst.copyTo(out);
    if (count) counts->create(dst.size(), CV_32SC1);
    // Where the device works in host memory each band's buffer is out's rows themselves
    // (they hold dst's pixels for keep); otherwise one staging buffer, written and read back.
    cl::Buffer staging;
    cl::Buffer count_buf(ctx.context, CL_MEM_WRITE_ONLY,
                         count ? band_rows * dst.cols * sizeof(cl_int) : sizeof(cl_int));
    ewa_gather_args args = plan.args;
    args.dst_step = dst.cols * dst.channels();
    args.dst_offset = 0;
    Recording recording = beginRecording(kept);
    GatherKernel gather = prepareGather(ctx, plan, in, kept, &uploads, recording);
    std::vector<cl::Event> kernels, downloads;
    int bands = 0;
    for (int y0 = 0; y0 < dst.rows; y0 += band_rows, ++bands) {
        args.dst_y0 = y0;
        args.band_rows = std::min(band_rows, dst.rows - y0);
        const size_t band_bytes = args.band_rows * row_bytes;
        cl::Buffer dst_buf = ctx.outputBuffer(out.ptr(y0), band_bytes, band_rows * row_bytes, keep,
                                              &staging, &uploads);
        enqueueBand(ctx, gather, args, dst_buf, count_buf, &kernels);
        ctx.readBack(dst_buf, out.ptr(y0), band_bytes, &downloads);
        if (count) {
            queue.enqueueReadBuffer(count_buf, CL_TRUE, 0,
                                    args.band_rows * dst.cols * sizeof(cl_int), counts->ptr(y0));
        }
        progress.report(y0 + args.band_rows, dst.rows);
    }
    recordTimings(ctx, uploads, pyramid_events, kernels, downloads, bands);
    if (recording.mode == Recording::kCount || recording.mode == Recording::kWrite) {
        queue.finish();
        finishRecording(ctx, plan, *kept->recorder, recording.mode);
    }
    if (out.data != dst.data) out.copyTo(dst);
}

// UMat in, UMat out, on OpenCV's own context and in-order queue: the kernels read and write
// the UMats' buffers at their offsets and steps, with no host copy and no finish (OpenCV's
// next command on that queue runs after them).
void gatherUMatImpl(const GatherPlan& plan, const cv::UMat& src, cv::UMat& dst) {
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
    ensureLevels(ctx, plan, in, &pyramid_events);
    t_last_buffers.src = in.buffer();
    cl::Buffer dst_buf(
        static_cast<cl_mem>(
            dst.handle(plan.border == cv::BORDER_TRANSPARENT ? cv::ACCESS_RW : cv::ACCESS_WRITE)),
        true);
    t_last_buffers.dst = dst_buf();
    cl::Buffer count_buf(ctx.context, CL_MEM_WRITE_ONLY, sizeof(cl_int));
    ewa_gather_args args = plan.args;
    if (plan.float_levels == 0) bindSource(args, in.step_elems, in.offset_elems);
    args.dst_step = static_cast<int>(dst.step / esz);
    args.dst_offset = static_cast<int>(dst.offset / esz);
    GatherKernel gather = prepareGather(ctx, plan, in, nullptr, &uploads);
    std::vector<cl::Event> kernels;
    enqueueBand(ctx, gather, args, dst_buf, count_buf, &kernels);  // one band: all of dst
    recordTimings(ctx, uploads, pyramid_events, kernels, {}, 1);
}

// Whether the plan's gather runs ewa_gather_lanes' set-up, which ewa_gather_record writes
// down (kernels/gather.cl: a homography, the Gaussian on the pyramid, not an affine warp's
// shared ellipse, no texel counts, and not TRANSPARENT, whose lines are cut to the image).
bool recordable(const GatherPlan& plan) {
    return plan.homography && plan.pyramid && plan.filter.kind == EWA_FILTER_GAUSSIAN &&
           !plan.args.uniform && !plan.count_texels && plan.border != cv::BORDER_TRANSPARENT &&
           plan.first_level == 0;
}

}  // namespace

GatherDeviceData uploadGatherData(const GatherPlan& plan, size_t device_memory_budget) {
    GatherDeviceData d;
    withClErrors([&] {
        Context::Impl& ctx = defaultContext();
        d = uploadData(ctx, plan, nullptr);
        // The programs too (the context keeps them), so that no apply builds one.
        ctx.program(ewa_kernel_gather, plan.gather_options);
        if (plan.float_levels > 0) ctx.program(ewa_kernel_pyramid, plan.pyramid_options);
        if (recordable(plan)) {
            const DeviceMemoryLimits limits = deviceMemoryLimits(ctx, device_memory_budget);
            d.recorder = std::make_shared<GatherRecorder>();
            d.recorder->limit_bytes = std::min(limits.total_bytes / 4, limits.buffer_bytes);
        }
        ctx.queue.finish();  // later calls, from any thread, read it without waiting on events
    });
    return d;
}

void gatherOpenCL(const GatherPlan& plan, const cv::Mat& src, cv::Mat& dst, cv::Mat* counts,
                  Source::Impl* prepared, const GatherDeviceData* kept) {
    withClErrors([&] { gatherImpl(plan, src, dst, counts, prepared, kept); });
}

void gatherUMat(const GatherPlan& plan, const cv::UMat& src, cv::UMat& dst) {
    withClErrors([&] { gatherUMatImpl(plan, src, dst); });
}

BufferHandles lastUMatBuffers() { return t_last_buffers; }

}  // namespace detail

}  // namespace ewa
