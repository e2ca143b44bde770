// Finding and opening the tool's modules (modules.hpp).
#include "modules.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <filesystem>
#include <vector>

namespace ewa_cli {

namespace fs = std::filesystem;

void* openModule(const char* file, std::string* error) {
    char exe[PATH_MAX];
    ssize_t n = ::readlink("/proc/self/exe", exe, sizeof(exe) - 1);
    fs::path dir =
        n > 0 ? fs::path(std::string(exe, static_cast<size_t>(n))).parent_path() : fs::path(".");
    std::vector<fs::path> candidates = {dir / file, dir / EWA_MODULES_FROM_BIN / file};
    // A program of the build tree (a test, a fuzz target) in a folder of its own; an
    // installed program never looks there.
    const std::string build = EWA_MODULES_BUILD_DIR;
    if (dir.string().compare(0, build.size(), build) == 0) candidates.push_back(build + "/" + file);
    error->clear();
    for (const fs::path& p : candidates) {
        if (void* handle = ::dlopen(p.c_str(), RTLD_LAZY | RTLD_LOCAL)) return handle;
        const char* why = ::dlerror();
        std::error_code ec;
        if (error->empty() && fs::exists(p, ec)) *error = why ? why : "dlopen failed";
    }
    if (error->empty()) *error = "missing";
    return nullptr;
}

std::string moduleProblem(const char* support, const char* file, const std::string& error) {
    return std::string(support) + " (" + file + ", installed beside ewa-warp) is " +
           (error == "missing" ? error : "broken: " + error);
}

}  // namespace ewa_cli
