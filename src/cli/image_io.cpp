#include "image_io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>  // its constants only: the codecs are in the module

#include "codecs_helper.hpp"
#include "options.hpp"

namespace ewa_cli {

namespace fs = std::filesystem;

std::string lowerExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

namespace {

// OpenCV's imgcodecs: in the helper process when the run started one (codecs_helper.hpp),
// else libewa_imgcodecs.so opened in this one at the first image read or written.
const Codecs& codecs() {
    static const Codecs helper{helperRead, helperWrite, helperHaveWriter};
    if (codecsInHelper()) return helper;
    static Codecs c;
    static std::once_flag once;
    static std::string problem;
    std::call_once(once, [] { problem = openCodecs(&c); });
    if (!problem.empty()) throw UsageError(problem);
    return c;
}

// What a format keeps: its depths (CV_8U, CV_16U, CV_32F as bits 1, 2, 4) and channel
// counts (1, 3, 4 as bits 1, 2, 4).
struct FormatSpec {
    const char* extensions;  // space-separated, lower case
    const char* name;
    unsigned depths, channels;
};
constexpr unsigned k8 = 1, k16 = 2, k32F = 4, kGrey = 1, kColour = 2, kAlpha = 4;
const FormatSpec kFormats[] = {
    {".png", "PNG", k8 | k16, kGrey | kColour | kAlpha},
    {".tif .tiff", "TIFF", k8 | k16 | k32F, kGrey | kColour | kAlpha},
    {".exr", "OpenEXR", k32F, kGrey | kColour | kAlpha},
    {".pfm", "PFM", k32F, kGrey | kColour},
    {".hdr .pic", "Radiance HDR", k32F, kGrey | kColour},
    {".jpg .jpeg .jpe", "JPEG", k8, kGrey | kColour},
    {".bmp .dib", "BMP", k8, kGrey | kColour},
    {".webp", "WebP", k8, kColour | kAlpha},
    {".ppm", "PPM", k8 | k16, kColour},
    {".pgm", "PGM", k8 | k16, kGrey},
    {".pnm", "PNM", k8 | k16, kGrey | kColour},
    {".jp2", "JPEG 2000", k8 | k16, kGrey | kColour | kAlpha},
};

const FormatSpec* formatOf(const std::string& path) {
    const std::string ext = lowerExtension(path);
    for (const FormatSpec& f : kFormats) {
        std::string list = std::string(" ") + f.extensions + " ";
        if (!ext.empty() && list.find(" " + ext + " ") != std::string::npos) return &f;
    }
    return nullptr;
}

unsigned depthBit(int depth) { return depth == CV_8U ? k8 : depth == CV_16U ? k16 : k32F; }
unsigned channelBit(int cn) { return cn == 1 ? kGrey : cn == 3 ? kColour : kAlpha; }

// The formats that keep this depth and channel count, for the message.
std::string formatsFor(int type) {
    std::string names;
    for (const FormatSpec& f : kFormats) {
        if ((f.depths & depthBit(CV_MAT_DEPTH(type))) &&
            (f.channels & channelBit(CV_MAT_CN(type)))) {
            names += (names.empty() ? "" : ", ") +
                     std::string(f.extensions).substr(0, std::string(f.extensions).find(' '));
        }
    }
    return names;
}

const char* depthWords(int depth) {
    return depth == CV_8U ? "8-bit" : depth == CV_16U ? "16-bit" : "floating-point";
}

// A JPEG whose main scan has no end-of-image marker after it was cut short: libjpeg decodes
// it with a warning and grey rows. The marker FF D9 cannot occur inside entropy-coded data
// (FF is stuffed there), so it must follow the last start-of-scan FF DA.
bool truncatedJpeg(const std::string& path, const std::string& head, size_t size) {
    if (head.compare(0, 3, "\xFF\xD8\xFF") != 0) return false;
    // Backwards from the end, a chunk at a time (the marker is nearly always in the last
    // bytes): the last of FF D9 and FF DA decides. Chunks overlap by one byte, so a marker
    // across their boundary is seen.
    constexpr size_t kChunk = 1 << 16;
    std::ifstream in(path, std::ios::binary);
    std::string chunk;
    for (size_t end = size; end >= 2;) {
        const size_t begin = end > kChunk ? end - kChunk : 0;
        chunk.resize(end - begin);
        in.seekg(static_cast<std::streamoff>(begin));
        in.read(&chunk[0], static_cast<std::streamsize>(chunk.size()));
        for (size_t k = chunk.size() - 1; k-- > 0;) {
            if (static_cast<unsigned char>(chunk[k]) != 0xFF) continue;
            const unsigned char marker = static_cast<unsigned char>(chunk[k + 1]);
            if (marker == 0xD9) return false;
            if (marker == 0xDA) return true;
        }
        if (begin == 0) break;
        end = begin + 1;
    }
    return true;  // no end-of-image marker at all
}

// Big- or little-endian unsigned integers of n bytes at p.
uint64_t be(const unsigned char* p, int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v = v << 8 | p[i];
    return v;
}
uint64_t le(const unsigned char* p, int n) {
    uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = v << 8 | p[i];
    return v;
}

// The width and height a file's header declares, for PNG, JPEG, TIFF, BMP, WebP and the
// PNM family (PBM, PGM, PPM, PAM, PFM); false for any other (or a header it cannot read),
// which OpenCV's own limit of 2^30 pixels then guards. With type, also the type cv::imread
// (IMREAD_UNCHANGED) gives a PNG or a JPEG, as OpenCV's decoders choose it from the header;
// -1 for the other formats.
bool declaredSize(const std::string& data, uint64_t* w, uint64_t* h, int* type = nullptr) {
    const auto* d = reinterpret_cast<const unsigned char*>(data.data());
    const size_t n = data.size();
    if (type) *type = -1;
    if (n >= 24 && data.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) {
        *w = be(d + 16, 4);
        *h = be(d + 20, 4);
        if (type && n >= 26) {
            // Grey: 1 channel; grey with alpha, RGBA: 4; RGB and palette: 3, or 4 with a tRNS
            // chunk (which comes before the image data).
            const unsigned depth = d[24], colour = d[25];
            int cn = colour == 0 ? 1 : (colour == 4 || colour == 6) ? 4 : 3;
            for (size_t k = 8; cn == 3 && k + 8 <= n;) {
                if (data.compare(k + 4, 4, "IDAT") == 0) break;
                if (data.compare(k + 4, 4, "tRNS") == 0) cn = 4;
                k += 12 + be(d + k, 4);
            }
            *type = CV_MAKETYPE(depth == 16 ? CV_16U : CV_8U, cn);
        }
        return true;
    }
    if (n >= 4 && d[0] == 0xFF && d[1] == 0xD8) {
        size_t k = 2;
        while (k + 4 <= n) {
            if (d[k] != 0xFF) return false;
            unsigned marker = d[k + 1];
            if (marker == 0xFF) {  // fill byte
                ++k;
                continue;
            }
            if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD9)) {  // no length
                k += 2;
                continue;
            }
            size_t len = be(d + k + 2, 2);
            bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 &&
                       marker != 0xCC;
            if (sof && k + 9 <= n) {
                *h = be(d + k + 5, 2);
                *w = be(d + k + 7, 2);
                if (type && k + 10 <= n) *type = d[k + 9] == 1 ? CV_8UC1 : CV_8UC3;
                return true;
            }
            k += 2 + len;
        }
        return false;
    }
    const bool tiff_le = n >= 8 && data.compare(0, 4, "II*\0") == 0;
    const bool tiff_be = n >= 8 && data.compare(0, 4, std::string("MM\0*", 4)) == 0;
    if (tiff_le || tiff_be) {
        auto get = [&](size_t at, int bytes) {
            return tiff_le ? le(d + at, bytes) : be(d + at, bytes);
        };
        size_t ifd = get(4, 4);
        if (ifd + 2 > n) return false;
        size_t entries = get(ifd, 2);
        bool have_w = false, have_h = false;
        for (size_t e = 0; e < entries && ifd + 2 + 12 * (e + 1) <= n; ++e) {
            size_t at = ifd + 2 + 12 * e;
            unsigned tag = get(at, 2), type = get(at + 2, 2);
            uint64_t value = type == 3 ? get(at + 8, 2) : get(at + 8, 4);
            if (tag == 256) *w = value, have_w = true;
            if (tag == 257) *h = value, have_h = true;
        }
        return have_w && have_h;
    }
    if (n >= 26 && d[0] == 'B' && d[1] == 'M') {
        *w = static_cast<uint64_t>(std::llabs(static_cast<int32_t>(le(d + 18, 4))));
        *h = static_cast<uint64_t>(std::llabs(static_cast<int32_t>(le(d + 22, 4))));
        return true;
    }
    if (n >= 30 && data.compare(0, 4, "RIFF") == 0 && data.compare(8, 4, "WEBP") == 0) {
        if (data.compare(12, 4, "VP8X") == 0) {
            *w = le(d + 24, 3) + 1;
            *h = le(d + 27, 3) + 1;
        } else if (data.compare(12, 4, "VP8L") == 0) {
            uint64_t bits = le(d + 21, 4);
            *w = (bits & 0x3FFF) + 1;
            *h = (bits >> 14 & 0x3FFF) + 1;
        } else if (data.compare(12, 4, "VP8 ") == 0) {
            *w = le(d + 26, 2) & 0x3FFF;
            *h = le(d + 28, 2) & 0x3FFF;
        } else {
            return false;
        }
        return true;
    }
    if (n >= 3 && d[0] == 'P' && std::strchr("1234567fF", d[1]) && d[1] != '\0') {
        // Text header: magic, then width and height, with # comments.
        size_t k = 2;
        uint64_t v[2];
        for (int t = 0; t < 2; ++t) {
            while (k < n && (std::isspace(d[k]) || d[k] == '#')) {
                if (d[k] == '#') {
                    while (k < n && d[k] != '\n') ++k;
                } else {
                    ++k;
                }
            }
            if (d[1] == '7') {  // PAM: WIDTH w / HEIGHT h lines
                size_t wpos = data.find("WIDTH"), hpos = data.find("HEIGHT");
                if (wpos == std::string::npos || hpos == std::string::npos) return false;
                *w = std::strtoull(data.c_str() + wpos + 5, nullptr, 10);
                *h = std::strtoull(data.c_str() + hpos + 6, nullptr, 10);
                return true;
            }
            if (k >= n || !std::isdigit(d[k])) return false;
            v[t] = std::strtoull(data.c_str() + k, nullptr, 10);
            while (k < n && std::isdigit(d[k])) ++k;
        }
        *w = v[0];
        *h = v[1];
        return true;
    }
    return false;
}

