// OpenCL launcher of the splat (kernels/splat.cl, kernels/sort.cl): footprints, binning into
// tiles by a prefix sum and a stable radix sort, accumulation per tile. All on the device;
// the host reads back one number (the pair count, to size the pair arrays).
#include "splat/splat_cl.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "ewa/splat.hpp"
#include "runtime/kernels.hpp"

namespace ewa {
namespace detail {

namespace {

// Radix passes split the pairs into at most this many blocks (one work-item each).
constexpr size_t kMaxRadixBlocks = 4096;
// ...of at least this many pairs (fewer blocks, each longer, when there are few pairs).
constexpr size_t kMinRadixBlock = 4096;

size_t ceilDiv(size_t n, size_t d) { return (n + d - 1) / d; }

// One enqueue of a 1D kernel over `items` work-items, its event kept for the timings.
void enqueue1D(Context::Impl& ctx, cl::Kernel& kernel, size_t items,
               std::vector<cl::Event>* events) {
    ctx.queue.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(items), cl::NullRange,
                                   nullptr, ctx.newEvent(events));
}

// Exclusive prefix sum of data[0, n) (ulong), in place: blocks scanned serially, the block
// totals scanned recursively, then added back.
void scanInPlace(Context::Impl& ctx, const cl::Program& sort, const cl::Buffer& data, size_t n,
                 std::vector<cl::Event>* events) {
    const size_t blocks = ceilDiv(n, EWA_SCAN_BLOCK);
    cl::Buffer sums(ctx.context, CL_MEM_READ_WRITE, blocks * sizeof(cl_ulong));
    cl::Kernel scan(sort, "ewa_scan_blocks");
    scan.setArg(0, data);
    scan.setArg(1, static_cast<cl_uint>(n));
    scan.setArg(2, sums);
    enqueue1D(ctx, scan, blocks, events);
    if (blocks == 1) return;
    scanInPlace(ctx, sort, sums, blocks, events);
    cl::Kernel add(sort, "ewa_scan_add");
    add.setArg(0, data);
    add.setArg(1, static_cast<cl_uint>(n));
    add.setArg(2, sums);
    enqueue1D(ctx, add, blocks, events);
}

// Sorts (keys, vals) by the low key_bits bits of keys, stably (LSD radix sort); keys and vals
// end up naming the sorted buffers.
void radixSort(Context::Impl& ctx, const cl::Program& sort, cl::Buffer* keys, cl::Buffer* vals,
               size_t n, int key_bits, std::vector<cl::Event>* events) {
    if (key_bits == 0) return;  // one tile: nothing to sort
    const size_t blocks = std::min(kMaxRadixBlocks, ceilDiv(n, kMinRadixBlock));
    const size_t block_size = ceilDiv(n, blocks);
    const size_t hist_len = EWA_RADIX_BUCKETS * blocks;
    cl::Buffer keys2(ctx.context, CL_MEM_READ_WRITE, n * sizeof(cl_uint));
    cl::Buffer vals2(ctx.context, CL_MEM_READ_WRITE, n * sizeof(cl_uint));
    cl::Buffer hist(ctx.context, CL_MEM_READ_WRITE, hist_len * sizeof(cl_ulong));
    for (int shift = 0; shift < key_bits; shift += EWA_RADIX_BITS) {
        cl::Kernel histogram(sort, "ewa_radix_histogram");
        histogram.setArg(0, *keys);
        histogram.setArg(1, static_cast<cl_uint>(n));
        histogram.setArg(2, static_cast<cl_uint>(block_size));
        histogram.setArg(3, static_cast<cl_uint>(blocks));
        histogram.setArg(4, static_cast<cl_uint>(shift));
        histogram.setArg(5, hist);
        enqueue1D(ctx, histogram, blocks, events);
        scanInPlace(ctx, sort, hist, hist_len, events);
        cl::Kernel scatter(sort, "ewa_radix_scatter");
        scatter.setArg(0, *keys);
        scatter.setArg(1, *vals);
        scatter.setArg(2, keys2);
        scatter.setArg(3, vals2);
        scatter.setArg(4, static_cast<cl_uint>(n));
        scatter.setArg(5, static_cast<cl_uint>(block_size));
        scatter.setArg(6, static_cast<cl_uint>(blocks));
        scatter.setArg(7, static_cast<cl_uint>(shift));
        scatter.setArg(8, hist);
        enqueue1D(ctx, scatter, blocks, events);
        std::swap(*keys, keys2);
        std::swap(*vals, vals2);
    }
}

// Bits that hold every tile index below num_tiles.
int keyBits(size_t num_tiles) {
    int bits = 0;
    while ((size_t{1} << bits) < num_tiles) ++bits;
    return bits;
}

// The splat's kernels and the buffers they share across the destination's bands.
struct SplatRun {
    SplatRun(Context::Impl& c, size_t n) : ctx(c), samples(n) {}
    Context::Impl& ctx;
    size_t samples;
    cl::Program program, sort;
    cl::Buffer src, footprints, value_index, first_pair, table;
    std::vector<cl::Event> uploads, kernels, downloads;
};

// Tile counts of the band in args (the set-up's, or ewa_splat_count's) scanned into first
// pairs; returns the band's pair count.
cl_ulong scanPairs(SplatRun& run, const ewa_splat_args& args, bool count) {
    if (count) {
        cl::Kernel k(run.program, "ewa_splat_count");
        k.setArg(0, run.footprints);
        k.setArg(1, run.first_pair);
        k.setArg(2, static_cast<cl_uint>(run.samples));
        k.setArg(3, sizeof(args), &args);
        enqueue1D(run.ctx, k, run.samples, &run.kernels);
    }
    const cl_ulong zero = 0;  // the extra last element: the scan turns it into the total
    run.ctx.queue.enqueueFillBuffer(run.first_pair, zero, run.samples * sizeof(cl_ulong),
                                    sizeof(cl_ulong));
    scanInPlace(run.ctx, run.sort, run.first_pair, run.samples + 1, &run.kernels);
    cl_ulong pairs = 0;
    run.ctx.queue.enqueueReadBuffer(run.first_pair, CL_TRUE, run.samples * sizeof(cl_ulong),
                                    sizeof(cl_ulong), &pairs);
    return pairs;
}

// The geometry's first step, for the whole destination: the map and table uploaded, every
// sample's footprint set up (ewa_splat_setup) and its tiles counted and scanned. Returns the
// pair count; refuses more than kMaxSplatPairs.
cl_ulong setUpFootprints(SplatRun& run, const SplatPlan& plan, const ewa_splat_args& args) {
    Context::Impl& ctx = run.ctx;
    const size_t map_bytes = plan.map.total() * plan.map.elemSize();
    cl::Buffer map_buf(ctx.context, CL_MEM_READ_ONLY, std::max(map_bytes, sizeof(cl_float2)));
    if (!plan.homography) {
        ctx.queue.enqueueWriteBuffer(map_buf, CL_FALSE, 0, map_bytes, plan.map.data, nullptr,
                                     ctx.newEvent(&run.uploads));
    }
    const std::vector<float>& table = plan.footprint.table;
    run.table = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, table.size() * sizeof(cl_float));
    ctx.queue.enqueueWriteBuffer(run.table, CL_FALSE, 0, table.size() * sizeof(cl_float),
                                 table.data(), nullptr, ctx.newEvent(&run.uploads));
    run.program = ctx.program(ewa_kernel_splat, plan.options);
    run.sort = ctx.program(ewa_kernel_sort, "-cl-std=CL1.2");
    run.footprints = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, run.samples * sizeof(cl_float8));
    run.value_index = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, run.samples * sizeof(cl_int));
    run.first_pair =
        cl::Buffer(ctx.context, CL_MEM_READ_WRITE, (run.samples + 1) * sizeof(cl_ulong));
    cl::Kernel setup(run.program, "ewa_splat_setup");
    setup.setArg(0, map_buf);
    setup.setArg(1, run.footprints);
    setup.setArg(2, run.value_index);
    setup.setArg(3, run.first_pair);
    setup.setArg(4, static_cast<cl_uint>(run.samples));
    setup.setArg(5, sizeof(args), &args);  // the band: all of dst
    enqueue1D(ctx, setup, ceilDiv(run.samples, EWA_SPLAT_LANES), &run.kernels);
    cl_ulong pairs = scanPairs(run, args, false);
    if (pairs > static_cast<cl_ulong>(kMaxSplatPairs)) {
        CV_Error(cv::Error::StsOutOfRange,
                 cv::format("ewa: the splat's footprints cover %llu (footprint, tile) pairs, "
                            "above the limit of %lld: lower Params::max_footprint or dsize",
                            static_cast<unsigned long long>(pairs), kMaxSplatPairs));
    }
    return pairs;
}

