// ewa-warp's whole run, from its arguments to its exit status (tool.hpp).
#include "tool.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "batch.hpp"
#include "codecs_helper.hpp"
#include "demo.hpp"
#include "ewa/ewa.hpp"
#include "image_io.hpp"
#include "options.hpp"
#include "progress.hpp"
#include "video.hpp"
#include "video_io.hpp"
#include "warp_setup.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using ewa_cli::UsageError;

// Outputs from this many pixels on show their progress, in this many bands of rows.
constexpr double kProgressPixels = 4e6;
constexpr int kProgressBands = 32;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The run's plan, made on a second thread from the input's declared size and type while this
// thread loads the image codecs and decodes: PoCL's set-up and the kernels' build then overlap
// the codecs' loading, most of a small image's process. Both load libraries, which the
// dynamic loader does one at a time, so the codecs wait until OpenCL's libraries are in
// (waitForRuntime). The plan serves only the image it was made for (same size, type and
// homography; a plan's apply gives the one-shot call's bits); any failure on the thread just
// leaves no plan, and the one-shot call then reports it.
class EarlyPlan {
  public:
    EarlyPlan(const ewa_cli::Options& o, cv::Size size, int type) : size_(size), type_(type) {
        thread_ = std::thread([this, o] {
            ewa_cli::Options quiet = o;
            quiet.quiet = true;
            try {
                ewa::Context::instance();
            } catch (...) {
            }
            {
                std::lock_guard<std::mutex> lock(mutex_);
                loaded_ = true;
            }
            loaded_cv_.notify_all();
            try {
                M_ = ewa_cli::runHomography(quiet);
                plan_.emplace(ewa_cli::makePlan(quiet, M_, size_, type_));
            } catch (...) {
                // No plan: the one-shot call redoes this and reports what failed.
            }
        });
    }
    ~EarlyPlan() {
        if (thread_.joinable()) thread_.join();
    }
    EarlyPlan(const EarlyPlan&) = delete;
    EarlyPlan& operator=(const EarlyPlan&) = delete;

    // Returns once OpenCL's libraries are loaded (or failed to).
    void waitForRuntime() {
        std::unique_lock<std::mutex> lock(mutex_);
        loaded_cv_.wait(lock, [this] { return loaded_; });
    }
    // The plan, when it was made for this source and homography; nullptr otherwise.
    const ewa::WarpPlan* take(cv::Size size, int type, const cv::Matx33d& M) {
        thread_.join();
        if (!plan_ || size != size_ || type != type_ || M != M_) return nullptr;
        return &*plan_;
    }

  private:
    const cv::Size size_;
    const int type_;
    std::thread thread_;
    std::mutex mutex_;
    std::condition_variable loaded_cv_;
    bool loaded_ = false;
    cv::Matx33d M_;
    std::optional<ewa::WarpPlan> plan_;
};

// All or nothing: OUTPUT, and --compare / --coverage beside it, or none of them.
void writeOutputs(const ewa_cli::Options& o, const cv::Mat& dst, const cv::Mat& side,
                  const cv::Mat& coverage) {
    ewa_cli::AtomicWriter writer;
    if (!o.compare.empty()) writer.add(o.compare, side);
    if (!o.coverage.empty()) writer.add(o.coverage, ewa_cli::coverageImage(coverage, o.coverage));
    writer.add(o.output, dst);
    writer.commit();
}