// Bytes of a file read for its header: enough for every header declaredSize reads (a JPEG's
// frame header may follow large EXIF and ICC segments).
constexpr size_t kHeaderBytes = 1 << 20;

// Temporaries that a signal must remove, in storage a handler may read from any thread (PoCL's
// worker threads receive signals too). A name is published before its file is created, so no
// file exists that a handler would not remove.
constexpr int kMaxTemporaries = 8;
constexpr size_t kMaxTemporaryPath = 4096;  // with its terminating zero
char g_temporaries[kMaxTemporaries][kMaxTemporaryPath];
std::atomic<int> g_temporary_count{0};
static_assert(std::atomic<int>::is_always_lock_free, "a signal handler reads the count");

extern "C" void removeTemporariesAndDie(int sig) {
    const int n = g_temporary_count.load(std::memory_order_acquire);
    for (int i = 0; i < n; ++i) ::unlink(g_temporaries[i]);
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

// Publishes paths as the temporaries a signal removes (at most kMaxTemporaries are kept). The
// count is lowered before a slot changes and raised after, so a handler reads whole names.
void registerTemporaries(const std::vector<std::string>& paths) {
    const int current = g_temporary_count.load(std::memory_order_relaxed);
    const int n = static_cast<int>(std::min<size_t>(paths.size(), kMaxTemporaries));
    int same = 0;
    while (same < current && same < n && paths[same] == g_temporaries[same]) ++same;
    g_temporary_count.store(same, std::memory_order_release);
    for (int i = same; i < n; ++i) {
        const std::string& p = paths[i];  // reserve() keeps each under kMaxTemporaryPath
        std::memcpy(g_temporaries[i], p.c_str(), std::min(p.size() + 1, kMaxTemporaryPath));
    }
    g_temporary_count.store(n, std::memory_order_release);
}

}  // namespace