// A band's (footprint, tile) pairs, sorted by tile, and each tile's range of them.
struct SplatBins {
    cl::Buffer vals, ranges;
};

// Bins the band in args: its pairs emitted (first_pair scanned for this band), sorted by
// tile, and each tile's range found.
SplatBins binBand(SplatRun& run, const ewa_splat_args& args, cl_ulong pairs) {
    Context::Impl& ctx = run.ctx;
    const size_t num_tiles = static_cast<size_t>(args.tiles_x) * args.tiles_y;
    const cl_ulong zero = 0;
    SplatBins bins;
    bins.ranges = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, num_tiles * sizeof(cl_uint2));
    ctx.queue.enqueueFillBuffer(bins.ranges, zero, 0, num_tiles * sizeof(cl_uint2));
    if (pairs == 0) {
        bins.vals = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, sizeof(cl_uint));  // never read
        return bins;
    }
    cl::Buffer keys(ctx.context, CL_MEM_READ_WRITE, pairs * sizeof(cl_uint));
    bins.vals = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, pairs * sizeof(cl_uint));
    cl::Kernel emit(run.program, "ewa_splat_emit");
    emit.setArg(0, run.footprints);
    emit.setArg(1, run.first_pair);
    emit.setArg(2, keys);
    emit.setArg(3, bins.vals);
    emit.setArg(4, static_cast<cl_uint>(run.samples));
    emit.setArg(5, sizeof(args), &args);
    enqueue1D(ctx, emit, run.samples, &run.kernels);
    radixSort(ctx, run.sort, &keys, &bins.vals, pairs, keyBits(num_tiles), &run.kernels);
    cl::Kernel tile_ranges(run.program, "ewa_splat_tile_ranges");
    tile_ranges.setArg(0, keys);
    tile_ranges.setArg(1, static_cast<cl_uint>(pairs));
    tile_ranges.setArg(2, bins.ranges);
    enqueue1D(ctx, tile_ranges, pairs, &run.kernels);
    return bins;
}

