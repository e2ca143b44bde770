// ewa-warp's image files: reading what the user names, refusing what would be lost, and
// writing all or nothing.
#pragma once

#include <cstdio>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace ewa_cli {

// Largest input decoded by default, in pixels (--max-input-pixels raises it): 2^27, about
// 134 megapixels (2 GiB as 4-channel float). Checked from the file's header, before decoding.
constexpr long long kDefaultMaxInputPixels = 1LL << 27;

// The tool's own stderr: a copy of file descriptor 2 made at first use, unbuffered, which
// the decoders' silencing (while readImage and AtomicWriter::add run, possibly on other
// threads) does not redirect. Every message of the tool goes here.
FILE* toolStderr();

// stderr (file descriptor 2) sent to /dev/null while any of these lives: libpng, libjpeg and
// FFmpeg print their own warnings, which the tool's one-line messages replace. Counted, so
// that decoders and encoders on several threads restore it once, after the last; the tool's
// own messages go to toolStderr(), which this leaves alone.
class QuietStderr {
  public:
    QuietStderr();
    ~QuietStderr();
    QuietStderr(const QuietStderr&) = delete;
    QuietStderr& operator=(const QuietStderr&) = delete;

  private:
    static std::mutex mutex_;
    static int count_, saved_;
};

// path's extension, lower-cased, with its dot ("x.PNG": ".png"; none: "").
std::string lowerExtension(const std::string& path);

// Sets the pixel budget every later readImage enforces. Call once, before the first read.
void setInputPixelBudget(long long pixels);

// The pixels of an image of this size, without cv::Size::area()'s int overflow.
inline double pixelCount(cv::Size size) { return static_cast<double>(size.width) * size.height; }

// Whether OpenCV here has an encoder for path's extension (cv::haveImageWriter).
bool haveImageWriter(const std::string& path);

// The image at path as it is stored (depth and alpha kept). Throws UsageError naming the
// problem: no such file, a directory or other non-regular file, more pixels than the budget,
// a truncated JPEG, or data no decoder here reads.
cv::Mat readImage(const std::string& path);

// The size and type cv::imread (IMREAD_UNCHANGED) gives the image at path as its header
// declares them, read without the codecs (PNG and JPEG; false for other formats, unreadable
// files, or a size beyond the input budget). A guess to plan ahead with: the decoded image
// decides.
bool declaredImage(const std::string& path, cv::Size* size, int* type);

// Throws UsageError when path's format cannot hold an image of this type without losing
// data OpenCV would drop silently (depth, or alpha), naming formats that can; `what` names
// the file for the message ("OUTPUT", "--coverage").
void checkEncodable(const std::string& path, int type, const std::string& what);

// The coverage (CV_32FC1) as that file wants it: float for TIFF and EXR, else 16-bit
// 0..65535 for 0..1 (checkEncodable refuses 8-bit formats for it).
cv::Mat coverageImage(const cv::Mat& coverage, const std::string& path);
// The type coverageImage gives for path.
int coverageType(const std::string& path);

// Throws UsageError ("cannot write 'path': ...") when path cannot name a file the writer's
// rename would create: an existing folder, or a file name longer than its folder takes
// (NAME_MAX) or a path longer than PATH_MAX. Checked for every output before any is
// written, so that no rename can fail for these after another has replaced its file.
void checkOutputName(const std::string& path);

// Refuses two of these (name, path) that name the same file (INPUT, OUTPUT, --compare,
// --coverage): an output would overwrite the input or another output. Empty paths are not
// given; with first_two_may_match the first two may be one file (OUTPUT replacing INPUT).
void checkDistinct(const std::vector<std::pair<std::string, std::string>>& named_paths,
                   bool first_two_may_match);

// Writes a set of images all or nothing. add() encodes each to a temporary file beside its
// target (short name: any valid target name works); commit() renames them all into place.
// A target that exists keeps its permission bits; a new one gets 0666 less the umask. The
// rename replaces the directory entry: a hard link to the old file keeps the old image, and
// a symbolic link at the target is replaced by the file. Until commit, nothing the user had
// is touched; a failure, or SIGINT / SIGTERM / SIGHUP, removes the temporaries.
class AtomicWriter {
  public:
    AtomicWriter();
    ~AtomicWriter();
    AtomicWriter(const AtomicWriter&) = delete;
    AtomicWriter& operator=(const AtomicWriter&) = delete;

    // Throws UsageError ("cannot write 'path': ...") when it cannot be encoded or written.
    void add(const std::string& path, const cv::Mat& img);
    // The temporary file (beside path, with its extension) that commit() renames to path,
    // for a caller that writes it itself (a video); removed like add()'s on failure.
    std::string reserve(const std::string& path);
    void commit();

  private:
    struct Pending {
        std::string target, temporary;
    };
    std::vector<Pending> pending_;
    void discard();
};

}  // namespace ewa_cli
