// Warps a constant image through the installed library and checks the result.
#include <cstdio>
#include <ewa/ewa.hpp>

int main() {
    cv::Mat src(64, 64, CV_8UC3, cv::Scalar(10, 20, 30)), dst;
    cv::Matx33d M(0.5, 0.1, 4, -0.1, 0.6, 3, 0, 0, 1);
    ewa::warpPerspective(src, dst, M, cv::Size(32, 32), 0, cv::BORDER_REPLICATE);
    cv::Vec3b p = dst.at<cv::Vec3b>(16, 16);
    if (p != cv::Vec3b(10, 20, 30)) {
        std::printf("consumer: unexpected pixel %d %d %d\n", p[0], p[1], p[2]);
        return 1;
    }
    std::printf("consumer: ewa %s on %s works\n", ewa::kVersion,
                ewa::Context::instance().deviceName().c_str());
    return 0;
}
