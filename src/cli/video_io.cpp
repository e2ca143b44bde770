// Finding libewa_videoio.so and opening videos through it (video_io.hpp).
#include "video_io.hpp"

#include <dlfcn.h>
#include <sys/stat.h>

#include <cstring>
#include <map>
#include <mutex>

#include "image_io.hpp"
#include "modules.hpp"
#include "options.hpp"

namespace ewa_cli {

namespace {

using OpenReader = VideoReader* (*)(const char*);
using OpenWriter = VideoWriter* (*)(const char*, int, double, int, int, bool);

struct Module {
    OpenReader open_reader = nullptr;
    OpenWriter open_writer = nullptr;
};

// FourCC of the codec written for each container.
const std::map<std::string, const char*>& codecs() {
    static const std::map<std::string, const char*> table = {
        {".mp4", "mp4v"}, {".m4v", "mp4v"},  {".mov", "mp4v"}, {".avi", "MJPG"},
        {".mkv", "X264"}, {".webm", "VP90"}, {".mpg", "MPG1"}, {".mpeg", "MPG1"}};
    return table;
}

// libewa_videoio.so, opened at the first video.
const Module& module() {
    static Module m;
    static std::once_flag once;
    static std::string error;
    std::call_once(once, [] {
        void* handle = openModule("libewa_videoio.so", &error);
        if (!handle) return;
        m.open_reader = reinterpret_cast<OpenReader>(::dlsym(handle, "ewa_video_open_reader"));
        m.open_writer = reinterpret_cast<OpenWriter>(::dlsym(handle, "ewa_video_open_writer"));
        if (!m.open_reader || !m.open_writer) error = "its entry points are missing";
    });
    if (!m.open_reader || !m.open_writer) {
        throw UsageError(moduleProblem("video support", "libewa_videoio.so", error));
    }
    return m;
}

}  // namespace

bool isVideoPath(const std::string& path) { return codecs().count(lowerExtension(path)) > 0; }

std::unique_ptr<VideoReader> openVideoReader(const std::string& path) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) {
        throw UsageError("cannot read video '" + path + "': " + std::strerror(errno));
    }
    if (!S_ISREG(st.st_mode)) {
        throw UsageError("cannot read video '" + path + "': not a regular file");
    }
    const Module& m = module();
    std::unique_ptr<VideoReader> reader;
    {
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
    const Module& m = module();
    std::unique_ptr<VideoWriter> writer;
    {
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
