// ewa-warp keeps depth and alpha: 16-bit and float images with alpha in, the same out, for
// PNG, TIFF (and EXR when this OpenCV writes it), pixel for pixel the library's result. Runs
// the real binary (EWA_WARP_BINARY).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "ewa/ewa.hpp"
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
    ASSERT_EQ(runTool(in + " " + out +
                      " --matrix 0.8,0.1,2,-0.1,0.9,3,0,0,1 --alpha independent --quiet"),
              0)
        << ext;
    cv::Mat got = cv::imread(out, cv::IMREAD_UNCHANGED), want;
    ASSERT_FALSE(got.empty()) << out;
    EXPECT_EQ(got.type(), type) << ext << ": " << cv::typeToString(got.type());
    EXPECT_EQ(got.size(), src.size());
    // The pixels: the library's warp of what the tool read, bit for bit (the tool writes TIFF
    // with LZW, lossless at every depth, where OpenCV's default for 3-channel float, SGILOG,
    // keeps about 1% of precision).
    cv::Mat read = cv::imread(in, cv::IMREAD_UNCHANGED);
    ewa::warpPerspective(read, want, cv::Matx33d(0.8, 0.1, 2, -0.1, 0.9, 3, 0, 0, 1), read.size());
    EXPECT_TRUE(ewa_test::bitIdentical(got, want)) << ext;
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

TEST(CliFormats, FormatsThatWouldLoseDataAreRefused) {
    // Float into PNG, 16-bit into JPEG, BMP or WebP, alpha into JPEG: OpenCV would write
    // them silently converted (float to 0/1, 16-bit saturated, alpha dropped). The tool
    // refuses, writes nothing, and names formats that keep the data.
    fs::path dir = fs::temp_directory_path() / ("ewa_lossy_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string matrix = " --matrix 1,0,0,0,1,0,0,0,1 --quiet";
    struct Case {
        int type;
        const char *in_ext, *out_ext, *needle;
    };
    for (const Case& c : {Case{CV_32FC3, ".tiff", ".png", "cannot hold floating-point"},
                          Case{CV_16UC1, ".png", ".jpg", "cannot hold 16-bit"},
                          Case{CV_16UC3, ".png", ".bmp", "cannot hold 16-bit"},
                          Case{CV_16UC4, ".png", ".webp", "cannot hold 16-bit"},
                          Case{CV_8UC4, ".png", ".jpg", "alpha would be dropped"}}) {
        std::string in = (dir / (std::string("in") + c.in_ext)).string();
        std::string out = (dir / (std::string("out") + c.out_ext)).string();
        ASSERT_TRUE(cv::imwrite(in, ewa_test::randomImage(cv::Size(20, 10), c.type, 3)));
        std::string cmd = std::string(EWA_WARP_BINARY) + " " + in + " " + out + matrix + " 2>" +
                          (dir / "err.txt").string();
        EXPECT_NE(std::system(cmd.c_str()), 0) << c.out_ext;
        std::ifstream err(dir / "err.txt");
        std::string message((std::istreambuf_iterator<char>(err)),
                            std::istreambuf_iterator<char>());
        EXPECT_NE(message.find(c.needle), std::string::npos) << message;
        EXPECT_FALSE(fs::exists(out)) << out;
    }
    // What the format holds goes through: 8-bit colour into JPEG.
    std::string in = (dir / "rgb.png").string(), out = (dir / "rgb.jpg").string();
    ASSERT_TRUE(cv::imwrite(in, ewa_test::randomImage(cv::Size(20, 10), CV_8UC3, 4)));
    EXPECT_EQ(runTool(in + " " + out + matrix), 0);
    EXPECT_TRUE(fs::exists(out));
    fs::remove_all(dir);
}

TEST(CliFormats, AlphaImagesArePremultipliedByDefault) {
    // An RGBA PNG goes through premultiplied alpha unless --alpha independent says otherwise:
    // the tool's output equals the library's in that mode, pixel for pixel.
    fs::path dir = fs::temp_directory_path() / ("ewa_alpha_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::string in = (dir / "in.png").string(), out = (dir / "out.png").string();
    cv::Mat src(48, 48, CV_8UC4, cv::Scalar(0, 0, 0, 0));
    src(cv::Rect(12, 12, 24, 24)).setTo(cv::Scalar(0, 0, 255, 255));
    ASSERT_TRUE(cv::imwrite(in, src));
    const cv::Matx33d M(0.8, 0.3, 2, -0.3, 0.8, 14, 0, 0, 1);
    const std::string matrix = " --matrix 0.8,0.3,2,-0.3,0.8,14,0,0,1 --quiet";
    for (ewa::Alpha mode : {ewa::Alpha::Premultiplied, ewa::Alpha::Independent}) {
        std::string flag = mode == ewa::Alpha::Premultiplied ? "" : " --alpha independent";
        ASSERT_EQ(runTool(in + " " + out + matrix + flag), 0);
        cv::Mat got = cv::imread(out, cv::IMREAD_UNCHANGED), want;
        ewa::Params params;
        params.alpha = mode;
        ewa::warpPerspective(src, want, M, src.size(), 0, cv::BORDER_CONSTANT, cv::Scalar(),
                             params);
        EXPECT_TRUE(ewa_test::bitIdentical(got, want)) << "mode " << static_cast<int>(mode);
    }
    fs::remove_all(dir);
}

TEST(CliFormats, KernelsBuiltFromSourceSayNothing) {
    // A user's first run builds the kernels from source (both caches empty). The compiler's
    // diagnostics would reach the terminal as "N warnings generated.": with --quiet the run
    // says nothing. The gather for each filter and 1, 3 and 4 channels, its pyramid, the splat.
    fs::path dir = fs::temp_directory_path() / ("ewa_cold_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string env = "POCL_CACHE_DIR=" + (dir / "pocl").string() +
                            " EWA_KERNEL_CACHE=" + (dir / "ewa").string() + " ";
    struct Case {
        int type;
        const char* options;
    };
    for (const Case& c : {Case{CV_8UC1, "--filter robidoux"}, Case{CV_8UC3, "--filter lanczos"},
                          Case{CV_8UC4, "--filter gaussian"}, Case{CV_8UC4, "--filter robidoux"},
                          Case{CV_8UC3, "--mode forward"}}) {
        std::string in = (dir / "in.png").string(), out = (dir / "out.png").string();
        ASSERT_TRUE(cv::imwrite(in, ewa_test::randomImage(cv::Size(40, 30), c.type, 5)));
        std::string cmd = env + EWA_WARP_BINARY + " " + in + " " + out + " " + c.options +
                          " --matrix 0.8,0.1,2,-0.1,0.9,3,0.001,0.002,1 --quiet > " +
                          (dir / "out.txt").string() + " 2>&1";
        EXPECT_EQ(std::system(cmd.c_str()), 0) << c.options;
        std::ifstream said(dir / "out.txt");
        std::string text((std::istreambuf_iterator<char>(said)), std::istreambuf_iterator<char>());
        EXPECT_EQ(text, "") << cv::typeToString(c.type) << " " << c.options;
    }
    fs::remove_all(dir);
}

}  // namespace
