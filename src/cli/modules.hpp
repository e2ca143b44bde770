// The tool's modules: shared objects it loads with dlopen (RTLD_LOCAL) only when a run needs
// them, so their libraries cost nothing to a run that does not and stay out of the global
// symbol scope that every later lookup searches first (docs/design.md, section 6).
#pragma once

#include <string>

namespace ewa_cli {

// Opens the module `file` (e.g. "libewa_videoio.so") from beside the executable (the build
// tree), where the install put it, or, for a program elsewhere in the build tree (a test), the
// build folder. Lazy binding: its libraries' functions are resolved at their first call, and
// most are never called. Returns its handle, or nullptr with *error saying why ("missing", or
// dlopen's message for a module that exists but does not load).
void* openModule(const char* file, std::string* error);

// What the tool says of a module that did not open, or lacks an entry point (error as
// openModule sets it): "<support> (<file>, installed beside ewa-warp) is missing", or
// "... is broken: <error>".
std::string moduleProblem(const char* support, const char* file, const std::string& error);

}  // namespace ewa_cli
