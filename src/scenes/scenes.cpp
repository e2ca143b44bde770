#include "scenes.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace ewa_scenes {

cv::Mat checkerboard(int size, int square, cv::Scalar a, cv::Scalar b) {
    cv::Mat img(size, size, CV_8UC3);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            bool odd = ((x / square) + (y / square)) % 2 != 0;
            const cv::Scalar& c = odd ? b : a;
            img.at<cv::Vec3b>(y, x) =
                cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                          cv::saturate_cast<uchar>(c[2]));
        }
    }
    return img;
}

cv::Matx33d groundPlane(cv::Size dsize, double horizon_y, double focal, double texels_per_unit) {
    // Camera at height h = 1 looking along +Z: a plane point (X, Z) appears at
    // x = cx + f X / Z, y = horizon_y + f / Z. Inverting, with w = y - horizon_y > 0:
    // Z = f / w, X = (x - cx) / w, and u = s X + u0, v = s Z (s = texels per unit).
    double s = texels_per_unit, cx = 0.5 * (dsize.width - 1), f = focal;
    return cv::Matx33d(s, 0, -s * cx,  //
                       0, 0, s * f,    //
                       0, 1, -horizon_y);
}

cv::Mat textPage(cv::Size size) {
    cv::Mat page(size, CV_8UC1, cv::Scalar(255));
    cv::RNG rng(7);
    const char* words[] = {"EWA",     "filter",   "alias",   "moire", "Heckbert", "ellipse",
                           "horizon", "Gaussian", "pyramid", "texel", "warp",     "OpenCL"};
    int line_height = std::max(8, size.height / 40);
    double scale = line_height / 30.0;
    for (int y = line_height; y < size.height - 4; y += line_height + line_height / 3) {
        int x = 4;
        while (x < size.width - 20) {
            const char* w = words[rng.uniform(0, 12)];
            cv::putText(page, w, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0),
                        std::max(1, line_height / 12), cv::LINE_AA);
            int base = 0;
            x += cv::getTextSize(w, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base).width +
                 line_height / 2;
        }
    }
    return page;
}

cv::Mat photo(cv::Size size) {
    cv::Mat img(size, CV_8UC3);
    for (int y = 0; y < size.height; ++y) {
        for (int x = 0; x < size.width; ++x) {
            double u = x / static_cast<double>(size.width),
                   v = y / static_cast<double>(size.height);
            double g = 0.5 + 0.25 * std::sin(40 * u + 9 * v) + 0.15 * std::sin(170 * (u + v)) +
                       0.1 * std::cos(320 * u * v + 5 * u);
            double blob = std::exp(-30 * ((u - 0.3) * (u - 0.3) + (v - 0.6) * (v - 0.6)));
            double ring =
                0.5 + 0.5 * std::cos(900 * ((u - 0.7) * (u - 0.7) + (v - 0.3) * (v - 0.3)));
            img.at<cv::Vec3b>(y, x) =
                cv::Vec3b(cv::saturate_cast<uchar>(255 * (0.6 * g + 0.4 * ring)),
                          cv::saturate_cast<uchar>(255 * (0.7 * g + 0.3 * blob)),
                          cv::saturate_cast<uchar>(255 * (0.5 * ring + 0.5 * blob)));
        }
    }
    return img;
}

}  // namespace ewa_scenes
