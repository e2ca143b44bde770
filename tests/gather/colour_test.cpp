// The gather's colour space: premultiplied alpha (no dark fringes at transparent edges) and
// linear light (averages of light, not of sRGB code values), against the reference too.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "ewa/ewa.hpp"
#include "test_util.hpp"

namespace {

using ewa_test::imagesNear;

using Colour = ewa_test::DeviceTest;

// Rotation by 30 degrees and scale s about the centre of a size image.
cv::Matx33d rotation(cv::Size size, double s) {
    cv::Matx23d A =
        cv::getRotationMatrix2D(cv::Point2f(size.width / 2.f, size.height / 2.f), 30.0, s);
    return cv::Matx33d(A(0, 0), A(0, 1), A(0, 2), A(1, 0), A(1, 1), A(1, 2), 0, 0, 1);
}

// Pixels with alpha > 16 whose colour is not the square's red (within 3 levels).
int fringePixels(const cv::Mat& bgra) {
    int n = 0;
    for (int y = 0; y < bgra.rows; ++y) {
        for (int x = 0; x < bgra.cols; ++x) {
            cv::Vec4b p = bgra.at<cv::Vec4b>(y, x);
            if (p[3] > 16 && (p[2] < 252 || p[1] > 3 || p[0] > 3)) ++n;
        }
    }
    return n;
}

TEST_F(Colour, PremultipliedAlphaLeavesNoDarkFringe) {
    // An opaque red square on transparent black, rotated and shrunk, and magnified: with
    // independent channels the edge pixels mix in the transparent pixels' black (a dark
    // fringe: the test checks it is there); premultiplied, every visible pixel stays red.
    cv::Size size(64, 64);
    cv::Mat src(size, CV_8UC4, cv::Scalar(0, 0, 0, 0));
    src(cv::Rect(16, 16, 32, 32)).setTo(cv::Scalar(0, 0, 255, 255));
    for (double s : {0.7, 2.5}) {
        for (ewa::Filter f : {ewa::Filter::Gaussian, ewa::Filter::Robidoux}) {
            ewa::Params params;
            params.filter = f;
            cv::Mat independent, premultiplied;
            ewa::warpPerspective(src, independent, rotation(size, s), size, 0, cv::BORDER_CONSTANT,
                                 cv::Scalar(0, 0, 0, 0), params);
            params.alpha = ewa::Alpha::Premultiplied;
            ewa::warpPerspective(src, premultiplied, rotation(size, s), size, 0,
                                 cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0, 0), params);
            std::string what = cv::format("scale %g filter %d", s, static_cast<int>(f));
            EXPECT_GT(fringePixels(independent), 20) << what << ": no fringe to remove";
            EXPECT_EQ(fringePixels(premultiplied), 0) << what;
            // Alpha itself is filtered the same way in both modes.
            cv::Mat a1, a2;
            cv::extractChannel(independent, a1, 3);
            cv::extractChannel(premultiplied, a2, 3);
            EXPECT_TRUE(imagesNear(a1, a2, 0, what + " alpha"));
        }
    }
}

TEST_F(Colour, LinearLightCheckerboardShrinksTo188) {
    // A black/white 1-pixel checkerboard shrunk 8x: half the light of white is sRGB 188;
    // filtering code values gives 128. Grey and colour, 8- and 16-bit.
    cv::Size size(256, 256);
    for (int type : {CV_8UC1, CV_8UC3, CV_16UC1}) {
        const double one = CV_MAT_DEPTH(type) == CV_16U ? 65535 : 255;
        cv::Mat src(size, type);
        for (int y = 0; y < size.height; ++y) {
            for (int x = 0; x < size.width; ++x) {
                cv::Mat px = src(cv::Rect(x, y, 1, 1));
                px.setTo(cv::Scalar::all((x + y) % 2 ? one : 0));
            }
        }
        cv::Matx33d M(0.125, 0, 0.4375, 0, 0.125, 0.4375, 0, 0, 1);  // texel centres align
        cv::Size dsize(32, 32);
        ewa::Params params;
        cv::Mat code, linear;
        ewa::warpPerspective(src, code, M, dsize, 0, cv::BORDER_REFLECT_101, cv::Scalar(), params);
        params.linear_light = true;
        ewa::warpPerspective(src, linear, M, dsize, 0, cv::BORDER_REFLECT_101, cv::Scalar(),
                             params);
        cv::Scalar mc = cv::mean(code), ml = cv::mean(linear);
        double lo, hi;
        cv::minMaxLoc(linear.reshape(1), &lo, &hi);
        std::string what = cv::format("type %d", type);
        EXPECT_NEAR(mc[0] / one * 255, 127.5, 1.5) << what;
        EXPECT_NEAR(ml[0] / one * 255, 187.5, 1.5) << what;  // 255 srgbEncode(0.5) = 187.5
        EXPECT_GE(lo / one * 255, 185) << what;
        EXPECT_LE(hi / one * 255, 190) << what;
    }
}