namespace {
long long g_pixel_budget = kDefaultMaxInputPixels;  // setInputPixelBudget
}  // namespace

void setInputPixelBudget(long long pixels) { g_pixel_budget = pixels; }

namespace {

// The first bytes of a regular file of file_size bytes, at most kHeaderBytes: where
// declaredSize finds its header.
std::string fileHead(const std::string& path, size_t file_size) {
    std::string head(std::min(file_size, kHeaderBytes), '\0');
    std::ifstream in(path, std::ios::binary);
    in.read(&head[0], static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<size_t>(in.gcount()));
    return head;
}

// Whether a header's w x h is above the input budget (a side beyond 2^31 always is).
bool aboveBudget(uint64_t w, uint64_t h) {
    return w > (1ULL << 31) || h > (1ULL << 31) || w * h > static_cast<uint64_t>(g_pixel_budget);
}

}  // namespace

std::mutex QuietStderr::mutex_;
int QuietStderr::count_ = 0, QuietStderr::saved_ = -1;

QuietStderr::QuietStderr() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (count_++ > 0) return;
    toolStderr();  // the copy of the real stderr exists before it is redirected
    saved_ = ::dup(2);
    int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
        ::dup2(null, 2);
        ::close(null);
    }
}

QuietStderr::~QuietStderr() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (--count_ > 0) return;
    if (saved_ >= 0) {
        ::dup2(saved_, 2);
        ::close(saved_);
        saved_ = -1;
    }
}

