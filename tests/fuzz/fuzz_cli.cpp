// libFuzzer target: ewa-warp's whole command line (ewa_cli::runTool), run in a sandbox folder
// holding a few small input files (8-bit colour, RGBA, 16-bit grey, float, a point file, half
// a JPEG). The input is the argument list, one argument per line. Every run must end with
// exit status 0 or 2, leave no temporary file behind and, when it fails, write nothing (a
// batch, --out-dir, writes the files that did not fail: there, only the first two hold); a
// crash, a hang, a leak, an escaping exception or another status is a finding.
//
// Kept out, so that one input costs milliseconds: paths outside the sandbox ('/' becomes
// '_'), --device (it sets the process's device for good), --demo (a 1280x720 scene),
// --fit and outputs over 128x128 pixels, the exact filter and the reference (unbounded or
// slow near a horizon), and the costly settings the usage text prices (cutoff over 4,
// max-anisotropy over 16, max-footprint over 256). Their limits have tests of their own.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <vector>

#include "image_io.hpp"
#include "options.hpp"
#include "tool.hpp"

namespace fs = std::filesystem;

namespace {

constexpr size_t kMaxArgs = 32;
constexpr int kMaxOutputPixels = 128 * 128;

// The sandbox's input files, name -> bytes, made once and restored before every run.
std::vector<std::pair<std::string, std::vector<uchar>>>& inputs() {
    static std::vector<std::pair<std::string, std::vector<uchar>>> files;
    return files;
}

void makeInputs() {
    auto encode = [](const std::string& name, const cv::Mat& img) {
        std::vector<uchar> bytes;
        cv::imencode(fs::path(name).extension().string(), img, bytes);
        inputs().emplace_back(name, bytes);
    };
    cv::Mat colour(24, 32, CV_8UC3), rgba(16, 16, CV_8UC4), grey16(10, 20, CV_16UC1),
        flt(12, 12, CV_32FC3);
    cv::randu(colour, 0, 256);
    cv::randu(rgba, 0, 256);
    cv::randu(grey16, 0, 65536);
    cv::randu(flt, -1.0, 2.0);
    encode("in.png", colour);
    encode("a.png", rgba);
    encode("g16.png", grey16);
    encode("f.exr", flt);
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", colour, jpeg);
    jpeg.resize(jpeg.size() / 2);
    inputs().emplace_back("half.jpg", jpeg);
    const std::string points = "0 0 1 2\n31 0 30 1\n31 23 29 22\n0 23 2 21\n";
    inputs().emplace_back("pts.txt", std::vector<uchar>(points.begin(), points.end()));
}

// Removes everything in the sandbox, then writes the inputs.
void resetSandbox() {
    for (const auto& e : fs::directory_iterator(".")) fs::remove_all(e.path());
    for (const auto& [name, bytes] : inputs()) {
        FILE* f = std::fopen(name.c_str(), "wb");
        if (!f) std::abort();
        std::fwrite(bytes.data(), 1, bytes.size(), f);
        std::fclose(f);
    }
}

std::set<std::string> sandboxFiles() {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(".")) names.insert(e.path().filename().string());
    return names;
}

// Whether a parsed command line is cheap enough to run (see the header).
bool cheap(const ewa_cli::Options& o) {
    if (o.demo || o.fit || !o.device.empty()) return false;
    if (ewa_cli::pixelCount(o.size) > kMaxOutputPixels) return false;
    const ewa::Params& p = o.params;
    return p.pyramid && p.backend == ewa::Backend::OpenCL && p.cutoff <= 4 &&
           p.max_anisotropy <= 16 && p.max_footprint <= 256;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    char dir[] = "/tmp/ewa_fuzz_cli_XXXXXX";
    if (!::mkdtemp(dir)) std::abort();
    fs::current_path(dir);
    makeInputs();
    std::freopen("/dev/null", "w", stdout);  // the tool's progress lines
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::vector<std::string> args(1);
    for (size_t i = 0; i < size; ++i) {
        char c = static_cast<char>(data[i]);
        if (c == '\n') {
            if (args.size() == kMaxArgs) return 0;
            args.emplace_back();
        } else {
            args.back() += c == '/' || c == '\0' ? '_' : c;
        }
    }
    if (args.size() == 1 && args[0].empty()) args.clear();
    bool batch = false;
    try {
        const ewa_cli::Options o = ewa_cli::parseOptions(args);
        if (!cheap(o)) return 0;
        batch = !o.out_dir.empty();
    } catch (const ewa_cli::UsageError&) {
        // Refused while parsing: runTool must say so and exit 2.
    }
    resetSandbox();
    const std::set<std::string> before = sandboxFiles();
    const int status = ewa_cli::runTool(args);
    if (status != 0 && status != 2) __builtin_trap();
    const std::set<std::string> after = sandboxFiles();
    const std::set<std::string> named(args.begin(), args.end());
    for (const std::string& name : after) {
        // A temporary left behind: the writer's ".ewa-XXXXXX.ext", not a file the user named.
        if (name.rfind(".ewa-", 0) == 0 && !named.count(name)) __builtin_trap();
    }
    if (status != 0 && !batch) {  // a failed run writes nothing and changes nothing
        if (after != before) __builtin_trap();
        for (const auto& [name, bytes] : inputs()) {
            std::vector<uchar> now(fs::file_size(name));
            FILE* f = std::fopen(name.c_str(), "rb");
            if (!f || std::fread(now.data(), 1, now.size(), f) != now.size()) __builtin_trap();
            std::fclose(f);
            if (now != bytes) __builtin_trap();
        }
    }
    return 0;
}
