// libewa_videoio.so: the VideoReader and VideoWriter of video_io.hpp on cv::VideoCapture and
// cv::VideoWriter, behind two C entry points the tool finds with dlsym.
#include <cstdlib>
#include <opencv2/videoio.hpp>

#include "video_io.hpp"

namespace {

class CaptureReader : public ewa_cli::VideoReader {
  public:
    explicit CaptureReader(cv::VideoCapture capture) : capture_(std::move(capture)) {
        VideoReader::fps = capture_.get(cv::CAP_PROP_FPS);
        frames = static_cast<long long>(capture_.get(cv::CAP_PROP_FRAME_COUNT));
        if (frames < 0) frames = 0;
        size = cv::Size(static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH)),
                        static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT)));
    }
    bool read(cv::Mat& frame) override { return capture_.read(frame) && !frame.empty(); }

  private:
    cv::VideoCapture capture_;
};

class FileWriter : public ewa_cli::VideoWriter {
  public:
    explicit FileWriter(cv::VideoWriter writer) : writer_(std::move(writer)) {}
    void write(const cv::Mat& frame) override { writer_.write(frame); }
    bool close() override {
        const bool ok = writer_.isOpened();
        writer_.release();
        return ok;
    }

  private:
    cv::VideoWriter writer_;
};

// FFmpeg's own messages off (the tool's one-line messages replace them), unless the user
// asked for some; read by OpenCV when it first opens a file.
void quietFfmpeg() { ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0); }

}  // namespace

// nullptr when OpenCV cannot open it.
extern "C" ewa_cli::VideoReader* ewa_video_open_reader(const char* path) {
    quietFfmpeg();
    cv::VideoCapture capture(path, cv::CAP_FFMPEG);
    if (!capture.isOpened()) return nullptr;
    return new CaptureReader(std::move(capture));
}

extern "C" ewa_cli::VideoWriter* ewa_video_open_writer(const char* path, int fourcc, double fps,
                                                       int width, int height, bool color) {
    quietFfmpeg();
    cv::VideoWriter writer(path, cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height), color);
    if (!writer.isOpened()) return nullptr;
    return new FileWriter(std::move(writer));
}