FILE* toolStderr() {
    static FILE* const stream = [] {
        const int fd = ::dup(2);
        FILE* f = fd >= 0 ? ::fdopen(fd, "w") : nullptr;
        if (!f) return stderr;
        std::setvbuf(f, nullptr, _IONBF, 0);
        return f;
    }();
    return stream;
}

bool haveImageWriter(const std::string& path) {
    // OpenCV chooses the encoder by the extension alone: asked once per extension (a batch's
    // writer would otherwise wait for the helper's decoding of the next file to ask).
    static std::mutex mutex;
    static std::map<std::string, bool> known;
    const std::string ext = lowerExtension(path);
    {
        std::lock_guard<std::mutex> lock(mutex);
        auto it = known.find(ext);
        if (it != known.end()) return it->second;
    }
    bool have = false;
    try {
        have = codecs().have_writer(path.c_str()) != 0;
    } catch (const CodecsCrashed& e) {
        throw UsageError("cannot write '" + path + "': " + e.what());
    }
    std::lock_guard<std::mutex> lock(mutex);
    known[ext] = have;
    return have;
}

cv::Mat readImage(const std::string& path) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) {
        throw UsageError("cannot read image '" + path + "': " + std::strerror(errno));
    }
    if (S_ISDIR(st.st_mode)) throw UsageError("cannot read image '" + path + "': a directory");
    if (!S_ISREG(st.st_mode)) {
        throw UsageError("cannot read image '" + path +
                         "': not a regular file (a device, pipe or socket)");
    }
    // The header's size against the budget, before anything is decoded.
    const std::string head = fileHead(path, static_cast<size_t>(st.st_size));
    uint64_t w = 0, h = 0;
    if (declaredSize(head, &w, &h) && aboveBudget(w, h)) {
        throw UsageError(
            cv::format("cannot read image '%s': its header declares %llux%llu "
                       "pixels, above the input budget of %lld (not decoded; "
                       "raise it with --max-input-pixels)",
                       path.c_str(), static_cast<unsigned long long>(w),
                       static_cast<unsigned long long>(h), g_pixel_budget));
    }
    // DICOM ("DICM" after a 128-byte preamble): OpenCV hands it to GDCM, which aborts the
    // process on a malformed file (an assertion) instead of reporting it.
    if (head.size() >= 132 && head.compare(128, 4, "DICM") == 0) {
        throw UsageError("cannot read image '" + path +
                         "': a DICOM file, which ewa-warp does not read (convert it first)");
    }
    if (truncatedJpeg(path, head, static_cast<size_t>(st.st_size))) {
        throw UsageError("cannot read image '" + path +
                         "': the JPEG is truncated (no end-of-image marker after its data)");
    }
    const Codecs& c = codecs();
    cv::Mat src;
    {
        QuietStderr quiet;  // the decoders' own warnings: our message replaces them
        try {
            c.read(path.c_str(), &src);
        } catch (const CodecsCrashed& e) {
            throw UsageError("cannot read image '" + path + "': " + e.what());
        }
    }
    if (src.empty()) {
        throw UsageError("cannot read image '" + path + "': not an image OpenCV can decode");
    }
    return src;
}

