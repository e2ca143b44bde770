// cv::UMat in and out on OpenCV's own OpenCL context: no host round trip, the same results
// as cv::Mat. OpenCV uses a CPU OpenCL device only with OPENCV_OPENCL_DEVICE=:CPU:, which
// the fixture sets (unless already set) before OpenCV's OpenCL initialises.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/core/ocl.hpp>
#include <opencv2/imgproc.hpp>

#include "ewa/ewa.hpp"
#include "gather/gather_cl.hpp"
#include "test_util.hpp"

namespace {

using ewa_test::imagesNear;

class UMatPath : public ::testing::Test {
  protected:
    void SetUp() override {
        setenv("OPENCV_OPENCL_DEVICE", ":CPU:", 0);
        ASSERT_TRUE(cv::ocl::useOpenCL()) << "OpenCV's OpenCL is off on this machine";
        ewa_test::announceDevice();
    }
};

const cv::Matx33d kM(0.7, 0.15, 10, -0.1, 0.8, 6, 0.0008, 0.0004, 1);

TEST_F(UMatPath, ZeroCopyAndSameResultAsMat) {
    cv::Mat img = ewa_test::randomImage(cv::Size(120, 90), CV_8UC4, 3), want;
    for (int border : {cv::BORDER_CONSTANT, cv::BORDER_WRAP, cv::BORDER_REFLECT_101}) {
        ewa::warpPerspective(img, want, kM, cv::Size(100, 80), 0, border, cv::Scalar(9));
        cv::UMat src = img.getUMat(cv::ACCESS_READ).clone(), dst;
        ewa::warpPerspective(src, dst, kM, cv::Size(100, 80), 0, border, cv::Scalar(9));
        // The kernel read src's buffer and wrote dst's: OpenCV marks dst's host copy
        // obsolete (the data lives in the device buffer only), which a host round trip
        // (map, write, unmap) would not leave.
        ewa::detail::BufferHandles used = ewa::detail::lastUMatBuffers();
        EXPECT_EQ(used.src, src.handle(cv::ACCESS_READ));
        EXPECT_EQ(used.dst, dst.handle(cv::ACCESS_READ));
        EXPECT_TRUE(dst.u->hostCopyObsolete());
        EXPECT_TRUE(
            imagesNear(dst.getMat(cv::ACCESS_READ), want, 0, cv::format("border %d", border)));
    }
}

TEST_F(UMatPath, FiltersAndColourSpacesEqualTheMatPath) {
    // Robidoux and Lanczos, premultiplied alpha and linear light on the UMat path: the same
    // bits as the cv::Mat path (the colour conversion reads the UMat's buffer at its offset).
    cv::Mat big = ewa_test::randomImage(cv::Size(140, 100), CV_8UC4, 4), want;
    cv::Mat img = big(cv::Rect(9, 5, 120, 90));
    cv::UMat src = big.getUMat(cv::ACCESS_READ).clone()(cv::Rect(9, 5, 120, 90)), dst;
    for (ewa::Filter f : {ewa::Filter::Gaussian, ewa::Filter::Robidoux, ewa::Filter::Lanczos}) {
        ewa::Params params;
        params.filter = f;
        params.alpha = ewa::Alpha::Premultiplied;
        params.linear_light = f != ewa::Filter::Lanczos;
        ewa::warpPerspective(img, want, kM, cv::Size(100, 80), 0, cv::BORDER_CONSTANT,
                             cv::Scalar(9, 60, 200, 128), params);
        ewa::warpPerspective(src, dst, kM, cv::Size(100, 80), 0, cv::BORDER_CONSTANT,
                             cv::Scalar(9, 60, 200, 128), params);
        EXPECT_EQ(ewa::detail::lastUMatBuffers().dst, dst.handle(cv::ACCESS_READ));
        EXPECT_TRUE(imagesNear(dst.getMat(cv::ACCESS_READ), want, 0,
                               cv::format("filter %d", static_cast<int>(f))));
    }
}

TEST_F(UMatPath, PyramidOfASourceRoiEqualsTheMatPath) {
    // An 8x minification, so the gather reads the pyramid's coarser levels (level 1 from the
    // source's own elements, read at the UMat's offset and step): the same bits as from the
    // Mat. Odd sizes, and the borders with and without the levels' margins.
    cv::Mat big = ewa_test::randomImage(cv::Size(300, 220), CV_8UC4, 6), want;
    const cv::Rect roi(11, 7, 257, 181);
    cv::Mat img = big(roi);
    cv::UMat src = big.getUMat(cv::ACCESS_READ).clone()(roi), dst;
    const cv::Matx33d shrink(8.1, 0.4, 1.5, -0.3, 7.8, 2.5, 0.002, 0.001, 1);
    for (int border : {cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, cv::BORDER_WRAP}) {
        ewa::warpPerspective(img, want, shrink, cv::Size(31, 22), cv::WARP_INVERSE_MAP, border,
                             cv::Scalar(9, 60, 200, 128));
        ewa::warpPerspective(src, dst, shrink, cv::Size(31, 22), cv::WARP_INVERSE_MAP, border,
                             cv::Scalar(9, 60, 200, 128));
        EXPECT_TRUE(
            imagesNear(dst.getMat(cv::ACCESS_READ), want, 0, cv::format("border %d", border)));
    }
}

TEST_F(UMatPath, ChainWithOpenCVEqualsMatChain) {
    // UMat -> ewa -> cv::GaussianBlur (OpenCV's OpenCL) -> ewa, against the same on cv::Mat.
    // 2 LSB: OpenCV's OpenCL and CPU GaussianBlur round differently by 1, and ewa can carry
    // that 1 into one more.
    cv::Mat img = ewa_test::randomImage(cv::Size(128, 96), CV_8UC3, 5), a, b;
    cv::Matx33d M2(1.1, -0.05, -4, 0.05, 1.05, -3, -0.0004, 0.0002, 1);
    ewa::warpPerspective(img, a, kM, img.size());
    cv::GaussianBlur(a, b, cv::Size(5, 5), 1.2);
    ewa::warpPerspective(b, a, M2, img.size());
    cv::UMat u = img.getUMat(cv::ACCESS_READ).clone(), v, w;
    ewa::warpPerspective(u, v, kM, img.size());
    cv::GaussianBlur(v, w, cv::Size(5, 5), 1.2);
    ewa::warpPerspective(w, v, M2, img.size());
    EXPECT_TRUE(imagesNear(v.getMat(cv::ACCESS_READ), a, 2.0, "chain"));
}

TEST_F(UMatPath, RoisInPlaceTransparentAndRemap) {
    cv::Mat img = ewa_test::randomImage(cv::Size(90, 70), CV_32FC1, 8), want;
    ewa::warpPerspective(img, want, kM, cv::Size(60, 50));
    // ROIs: the source inside a bigger UMat, the destination a ROI of another (offsets and
    // steps that are not the image's own).
    cv::UMat big(100, 120, CV_32FC1, cv::Scalar(-1)), big_dst(70, 80, CV_32FC1, cv::Scalar(5));
    img.copyTo(big(cv::Rect(13, 7, 90, 70)));
    cv::UMat roi = big_dst(cv::Rect(9, 11, 60, 50));
    ewa::warpPerspective(big(cv::Rect(13, 7, 90, 70)), roi, kM, cv::Size(60, 50));
    EXPECT_TRUE(imagesNear(roi.getMat(cv::ACCESS_READ), want, 0, "ROI"));
    EXPECT_EQ(big_dst.getMat(cv::ACCESS_READ).at<float>(0, 0), 5.f);  // outside the ROI
    // In place.
    cv::UMat inplace = img.getUMat(cv::ACCESS_READ).clone();
    cv::Mat want_same;
    ewa::warpPerspective(img, want_same, kM, img.size());
    ewa::warpPerspective(inplace, inplace, kM, img.size());
    EXPECT_TRUE(imagesNear(inplace.getMat(cv::ACCESS_READ), want_same, 0, "in place"));
    // TRANSPARENT keeps what dst held.
    cv::Mat prior(img.size(), CV_32FC1, cv::Scalar(42)), t_want = prior.clone();
    ewa::warpPerspective(img, t_want, kM, img.size(), 0, cv::BORDER_TRANSPARENT);
    cv::UMat t = prior.getUMat(cv::ACCESS_READ).clone();
    ewa::warpPerspective(img.getUMat(cv::ACCESS_READ), t, kM, img.size(), 0,
                         cv::BORDER_TRANSPARENT);
    EXPECT_TRUE(imagesNear(t.getMat(cv::ACCESS_READ), t_want, 0, "transparent"));
    // remap.
    cv::Mat map(40, 50, CV_32FC2);
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 50; ++x) map.at<cv::Vec2f>(y, x) = cv::Vec2f(1.7f * x, 1.6f * y + 2);
    cv::Mat r_want;
    ewa::remap(img, r_want, map, cv::noArray(), cv::INTER_LINEAR);
    cv::UMat r;
    ewa::remap(img.getUMat(cv::ACCESS_READ), r, map, cv::noArray(), cv::INTER_LINEAR);
    EXPECT_TRUE(imagesNear(r.getMat(cv::ACCESS_READ), r_want, 0, "remap"));
}

}  // namespace
