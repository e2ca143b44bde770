// ewa-warp IN.mp4 OUT.mp4: a round trip keeps the frame count, the frame rate and the size
// asked for, each frame is the warp of the decoded input frame, and bad videos, and codecs
// that crash or hang on one, are refused with one line and nothing written. Runs the real
// binary (EWA_WARP_BINARY).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "ewa/ewa.hpp"

namespace {

namespace fs = std::filesystem;

const char* const kMatrix = "0.8,0.1,10,-0.05,0.9,6,0.0006,0.0008,1";

struct ToolRun {
    int status;
    std::string err;
};

// Runs the tool with args; with `binary` false, args is the whole command (variables first).
ToolRun runTool(const fs::path& dir, const std::string& args, bool binary = true) {
    const fs::path err = dir / "stderr.txt";
    std::string cmd = (binary ? std::string(EWA_WARP_BINARY) + " " : std::string()) + args +
                      " > /dev/null 2> " + err.string();
    int rc = std::system(cmd.c_str());
    std::ifstream in(err);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, text};
}

// A moving grey checkerboard, `frames` frames of size at fps.
void makeVideo(const std::string& path, const char* fourcc, int frames, cv::Size size, double fps) {
    cv::VideoWriter w(path, cv::CAP_FFMPEG,
                      cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), fps,
                      size);
    ASSERT_TRUE(w.isOpened()) << path;
    for (int i = 0; i < frames; ++i) {
        cv::Mat f(size, CV_8UC3);
        for (int y = 0; y < size.height; ++y) {
            for (int x = 0; x < size.width; ++x) {
                uchar v = ((x + 2 * i) / 6 + y / 6) % 2 ? 220 : 30;
                f.at<cv::Vec3b>(y, x) = cv::Vec3b(v, v, v);  // grey: no chroma subsampling loss
            }
        }
        w.write(f);
    }
}

