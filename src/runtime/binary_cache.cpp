// On-disk program binaries (binary_cache.hpp).
#include "runtime/binary_cache.hpp"

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <vector>

#include "ewa/ewa.hpp"

namespace ewa {
namespace detail {

namespace {

namespace fs = std::filesystem;

// Two 64-bit FNV-1a hashes (different offsets) of everything a binary depends on: 128 bits,
// so two inputs never share a file in practice.
std::string keyOf(const cl::Device& device, const char* source, const std::string& options) {
    const std::string text = std::string(source) + '\0' + options + '\0' +
                             device.getInfo<CL_DEVICE_NAME>() + '\0' +
                             device.getInfo<CL_DRIVER_VERSION>() + '\0' +
                             device.getInfo<CL_DEVICE_VERSION>() + '\0' + kVersion;
    uint64_t a = 14695981039346656037ULL, b = 1099511628211ULL * 31;
    for (unsigned char c : text) {
        a = (a ^ c) * 1099511628211ULL;
        b = (b ^ c) * 1099511628211ULL + 0x9e3779b97f4a7c15ULL;
    }
    return cv::format("%016llx%016llx", static_cast<unsigned long long>(a),
                      static_cast<unsigned long long>(b));
}

std::vector<unsigned char> readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return {};
    return std::vector<unsigned char>(std::istreambuf_iterator<char>(in),
                                      std::istreambuf_iterator<char>());
}

// Written to a temporary file and renamed, so a concurrent reader never sees half a binary.
void writeFile(const fs::path& path, const std::vector<unsigned char>& data) {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    if (ec) return;
    const fs::path tmp = path.string() + ".tmp" + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::binary);
        if (!out) return;
        out.write(reinterpret_cast<const char*>(data.data()),
                  static_cast<std::streamsize>(data.size()));
        if (!out) {
            out.close();
            fs::remove(tmp, ec);
            return;
        }
    }
    fs::rename(tmp, path, ec);
    if (ec) fs::remove(tmp, ec);
}

// The program from a stored binary, or an empty one when there is none or it does not build.
cl::Program fromBinary(const cl::Context& context, const cl::Device& device, const fs::path& path,
                       const std::string& options) {
    std::vector<unsigned char> binary = readFile(path);
    if (binary.empty()) return cl::Program();
    try {
        cl::Program program(context, {device}, cl::Program::Binaries{binary});
        program.build({device}, options.c_str());
        return program;
    } catch (const cl::Error&) {
        std::error_code ec;
        fs::remove(path, ec);  // stale (another driver): rebuilt from source below
        return cl::Program();
    }
}

}  // namespace

std::string binaryCacheDir() {
    if (const char* env = std::getenv("EWA_KERNEL_CACHE")) return env;
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
        return std::string(xdg) + "/ewa";
    }
    if (const char* home = std::getenv("HOME"); home && *home) {
        return std::string(home) + "/.cache/ewa";
    }
    return "";
}

cl::Program buildCachedProgram(const cl::Context& context, const cl::Device& device,
                               const char* source, const std::string& options) {
    const std::string dir = binaryCacheDir();
    const fs::path path =
        dir.empty() ? fs::path() : fs::path(dir) / (keyOf(device, source, options) + ".bin");
    if (!dir.empty()) {
        cl::Program cached = fromBinary(context, device, path, options);
        if (cached()) return cached;
    }
    cl::Program program(context, std::string(source));
    try {
        program.build(std::vector<cl::Device>{device}, options.c_str());
    } catch (const cl::Error& e) {
        std::string log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device);
        CV_Error(cv::Error::OpenCLApiCallError,
                 cv::format("ewa: clBuildProgram failed: %s (%d)\noptions: %s\nbuild log:\n%s",
                            clErrorName(e.err()), e.err(), options.c_str(), log.c_str()));
    }
    if (!dir.empty()) {
        std::vector<std::vector<unsigned char>> binaries = program.getInfo<CL_PROGRAM_BINARIES>();
        if (binaries.size() == 1 && !binaries[0].empty()) writeFile(path, binaries[0]);
    }
    return program;
}

}  // namespace detail
}  // namespace ewa
