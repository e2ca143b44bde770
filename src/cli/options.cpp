#include "options.hpp"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

namespace ewa_cli {

const char* const kUsage =
    "usage: ewa-warp (INPUT OUTPUT | INPUT... --out-dir DIR [--format EXT])\n"
    "                (--points \"u1,v1 x1,y1 u2,v2 x2,y2 ...\" | --points-file F |\n"
    "                 --matrix \"h00,h01,h02,h10,h11,h12,h20,h21,h22\")\n"
    "                [--size WxH | --fit] [--mode backward|forward] [--coverage FILE]\n"
    "                [--border MODE] [--border-value V[,V,V,V]]\n"
    "                [--filter gaussian|robidoux|lanczos] [--no-anti-ringing]\n"
    "                [--alpha independent|premultiplied] [--linear]\n"
    "                [--sigma-r S] [--sigma-h S] [--cutoff R] [--max-anisotropy A] [--no-pyramid]\n"
    "                [--min-coverage C] [--max-footprint PX]\n"
    "                [--estimator lsq|ransac|lmeds|rho|magsac] [--ransac-threshold PX]\n"
    "                [--coords opencv|imagemagick] [--device NAME] [--reference]\n"
    "                [--time] [--compare FILE] [--quiet] [--max-input-pixels N]\n"
    "                [--codec-timeout S]\n"
    "       ewa-warp --demo [DIR]\n"
    "       ewa-warp --help | --version\n"
    "\n"
    "Warps INPUT with an EWA filter (Gaussian by default) and writes OUTPUT atomically (a "
    "temporary file,\n"
    "then rename). The warp is a homography source -> destination: from point pairs (each\n"
    "maps a source point u,v to a destination point x,y; exactly 4 pairs are solved exactly,\n"
    "more go to the estimator), or given as a matrix.\n"
    "  --points-file F       one pair per line, \"u v x y\" or \"u,v x,y\"; # starts a comment\n"
    "  --coords MODE         opencv (default): integer coordinates are pixel centres;\n"
    "                        imagemagick: centres at +0.5, as -distort Perspective takes them\n"
    "  --estimator E         for more than 4 pairs: lsq, ransac (default), lmeds, rho, magsac\n"
    "  --ransac-threshold PX largest inlier reprojection error (default 3)\n"
    "  --size WxH            output size (default: the input's)\n"
    "  --fit                 size the output to the warped input's bounding box, shifted\n"
    "                        into view (refused above 32767 per side or 2^28 pixels)\n"
    "  --mode M              backward (default: EWA gather, one ellipse per output pixel);\n"
    "                        forward (EWA splat, one footprint per input pixel)\n"
    "  --coverage FILE       forward: also write the coverage (sum of the input's footprint\n"
    "                        weights: ~1 inside, ~0.5 on the edge), 16-bit PNG/TIFF 0..65535\n"
    "                        for 0..1, or float TIFF/EXR as it is\n"
    "  --border MODE         constant|replicate|reflect|reflect101|wrap|transparent\n"
    "                        (default constant)\n"
    "  --border-value V      border colour, 1 to 4 comma-separated values (default 0)\n"
    "  --filter F            backward: gaussian (default), robidoux (ImageMagick's EWA\n"
    "                        default, sharper) or lanczos (jinc-windowed jinc, sharpest);\n"
    "                        they cost 1.2-6x the gaussian's time on affine warps and\n"
    "                        5-8x near a horizon\n"
    "  --no-anti-ringing     robidoux/lanczos: let the negative lobes overshoot edges\n"
    "  --alpha MODE          4-channel input: premultiplied (default in backward mode:\n"
    "                        no dark fringes at transparent edges) or independent\n"
    "  --linear              backward, 8/16-bit: filter in linear light (sRGB decoded)\n"
    "  --sigma-r S           reconstruction sigma in source texels (default 0.55)\n"
    "  --sigma-h S           prefilter sigma in output pixels (default 0.4)\n"
    "  --cutoff R            Mahalanobis cut-off of the Gaussian (default 2, at most 8);\n"
    "                        cost grows as R^2 (8: ~9x the default's time)\n"
    "  --max-anisotropy A    largest ellipse axis ratio with the pyramid (default 9, at most\n"
    "                        64); cost grows with A (lanczos at 64: ~30x the default's time)\n"
    "  --no-pyramid          exact filter: cost grows without bound near a horizon; a warp\n"
    "                        that would visit more than 4e9 texels (10-20 s) is refused\n"
    "  --min-coverage C      forward: pixels covered less get the border value (default 0.5)\n"
    "  --max-footprint PX    forward: widest footprint; wider samples are skipped (default 128);\n"
    "                        cost grows as its square (2^30 vector steps at most)\n"
    "  --max-input-pixels N  largest input decoded, in pixels, checked from the file's header\n"
    "                        before decoding (default 134217728 = 2^27)\n"
    "  --codec-timeout S     longest an image's, or a video frame's, decoding or encoding may\n"
    "                        take, in seconds: a file that takes longer fails, and a batch\n"
    "                        goes on (default 300; 0: no limit)\n"
    "  --device NAME         OpenCL device: a name substring or an index (as EWA_DEVICE)\n"
    "  --reference           run the C++ double-precision reference instead of OpenCL\n"
    "  --compare FILE        also write ewa | cv::warpPerspective (bilinear) side by side\n"
    "  --out-dir DIR         warp every INPUT with the same warp, in one process, into the\n"
    "                        existing folder DIR under its own name; a file that fails is\n"
    "                        reported on its own line and the others go on (exit status 2\n"
    "                        if any failed). Progress on stderr (a bar on a terminal, else a\n"
    "                        line every few seconds; none with --quiet)\n"
    "  --format EXT          with --out-dir: write EXT files (png, jpg, tif, ...) instead of\n"
    "                        each input's own format\n"
    "  --time                print the time of each stage\n"
    "  --quiet               print nothing but errors (no progress: batches, videos and\n"
    "                        outputs of 4 Mpx or more show it on stderr otherwise)\n"
    "  --demo [DIR]          render the built-in ground-plane scene with ewa and with\n"
    "                        cv::warpPerspective (bilinear) into DIR (default .)\n"
    "Exit status: 0 on success, 2 on any error (nothing is written then; with --out-dir,\n"
    "nothing for the files that failed).\n";

double parseNumber(const std::string& text, const std::string& what) {
    // Decimal only, the whole string: [+-] digits [. digits] [e [+-] digits]. strtod alone
    // would also take leading spaces, hexadecimal (0x10, 0x1p-1), inf and nan.
    size_t k = 0;
    auto digits = [&] {
        size_t start = k;
        while (k < text.size() && std::isdigit(static_cast<unsigned char>(text[k]))) ++k;
        return k - start;
    };
    if (k < text.size() && (text[k] == '+' || text[k] == '-')) ++k;
    size_t mantissa = digits();
    if (k < text.size() && text[k] == '.') {
        ++k;
        mantissa += digits();
    }
    bool syntax = mantissa > 0;
    if (syntax && k < text.size() && (text[k] == 'e' || text[k] == 'E')) {
        ++k;
        if (k < text.size() && (text[k] == '+' || text[k] == '-')) ++k;
        syntax = digits() > 0;
    }
    if (!syntax || k != text.size()) {
        throw UsageError(what + ": '" + text + "' is not a decimal number");
    }
    errno = 0;
    double v = std::strtod(text.c_str(), nullptr);
    if (errno == ERANGE && std::abs(v) < 1) {
        throw UsageError(what + ": '" + text + "' is too close to zero for a double (below " +
                         "2.2e-308)");
    }
    if (errno == ERANGE || !std::isfinite(v)) {
        throw UsageError(what + ": '" + text + "' is beyond a double's range (1.8e308)");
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

void parsePairs(const std::string& text, const std::string& what, bool one_per_line,
                std::vector<cv::Point2d>& src, std::vector<cv::Point2d>& dst) {
    std::istringstream lines(text);
    std::string line;
    int line_no = 0;
    std::vector<double> pending;  // numbers of the pair being read
    auto flush = [&](const std::string& where) {
        if (pending.empty()) return;
        if (pending.size() != 4) {
            throw UsageError(what + where + ": a pair needs 4 numbers (u,v x,y), got " +
                             std::to_string(pending.size()));
        }
        src.emplace_back(pending[0], pending[1]);
        dst.emplace_back(pending[2], pending[3]);
        pending.clear();
    };
    while (std::getline(lines, line)) {
        ++line_no;
        std::string where = one_per_line ? " line " + std::to_string(line_no) : "";
        line = line.substr(0, line.find('#'));
        for (char& c : line) {
            if (c == ',' || c == '\t' || c == '\r') c = ' ';
        }
        std::istringstream tokens(line);
        std::string token;
        while (tokens >> token) {
            pending.push_back(parseNumber(token, what + where));
            // On the command line points are whitespace-separated "u,v x,y" pairs.
            if (!one_per_line && pending.size() == 4) flush(where);
        }
        if (one_per_line) flush(where);
    }
    flush("");
}

namespace {

// The value called `name` among `choices`; otherwise UsageError
// "OPTION: unknown NOUN 'name' (choice, choice, ...)", listing them in the given order.
template <typename T>
T choose(const std::vector<std::pair<const char*, T>>& choices, const std::string& name,
         const std::string& option, const std::string& noun) {
    std::string listed;
    for (const auto& c : choices) {
        if (name == c.first) return c.second;
        listed += (listed.empty() ? "" : ", ") + std::string(c.first);
    }
    throw UsageError(option + ": unknown " + noun + " '" + name + "' (" + listed + ")");
}

ewa::Estimator parseEstimator(const std::string& name) {
    return choose<ewa::Estimator>({{"lsq", ewa::Estimator::LeastSquares},
                                   {"ransac", ewa::Estimator::Ransac},
                                   {"lmeds", ewa::Estimator::Lmeds},
                                   {"rho", ewa::Estimator::Rho},
                                   {"magsac", ewa::Estimator::Magsac}},
                                  name, "--estimator", "estimator");
}

// A point file's text: a regular file of at most kMaxPointsFileBytes, its UTF-8 byte-order
// mark dropped.
std::string readPointsFile(const std::string& path) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) {
        throw UsageError("--points-file: cannot read '" + path + "': " + std::strerror(errno));
    }
    if (S_ISDIR(st.st_mode)) {
        throw UsageError("--points-file: '" + path + "' is a directory, not a file");
    }
    if (!S_ISREG(st.st_mode)) {
        throw UsageError("--points-file: '" + path +
                         "' is not a regular file (a device, pipe or socket may never end)");
    }
    if (st.st_size > kMaxPointsFileBytes) {
        throw UsageError(
            cv::format("--points-file: '%s' is %lld bytes, above the limit of %lld "
                       "(about a million pairs)",
                       path.c_str(), static_cast<long long>(st.st_size),
                       static_cast<long long>(kMaxPointsFileBytes)));
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) throw UsageError("--points-file: cannot read '" + path + "'");
    std::string text(static_cast<size_t>(st.st_size), '\0');
    in.read(&text[0], st.st_size);
    text.resize(static_cast<size_t>(in.gcount()));  // a file that shrank meanwhile
    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
    return text;
}

int parseBorder(const std::string& name) {
    return choose<int>({{"constant", cv::BORDER_CONSTANT},
                        {"replicate", cv::BORDER_REPLICATE},
                        {"reflect", cv::BORDER_REFLECT},
                        {"reflect101", cv::BORDER_REFLECT_101},
                        {"wrap", cv::BORDER_WRAP},
                        {"transparent", cv::BORDER_TRANSPARENT}},
                       name, "--border", "mode");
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
            if (o.have_matrix) throw UsageError("--matrix given twice");
            std::vector<double> h = parseList(value(), "--matrix");
            if (h.size() != 9) {
                throw UsageError("--matrix: expected 9 comma-separated numbers, got " +
                                 std::to_string(h.size()));
            }
            o.matrix = cv::Matx33d(h.data());
            o.have_matrix = true;
        } else if (a == "--points" || a == "--points-file") {
            if (o.have_points) {
                throw UsageError(a + ": point pairs given twice (one --points or --points-file)");
            }
            if (a == "--points") {
                parsePairs(value(), "--points", false, o.points_src, o.points_dst);
            } else {
                parsePairs(readPointsFile(value()), "--points-file", true, o.points_src,
                           o.points_dst);
            }
            o.have_points = true;
        } else if (a == "--coords") {
            o.imagemagick_coords = choose<bool>({{"opencv", false}, {"imagemagick", true}}, value(),
                                                "--coords", "convention");
        } else if (a == "--estimator") {
            o.estimate.estimator = parseEstimator(value());
        } else if (a == "--ransac-threshold") {
            o.estimate.ransac_threshold = parseNumber(value(), "--ransac-threshold");
            if (o.estimate.ransac_threshold <= 0) {
                throw UsageError("--ransac-threshold: must be > 0");
            }
        } else if (a == "--fit") {
            o.fit = true;
        } else if (a == "--mode") {
            o.forward =
                choose<bool>({{"backward", false}, {"forward", true}}, value(), "--mode", "mode");
        } else if (a == "--coverage") {
            o.coverage = value();
        } else if (a == "--min-coverage") {
            o.params.min_coverage = parseNumber(value(), "--min-coverage");
            o.splat_option = a;
        } else if (a == "--max-footprint") {
            o.params.max_footprint = parseNumber(value(), "--max-footprint");
            o.splat_option = a;
        } else if (a == "--max-input-pixels") {
            double n = parseNumber(value(), "--max-input-pixels");
            if (!(n >= 1 && n <= 9.2e18 && n == std::floor(n))) {
                throw UsageError("--max-input-pixels: must be a whole number >= 1");
            }
            o.max_input_pixels = static_cast<long long>(n);
        } else if (a == "--codec-timeout") {
            o.codec_timeout = parseNumber(value(), "--codec-timeout");
            if (!(o.codec_timeout >= 0)) throw UsageError("--codec-timeout: must be >= 0");
        } else if (a == "--device") {
            o.device = value();
        } else if (a == "--compare") {
            o.compare = value();
        } else if (a == "--out-dir") {
            o.out_dir = value();
            if (o.out_dir.empty()) throw UsageError("--out-dir: empty folder name");
        } else if (a == "--format") {
            o.format = value();
            if (!o.format.empty() && o.format[0] == '.') o.format.erase(0, 1);
            if (o.format.empty() || o.format.find('/') != std::string::npos) {
                throw UsageError("--format: expected an extension such as png, jpg or tif");
            }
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
        } else if (a == "--filter") {
            o.params.filter = choose<ewa::Filter>({{"gaussian", ewa::Filter::Gaussian},
                                                   {"robidoux", ewa::Filter::Robidoux},
                                                   {"lanczos", ewa::Filter::Lanczos}},
                                                  value(), "--filter", "filter");
        } else if (a == "--no-anti-ringing") {
            o.params.anti_ringing = false;
        } else if (a == "--alpha") {
            o.params.alpha = choose<ewa::Alpha>({{"independent", ewa::Alpha::Independent},
                                                 {"premultiplied", ewa::Alpha::Premultiplied}},
                                                value(), "--alpha", "alpha mode");
            o.alpha_given = true;
        } else if (a == "--linear") {
            o.params.linear_light = true;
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
    if (!o.out_dir.empty()) {
        if (positional.empty()) throw UsageError("--out-dir: no INPUT given");
        if (!o.compare.empty() || !o.coverage.empty()) {
            throw UsageError("--compare and --coverage take one INPUT and OUTPUT, not --out-dir");
        }
        o.inputs = positional;
    } else if (!o.format.empty()) {
        throw UsageError("--format: only with --out-dir (OUTPUT's extension picks its format)");
    } else if (positional.size() != 2) {
        throw UsageError("expected INPUT and OUTPUT, got " + std::to_string(positional.size()) +
                         " file arguments (see --help)");
    } else {
        o.input = positional[0];
        o.output = positional[1];
    }
    if (o.have_matrix == o.have_points) {
        throw UsageError(o.have_matrix ? "give --matrix or point pairs, not both"
                                       : "no warp given: pass --points, --points-file or "
                                         "--matrix (see --help)");
    }
    if (o.fit && !o.size.empty()) throw UsageError("give --size or --fit, not both");
    if (!o.coverage.empty() && !o.forward) {
        throw UsageError("--coverage: only --mode forward has a coverage to write");
    }
    if (!o.splat_option.empty() && !o.forward) {
        throw UsageError(o.splat_option + ": a setting of the forward splat; add --mode forward");
    }
    if (o.imagemagick_coords) {
        // ImageMagick puts pixel centres at +0.5; OpenCV (and ewa) at integers.
        for (auto& p : o.points_src) p -= cv::Point2d(0.5, 0.5);
        for (auto& p : o.points_dst) p -= cv::Point2d(0.5, 0.5);
        cv::Matx33d to_cv(1, 0, -0.5, 0, 1, -0.5, 0, 0, 1), to_im(1, 0, 0.5, 0, 1, 0.5, 0, 0, 1);
        o.matrix = to_cv * o.matrix * to_im;
    }
    return o;
}

}  // namespace ewa_cli