class VideoRun : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() / ("ewa_video_" + std::to_string(::getpid()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string path(const std::string& name) const { return (dir_ / name).string(); }
    fs::path dir_;
};

TEST_F(VideoRun, RoundTripKeepsFrameCountRateAndSize) {
    for (const auto& c : {std::make_pair(".mp4", "mp4v"), std::make_pair(".avi", "MJPG")}) {
        SCOPED_TRACE(c.first);
        const std::string in = path(std::string("in") + c.first);
        const std::string out = path(std::string("out") + c.first);
        makeVideo(in, c.second, 24, cv::Size(160, 120), 12);
        ToolRun r = runTool(dir_, in + " " + out + " --matrix " + kMatrix + " --size 128x96");
        ASSERT_EQ(r.status, 0) << r.err;
        cv::VideoCapture got(out, cv::CAP_FFMPEG), src(in, cv::CAP_FFMPEG);
        ASSERT_TRUE(got.isOpened());
        EXPECT_EQ(got.get(cv::CAP_PROP_FRAME_COUNT), 24);
        EXPECT_EQ(got.get(cv::CAP_PROP_FPS), 12);
        EXPECT_EQ(got.get(cv::CAP_PROP_FRAME_WIDTH), 128);
        EXPECT_EQ(got.get(cv::CAP_PROP_FRAME_HEIGHT), 96);
        // Every frame is the warp of the decoded input frame, up to the codec's loss (a few
        // levels on average), and far from the warp of its neighbour (the pattern moves).
        const cv::Matx33d M(0.8, 0.1, 10, -0.05, 0.9, 6, 0.0006, 0.0008, 1);
        auto meanError = [](const cv::Mat& a, const cv::Mat& b) {
            return cv::norm(a, b, cv::NORM_L1) / a.total() / a.channels();
        };
        int frames = 0;
        cv::Mat previous;
        for (cv::Mat a, b, want; src.read(a) && got.read(b); ++frames) {
            ewa::warpPerspective(a, want, M, cv::Size(128, 96));
            const double error = meanError(want, b);
            EXPECT_LT(error, 10.0) << frames;
            if (!previous.empty()) EXPECT_LT(2 * error, meanError(previous, b)) << frames;
            previous = want.clone();
        }
        EXPECT_EQ(frames, 24);
        EXPECT_NE(r.err.find("24 frames"), std::string::npos) << r.err;  // progress's last line
    }
}

TEST_F(VideoRun, QuietPrintsNothingAndAnExistingOutputIsReplacedWhole) {
    const std::string in = path("in.mp4"), out = path("out.mp4");
    makeVideo(in, "mp4v", 10, cv::Size(96, 64), 25);
    { std::ofstream(out) << "old"; }
    ToolRun r = runTool(dir_, in + " " + out + " --matrix " + kMatrix + " --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err, "");
    cv::VideoCapture got(out, cv::CAP_FFMPEG);
    EXPECT_EQ(got.get(cv::CAP_PROP_FRAME_COUNT), 10);
    EXPECT_EQ(got.get(cv::CAP_PROP_FRAME_WIDTH), 96);
}

TEST_F(VideoRun, BadVideosAreRefusedWithOneLineAndNothingWritten) {
    const std::string good = path("good.mp4");
    makeVideo(good, "mp4v", 4, cv::Size(64, 48), 25);
    { std::ofstream(path("corrupt.mp4")) << "not a video at all"; }
    struct Case {
        std::string args, needle, output;
    } cases[] = {
        {path("missing.mp4") + " " + path("o1.mp4"), "No such file", path("o1.mp4")},
        {path("corrupt.mp4") + " " + path("o2.mp4"), "not a video", path("o2.mp4")},
        {good + " " + path("o3.png"), "video OUTPUT", path("o3.png")},
        {good + " " + good, "name the same file", ""},
        {good + " " + path("o4.mp4") + " --compare " + path("c.png"), "not for a video",
         path("o4.mp4")},
        {good + " " + path("o5.mp4") + " --max-input-pixels 100", "max-input-pixels",
         path("o5.mp4")},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.args);
        ToolRun r = runTool(dir_, c.args + " --matrix " + kMatrix);
        EXPECT_EQ(r.status, 2);
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        if (!c.output.empty()) EXPECT_FALSE(fs::exists(c.output));
    }
    for (const auto& entry : fs::directory_iterator(dir_)) {
        EXPECT_NE(entry.path().filename().string().rfind(".ewa-", 0), 0u) << entry.path();
    }
}

// A video decoder or encoder that crashes or hangs (video_crash.cpp, preloaded; from its
// fifth call on) ends a worker of the codecs' helper, not the tool: the run fails with one
// line naming the video, the frame and what happened, exit 2, nothing written, no temporary
// left and no helper process outliving the tool. The time limit also applies to the good
// frames before, so it is wide enough for a loaded machine. (Not under AddressSanitizer, whose
// runtime must come first among the libraries.)
TEST_F(VideoRun, ACodecThatCrashesOrHangsFailsTheRunWithOneLineAndNothingWritten) {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "a preloaded library cannot come before AddressSanitizer's runtime";
#endif
    const std::string in = path("in.mp4");
    makeVideo(in, "mp4v", 12, cv::Size(64, 48), 25);
    struct Case {
        const char *variable, *how, *needle;
    } cases[] = {
        {"EWA_TEST_VIDEO_DECODER", "crash", "' at frame 3: the video decoder crashed (signal 6"},
        {"EWA_TEST_VIDEO_ENCODER", "crash", "' at frame 5: the video encoder crashed (signal 6"},
        {"EWA_TEST_VIDEO_DECODER", "hang",
         "' at frame 3: the video decoder did not finish within 2 s (--codec-timeout)"},
        {"EWA_TEST_VIDEO_ENCODER", "hang",
         "' at frame 5: the video encoder did not finish within 2 s (--codec-timeout)"},
    };
    int n = 0;
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(c.variable) + "=" + c.how);
        const std::string out = path("out" + std::to_string(++n) + ".mp4");
        const auto t0 = std::chrono::steady_clock::now();
        ToolRun r =
            runTool(dir_,
                    std::string(c.variable) + "=" + c.how + " LD_PRELOAD=" + EWA_VIDEO_CRASH + " " +
                        EWA_WARP_BINARY + " " + in + " " + out + " --matrix " + kMatrix +
                        " --codec-timeout 2 --quiet",
                    false);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        EXPECT_EQ(r.status, 2);
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(fs::exists(out));
        EXPECT_LT(seconds, 20);
    }
    for (const auto& entry : fs::directory_iterator(dir_)) {
        EXPECT_NE(entry.path().filename().string().rfind(".ewa-", 0), 0u) << entry.path();
    }
    // No helper outlives the tool: none has the run's folder on its command line.
    for (const auto& proc : fs::directory_iterator("/proc")) {
        std::ifstream cmdline(proc.path() / "cmdline");
        std::string text((std::istreambuf_iterator<char>(cmdline)),
                         std::istreambuf_iterator<char>());
        EXPECT_EQ(text.find(dir_.string()), std::string::npos) << proc.path();
    }
}

}  // namespace
