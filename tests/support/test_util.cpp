#include "test_util.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "ewa/ewa.hpp"
#include "scenes.hpp"

namespace ewa_test {

double referenceTolerance(int depth) {
    return depth == CV_32F ? 0.02 : depth == CV_16U ? 6.0 : 1.0;
}

cv::Mat randomImage(cv::Size size, int type, uint64_t seed) {
    cv::Mat img(size, type);
    cv::RNG rng(seed);
    double hi = CV_MAT_DEPTH(type) == CV_16U ? 65535 : 255;
    rng.fill(img, cv::RNG::UNIFORM, 0, hi + (CV_MAT_DEPTH(type) == CV_32F ? 0 : 1));
    return img;
}

std::vector<Warp> standardWarps(cv::Size size) {
    double cx = 0.5 * (size.width - 1), cy = 0.5 * (size.height - 1);
    cv::Matx33d to_origin(1, 0, -cx, 0, 1, -cy, 0, 0, 1), back(1, 0, cx, 0, 1, cy, 0, 0, 1);
    auto about_centre = [&](const cv::Matx33d& A) { return back * A * to_origin; };
    double c = std::cos(CV_PI / 6), s = std::sin(CV_PI / 6);
    // Ground plane: horizon at a quarter of the height, unit scale near the bottom row.
    double horizon = 0.25 * size.height;
    double focal = std::max(4.0, 0.75 * size.height);
    cv::Matx33d plane = ewa_scenes::groundPlane(size, horizon, focal, 1.0);
    return {
        {"identity", cv::Matx33d::eye(), 0, false},
        {"shrink0.3", about_centre(cv::Matx33d(0.3, 0, 0, 0, 0.3, 0, 0, 0, 1)), 0, false},
        {"magnify3", about_centre(cv::Matx33d(3, 0, 0, 0, 3, 0, 0, 0, 1)), 0, false},
        {"rotate30", about_centre(cv::Matx33d(c, -s, 0, s, c, 0, 0, 0, 1)), 0, false},
        {"shear", about_centre(cv::Matx33d(1, 2.5, 0, 0, 0.2, 0, 0, 0, 1)), 0, false},
        {"horizon", plane, cv::WARP_INVERSE_MAP, true},
    };
}

::testing::AssertionResult imagesNear(const cv::Mat& a, const cv::Mat& b, double tol,
                                      const std::string& what) {
    if (a.size() != b.size() || a.type() != b.type()) {
        return ::testing::AssertionFailure() << what << ": size/type differ";
    }
    cv::Mat a64, b64;
    a.convertTo(a64, CV_64F);
    b.convertTo(b64, CV_64F);
    int cn = a.channels();
    double worst = 0;
    int bad = 0;
    std::string first;
    for (int y = 0; y < a.rows; ++y) {
        const double* pa = a64.ptr<double>(y);
        const double* pb = b64.ptr<double>(y);
        for (int i = 0; i < a.cols * cn; ++i) {
            double d = std::abs(pa[i] - pb[i]);
            if (!(d <= tol)) {
                if (bad++ == 0) {
                    first = cv::format("first at (x=%d, y=%d, c=%d): %.6g vs %.6g", i / cn, y,
                                       i % cn, pa[i], pb[i]);
                }
            }
            if (!(d <= worst)) worst = d;
        }
    }
    if (bad == 0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << what << ": " << bad << " values differ by more than "
                                         << tol << " (max " << worst << "); " << first;
}

bool allFinite(const cv::Mat& img) { return cv::checkRange(img); }

bool bitIdentical(const cv::Mat& a, const cv::Mat& b) {
    if (a.size() != b.size() || a.type() != b.type()) return false;
    for (int y = 0; y < a.rows; ++y) {
        if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
    }
    return true;
}

::testing::internal::ParamGenerator<TypeBorderCase> allTypesAndBorders() {
    return ::testing::Combine(
        ::testing::Values(CV_8U, CV_16U, CV_32F), ::testing::Values(1, 3, 4),
        ::testing::Values(cv::BORDER_CONSTANT, cv::BORDER_REPLICATE, cv::BORDER_REFLECT,
                          cv::BORDER_WRAP, cv::BORDER_REFLECT_101, cv::BORDER_TRANSPARENT));
}

std::string typeBorderName(const ::testing::TestParamInfo<TypeBorderCase>& info) {
    static const char* borders[] = {"constant", "replicate",  "reflect",
                                    "wrap",     "reflect101", "transparent"};
    auto [depth, cn, border] = info.param;
    return std::string(depth == CV_8U    ? "u8"
                       : depth == CV_16U ? "u16"
                                         : "f32") +
           "_c" + std::to_string(cn) + "_" + borders[border];
}

void announceDevice() {
    static bool done = false;
    if (done) return;
    done = true;
    std::printf("[ ewa      ] OpenCL device: %s (%s)\n",
                ewa::Context::instance().deviceName().c_str(),
                ewa::Context::instance().platformName().c_str());
}

// Pixels next to the horizon are the one place where float and double legitimately part:
// p2 there is a difference of nearly equal terms, so the float source position (and the
// pyramid level chosen from it) carries a relative error of ~1e-7 / p2. The comparison
// skips destination rows within kHorizonGuardRows of the horizon row; the tests of the
// horizon itself (finite output, border value beyond it) cover those rows.
constexpr int kHorizonGuardRows = 2;

// TRANSPARENT leaves a pixel alone when its source point lies outside the image's area; a
// float and a double position on that boundary may decide differently. Pixels whose
// (double) source point lies within kEdgeSlack texels of the boundary are not compared.
constexpr double kEdgeSlack = 1e-3;

void maskHorizonRows(const ewa_test::Warp& warp, int guard_rows, cv::Mat& a, cv::Mat& b) {
    if (!warp.has_horizon) return;
    int h = static_cast<int>(0.25 * a.rows);
    cv::Range guard(std::max(0, h - guard_rows), std::min(a.rows, h + guard_rows + 1));
    a.rowRange(guard).setTo(0);
    b.rowRange(guard).setTo(0);
}

// Zeroes, in both images, the pixels the comparison must skip (see above).
void maskUndecidable(const ewa_test::Warp& warp, cv::Size src_size, int border, cv::Mat& a,
                     cv::Mat& b) {
    maskHorizonRows(warp, kHorizonGuardRows, a, b);
    if (border != cv::BORDER_TRANSPARENT) return;
    cv::Matx33d N = warp.flags & cv::WARP_INVERSE_MAP ? warp.M : warp.M.inv();
    auto near = [](double u, double edge) { return std::abs(u - edge) < kEdgeSlack; };
    for (int y = 0; y < a.rows; ++y) {
        for (int x = 0; x < a.cols; ++x) {
            cv::Vec3d p = N * cv::Vec3d(x, y, 1);
            double u = p[0] / p[2], v = p[1] / p[2];
            if (near(u, -0.5) || near(v, -0.5) || near(u, src_size.width - 0.5) ||
                near(v, src_size.height - 0.5)) {
                a(cv::Rect(x, y, 1, 1)).setTo(0);
                b(cv::Rect(x, y, 1, 1)).setTo(0);
            }
        }
    }
}

}  // namespace ewa_test