int runWarp(ewa_cli::Options o) {
    // Checked before any work, so a bad OUTPUT costs nothing and leaves nothing behind.
    for (const std::string& out : {o.output, o.compare, o.coverage}) {
        if (!out.empty()) ewa_cli::checkOutputName(out);
    }
    ewa_cli::checkDistinct({{"INPUT", o.input},
                            {"OUTPUT", o.output},
                            {"--compare", o.compare},
                            {"--coverage", o.coverage}},
                           true);
    // A small image whose header says what it holds is planned ahead (EarlyPlan); a large one
    // spends its time in the warp, with progress by rows, and takes the one-shot call.
    std::optional<EarlyPlan> early;
    cv::Size declared_size;
    int declared_type = -1;
    if (o.params.backend == ewa::Backend::OpenCL && !o.fit &&
        (o.size.empty() || ewa_cli::pixelCount(o.size) < kProgressPixels) &&
        ewa_cli::declaredImage(o.input, &declared_size, &declared_type) &&
        ewa_cli::pixelCount(declared_size) < kProgressPixels) {
        // With the codecs in their helper process, OpenCL's libraries load beside them;
        // without it, the codecs wait until OpenCL's are in.
        try {
            early.emplace(o, declared_size, declared_type);
            if (!ewa_cli::codecsInHelper()) early->waitForRuntime();
        } catch (const std::system_error&) {
            early.reset();  // no thread to be had: the one-shot call does it all
        }
    }
    for (const std::string& out : {o.output, o.compare, o.coverage}) {
        if (!out.empty() && !ewa_cli::haveImageWriter(out)) {
            throw UsageError("cannot write '" + out + "': no image encoder for its extension");
        }
    }
    auto t0 = Clock::now();
    cv::Mat src = ewa_cli::readImage(o.input);
    double read_ms = msSince(t0);
    ewa_cli::checkEncodable(o.output, src.type(), "OUTPUT");
    if (!o.compare.empty()) ewa_cli::checkEncodable(o.compare, src.type(), "--compare");
    if (!o.coverage.empty()) {
        ewa_cli::checkEncodable(o.coverage, ewa_cli::coverageType(o.coverage), "--coverage");
    }

    t0 = Clock::now();
    cv::Matx33d M = ewa_cli::runHomography(o);
    cv::Size dsize = ewa_cli::outputSize(o, M, src.size());
    double estimate_ms = msSince(t0);

    t0 = Clock::now();
    cv::Mat dst, coverage;
    o.params = ewa_cli::imageParams(o, src.type());
    // A large output shows its rows' progress (the library then works in bands: same bits).
    const cv::Size out_size = dsize.empty() ? src.size() : dsize;
    std::unique_ptr<ewa_cli::Progress> rows;
    if (!o.quiet && ewa_cli::pixelCount(out_size) >= kProgressPixels) {
        rows = std::make_unique<ewa_cli::Progress>("rows", out_size.height, false);
        ewa::setCallProgress([&rows](int done, int) { rows->update(done); }, kProgressBands);
    }
    const ewa::WarpPlan* plan = early ? early->take(src.size(), src.type(), M) : nullptr;
    if (plan && !rows) {
        if (o.coverage.empty()) {
            plan->apply(src, dst);
        } else {
            plan->apply(src, dst, coverage);
        }
    } else if (o.forward) {
        if (o.coverage.empty()) {
            ewa::splatPerspective(src, dst, M, dsize, 0, o.border, o.border_value, o.params);
        } else {
            ewa::splatPerspective(src, dst, M, dsize, 0, o.border, o.border_value, o.params,
                                  coverage);
        }
    } else {
        ewa::warpPerspective(src, dst, M, dsize, 0, o.border, o.border_value, o.params);
    }
    double warp_ms = msSince(t0);
    ewa::Timings stages = ewa::lastCallTimings();
    if (rows) {
        ewa::setCallProgress({});
        rows->finish();
    }

    cv::Mat side;
    if (!o.compare.empty()) {
        cv::Mat bilinear;
        cv::warpPerspective(src, bilinear, M, dst.size(), cv::INTER_LINEAR,
                            o.border == cv::BORDER_TRANSPARENT ? cv::BORDER_CONSTANT : o.border,
                            o.border_value);
        cv::hconcat(dst, bilinear, side);
    }
    t0 = Clock::now();
    writeOutputs(o, dst, side, coverage);
    double write_ms = msSince(t0);
    if (o.time) {
        std::printf(
            "read %.1f ms, estimate %.1f ms, warp %.1f ms (upload %.1f, pyramid %.1f, "
            "kernel %.1f, download %.1f; device times), write %.1f ms\n",
            read_ms, estimate_ms, warp_ms, stages.upload_ms, stages.pyramid_ms, stages.kernel_ms,
            stages.download_ms, write_ms);
    }
    if (!o.quiet) std::printf("wrote %s (%dx%d)\n", o.output.c_str(), dst.cols, dst.rows);
    return 0;
}

}  // namespace

namespace ewa_cli {

int runTool(const std::vector<std::string>& args) {
    // Our own one-line messages replace OpenCV's warnings on stderr.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    try {
        ewa_cli::Options o = ewa_cli::parseOptions(args);
        if (o.help) {
            std::fputs(ewa_cli::kUsage, stdout);
            return 0;
        }
        if (o.version) {
            std::printf("ewa-warp %s\n", ewa::kVersion);
            return 0;
        }
        if (!o.device.empty()) setenv("EWA_DEVICE", o.device.c_str(), 1);  // before any OpenCL
        ewa_cli::setInputPixelBudget(o.max_input_pixels);                  // before any read
        const bool video = o.out_dir.empty() && !o.demo &&
                           (ewa_cli::isVideoPath(o.input) || ewa_cli::isVideoPath(o.output));
        // Images and videos go through the codecs' helper processes (codecs_helper.hpp):
        // forked now, before the run's first thread, they load the codecs beside OpenCL, and a
        // decoder that crashes or hangs on a file costs that file (a video: the run, with a
        // message, not the tool). A video's input and output each have their own.
        if (video) {
            ewa_cli::startCodecsHelper(2, o.codec_timeout, ewa_cli::HelperCodecs::Video);
        } else {
            ewa_cli::startCodecsHelper(o.out_dir.empty() ? 1 : 2, o.codec_timeout);
        }
        if (o.demo) return ewa_cli::runDemo(o);
        if (!o.out_dir.empty()) return ewa_cli::runBatch(o);
        if (video) return ewa_cli::runVideo(o);
        return runWarp(o);
    } catch (const ewa_cli::UsageError& e) {
        std::fprintf(ewa_cli::toolStderr(), "ewa-warp: %s\n", e.what());
    } catch (const std::exception& e) {
        std::fprintf(ewa_cli::toolStderr(), "ewa-warp: %s\n", ewa_cli::oneLine(e).c_str());
    }
    return 2;
}

}  // namespace ewa_cli
