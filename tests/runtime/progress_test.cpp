// ewa::setCallProgress: the gather and the splat report each band of rows, and the bands
// they then work in give the same bits as one launch.
#include <gtest/gtest.h>

#include <vector>

#include "ewa/ewa.hpp"
#include "test_util.hpp"

namespace {

using ewa_test::bitIdentical;

class CallProgress : public ewa_test::DeviceTest {
  protected:
    void TearDown() override { ewa::setCallProgress({}); }
};

const cv::Matx33d kM(0.7, 0.15, 10, -0.1, 0.8, 6, 0.0008, 0.0004, 1);

// Reports of one call: (rows done, rows in all) in order.
std::vector<std::pair<int, int>> reportsOf(const std::function<void()>& call, int bands) {
    std::vector<std::pair<int, int>> reports;
    ewa::setCallProgress([&](int done, int total) { reports.emplace_back(done, total); }, bands);
    call();
    ewa::setCallProgress({});
    return reports;
}

void expectRisingToTheEnd(const std::vector<std::pair<int, int>>& reports, int rows,
                          size_t at_least) {
    ASSERT_GE(reports.size(), at_least);
    for (size_t i = 0; i < reports.size(); ++i) {
        EXPECT_EQ(reports[i].second, rows);
        if (i > 0) EXPECT_GT(reports[i].first, reports[i - 1].first);
    }
    EXPECT_EQ(reports.back().first, rows);
}

TEST_F(CallProgress, GatherReportsEveryBandWithTheSameBits) {
    cv::Mat img = ewa_test::randomImage(cv::Size(180, 140), CV_8UC4, 1);
    for (int border : {cv::BORDER_CONSTANT, cv::BORDER_TRANSPARENT, cv::BORDER_WRAP}) {
        cv::Mat want(160, 200, CV_8UC4, cv::Scalar::all(50)), got = want.clone();
        ewa::warpPerspective(img, want, kM, cv::Size(200, 160), 0, border, cv::Scalar(3));
        auto reports = reportsOf(
            [&] {
                ewa::warpPerspective(img, got, kM, cv::Size(200, 160), 0, border, cv::Scalar(3));
            },
            8);
        expectRisingToTheEnd(reports, 160, 8);
        EXPECT_EQ(ewa::lastCallTimings().bands, static_cast<int>(reports.size()));
        EXPECT_TRUE(bitIdentical(got, want)) << border;
    }
}

TEST_F(CallProgress, SplatReportsEveryBandWithTheSameBits) {
    cv::Mat img = ewa_test::randomImage(cv::Size(150, 120), CV_32FC3, 2);
    cv::Mat want, got, want_cov, got_cov;
    ewa::splatPerspective(img, want, kM, cv::Size(200, 160), 0, cv::BORDER_REPLICATE, cv::Scalar(),
                          {}, want_cov);
    auto reports = reportsOf(
        [&] {
            ewa::splatPerspective(img, got, kM, cv::Size(200, 160), 0, cv::BORDER_REPLICATE,
                                  cv::Scalar(), {}, got_cov);
        },
        8);
    expectRisingToTheEnd(reports, 160, 4);  // bands of whole 16-row tiles
    EXPECT_TRUE(bitIdentical(got, want));
    EXPECT_TRUE(bitIdentical(got_cov, want_cov));
}

TEST_F(CallProgress, OffReportsNothing) {
    cv::Mat img = ewa_test::randomImage(cv::Size(64, 48), CV_8UC1, 3), dst;
    int calls = 0;
    ewa::setCallProgress([&](int, int) { ++calls; }, 4);
    ewa::setCallProgress({});
    ewa::warpPerspective(img, dst, kM);
    EXPECT_EQ(calls, 0);
    EXPECT_EQ(ewa::lastCallTimings().bands, 1);
}

}  // namespace
