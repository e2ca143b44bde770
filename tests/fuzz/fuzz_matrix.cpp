// libFuzzer target: the --matrix parser (and --size, --border-value, which share its number
// parsing), through the CLI's parseOptions. Accepted or UsageError; nothing else.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "options.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    static const char* const kOptions[] = {"--matrix", "--size", "--border-value"};
    const std::string option = kOptions[data[0] % 3];
    const std::string value(reinterpret_cast<const char*>(data + 1), size - 1);
    try {
        ewa_cli::Options o = ewa_cli::parseOptions(
            {"in.png", "out.png", option, value, option == "--matrix" ? "--size" : "--matrix",
             option == "--matrix" ? "8x8" : "1,0,0,0,1,0,0,0,1"});
        for (double h : o.matrix.val) {
            if (!std::isfinite(h)) __builtin_trap();  // accepted numbers are finite
        }
        if (o.size.width < 0 || o.size.height < 0) __builtin_trap();
    } catch (const ewa_cli::UsageError&) {
    }
    return 0;
}
