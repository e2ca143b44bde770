// ewa-warp's video run (video.hpp).
#include "video.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "image_io.hpp"
#include "pipeline.hpp"
#include "progress.hpp"
#include "video_io.hpp"
#include "warp_setup.hpp"

namespace ewa_cli {

namespace {

using Clock = std::chrono::steady_clock;

// The frame rate written when the input's container gives none.
constexpr double kDefaultFps = 25;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Frame {
    cv::Mat src, dst;
};

}  // namespace

int runVideo(const Options& o) {
    if (!isVideoPath(o.input) || !isVideoPath(o.output)) {
        throw UsageError(
            "a video warp takes a video INPUT and a video OUTPUT (.mp4, .avi, "
            ".mkv, .mov, .webm, ...), got '" +
            o.input + "' and '" + o.output + "'");
    }
    if (!o.compare.empty() || !o.coverage.empty()) {
        throw UsageError("--compare and --coverage write images: not for a video");
    }
    checkOutputName(o.output);
    checkDistinct({{"INPUT", o.input}, {"OUTPUT", o.output}}, false);
    std::unique_ptr<VideoReader> reader = openVideoReader(o.input);
    const long long budget = o.max_input_pixels;
    if (pixelCount(reader->size) > static_cast<double>(budget)) {
        throw UsageError(
            cv::format("cannot read video '%s': its %dx%d frames are above "
                       "--max-input-pixels (%lld)",
                       o.input.c_str(), reader->size.width, reader->size.height, budget));
    }
    Frame first;
    if (!reader->read(first.src)) {
        throw UsageError("cannot read video '" + o.input + "': no frame could be decoded");
    }
    const cv::Matx33d M = runHomography(o);
    const ewa::WarpPlan plan = makePlan(o, M, first.src.size(), first.src.type());
    const double fps = reader->fps > 0 && std::isfinite(reader->fps) ? reader->fps : kDefaultFps;

    AtomicWriter files;
    const std::string temporary = files.reserve(o.output);
    std::unique_ptr<VideoWriter> writer =
        openVideoWriter(temporary, o.output, fps, plan.dstSize(), first.src.channels() != 1);

    Progress progress("frames", reader->frames, o.quiet);
    long long frames = 0;
    double decode_ms = 0, warp_ms = 0, encode_ms = 0;
    const auto start = Clock::now();
    bool have_first = true;
    auto read = [&](Frame& f) {
        if (have_first) {
            f = std::move(first);
            have_first = false;
            return true;
        }
        const auto t0 = Clock::now();
        const bool more = reader->read(f.src);
        decode_ms += msSince(t0);
        if (more && (f.src.size() != plan.srcSize() || f.src.type() != plan.srcType())) {
            throw UsageError(
                cv::format("video '%s': frame %lld is %dx%d, not %dx%d like the "
                           "first",
                           o.input.c_str(), frames + 1, f.src.cols, f.src.rows,
                           plan.srcSize().width, plan.srcSize().height));
        }
        return more;
    };
    auto work = [&](Frame& f) {
        const auto t0 = Clock::now();
        plan.apply(f.src, f.dst);
        warp_ms += msSince(t0);
        f.src.release();
    };
    auto write = [&](Frame& f) {
        const auto t0 = Clock::now();
        writer->write(f.dst);
        encode_ms += msSince(t0);
        ++frames;
        progress.step();
    };
    runPipeline<Frame>(read, work, write);
    if (!writer->close()) throw UsageError("cannot write '" + o.output + "': the encoder failed");
    files.commit();
    progress.finish();
    const double wall_ms = msSince(start);
    if (o.time) {
        std::printf(
            "%lld frames in %.2f s (%.1f frames/s); per frame: decode %.1f ms, warp %.1f ms, "
            "encode %.1f ms, on three threads at once\n",
            frames, wall_ms / 1e3, frames / (wall_ms / 1e3), decode_ms / frames, warp_ms / frames,
            encode_ms / frames);
    }
    if (!o.quiet) {
        std::printf("wrote %s (%lld frames, %dx%d, %.3g frames/s)\n", o.output.c_str(), frames,
                    plan.dstSize().width, plan.dstSize().height, fps);
    }
    return 0;
}

}  // namespace ewa_cli
