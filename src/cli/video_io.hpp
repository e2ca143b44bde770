// Video files for ewa-warp, through OpenCV's videoio in a module of its own
// (libewa_videoio.so), which the tool loads only for a video: an image run never pays for
// loading videoio and its codec libraries (docs/design.md, section 6).
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace ewa_cli {

class VideoReader {
  public:
    virtual ~VideoReader() = default;
    // The next frame (8-bit, 1 or 3 channels); false at the end of the stream.
    virtual bool read(cv::Mat& frame) = 0;
    double fps = 0;        // 0 when the container does not say
    long long frames = 0;  // the container's frame count; 0 when unknown
    cv::Size size;
};

class VideoWriter {
  public:
    virtual ~VideoWriter() = default;
    virtual void write(const cv::Mat& frame) = 0;
    // Flushes and closes the file; false when the encoder failed.
    virtual bool close() = 0;
};

// libewa_videoio.so's two entry points (video_module.cpp): nullptr when OpenCV cannot open
// the file, or has no such encoder.
struct VideoModule {
    VideoReader* (*open_reader)(const char* path) = nullptr;
    VideoWriter* (*open_writer)(const char* path, int fourcc, double fps, int width, int height,
                                bool color) = nullptr;
};

// Opens the module in this process and fills *m: returns "" when it did, else what the tool
// says of it (moduleProblem).
std::string openVideoModule(VideoModule* m);

// An opened video's fps, frame count, width and height as one row of four doubles: how the
// codecs' helper (codecs_helper.hpp) sends them.
cv::Mat videoFacts(const VideoReader& reader);

// Whether path names a video file (by its extension: .mp4, .avi, .mkv, ...).
bool isVideoPath(const std::string& path);

// Opens path for reading; throws UsageError naming the problem. With the video codecs in
// their helper process (videoInHelper), the reader and the writer are its: a decoder or
// encoder that crashes or outlasts --codec-timeout there throws UsageError naming the video
// and the frame.
std::unique_ptr<VideoReader> openVideoReader(const std::string& path);
// Opens path (a temporary file) for writing frames of this size, encoded for the extension of
// `named` (mp4: MPEG-4 part 2, avi: Motion JPEG, mkv: H.264, webm: VP9); throws UsageError.
std::unique_ptr<VideoWriter> openVideoWriter(const std::string& path, const std::string& named,
                                             double fps, cv::Size size, bool color);

}  // namespace ewa_cli
