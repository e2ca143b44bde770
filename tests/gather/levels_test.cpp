// An image warped in pieces (ewa/levels.hpp): pyramidLevel of a window equals the whole image's
// level away from the window's cut edges, and warpPerspectiveFromLevel gives every pixel it
// computes exactly what warpPerspective of the whole image gives it.
#include <gtest/gtest.h>

#include "ewa/ewa.hpp"
#include "test_util.hpp"

namespace {

using LevelsTest = ewa_test::DeviceTest;

// The horizon warp of the standard set (its horizon a quarter of the way down).
ewa_test::Warp horizonWarp(cv::Size size) {
    for (const ewa_test::Warp& w : ewa_test::standardWarps(size)) {
        if (w.has_horizon) return w;
    }
    ADD_FAILURE() << "no horizon warp";
    return {};
}

TEST_F(LevelsTest, LevelSizeMatchesTheStoredLevel) {
    cv::Mat img = ewa_test::randomImage(cv::Size(37, 20), CV_8UC3, 3);
    for (int border : {cv::BORDER_CONSTANT, cv::BORDER_REPLICATE, cv::BORDER_TRANSPARENT}) {
        for (int level : {0, 1, 3, 5}) {
            cv::Mat L = ewa::pyramidLevel(img, level, border);
            EXPECT_EQ(L.size(), ewa::pyramidLevelSize(img.size(), level, border));
            EXPECT_EQ(L.type(), CV_32FC3);
            const int m = ewa::pyramidLevelMargin(level, border);
            EXPECT_EQ(L.cols - 2 * m, (37 + (1 << level) - 1) >> level);
        }
    }
    // Level 0 is the image in float (no colour option set).
    cv::Mat want;
    img.convertTo(want, CV_32FC3);
    EXPECT_TRUE(ewa_test::bitIdentical(ewa::pyramidLevel(img, 0), want));
}

TEST_F(LevelsTest, SeveralLevelsAtOnceAreEachLevel) {
    cv::Mat img = ewa_test::randomImage(cv::Size(90, 70), CV_16UC4, 8);
    std::vector<cv::Mat> levels = ewa::pyramidLevels(img, 1, 3, cv::BORDER_CONSTANT);
    ASSERT_EQ(levels.size(), 3u);
    for (int L = 1; L <= 3; ++L) {
        EXPECT_TRUE(ewa_test::bitIdentical(levels[L - 1], ewa::pyramidLevel(img, L))) << L;
    }
    ewa_test::expectRefused([&] { ewa::pyramidLevels(img, 3, 2); }, cv::Error::StsOutOfRange,
                            "levels 3 to 2");
}

// A window whose origin lies on level 3's grid, reaching the image's right and bottom edges:
// its level 3 is the image's, but for the texels next to the cut (left and top) edges. At
// x0 = 40 (5 texels of level 3, 10 of level 2) ewa_pyr_down's groups of four texels fall
// elsewhere in the window than in the image, so a texel one path sums as vectors the other
// sums alone: the same bits either way.
TEST_F(LevelsTest, WindowLevelEqualsTheImageLevelAwayFromItsCuts) {
    const int level = 3, y0 = 32;
    for (int x0 : {64, 40}) {
        for (int type : {CV_8UC4, CV_8UC3, CV_32FC1}) {
            for (int border : {cv::BORDER_CONSTANT, cv::BORDER_REPLICATE, cv::BORDER_TRANSPARENT}) {
                cv::Mat img = ewa_test::randomImage(cv::Size(300, 203), type, 11);
                const cv::Scalar value(10, 200, 30, 255);
                cv::Mat whole = ewa::pyramidLevel(img, level, border, value);
                cv::Mat part = ewa::pyramidLevel(img(cv::Rect(x0, y0, 300 - x0, 203 - y0)), level,
                                                 border, value);
                // Window stored (i, j) is whole stored (i + x0 / 8, j + y0 / 8); skip the halo.
                const int h = ewa::pyramidLevelHalo + ewa::pyramidLevelMargin(level, border);
                cv::Rect in_part(h, h, part.cols - h, part.rows - h);
                cv::Rect in_whole = in_part + cv::Point(x0 >> level, y0 >> level);
                ASSERT_EQ(in_whole.br(), cv::Point(whole.cols, whole.rows));
                EXPECT_TRUE(ewa_test::bitIdentical(part(in_part), whole(in_whole)))
                    << "x0 " << x0 << " type " << type << " border " << border;
            }
        }
    }
}

// Pixels computed from level 2 on equal the whole warp's; those that need level 0 or 1 keep
// dst. A pixel counts as computed when two different initial dsts give the same value.
TEST_F(LevelsTest, WarpFromLevelEqualsTheWholeWarpWhereItWrites) {
    const cv::Size size(256, 192);
    const ewa_test::Warp warp = horizonWarp(size);
    const int level = 2;
    for (int type : {CV_8UC4, CV_8UC1, CV_32FC3}) {
        for (int border : {cv::BORDER_CONSTANT, cv::BORDER_REPLICATE, cv::BORDER_TRANSPARENT}) {
            cv::Mat img = ewa_test::randomImage(size, type, 5);
            const cv::Scalar value(40, 80, 120, 200);
            cv::Mat whole(size, type, cv::Scalar::all(0));
            ewa::warpPerspective(img, whole, warp.M, size, warp.flags, border, value);
            cv::Mat L = ewa::pyramidLevel(img, level, border, value);
            cv::Mat a(size, type, cv::Scalar::all(0)), b(size, type, cv::Scalar::all(1));
            ewa::warpPerspectiveFromLevel(L, level, size, type, a, warp.M, warp.flags, border,
                                          value);
            ewa::warpPerspectiveFromLevel(L, level, size, type, b, warp.M, warp.flags, border,
                                          value);
            cv::Mat same;
            cv::compare(a.reshape(1), b.reshape(1), same, cv::CMP_EQ);
            cv::Mat computed = same.reshape(img.channels());
            int written = 0, wrong = 0, kept = 0;
            for (int y = 0; y < size.height; ++y) {
                for (int x = 0; x < size.width; ++x) {
                    const uchar* c = computed.ptr<uchar>(y) + x * img.channels();
                    bool all = true;
                    for (int k = 0; k < img.channels(); ++k) all = all && c[k];
                    if (!all) {
                        ++kept;
                        continue;
                    }
                    ++written;
                    const uchar* pa = a.ptr(y) + x * a.elemSize();
                    const uchar* pw = whole.ptr(y) + x * whole.elemSize();
                    if (std::memcmp(pa, pw, a.elemSize()) != 0) ++wrong;
                }
            }
            const std::string what = cv::format("type %d border %d", type, border);
            EXPECT_EQ(wrong, 0) << what;
            // Near the horizon (a quarter down) the coarse levels; far below, level 0. (Under
            // TRANSPARENT most of the coarse pixels see beyond the image and keep dst.)
            EXPECT_GT(written, border == cv::BORDER_TRANSPARENT ? 64 : size.area() / 8) << what;
            EXPECT_GT(kept, size.area() / 8) << what;
            EXPECT_EQ(a.at<uchar>(size.height - 1, size.width / 2 * img.channels()), 0) << what;
        }
    }
}

TEST_F(LevelsTest, BadArgumentsAreRefused) {
    const cv::Size size(64, 48);
    const ewa_test::Warp warp = horizonWarp(size);
    cv::Mat img = ewa_test::randomImage(size, CV_8UC3, 1);
    cv::Mat L = ewa::pyramidLevel(img, 2);
    cv::Mat dst(size, CV_8UC3, cv::Scalar::all(0));
    auto from = [&](const cv::Mat& level_image, int level, cv::Mat& d, const ewa::Params& p) {
        ewa::warpPerspectiveFromLevel(level_image, level, size, CV_8UC3, d, warp.M, warp.flags,
                                      cv::BORDER_CONSTANT, cv::Scalar(), p);
    };
    ewa::Params params;
    ewa_test::expectRefused([&] { ewa::pyramidLevel(img, 7); }, cv::Error::StsOutOfRange,
                            "levels 0 to 6");
    ewa_test::expectRefused([&] { ewa::pyramidLevel(img, -1); }, cv::Error::StsOutOfRange,
                            "level -1");
    ewa_test::expectRefused([&] { from(L, 0, dst, params); }, cv::Error::StsOutOfRange,
                            "use warpPerspective");
    ewa_test::expectRefused([&] { from(L, 3, dst, params); }, cv::Error::StsBadSize,
                            "level 3 of a 64x48 image is stored as");
    ewa_test::expectRefused([&] { from(L(cv::Rect(0, 0, 4, 4)), 2, dst, params); },
                            cv::Error::StsBadSize, "level_image is 4x4");
    cv::Mat L8;
    L.convertTo(L8, CV_8U);
    ewa_test::expectRefused([&] { from(L8, 2, dst, params); }, cv::Error::StsBadSize, "CV_8UC3");
    cv::Mat empty;
    ewa_test::expectRefused([&] { from(L, 2, empty, params); }, cv::Error::StsBadArg,
                            "must be an allocated 2D image");
    cv::Mat bad = L.clone();
    bad.at<float>(3, 3) = std::numeric_limits<float>::quiet_NaN();
    ewa_test::expectRefused([&] { from(bad, 2, dst, params); }, cv::Error::StsBadArg,
                            "level_image holds nan at pixel (1, 3)");
    ewa::Params flat;
    flat.pyramid = false;
    ewa_test::expectRefused([&] { from(L, 2, dst, flat); }, cv::Error::StsBadArg,
                            "needs Params::pyramid");
    ewa::Params reference;
    reference.backend = ewa::Backend::Reference;
    ewa_test::expectRefused([&] { ewa::pyramidLevel(img, 2, cv::BORDER_CONSTANT, {}, reference); },
                            cv::Error::StsBadArg, "OpenCL backend only");
    ewa_test::expectRefused(
        [&] { ewa::warpPerspectiveFromLevel(L, 2, cv::Size(0, 5), CV_8UC3, dst, warp.M); },
        cv::Error::StsBadSize, "image_size 0x5");
    // A warp that never leaves level 0 has no level 2 to start from.
    ewa_test::expectRefused(
        [&] { ewa::warpPerspectiveFromLevel(L, 2, size, CV_8UC3, dst, cv::Matx33d::eye()); },
        cv::Error::StsOutOfRange, "reads levels 0 to 0");
}

}  // namespace