bool declaredImage(const std::string& path, cv::Size* size, int* type) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;  // a FIFO blocks
    uint64_t w = 0, h = 0;
    if (!declaredSize(fileHead(path, static_cast<size_t>(st.st_size)), &w, &h, type) || *type < 0 ||
        w == 0 || h == 0 || w > (1u << 30) || h > (1u << 30) || aboveBudget(w, h)) {
        return false;
    }
    *size = cv::Size(static_cast<int>(w), static_cast<int>(h));
    return true;
}

void checkEncodable(const std::string& path, int type, const std::string& what) {
    const FormatSpec* f = formatOf(path);
    if (!f) return;  // a format this table does not describe: OpenCV decides
    const int depth = CV_MAT_DEPTH(type), cn = CV_MAT_CN(type);
    if (!(f->depths & depthBit(depth))) {
        throw UsageError(what + " '" + path + "': " + f->name + " cannot hold " +
                         depthWords(depth) + " images; write " + formatsFor(type) +
                         " (or convert the input first)");
    }
    if (!(f->channels & channelBit(cn))) {
        throw UsageError(what + " '" + path + "': " + f->name + " cannot hold " +
                         std::to_string(cn) + "-channel images" +
                         (cn == 4 ? " (its alpha would be dropped)" : "") + "; write " +
                         formatsFor(type));
    }
}

int coverageType(const std::string& path) {
    const std::string ext = lowerExtension(path);
    return ext == ".tif" || ext == ".tiff" || ext == ".exr" || ext == ".pfm" ? CV_32FC1 : CV_16UC1;
}

cv::Mat coverageImage(const cv::Mat& coverage, const std::string& path) {
    if (coverageType(path) == CV_32FC1) return coverage;
    cv::Mat out;
    coverage.convertTo(out, CV_16U, 65535.0);
    return out;
}

void checkDistinct(const std::vector<std::pair<std::string, std::string>>& named_paths,
                   bool first_two_may_match) {
    auto sameFile = [](const std::string& a, const std::string& b) {
        std::error_code ec;
        if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
        return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
    };
    for (size_t i = 0; i < named_paths.size(); ++i) {
        for (size_t j = i + 1; j < named_paths.size(); ++j) {
            const auto& a = named_paths[i];
            const auto& b = named_paths[j];
            if (a.second.empty() || b.second.empty()) continue;
            if (first_two_may_match && i == 0 && j == 1) continue;
            if (sameFile(a.second, b.second)) {
                throw UsageError(a.first + " and " + b.first + " name the same file '" + b.second +
                                 "'");
            }
        }
    }
}

AtomicWriter::AtomicWriter() {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, removeTemporariesAndDie);
}

AtomicWriter::~AtomicWriter() {
    discard();
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_DFL);
}

void AtomicWriter::discard() {
    registerTemporaries({});
    for (const Pending& p : pending_) ::unlink(p.temporary.c_str());
    pending_.clear();
}

