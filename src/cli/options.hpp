// Command-line options of ewa-warp.
#pragma once

#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "ewa/params.hpp"

namespace ewa_cli {

// A usage or input error: printed as one line, exit code 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct Options {
    bool help = false, version = false, demo = false, time = false, quiet = false;
    std::string demo_dir = ".";
    std::string input, output;
    bool have_matrix = false;
    cv::Matx33d matrix;
    cv::Size size;  // empty: input's size
    int border = cv::BORDER_CONSTANT;
    cv::Scalar border_value;
    ewa::Params params;
};

// Parses argv; throws UsageError naming the bad argument.
Options parseOptions(const std::vector<std::string>& args);

// Strict number parsing: the whole string, finite.
double parseNumber(const std::string& text, const std::string& what);

// Comma-separated finite numbers.
std::vector<double> parseList(const std::string& text, const std::string& what);

extern const char* const kUsage;

}  // namespace ewa_cli
