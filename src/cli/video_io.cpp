// Finding libewa_videoio.so and opening videos through it (video_io.hpp).
#include "video_io.hpp"

#include <dlfcn.h>
#include <sys/stat.h>

#include <cstring>
#include <map>
#include <mutex>

#include "codecs_helper.hpp"
#include "image_io.hpp"
#include "modules.hpp"
#include "options.hpp"

namespace ewa_cli {

namespace {

// FourCC of the codec written for each container.
const std::map<std::string, const char*>& codecs() {
    static const std::map<std::string, const char*> table = {
        {".mp4", "mp4v"}, {".m4v", "mp4v"},  {".mov", "mp4v"}, {".avi", "MJPG"},
        {".mkv", "X264"}, {".webm", "VP90"}, {".mpg", "MPG1"}, {".mpeg", "MPG1"}};
    return table;
}

// libewa_videoio.so in this process, opened at the first video.
const VideoModule& module() {
    static VideoModule m;
    static std::once_flag once;
    static std::string problem;
    std::call_once(once, [] { problem = openVideoModule(&m); });
    if (!problem.empty()) throw UsageError(problem);
    return m;
}

// The frame a reader or writer is at, in what it throws: "cannot read video 'in.mp4' at
// frame 7: the video decoder crashed (signal 6, Aborted)".
std::string atFrame(const char* verb, const std::string& path, long long frame, const char* what) {
    return cv::format("cannot %s '%s' at frame %lld: %s", verb, path.c_str(), frame, what);
}

// The input, decoded by the codecs' helper.
class HelperReader : public VideoReader {
  public:
    HelperReader(std::string path, const cv::Mat& facts) : path_(std::move(path)) {
        fps = facts.at<double>(0);
        frames = static_cast<long long>(facts.at<double>(1));
        size =
            cv::Size(static_cast<int>(facts.at<double>(2)), static_cast<int>(facts.at<double>(3)));
    }
    bool read(cv::Mat& frame) override {
        ++frame_;
        try {
            return helperVideoRead(&frame);
        } catch (const CodecsCrashed& e) {
            throw UsageError(atFrame("read video", path_, frame_, e.what()));
        }
    }

  private:
    std::string path_;
    long long frame_ = 0;
};

// The output, encoded by the codecs' helper; `named` is the file the user asked for.
class HelperWriter : public VideoWriter {
  public:
    explicit HelperWriter(std::string named) : named_(std::move(named)) {}
    void write(const cv::Mat& frame) override {
        ++frame_;
        bool written = false;
        try {
            written = helperVideoWrite(frame);
        } catch (const CodecsCrashed& e) {
            throw UsageError(atFrame("write", named_, frame_, e.what()));
        }
        if (!written) {
            throw UsageError(
                atFrame("write", named_, frame_, "the video encoder has no open output"));
        }
    }
    bool close() override {
        try {
            return helperVideoClose();
        } catch (const CodecsCrashed& e) {
            throw UsageError("cannot write '" + named_ + "' at its end: " + e.what());
        }
    }

  private:
    std::string named_;
    long long frame_ = 0;
};

}  // namespace

std::string openVideoModule(VideoModule* m) {
    std::string error;
    if (void* handle = openModule("libewa_videoio.so", &error)) {
        m->open_reader =
            reinterpret_cast<decltype(m->open_reader)>(::dlsym(handle, "ewa_video_open_reader"));
        m->open_writer =
            reinterpret_cast<decltype(m->open_writer)>(::dlsym(handle, "ewa_video_open_writer"));
        if (m->open_reader && m->open_writer) return "";
        error = "its entry points are missing";
    }
    return moduleProblem("video support", "libewa_videoio.so", error);
}

cv::Mat videoFacts(const VideoReader& reader) {
    return (cv::Mat_<double>(1, 4) << reader.fps, static_cast<double>(reader.frames),
            reader.size.width, reader.size.height);
}

bool isVideoPath(const std::string& path) { return codecs().count(lowerExtension(path)) > 0; }

std::unique_ptr<VideoReader> openVideoReader(const std::string& path) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) {
        throw UsageError("cannot read video '" + path + "': " + std::strerror(errno));
    }
    if (!S_ISREG(st.st_mode)) {
        throw UsageError("cannot read video '" + path + "': not a regular file");
    }
    std::unique_ptr<VideoReader> reader;
    if (videoInHelper()) {
        cv::Mat facts;
        try {
            facts = helperVideoOpenReader(path.c_str());
        } catch (const CodecsCrashed& e) {
            throw UsageError("cannot read video '" + path + "': " + e.what());
        }
        if (!facts.empty()) reader = std::make_unique<HelperReader>(path, facts);
    } else {
        const VideoModule& m = module();
        QuietStderr quiet;  // FFmpeg's and OpenCV's own messages: ours replaces them
        reader.reset(m.open_reader(path.c_str()));
    }
    if (!reader) {
        throw UsageError("cannot read video '" + path +
                         "': not a video OpenCV's FFmpeg back-end can decode");
    }
    return reader;
}

std::unique_ptr<VideoWriter> openVideoWriter(const std::string& path, const std::string& named,
                                             double fps, cv::Size size, bool color) {
    auto codec = codecs().find(lowerExtension(named));
    if (codec == codecs().end()) {
        throw UsageError("cannot write '" + named + "': not a video extension");
    }
    const char* c = codec->second;
    const int fourcc = (c[0] & 255) | ((c[1] & 255) << 8) | ((c[2] & 255) << 16) |
                       ((c[3] & 255) << 24);  // cv::VideoWriter::fourcc, without videoio
    std::unique_ptr<VideoWriter> writer;
    if (videoInHelper()) {
        try {
            if (helperVideoOpenWriter(path.c_str(), fourcc, fps, size, color)) {
                writer = std::make_unique<HelperWriter>(named);
            }
        } catch (const CodecsCrashed& e) {
            throw UsageError("cannot write '" + named + "': " + e.what());
        }
    } else {
        const VideoModule& m = module();
        QuietStderr quiet;
        writer.reset(m.open_writer(path.c_str(), fourcc, fps, size.width, size.height, color));
    }
    if (!writer) {
        throw UsageError("cannot write '" + named + "': no " + std::string(c) +
                         " encoder for it here");
    }
    return writer;
}

}  // namespace ewa_cli