TEST_F(Colour, MatchesReference) {
    // Linear light and premultiplied alpha, OpenCL against the reference (exact transfer
    // functions in double), pyramid on and off, with a CONSTANT border value that must be
    // converted too. Tolerance: 1 LSB at 8 bits; at 16 bits the encode's slope near black
    // (12.92) magnifies the float vs double difference, so 20 LSB of 65535.
    cv::Size size(97, 61);
    const cv::Matx33d warps[] = {rotation(size, 0.3), rotation(size, 1.7),
                                 cv::Matx33d(0.4, 0.3, 5, -0.1, 0.5, 8, 0.0004, 0.003, 1)};
    for (int type : {CV_8UC4, CV_16UC3}) {
        cv::Mat src = ewa_test::randomImage(size, type, 5);
        cv::GaussianBlur(src, src, cv::Size(), 1.5, 1.5);
        for (const cv::Matx33d& M : warps) {
            for (bool pyramid : {true, false}) {
                for (int mode = 1; mode < 4; ++mode) {  // linear, premultiplied, both
                    ewa::Params params;
                    params.pyramid = pyramid;
                    params.linear_light = mode & 1;
                    params.alpha = (mode & 2) && CV_MAT_CN(type) == 4 ? ewa::Alpha::Premultiplied
                                                                      : ewa::Alpha::Independent;
                    if (!params.linear_light && params.alpha == ewa::Alpha::Independent) continue;
                    const double one = CV_MAT_DEPTH(type) == CV_16U ? 65535 : 255;
                    cv::Scalar border(0.2 * one, 0.5 * one, 0.9 * one, 0.6 * one);
                    cv::Mat got, want;
                    ewa::warpPerspective(src, got, M, size, 0, cv::BORDER_CONSTANT, border, params);
                    params.backend = ewa::Backend::Reference;
                    ewa::warpPerspective(src, want, M, size, 0, cv::BORDER_CONSTANT, border,
                                         params);
                    EXPECT_TRUE(
                        imagesNear(got, want, CV_MAT_DEPTH(type) == CV_16U ? 20 : 1,
                                   cv::format("type %d mode %d pyramid %d", type, mode, pyramid)));
                }
            }
        }
    }
}

TEST_F(Colour, PreparedSourceKeepsAPyramidPerColourSpace) {
    // ewa::Source caches its pyramid per colour space: each call equals the plain call.
    cv::Mat img = ewa_test::randomImage(cv::Size(128, 96), CV_8UC4, 8);
    ewa::Source prepared(img);
    cv::Matx33d M = rotation(img.size(), 0.3);
    for (int mode = 0; mode < 4; ++mode) {
        ewa::Params params;
        params.linear_light = mode & 1;
        params.alpha = mode & 2 ? ewa::Alpha::Premultiplied : ewa::Alpha::Independent;
        cv::Mat plain, cached;
        ewa::warpPerspective(img, plain, M, img.size(), 0, cv::BORDER_CONSTANT, cv::Scalar(),
                             params);
        ewa::warpPerspective(prepared, cached, M, img.size(), 0, cv::BORDER_CONSTANT, cv::Scalar(),
                             params);
        EXPECT_TRUE(ewa_test::bitIdentical(plain, cached)) << "mode " << mode;
    }
}

TEST_F(Colour, RefusesWhatItCannotMean) {
    cv::Mat rgb(8, 8, CV_8UC3, cv::Scalar::all(9)), grey_f(8, 8, CV_32FC1, cv::Scalar(1)), dst;
    cv::Mat rgba(8, 8, CV_8UC4, cv::Scalar::all(9));
    ewa::Params premultiplied;
    premultiplied.alpha = ewa::Alpha::Premultiplied;
    ewa::Params linear;
    linear.linear_light = true;
    cv::Matx33d I = cv::Matx33d::eye();
    ewa_test::expectRefused([&] { ewa::warpPerspective(rgb, dst, I, {}, 0, 0, {}, premultiplied); },
                            cv::Error::StsBadArg, "4-channel");
    ewa_test::expectRefused([&] { ewa::warpPerspective(grey_f, dst, I, {}, 0, 0, {}, linear); },
                            cv::Error::StsBadArg, "linear_light");
    ewa_test::expectRefused(
        [&] { ewa::splatPerspective(rgba, dst, I, cv::Size(8, 8), 0, 0, {}, premultiplied); },
        cv::Error::StsBadArg, "for the gather");
    ewa_test::expectRefused(
        [&] { ewa::splatPerspective(rgba, dst, I, cv::Size(8, 8), 0, 0, {}, linear); },
        cv::Error::StsBadArg, "for the gather");
    ewa::Params bad;
    bad.filter = static_cast<ewa::Filter>(7);
    ewa_test::expectRefused([&] { ewa::warpPerspective(rgba, dst, I, {}, 0, 0, {}, bad); },
                            cv::Error::StsBadArg, "Params::filter");
    bad = ewa::Params();
    bad.alpha = static_cast<ewa::Alpha>(7);
    ewa_test::expectRefused([&] { ewa::warpPerspective(rgba, dst, I, {}, 0, 0, {}, bad); },
                            cv::Error::StsBadArg, "Params::alpha");
}

}  // namespace
