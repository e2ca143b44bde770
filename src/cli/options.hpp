// Command-line options of ewa-warp.
#pragma once

#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "ewa/homography.hpp"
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
    // --out-dir DIR: every file argument is an INPUT, each written to DIR under its own name
    // (with --format EXT's extension, if given).
    std::string out_dir, format;
    std::vector<std::string> inputs;
    bool have_matrix = false;
    cv::Matx33d matrix;
    // Correspondences (source -> destination), in OpenCV coordinates once parsed.
    std::vector<cv::Point2d> points_src, points_dst;
    bool have_points = false;
    bool imagemagick_coords = false;  // --coords imagemagick: centres at +0.5
    ewa::HomographyOptions estimate;
    cv::Size size;  // empty: input's size
    bool fit = false;
    bool forward = false;  // --mode forward
    std::string device;
    std::string compare;
    std::string coverage;  // --coverage FILE (forward mode)
    int border = cv::BORDER_CONSTANT;
    cv::Scalar border_value;
    ewa::Params params;
    bool alpha_given = false;
    long long max_input_pixels = 1LL << 27;  // --max-input-pixels (image_io.hpp)
    double codec_timeout = 300;  // --codec-timeout: seconds per image decode or encode, 0: none
    std::string splat_option;    // --min-coverage or --max-footprint, given (forward mode only)  //
                                 // --alpha; otherwise premultiplied for 4-channel input (backward)
};

// Largest --points-file accepted, in bytes.
constexpr long long kMaxPointsFileBytes = 64LL << 20;

// Parses argv; throws UsageError naming the bad argument.
Options parseOptions(const std::vector<std::string>& args);

// Strict number parsing: the whole string, a decimal number ([+-]d[.d][e[+-]d]) within a
// double's range.
double parseNumber(const std::string& text, const std::string& what);

// Pairs "u,v x,y u,v x,y ..." (whitespace between points) or, from a file, one pair per
// line as "u v x y" or "u,v x,y", with # comments. Appends to src and dst.
void parsePairs(const std::string& text, const std::string& what, bool one_per_line,
                std::vector<cv::Point2d>& src, std::vector<cv::Point2d>& dst);

// Comma-separated finite numbers.
std::vector<double> parseList(const std::string& text, const std::string& what);

extern const char* const kUsage;

}  // namespace ewa_cli
