// OpenCL launcher of the splat (kernels/splat.cl): every sample's footprint and box, then
// the accumulation by bands of destination rows. All on the device; the host reads back the
// chunks' costs (to refuse a call past kMaxSplatSteps) and the destination.
#include "splat/splat_cl.hpp"

#include <algorithm>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "ewa/splat.hpp"
#include "runtime/kernels.hpp"

namespace ewa {
namespace detail {

namespace {

size_t ceilDiv(size_t n, size_t d) { return (n + d - 1) / d; }

// The splat's kernels and the buffers they share across the destination's launches.
struct SplatRun {
    SplatRun(Context::Impl& c, size_t n) : ctx(c), samples(n) {}
    Context::Impl& ctx;
    size_t samples;
    cl::Program program;
    cl::Buffer src, footprints, boxes, value_index, chunk_rows;
    std::vector<cl::Event> uploads, kernels, downloads;
};

// The geometry, for the whole destination: the map uploaded, and every sample's footprint,
// box and value index and every chunk's rows set up (ewa_splat_setup). Refuses a call whose
// footprints' vector steps exceed kMaxSplatSteps.
void setUpFootprints(SplatRun& run, const SplatPlan& plan) {
    Context::Impl& ctx = run.ctx;
    cl::Buffer map_buf =
        plan.homography
            ? cl::Buffer(ctx.context, CL_MEM_READ_ONLY, sizeof(cl_float2))
            : ctx.inputBuffer(plan.map.data, plan.map.total() * plan.map.elemSize(), &run.uploads);
    run.program = ctx.program(ewa_kernel_splat, plan.options);
    const size_t chunks = ceilDiv(run.samples, EWA_SPLAT_CHUNK);
    const size_t stride = plan.args.sample_stride;
    run.footprints = ctx.scratchBuffer(stride * EWA_SPLAT_FP_COUNT * sizeof(cl_float));
    run.boxes = ctx.scratchBuffer(stride * 4 * sizeof(cl_int));
    run.value_index = ctx.scratchBuffer(stride * sizeof(cl_int));
    run.chunk_rows = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, chunks * sizeof(cl_int2));
    cl::Buffer chunk_cost(ctx.context, CL_MEM_WRITE_ONLY, chunks * sizeof(cl_ulong));
    cl::Kernel setup(run.program, "ewa_splat_setup");
    setup.setArg(0, map_buf);
    setup.setArg(1, run.footprints);
    setup.setArg(2, run.boxes);
    setup.setArg(3, run.value_index);
    setup.setArg(4, run.chunk_rows);
    setup.setArg(5, chunk_cost);
    setup.setArg(6, static_cast<cl_uint>(run.samples));
    setup.setArg(7, sizeof(plan.args), &plan.args);
    ctx.queue.enqueueNDRangeKernel(setup, cl::NullRange, cl::NDRange(chunks), cl::NullRange,
                                   nullptr, ctx.newEvent(&run.kernels));
    std::vector<cl_ulong> costs(chunks);
    ctx.queue.enqueueReadBuffer(chunk_cost, CL_TRUE, 0, chunks * sizeof(cl_ulong), costs.data());
    const cl_ulong steps = std::accumulate(costs.begin(), costs.end(), cl_ulong{0});
    if (steps > static_cast<cl_ulong>(kMaxSplatSteps)) {
        CV_Error(
            cv::Error::StsOutOfRange,
            cv::format("ewa: the splat's footprints cover %llu vector steps (rows of up to "
                       "%d pixels), above the limit of %lld: lower Params::max_footprint "
                       "or dsize",
                       static_cast<unsigned long long>(steps), EWA_SPLAT_LANES, kMaxSplatSteps));
    }
}

// src (continuous) must outlive run's commands: the buffer may be its memory.
void uploadSource(SplatRun& run, const cv::Mat& src) {
    run.src = run.ctx.inputBuffer(src.data, src.total() * src.elemSize(), &run.uploads);
}

// The destination as the splat writes it: continuous (staging for a ROI), with TRANSPARENT's
// current pixels, and the coverage allocated.
cv::Mat stagedDestination(const SplatPlan& plan, cv::Mat& dst, cv::Mat* coverage) {
    cv::Mat out = dst.isContinuous() ? dst : cv::Mat(dst.size(), dst.type());
    if (plan.border == cv::BORDER_TRANSPARENT && out.data != dst.data) dst.copyTo(out);
    if (coverage) coverage->create(dst.size(), CV_32FC1);
    return out;
}

void recordTimings(const SplatRun& run, int bands) {
    Timings t;
    t.bands = bands;
    if (run.ctx.profiling) {
        t.upload_ms = eventsMs(run.uploads);
        t.kernel_ms = eventsMs(run.kernels);
        t.download_ms = eventsMs(run.downloads);
    }
    setLastCallTimings(t);
}

// The accumulation, in launches of plan.band_rows rows (fewer where progress is reported):
// ewa_splat_accumulate writes each launch's rows of dst (and of the coverage, when asked).
void accumulate(SplatRun& run, const SplatPlan& plan, cv::Mat& dst, cv::Mat* coverage) {
    cv::Mat out = stagedDestination(plan, dst, coverage);
    const CallProgress& progress = callProgress();
    int launch_rows = progress.bandRows(plan.band_rows, dst.rows, EWA_SPLAT_BAND);
    if (launch_rows < dst.rows) launch_rows = launch_rows / EWA_SPLAT_BAND * EWA_SPLAT_BAND;
    const size_t launch_bands = ceilDiv(launch_rows, EWA_SPLAT_BAND);
    Context::Impl& ctx = run.ctx;
    const size_t row_bytes = out.cols * out.elemSize(), coverage_row_bytes = out.cols * 4;
    cl::Buffer dst_dev, coverage_dev, no_coverage;
    if (!coverage) no_coverage = cl::Buffer(ctx.context, CL_MEM_WRITE_ONLY, sizeof(cl_float));
    cl::Buffer scratch = ctx.scratchBuffer(launch_bands * EWA_SPLAT_BAND * plan.scratch_row_bytes);
    cl::Kernel kernel(run.program, "ewa_splat_accumulate");
    kernel.setArg(0, run.src);
    kernel.setArg(1, run.footprints);
    kernel.setArg(2, run.boxes);
    kernel.setArg(3, run.value_index);
    kernel.setArg(4, run.chunk_rows);
    kernel.setArg(5, static_cast<cl_uint>(run.samples));
    kernel.setArg(6, scratch);
    ewa_splat_args args = plan.args;
    int launches = 0;
    for (int y0 = 0; y0 < dst.rows; y0 += launch_rows, ++launches) {
        const int rows = std::min(launch_rows, dst.rows - y0);
        cl::Buffer dst_buf =
            ctx.outputBuffer(out.ptr(y0), rows * row_bytes, launch_rows * row_bytes,
                             plan.border == cv::BORDER_TRANSPARENT, &dst_dev, &run.uploads);
        cl::Buffer coverage_buf =
            coverage ? ctx.outputBuffer(coverage->ptr(y0), rows * coverage_row_bytes,
                                        launch_rows * coverage_row_bytes, false, &coverage_dev,
                                        &run.uploads)
                     : no_coverage;
        setSplatBand(args, y0, rows);
        kernel.setArg(7, dst_buf);
        kernel.setArg(8, coverage_buf);
        kernel.setArg(9, static_cast<cl_int>(coverage != nullptr));
        kernel.setArg(10, sizeof(args), &args);
        ctx.queue.enqueueNDRangeKernel(kernel, cl::NullRange,
                                       cl::NDRange(ceilDiv(rows, EWA_SPLAT_BAND)), cl::NDRange(1),
                                       nullptr, ctx.newEvent(&run.kernels));
        ctx.readBack(dst_buf, out.ptr(y0), rows * row_bytes, &run.downloads);
        if (coverage) {
            ctx.readBack(coverage_buf, coverage->ptr(y0), rows * coverage_row_bytes,
                         &run.downloads);
        }
        progress.report(y0 + rows, dst.rows);
    }
    if (out.data != dst.data) out.copyTo(dst);
    recordTimings(run, launches);
}

}  // namespace

struct SplatDeviceGeometry::State {
    SplatRun run;
};

SplatDeviceGeometry splatGeometryOpenCL(const SplatPlan& plan) {
    SplatDeviceGeometry g;
    withClErrors([&] {
        const ewa_splat_args& args = plan.args;
        auto state = std::make_shared<SplatDeviceGeometry::State>(SplatDeviceGeometry::State{
            SplatRun(defaultContext(), static_cast<size_t>(args.ext_rows) * args.ext_cols)});
        SplatRun& run = state->run;
        setUpFootprints(run, plan);
        run.ctx.queue.finish();  // applies, from any thread, read it without waiting on events
        run.uploads.clear();
        run.kernels.clear();
        g.bytes =
            splatFootprintBytes(args) + ceilDiv(run.samples, EWA_SPLAT_CHUNK) * sizeof(cl_int2);
        g.state = std::move(state);
    });
    return g;
}

void splatOpenCL(const SplatPlan& plan, const cv::Mat& src_in, cv::Mat& dst, cv::Mat* coverage,
                 const SplatDeviceGeometry* kept) {
    withClErrors([&] {
        const cv::Mat src = src_in.isContinuous() ? src_in : src_in.clone();  // outlives run
        if (!kept) {
            const ewa_splat_args& args = plan.args;
            SplatRun run(defaultContext(), static_cast<size_t>(args.ext_rows) * args.ext_cols);
            uploadSource(run, src);
            setUpFootprints(run, plan);
            accumulate(run, plan, dst, coverage);
            return;
        }
        // The plan's geometry: only the source goes up and the accumulation runs.
        const SplatRun& state = kept->state->run;
        SplatRun run(state.ctx, state.samples);
        run.program = state.program;
        run.footprints = state.footprints;
        run.boxes = state.boxes;
        run.value_index = state.value_index;
        run.chunk_rows = state.chunk_rows;
        uploadSource(run, src);
        accumulate(run, plan, dst, coverage);
    });
}

}  // namespace detail
}  // namespace ewa