// Sums the binned footprints of the band into dst_buf and coverage_buf (ewa_splat_accumulate).
void accumulateBand(SplatRun& run, const ewa_splat_args& args, const SplatBins& bins,
                    const cl::Buffer& dst_buf, const cl::Buffer& coverage_buf) {
    cl::Kernel accumulate(run.program, "ewa_splat_accumulate");
    accumulate.setArg(0, run.src);
    accumulate.setArg(1, run.footprints);
    accumulate.setArg(2, run.value_index);
    accumulate.setArg(3, bins.vals);
    accumulate.setArg(4, bins.ranges);
    accumulate.setArg(5, run.table);
    accumulate.setArg(6, dst_buf);
    accumulate.setArg(7, coverage_buf);
    accumulate.setArg(8, sizeof(args), &args);
    run.ctx.queue.enqueueNDRangeKernel(accumulate, cl::NullRange,
                                       cl::NDRange(args.tiles_x, args.tiles_y), cl::NDRange(1, 1),
                                       nullptr, run.ctx.newEvent(&run.kernels));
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

// Runs one band [y0, y0 + rows) through dst_buf: TRANSPARENT's pixels up, the accumulation,
// the band (and its coverage) down.
void runBand(SplatRun& run, const ewa_splat_args& args, const SplatBins& bins, cv::Mat& out,
             cv::Mat* coverage, int y0, int rows, bool transparent, const cl::Buffer& dst_buf,
             const cl::Buffer& coverage_buf) {
    cl::CommandQueue& queue = run.ctx.queue;
    const size_t band_bytes = rows * out.cols * out.elemSize();
    if (transparent) {
        queue.enqueueWriteBuffer(dst_buf, CL_FALSE, 0, band_bytes, out.ptr(y0), nullptr,
                                 run.ctx.newEvent(&run.uploads));
    }
    accumulateBand(run, args, bins, dst_buf, coverage_buf);
    // Blocking: the next band reuses the buffers.
    queue.enqueueReadBuffer(dst_buf, CL_TRUE, 0, band_bytes, out.ptr(y0), nullptr,
                            run.ctx.newEvent(&run.downloads));
    if (coverage) {
        queue.enqueueReadBuffer(coverage_buf, CL_TRUE, 0, rows * out.cols * sizeof(cl_float),
                                coverage->ptr(y0));
    }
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

constexpr size_t kPairBytes = 4 * sizeof(cl_uint);  // keys, vals and the sort's copies

// Whether rows of the destination and band_pairs pairs fit beside what stays whole.
bool bandFits(const SplatPlan& plan, int rows, cl_ulong band_pairs) {
    return plan.whole_bytes + rows * plan.row_bytes + band_pairs * kPairBytes <=
               plan.limits.total_bytes &&
           band_pairs * sizeof(cl_uint) <= plan.limits.buffer_bytes;
}

void splatImpl(const SplatPlan& plan, const cv::Mat& src_in, cv::Mat& dst, cv::Mat* coverage) {
    const cv::Mat src = src_in.isContinuous() ? src_in : src_in.clone();
    ewa_splat_args args = plan.args;
    SplatRun run(defaultContext(), static_cast<size_t>(args.ext_rows) * args.ext_cols);
    uploadSource(run, src);
    cl_ulong pairs = setUpFootprints(run, plan, args);

    const CallProgress& progress = callProgress();
    int band_rows = progress.bandRows(plan.band_rows, dst.rows, EWA_SPLAT_TILE);
    if (!bandFits(plan, dst.rows, pairs) && band_rows >= dst.rows) band_rows = dst.rows / 2;
    if (band_rows < dst.rows) {
        band_rows = std::max(EWA_SPLAT_TILE, band_rows / EWA_SPLAT_TILE * EWA_SPLAT_TILE);
    }
    cv::Mat out = stagedDestination(plan, dst, coverage);
    Context::Impl& ctx = run.ctx;
    cl::Buffer dst_buf(ctx.context, CL_MEM_READ_WRITE, band_rows * dst.cols * dst.elemSize());
    cl::Buffer coverage_buf(ctx.context, CL_MEM_WRITE_ONLY,
                            band_rows * dst.cols * sizeof(cl_float));
    int bands = 0;
    for (int y0 = 0; y0 < dst.rows;) {
        const int rows = std::min(band_rows, dst.rows - y0);
        if (rows < dst.rows) {
            setSplatBand(args, y0, rows);
            pairs = scanPairs(run, args, true);
            if (!bandFits(plan, rows, pairs)) {
                if (rows > EWA_SPLAT_TILE) {  // too many pairs here: halve the band, retry
                    band_rows =
                        std::max(EWA_SPLAT_TILE, rows / 2 / EWA_SPLAT_TILE * EWA_SPLAT_TILE);
                    continue;
                }
                std::vector<NamedBytes> need = plan.whole;
                need.push_back({"one band of rows", rows * plan.row_bytes});
                need.push_back({"its (footprint, tile) pairs", pairs * kPairBytes});
                checkDeviceMemory(plan.limits, need);
            }
        }
        SplatBins bins = binBand(run, args, pairs);
        runBand(run, args, bins, out, coverage, y0, rows, plan.border == cv::BORDER_TRANSPARENT,
                dst_buf, coverage_buf);
        y0 += rows;
        ++bands;
        progress.report(y0, dst.rows);
    }
    if (out.data != dst.data) out.copyTo(dst);
    recordTimings(run, bands);
}

}  // namespace

struct SplatDeviceGeometry::State {
    SplatRun run;
    SplatBins bins;
};

SplatDeviceGeometry splatGeometryOpenCL(const SplatPlan& plan) {
    SplatDeviceGeometry g;
    withClErrors([&] {
        const ewa_splat_args& args = plan.args;
        auto state = std::make_shared<SplatDeviceGeometry::State>(SplatDeviceGeometry::State{
            SplatRun(defaultContext(), static_cast<size_t>(args.ext_rows) * args.ext_cols), {}});
        SplatRun& run = state->run;
        const cl_ulong pairs = setUpFootprints(run, plan, args);
        const int rows = plan.dsize.height;
        if (!bandFits(plan, rows, pairs)) {
            std::vector<NamedBytes> need = plan.whole;
            need.push_back({"the destination", rows * plan.row_bytes});
            need.push_back({"its (footprint, tile) pairs", pairs * kPairBytes});
            try {
                checkDeviceMemory(plan.limits, need);
            } catch (const cv::Exception& e) {
                std::string why = e.err.rfind("ewa: ", 0) == 0 ? e.err.substr(5) : e.err;
                CV_Error(cv::Error::StsNoMem,
                         "ewa: a splat plan holds the whole destination and all its (footprint, "
                         "tile) pairs at once: " +
                             why + "; ewa::splatPerspective runs this warp in bands");
            }
        }
        state->bins = binBand(run, args, pairs);
        run.ctx.queue.finish();  // applies, from any thread, read it without waiting on events
        run.first_pair = cl::Buffer();  // the scan's, not needed by the accumulation
        run.uploads.clear();
        run.kernels.clear();
        const size_t tiles = static_cast<size_t>(args.tiles_x) * args.tiles_y;
        g.bytes = run.samples * (sizeof(cl_float8) + sizeof(cl_int)) + pairs * sizeof(cl_uint) +
                  tiles * sizeof(cl_uint2) + plan.footprint.table.size() * sizeof(cl_float);
        g.state = std::move(state);
    });
    return g;
}

void splatOpenCL(const SplatPlan& plan, const cv::Mat& src, cv::Mat& dst, cv::Mat* coverage,
                 const SplatDeviceGeometry* kept) {
    withClErrors([&] {
        if (!kept) {
            splatImpl(plan, src, dst, coverage);
            return;
        }
        // The plan's geometry: only the source goes up and the accumulation runs.
        const SplatDeviceGeometry::State& state = *kept->state;
        const cv::Mat continuous = src.isContinuous() ? src : src.clone();  // outlives run
        SplatRun run(state.run.ctx, state.run.samples);
        run.program = state.run.program;
        run.footprints = state.run.footprints;
        run.value_index = state.run.value_index;
        run.table = state.run.table;
        uploadSource(run, continuous);
        cv::Mat out = stagedDestination(plan, dst, coverage);
        Context::Impl& ctx = run.ctx;
        cl::Buffer dst_buf(ctx.context, CL_MEM_READ_WRITE, dst.total() * dst.elemSize());
        cl::Buffer coverage_buf(ctx.context, CL_MEM_WRITE_ONLY, dst.total() * sizeof(cl_float));
        runBand(run, plan.args, state.bins, out, coverage, 0, dst.rows,
                plan.border == cv::BORDER_TRANSPARENT, dst_buf, coverage_buf);
        callProgress().report(dst.rows, dst.rows);
        if (out.data != dst.data) out.copyTo(dst);
        recordTimings(run, 1);
    });
}

}  // namespace detail
}  // namespace ewa
