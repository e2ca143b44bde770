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
    Context::Impl& ctx;
    cl::Program program, sort;
    cl::Buffer src, footprints, value_index, first_pair, table;
    size_t samples;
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

// Emits, sorts and accumulates the band in args into dst_buf and coverage_buf (which hold
// the band).
void splatBand(SplatRun& run, const ewa_splat_args& args, cl_ulong pairs, const cl::Buffer& dst_buf,
               const cl::Buffer& coverage_buf) {
    Context::Impl& ctx = run.ctx;
    const size_t num_tiles = static_cast<size_t>(args.tiles_x) * args.tiles_y;
    const cl_ulong zero = 0;
    cl::Buffer ranges(ctx.context, CL_MEM_READ_WRITE, num_tiles * sizeof(cl_uint2));
    ctx.queue.enqueueFillBuffer(ranges, zero, 0, num_tiles * sizeof(cl_uint2));
    cl::Buffer keys, vals;
    if (pairs > 0) {
        keys = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, pairs * sizeof(cl_uint));
        vals = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, pairs * sizeof(cl_uint));
        cl::Kernel emit(run.program, "ewa_splat_emit");
        emit.setArg(0, run.footprints);
        emit.setArg(1, run.first_pair);
        emit.setArg(2, keys);
        emit.setArg(3, vals);
        emit.setArg(4, static_cast<cl_uint>(run.samples));
        emit.setArg(5, sizeof(args), &args);
        enqueue1D(ctx, emit, run.samples, &run.kernels);
        radixSort(ctx, run.sort, &keys, &vals, pairs, keyBits(num_tiles), &run.kernels);
        cl::Kernel tile_ranges(run.program, "ewa_splat_tile_ranges");
        tile_ranges.setArg(0, keys);
        tile_ranges.setArg(1, static_cast<cl_uint>(pairs));
        tile_ranges.setArg(2, ranges);
        enqueue1D(ctx, tile_ranges, pairs, &run.kernels);
    } else {
        vals = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, sizeof(cl_uint));  // never read
    }
    cl::Kernel accumulate(run.program, "ewa_splat_accumulate");
    accumulate.setArg(0, run.src);
    accumulate.setArg(1, run.footprints);
    accumulate.setArg(2, run.value_index);
    accumulate.setArg(3, vals);
    accumulate.setArg(4, ranges);
    accumulate.setArg(5, run.table);
    accumulate.setArg(6, dst_buf);
    accumulate.setArg(7, coverage_buf);
    accumulate.setArg(8, sizeof(args), &args);
    ctx.queue.enqueueNDRangeKernel(accumulate, cl::NullRange,
                                   cl::NDRange(args.tiles_x, args.tiles_y), cl::NDRange(1, 1),
                                   nullptr, ctx.newEvent(&run.kernels));
}

