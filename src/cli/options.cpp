#include "options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>

namespace ewa_cli {

const char* const kUsage =
    "usage: ewa-warp INPUT OUTPUT --matrix \"h00,h01,h02,h10,h11,h12,h20,h21,h22\"\n"
    "                [--size WxH] [--border MODE] [--border-value V[,V,V,V]]\n"
    "                [--sigma-r S] [--sigma-h S] [--cutoff R] [--max-anisotropy A]\n"
    "                [--no-pyramid] [--reference] [--time] [--quiet]\n"
    "       ewa-warp --demo [DIR]\n"
    "       ewa-warp --help | --version\n"
    "\n"
    "Warps INPUT by the homography (source -> destination, OpenCV's convention: pixel\n"
    "centres at integers) with the EWA Gaussian filter and writes OUTPUT atomically.\n"
    "  --size WxH          output size (default: the input's)\n"
    "  --border MODE       constant|replicate|reflect|reflect101|wrap|transparent\n"
    "                      (default constant)\n"
    "  --border-value V    border colour, 1 to 4 comma-separated values (default 0)\n"
    "  --sigma-r S         reconstruction sigma in source texels (default 0.55)\n"
    "  --sigma-h S         prefilter sigma in output pixels (default 0.4)\n"
    "  --cutoff R          Mahalanobis cut-off of the Gaussian (default 2)\n"
    "  --max-anisotropy A  largest ellipse axis ratio with the pyramid (default 8)\n"
    "  --no-pyramid        exact filter: cost grows without bound near a horizon\n"
    "  --reference         run the C++ double-precision reference instead of OpenCL\n"
    "  --time              print the time of each stage\n"
    "  --demo [DIR]        render the built-in ground-plane scene with ewa and with\n"
    "                      cv::warpPerspective (bilinear) into DIR (default .)\n"
    "Exit status: 0 on success, 2 on any error (nothing is written then).\n";

double parseNumber(const std::string& text, const std::string& what) {
    const char* begin = text.c_str();
    char* end = nullptr;
    errno = 0;
    double v = std::strtod(begin, &end);
    if (text.empty() || end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
        throw UsageError(what + ": '" + text + "' is not a finite number");
    }
    return v;
}

std::vector<double> parseList(const std::string& text, const std::string& what) {
    std::vector<double> out;
    size_t start = 0;
    for (;;) {
        size_t comma = text.find(',', start);
        out.push_back(parseNumber(text.substr(start, comma - start), what));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

namespace {

int parseBorder(const std::string& name) {
    static const std::map<std::string, int> modes = {
        {"constant", cv::BORDER_CONSTANT}, {"replicate", cv::BORDER_REPLICATE},
        {"reflect", cv::BORDER_REFLECT},   {"reflect101", cv::BORDER_REFLECT_101},
        {"wrap", cv::BORDER_WRAP},         {"transparent", cv::BORDER_TRANSPARENT}};
    auto it = modes.find(name);
    if (it == modes.end()) {
        throw UsageError("--border: unknown mode '" + name +
                         "' (constant, replicate, reflect, reflect101, wrap, transparent)");
    }
    return it->second;
}

cv::Size parseSize(const std::string& text) {
    size_t x = text.find('x');
    if (x == std::string::npos) throw UsageError("--size: '" + text + "' is not WxH");
    double w = parseNumber(text.substr(0, x), "--size width");
    double h = parseNumber(text.substr(x + 1), "--size height");
    if (w < 1 || h < 1 || w != std::floor(w) || h != std::floor(h) || w > 1e9 || h > 1e9) {
        throw UsageError("--size: '" + text + "' must be two positive integers WxH");
    }
    return cv::Size(static_cast<int>(w), static_cast<int>(h));
}

}  // namespace

Options parseOptions(const std::vector<std::string>& args) {
    Options o;
    std::vector<std::string> positional;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto value = [&]() -> const std::string& {
            if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
            return args[++i];
        };
        if (a == "--help" || a == "-h") {
            o.help = true;
        } else if (a == "--version") {
            o.version = true;
        } else if (a == "--demo") {
            o.demo = true;
            if (i + 1 < args.size() && args[i + 1].rfind("--", 0) != 0) o.demo_dir = args[++i];
        } else if (a == "--matrix") {
            std::vector<double> h = parseList(value(), "--matrix");
            if (h.size() != 9) {
                throw UsageError("--matrix: expected 9 comma-separated numbers, got " +
                                 std::to_string(h.size()));
            }
            o.matrix = cv::Matx33d(h.data());
            o.have_matrix = true;
        } else if (a == "--size") {
            o.size = parseSize(value());
        } else if (a == "--border") {
            o.border = parseBorder(value());
        } else if (a == "--border-value") {
            std::vector<double> v = parseList(value(), "--border-value");
            if (v.size() > 4) throw UsageError("--border-value: at most 4 values");
            for (size_t c = 0; c < v.size(); ++c) o.border_value[c] = v[c];
            if (v.size() == 1) o.border_value = cv::Scalar::all(v[0]);
        } else if (a == "--sigma-r") {
            o.params.sigma_r = parseNumber(value(), "--sigma-r");
        } else if (a == "--sigma-h") {
            o.params.sigma_h = parseNumber(value(), "--sigma-h");
        } else if (a == "--cutoff") {
            o.params.cutoff = parseNumber(value(), "--cutoff");
        } else if (a == "--max-anisotropy") {
            o.params.max_anisotropy = parseNumber(value(), "--max-anisotropy");
        } else if (a == "--no-pyramid") {
            o.params.pyramid = false;
        } else if (a == "--reference") {
            o.params.backend = ewa::Backend::Reference;
        } else if (a == "--time") {
            o.time = true;
        } else if (a == "--quiet") {
            o.quiet = true;
        } else if (a.size() > 1 && a[0] == '-') {
            throw UsageError("unknown option '" + a + "' (see --help)");
        } else {
            positional.push_back(a);
        }
    }
    if (o.help || o.version) return o;
    if (o.demo) {
        if (!positional.empty()) throw UsageError("--demo takes no INPUT/OUTPUT");
        return o;
    }
    if (positional.size() != 2) {
        throw UsageError("expected INPUT and OUTPUT, got " + std::to_string(positional.size()) +
                         " file arguments (see --help)");
    }
    o.input = positional[0];
    o.output = positional[1];
    if (!o.have_matrix) throw UsageError("no warp given: pass --matrix (see --help)");
    return o;
}

}  // namespace ewa_cli
