#include "demo.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "../scenes/scenes.hpp"
#include "ewa/ewa.hpp"
#include "image_io.hpp"

namespace ewa_cli {

namespace {

constexpr int kDemoWidth = 1280, kDemoHeight = 720;
constexpr int kTextureSize = 512, kSquare = 32;
const cv::Scalar kSky(235, 206, 135);  // BGR
// Where the 600x800 page's corner pixels (0,0), (599,0), (599,799), (0,799) land in
// demo_page_photo.png; scripts/examples.sh rectifies the photo with these points.
const cv::Point2f kPageCorners[4] = {{430, 60}, {850, 90}, {1010, 650}, {250, 640}};

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

cv::Mat labelled(const cv::Mat& img, const std::string& label) {
    cv::Mat out = img.clone();
    cv::rectangle(out, cv::Rect(0, 0, 16 * static_cast<int>(label.size()) + 20, 40),
                  cv::Scalar(0, 0, 0), cv::FILLED);
    cv::putText(out, label, cv::Point(10, 28), cv::FONT_HERSHEY_SIMPLEX, 0.8,
                cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
    return out;
}

}  // namespace

int runDemo(const Options& options) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(options.demo_dir, ec);
    if (!fs::is_directory(options.demo_dir)) {
        throw UsageError("--demo: cannot create folder '" + options.demo_dir + "'");
    }
    cv::Size dsize(kDemoWidth, kDemoHeight);
    cv::Mat texture = ewa_scenes::checkerboard(kTextureSize, kSquare);
    cv::Matx33d N = ewa_scenes::groundPlane(dsize, 0.3 * kDemoHeight, 0.8 * kDemoWidth, 64.0);

    // One untimed call builds the kernels, so the timing below is the warp itself.
    cv::Mat ewa_out, cv_out;
    ewa::warpPerspective(texture, ewa_out, N, dsize, cv::WARP_INVERSE_MAP, cv::BORDER_WRAP, kSky,
                         options.params);
    auto t0 = std::chrono::steady_clock::now();
    ewa::warpPerspective(texture, ewa_out, N, dsize, cv::WARP_INVERSE_MAP, cv::BORDER_WRAP, kSky,
                         options.params);
    double ewa_ms = msSince(t0);
    t0 = std::chrono::steady_clock::now();
    cv::warpPerspective(texture, cv_out, N, dsize, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                        cv::BORDER_WRAP, kSky);
    double cv_ms = msSince(t0);

    // Inputs for the README's worked examples (scripts/examples.sh): the checkerboard, and a
    // text page photographed at an angle (corners at kPageCorners), rendered with ewa.
    cv::Mat page = ewa_scenes::textPage(cv::Size(600, 800)), page_bgr, photo;
    cv::cvtColor(page, page_bgr, cv::COLOR_GRAY2BGR);
    std::vector<cv::Point2f> page_pts = {{0, 0}, {599, 0}, {599, 799}, {0, 799}};
    std::vector<cv::Point2f> photo_pts(kPageCorners, kPageCorners + 4);
    ewa::warpPerspective(page_bgr, photo, cv::getPerspectiveTransform(page_pts, photo_pts), dsize,
                         0, cv::BORDER_CONSTANT, cv::Scalar(70, 90, 110), options.params);
    cv::Mat noise(photo.size(), CV_16SC3);
    cv::randn(noise, 0, 4);
    photo.convertTo(photo, CV_16SC3);
    photo += noise;
    photo.convertTo(photo, CV_8UC3);

    cv::Mat side;
    cv::hconcat(labelled(ewa_out, "ewa (EWA Gaussian)"),
                labelled(cv_out, "cv::warpPerspective INTER_LINEAR"), side);
    fs::path dir(options.demo_dir);
    const std::string files[5] = {
        (dir / "demo_ewa.png").string(), (dir / "demo_bilinear.png").string(),
        (dir / "demo_side_by_side.png").string(), (dir / "demo_checkerboard.png").string(),
        (dir / "demo_page_photo.png").string()};
    AtomicWriter writer;
    writer.add(files[0], ewa_out);
    writer.add(files[1], cv_out);
    writer.add(files[2], side);
    writer.add(files[3], texture);
    writer.add(files[4], photo);
    writer.commit();
    if (!options.quiet) {
        std::printf("ground plane %dx%d from a %dx%d checkerboard on %s\n", kDemoWidth, kDemoHeight,
                    kTextureSize, kTextureSize,
                    options.params.backend == ewa::Backend::Reference
                        ? "the C++ reference"
                        : ewa::Context::instance().deviceName().c_str());
        std::printf("ewa::warpPerspective      %8.1f ms\n", ewa_ms);
        std::printf("cv::warpPerspective       %8.1f ms (INTER_LINEAR)\n", cv_ms);
        for (const std::string& f : files) std::printf("wrote %s\n", f.c_str());
    }
    return 0;
}

}  // namespace ewa_cli