void checkOutputName(const std::string& path) {
    const fs::path target(path);
    const std::string name = target.filename().string();
    if (name.empty() || name == "." || name == "..") {
        throw UsageError("cannot write '" + path + "': it names a folder, not a file");
    }
    const std::string dir = target.parent_path().empty() ? "." : target.parent_path().string();
    // The folder, before any work: a run that would fail at its end costs nothing.
    struct stat folder;
    if (::stat(dir.c_str(), &folder) != 0) {
        const int err = errno;
        throw UsageError("cannot write '" + path + "': its folder '" + dir + "' " +
                         (err == ENOENT ? std::string("does not exist") : std::strerror(err)));
    }
    if (!S_ISDIR(folder.st_mode)) {
        throw UsageError("cannot write '" + path + "': '" + dir + "' is not a folder");
    }
    if (::access(dir.c_str(), W_OK | X_OK) != 0) {
        throw UsageError("cannot write '" + path + "': its folder '" + dir + "' is not writable");
    }
    const long name_max = ::pathconf(dir.c_str(), _PC_NAME_MAX);
    const long limit = name_max > 0 ? name_max : NAME_MAX;
    if (static_cast<long>(name.size()) > limit) {
        throw UsageError("cannot write '" + path + "': its file name has " +
                         std::to_string(name.size()) + " bytes, more than the " +
                         std::to_string(limit) + " its folder takes");
    }
    if (path.size() >= PATH_MAX) {
        throw UsageError("cannot write '" + path + "': the path is longer than " +
                         std::to_string(PATH_MAX - 1) + " bytes");
    }
    struct stat st;
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
        throw UsageError("cannot write '" + path + "': a folder of that name exists");
    }
}

std::string AtomicWriter::reserve(const std::string& path) {
    checkOutputName(path);
    // A short name beside the target, with its extension (which picks the encoder).
    const fs::path target(path);
    const std::string ext = target.extension().string();
    // ".ewa-<pid>-<n><ext>": only this process creates such a name while it runs, so one that
    // exists is an ewa temporary left by a killed earlier process with the same pid.
    const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    static unsigned counter = 0;
    if (pending_.size() == kMaxTemporaries) {
        throw UsageError("cannot write '" + path + "': more than " +
                         std::to_string(kMaxTemporaries) + " outputs at once");
    }
    std::vector<std::string> temporaries;
    for (const Pending& p : pending_) temporaries.push_back(p.temporary);
    std::string name;
    int fd = -1;
    for (int attempt = 0;; ++attempt) {
        name =
            (dir / (".ewa-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ext))
                .string();
        if (name.size() >= kMaxTemporaryPath) {
            throw UsageError("cannot write '" + path + "': its temporary file's path would be " +
                             "longer than " + std::to_string(kMaxTemporaryPath - 1) + " bytes");
        }
        temporaries.push_back(name);
        registerTemporaries(temporaries);
        fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
        if (fd >= 0) break;
        const int err = errno;
        temporaries.pop_back();
        registerTemporaries(temporaries);
        if (err != EEXIST || attempt == 100) {
            throw UsageError("cannot write '" + path + "': " + std::strerror(err));
        }
    }
    // The permission bits the file will have: the existing target's, or a new file's.
    struct stat st;
    mode_t mode;
    if (::stat(path.c_str(), &st) == 0) {
        mode = st.st_mode & 07777;
    } else {
        mode_t mask = ::umask(0);
        ::umask(mask);
        mode = 0666 & ~mask;
    }
    ::fchmod(fd, mode);
    ::close(fd);
    pending_.push_back({path, name});
    return name;
}

void AtomicWriter::add(const std::string& path, const cv::Mat& img) {
    if (!haveImageWriter(path)) {
        throw UsageError("cannot write '" + path + "': no image encoder for its extension");
    }
    const Codecs& c = codecs();
    const std::string temporary = reserve(path);
    std::vector<int> params;
    const std::string lower = lowerExtension(path);
    if (lower == ".tif" || lower == ".tiff") {
        params = {cv::IMWRITE_TIFF_COMPRESSION, 5};  // LZW: lossless for every depth
    }
    bool ok = false;
    {
        QuietStderr quiet;
        try {
            ok = c.write(temporary.c_str(), &img, params.data(), static_cast<int>(params.size())) !=
                 0;
        } catch (const CodecsCrashed& e) {
            discard();
            throw UsageError("cannot write '" + path + "': " + e.what());
        }
    }
    if (!ok) {
        discard();
        throw UsageError("cannot write '" + path + "': the encoder failed (disk full, or data " +
                         "this format does not take)");
    }
}

void AtomicWriter::commit() {
    for (const Pending& p : pending_) {
        std::error_code ec;
        fs::rename(p.temporary, p.target, ec);
        if (ec) {
            const std::string target = p.target;
            discard();
            throw UsageError("cannot write '" + target + "': " + ec.message());
        }
    }
    registerTemporaries({});
    pending_.clear();
}

}  // namespace ewa_cli
