// Program binaries kept on disk between processes, so a process builds each kernel program
// from its binary (a load) instead of from source (PoCL preprocesses and hashes every source
// it is given, ~50-100 ms a program, even when its own cache then has the result).
#pragma once

#include <string>

#include "runtime/cl_runtime.hpp"

namespace ewa {
namespace detail {

// The folder: EWA_KERNEL_CACHE when set (empty: no cache), else $XDG_CACHE_HOME/ewa, else
// $HOME/.cache/ewa.
std::string binaryCacheDir();

// The program of (source, options) for device: from the cache when it holds a binary that
// builds, else from source, its binary then stored (best effort: a cache that cannot be
// written is skipped). Throws cv::Exception with the build log when the source does not build.
cl::Program buildCachedProgram(const cl::Context& context, const cl::Device& device,
                               const char* source, const std::string& options);

}  // namespace detail
}  // namespace ewa
