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

// Whether path names a video file (by its extension: .mp4, .avi, .mkv, ...).
bool isVideoPath(const std::string& path);

// Opens path for reading; throws UsageError naming the problem.
std::unique_ptr<VideoReader> openVideoReader(const std::string& path);
// Opens path (a temporary file) for writing frames of this size, encoded for the extension of
// `named` (mp4: MPEG-4 part 2, avi: Motion JPEG, mkv: H.264, webm: VP9); throws UsageError.
std::unique_ptr<VideoWriter> openVideoWriter(const std::string& path, const std::string& named,
                                             double fps, cv::Size size, bool color);

}  // namespace ewa_cli