void splatImpl(const SplatPlan& plan, const cv::Mat& src_in, cv::Mat& dst, cv::Mat* coverage) {
    Context::Impl& ctx = defaultContext();
    cl::CommandQueue& queue = ctx.queue;
    const cv::Mat src = src_in.isContinuous() ? src_in : src_in.clone();
    ewa_splat_args args = plan.args;
    SplatRun run{
        ctx, {}, {}, {}, {}, {}, {}, {}, static_cast<size_t>(args.ext_rows) * args.ext_cols,
        {},  {}, {}};
    const size_t samples = run.samples;
    const DeviceMemoryLimits& limits = plan.limits;
    const size_t src_bytes = src.total() * src.elemSize();
    const size_t map_bytes = plan.map.total() * plan.map.elemSize();
    const size_t offsets_bytes = (samples + 1) * sizeof(cl_ulong);
    const size_t row_bytes = plan.row_bytes;
    int band_rows = plan.band_rows;

    // Uploads: the source, the forward map, the weight table.
    run.src = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, src_bytes);
    queue.enqueueWriteBuffer(run.src, CL_FALSE, 0, src_bytes, src.data, nullptr,
                             ctx.newEvent(&run.uploads));
    cl::Buffer map_buf(ctx.context, CL_MEM_READ_ONLY, std::max(map_bytes, sizeof(cl_float2)));
    if (!plan.homography) {
        queue.enqueueWriteBuffer(map_buf, CL_FALSE, 0, map_bytes, plan.map.data, nullptr,
                                 ctx.newEvent(&run.uploads));
    }
    const std::vector<float>& table = plan.footprint.table;
    run.table = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, table.size() * sizeof(cl_float));
    queue.enqueueWriteBuffer(run.table, CL_FALSE, 0, table.size() * sizeof(cl_float), table.data(),
                             nullptr, ctx.newEvent(&run.uploads));

    // Footprints, and the whole destination's pair count: kMaxSplatPairs bounds the call's
    // work whatever the banding.
    run.program = ctx.program(ewa_kernel_splat, plan.options);
    run.sort = ctx.program(ewa_kernel_sort, "-cl-std=CL1.2");
    run.footprints = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, samples * sizeof(cl_float8));
    run.value_index = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, samples * sizeof(cl_int));
    run.first_pair = cl::Buffer(ctx.context, CL_MEM_READ_WRITE, offsets_bytes);
    cl::Kernel setup(run.program, "ewa_splat_setup");
    setup.setArg(0, map_buf);
    setup.setArg(1, run.footprints);
    setup.setArg(2, run.value_index);
    setup.setArg(3, run.first_pair);
    setup.setArg(4, static_cast<cl_uint>(samples));
    setup.setArg(5, sizeof(args), &args);  // the band: all of dst
    enqueue1D(ctx, setup, samples, &run.kernels);
    cl_ulong pairs = scanPairs(run, args, false);
    if (pairs > static_cast<cl_ulong>(kMaxSplatPairs)) {
        CV_Error(cv::Error::StsOutOfRange,
                 cv::format("ewa: the splat's footprints cover %llu (footprint, tile) pairs, "
                            "above the limit of %lld: lower Params::max_footprint or dsize",
                            static_cast<unsigned long long>(pairs), kMaxSplatPairs));
    }

    // Bands: each with its own pairs (keys and values, twice for the radix sort), halved until
    // they fit; one band, with the counts above, when everything fits.
    const size_t pair_bytes = 4 * sizeof(cl_uint);
    auto fits = [&](int rows, cl_ulong band_pairs) {
        return plan.whole_bytes + rows * row_bytes + band_pairs * pair_bytes <=
                   limits.total_bytes &&
               band_pairs * sizeof(cl_uint) <= limits.buffer_bytes;
    };
    if (!fits(dst.rows, pairs) && band_rows >= dst.rows) band_rows = dst.rows / 2;
    if (band_rows < dst.rows) {
        band_rows = std::max(EWA_SPLAT_TILE, band_rows / EWA_SPLAT_TILE * EWA_SPLAT_TILE);
    }
    cv::Mat out = dst.isContinuous() ? dst : cv::Mat(dst.size(), dst.type());
    if (plan.border == cv::BORDER_TRANSPARENT && out.data != dst.data) dst.copyTo(out);
    if (coverage) coverage->create(dst.size(), CV_32FC1);
    cl::Buffer dst_buf(ctx.context, CL_MEM_READ_WRITE, band_rows * dst.cols * dst.elemSize());
    cl::Buffer coverage_buf(ctx.context, CL_MEM_WRITE_ONLY,
                            band_rows * dst.cols * sizeof(cl_float));
    int bands = 0;
    for (int y0 = 0; y0 < dst.rows;) {
        const int rows = std::min(band_rows, dst.rows - y0);
        if (rows < dst.rows) {
            setSplatBand(args, y0, rows);
            pairs = scanPairs(run, args, true);
            if (!fits(rows, pairs)) {
                if (rows > EWA_SPLAT_TILE) {  // too many pairs here: halve the band, retry
                    band_rows =
                        std::max(EWA_SPLAT_TILE, rows / 2 / EWA_SPLAT_TILE * EWA_SPLAT_TILE);
                    continue;
                }
                std::vector<NamedBytes> need = plan.whole;
                need.push_back({"one band of rows", rows * row_bytes});
                need.push_back({"its (footprint, tile) pairs", pairs * pair_bytes});
                checkDeviceMemory(limits, need);
            }
        }
        const size_t band_bytes = rows * dst.cols * dst.elemSize();
        if (plan.border == cv::BORDER_TRANSPARENT) {
            queue.enqueueWriteBuffer(dst_buf, CL_FALSE, 0, band_bytes, out.ptr(y0), nullptr,
                                     ctx.newEvent(&run.uploads));
        }
        splatBand(run, args, pairs, dst_buf, coverage_buf);
        // Blocking: the next band reuses the buffers.
        queue.enqueueReadBuffer(dst_buf, CL_TRUE, 0, band_bytes, out.ptr(y0), nullptr,
                                ctx.newEvent(&run.downloads));
        if (coverage) {
            queue.enqueueReadBuffer(coverage_buf, CL_TRUE, 0, rows * dst.cols * sizeof(cl_float),
                                    coverage->ptr(y0));
        }
        y0 += rows;
        ++bands;
    }
    if (out.data != dst.data) out.copyTo(dst);
    Timings t;
    t.bands = bands;
    if (ctx.profiling) {
        t.upload_ms = eventsMs(run.uploads);
        t.kernel_ms = eventsMs(run.kernels);
        t.download_ms = eventsMs(run.downloads);
    }
    setLastCallTimings(t);
}

}  // namespace

void splatOpenCL(const SplatPlan& plan, const cv::Mat& src, cv::Mat& dst, cv::Mat* coverage) {
    withClErrors([&] { splatImpl(plan, src, dst, coverage); });
}

}  // namespace detail
}  // namespace ewa
