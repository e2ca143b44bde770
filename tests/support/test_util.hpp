// Helpers shared by the tests: random images, the standard warps, and image comparison that
// names the first differing pixel and both values.
#pragma once

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <string>
#include <tuple>
#include <vector>

namespace ewa_test {

// Sets POCL_CACHE_DIR (if unset) and prints the device once.
void announceDevice();

// The fixture of every test that runs kernels: the device announced once per process.
class DeviceTest : public ::testing::Test {
  protected:
    void SetUp() override { announceDevice(); }
};
template <typename P>
class DeviceTestWithParam : public ::testing::TestWithParam<P> {
  protected:
    void SetUp() override { announceDevice(); }
};

// Tolerance of OpenCL (float) against the reference (double), per depth, on uniform noise,
// the worst case for position errors: the kernels' float matrix carries a relative error of
// ~6e-8, so a position |u| ~ 1000 texels (or pixels) is off by up to ~1e-4, and noise
// filtered at sigma ~0.7 has gradients up to ~150 per texel of a 255 range: 0.015 of 255;
// float sums add ~1e-5 relative.
// 8U: 1 LSB (that error, plus float sums landing on the other side of a .5 boundary).
// 16U: 6 LSB (the same 0.015/255 of range, 4 LSB, plus rounding). 32F: 0.02 on [0, 255].
double referenceTolerance(int depth);

// Uniform noise over the depth's range (CV_32F: [0, 255]): the hardest content for a filter
// comparison, since every position error shows.
cv::Mat randomImage(cv::Size size, int type, uint64_t seed);

struct Warp {
    std::string name;
    cv::Matx33d M;     // the matrix to pass
    int flags;         // 0 or cv::WARP_INVERSE_MAP
    bool has_horizon;  // some destination pixels see nothing
};

// identity, shrink 0.3, magnify 3, rotate 30 degrees, strong anisotropic shear, and a ground
// plane with its horizon a quarter of the way down: all about the centre of a size image.
std::vector<Warp> standardWarps(cv::Size size);

// Largest |a - b| over all pixels and channels, with the first pixel where it exceeds tol.
::testing::AssertionResult imagesNear(const cv::Mat& a, const cv::Mat& b, double tol,
                                      const std::string& what);

// True when no element of a CV_32F image is NaN or infinite.
bool allFinite(const cv::Mat& img);

// Same size, type and bytes (ROIs compared row by row).
bool bitIdentical(const cv::Mat& a, const cv::Mat& b);

// Expects fn to throw cv::Exception with `code` and a message containing `needle`.
template <typename Fn>
void expectRefused(Fn fn, int code, const std::string& needle) {
    try {
        fn();
        ADD_FAILURE() << "no exception; expected one mentioning '" << needle << "'";
    } catch (const cv::Exception& e) {
        EXPECT_EQ(e.code, code) << e.err;
        EXPECT_NE(e.err.find(needle), std::string::npos) << "message: " << e.err;
    }
}

// The depth x channels x border mode matrix of the reference comparisons, and its test names
// ("u8_c3_reflect101").
using TypeBorderCase = std::tuple<int, int, int>;  // depth, channels, border
::testing::internal::ParamGenerator<TypeBorderCase> allTypesAndBorders();
std::string typeBorderName(const ::testing::TestParamInfo<TypeBorderCase>& info);

// Zeroes, in both images, the pixels where float and double may legitimately decide
// differently: rows next to the warp's horizon, and under TRANSPARENT pixels whose source
// point lies on the image's boundary (test_util.cpp says why).
void maskUndecidable(const Warp& warp, cv::Size src_size, int border, cv::Mat& a, cv::Mat& b);

// Zeroes, in both images, the rows within guard_rows of a horizon warp's horizon row (the
// test warps put it at a quarter of the height); nothing for a warp without one.
void maskHorizonRows(const Warp& warp, int guard_rows, cv::Mat& a, cv::Mat& b);

}  // namespace ewa_test
