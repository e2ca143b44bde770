// ewa-warp as a function: the executable's main calls it, and so does the command-line fuzz
// target (tests/fuzz/fuzz_cli.cpp).
#pragma once

#include <string>
#include <vector>

namespace ewa_cli {

// Runs ewa-warp with these arguments (argv without the program name): the work, the lines on
// stdout, one message on stderr for any error. Returns the exit status (0 success, 2 error).
int runTool(const std::vector<std::string>& args);

}  // namespace ewa_cli
