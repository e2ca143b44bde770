// ewa-warp keeps depth and alpha: 16-bit and float images with alpha in, the same out, for
// PNG, TIFF (and EXR when this OpenCV writes it). Runs the real binary (EWA_WARP_BINARY).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "test_util.hpp"

namespace {

namespace fs = std::filesystem;

int runTool(const std::string& args) {
    std::string cmd = std::string(EWA_WARP_BINARY) + " " + args + " > /dev/null 2>&1";
    return std::system(cmd.c_str());
}

void roundTrip(int type, const std::string& ext) {
    fs::path dir = fs::temp_directory_path() / ("ewa_formats_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::string in = (dir / ("in" + ext)).string(), out = (dir / ("out" + ext)).string();
    cv::Mat src = ewa_test::randomImage(cv::Size(40, 30), type, 9);
    if (CV_MAT_DEPTH(type) == CV_32F) src /= 255.0;
    ASSERT_TRUE(cv::imwrite(in, src)) << in;
    ASSERT_EQ(runTool(in + " " + out + " --matrix 0.8,0.1,2,-0.1,0.9,3,0,0,1 --quiet"), 0) << ext;
    cv::Mat got = cv::imread(out, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(got.empty()) << out;
    EXPECT_EQ(got.type(), type) << ext << ": " << cv::typeToString(got.type());
    EXPECT_EQ(got.size(), src.size());
    fs::remove_all(dir);
}

TEST(CliFormats, SixteenBitPngWithAlpha) { roundTrip(CV_16UC4, ".png"); }
TEST(CliFormats, SixteenBitTiffGrey) { roundTrip(CV_16UC1, ".tiff"); }
TEST(CliFormats, EightBitPngWithAlpha) { roundTrip(CV_8UC4, ".png"); }
TEST(CliFormats, FloatTiff) { roundTrip(CV_32FC3, ".tiff"); }
TEST(CliFormats, FloatExrWhenAvailable) {
    if (!cv::haveImageWriter("x.exr")) GTEST_SKIP() << "this OpenCV writes no EXR";
    roundTrip(CV_32FC3, ".exr");
}

}  // namespace
