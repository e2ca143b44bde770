// ewa-warp's batch run (batch.hpp).
#include "batch.hpp"

#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <tuple>

#include "image_io.hpp"
#include "pipeline.hpp"
#include "progress.hpp"
#include "warp_setup.hpp"

namespace ewa_cli {

namespace {

namespace fs = std::filesystem;

struct Item {
    std::string input, output;
    std::string error;  // empty while the file is fine
    cv::Mat src, dst;
};

// DIR/NAME.EXT for INPUT: its own name, with --format's extension or its own.
std::string outputPath(const Options& o, const std::string& input) {
    const fs::path in(input);
    std::string ext = o.format.empty() ? in.extension().string() : "." + o.format;
    if (ext.empty()) {
        throw UsageError("has no extension to choose the output's format; give --format");
    }
    return (fs::path(o.out_dir) / in.stem()).string() + ext;
}

void checkOutDir(const Options& o) {
    struct stat st;
    if (::stat(o.out_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
        throw UsageError("--out-dir: '" + o.out_dir + "' is not an existing folder");
    }
    if (!o.format.empty() && !haveImageWriter("x." + o.format)) {
        throw UsageError("--format: no image encoder for '" + o.format + "'");
    }
}

}  // namespace

int runBatch(const Options& o) {
    checkOutDir(o);
    const cv::Matx33d M = runHomography(o);
    Progress progress("files", static_cast<long long>(o.inputs.size()), o.quiet);
    std::map<std::pair<int, int>, std::map<int, ewa::WarpPlan>> plans;  // size, then type
    std::set<std::string> outputs;
    size_t next = 0, written = 0;
    double warp_ms = 0;

    auto read = [&](Item& item) {
        if (next == o.inputs.size()) return false;
        item.input = o.inputs[next++];
        try {
            item.output = outputPath(o, item.input);
            if (!haveImageWriter(item.output)) {
                throw UsageError("cannot write '" + item.output +
                                 "': no image encoder for its extension");
            }
            checkOutputName(item.output);
            if (!outputs.insert(fs::absolute(item.output).lexically_normal().string()).second) {
                throw UsageError("'" + item.output + "' is also an earlier INPUT's output");
            }
            item.src = readImage(item.input);
            checkEncodable(item.output, item.src.type(), "its output");
        } catch (const std::exception& e) {
            item.error = oneLine(e);
        }
        return true;
    };
    auto work = [&](Item& item) {
        if (!item.error.empty()) return;
        try {
            auto t0 = std::chrono::steady_clock::now();
            auto& by_type = plans[{item.src.cols, item.src.rows}];
            auto plan = by_type.find(item.src.type());
            if (plan == by_type.end()) {
                plan =
                    by_type
                        .emplace(item.src.type(), makePlan(o, M, item.src.size(), item.src.type()))
                        .first;
            }
            plan->second.apply(item.src, item.dst);
            warp_ms +=
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count();
        } catch (const std::exception& e) {
            item.error = oneLine(e);
        }
        item.src.release();
    };
    auto write = [&](Item& item) {
        if (item.error.empty()) {
            try {
                AtomicWriter writer;
                writer.add(item.output, item.dst);
                writer.commit();
                ++written;
            } catch (const std::exception& e) {
                item.error = oneLine(e);
            }
        }
        if (!item.error.empty()) progress.message("ewa-warp: " + item.input + ": " + item.error);
        progress.step();
    };
    runPipeline<Item>(read, work, write);
    progress.finish();
    const size_t failed = o.inputs.size() - written;
    if (o.time && written > 0) {
        std::printf("warp %.1f ms per image (plans and kernels included)\n", warp_ms / written);
    }
    if (!o.quiet) {
        std::printf("wrote %zu of %zu files into %s%s\n", written, o.inputs.size(),
                    o.out_dir.c_str(), failed ? cv::format(" (%zu failed)", failed).c_str() : "");
    }
    return failed ? 2 : 0;
}

}  // namespace ewa_cli
