// Calls from several threads at once: each result equals the same call made alone.
#include <gtest/gtest.h>

#include <thread>
#include <utility>
#include <vector>

#include "ewa/ewa.hpp"
#include "scenes.hpp"
#include "test_util.hpp"

namespace {

TEST(Threads, FourThreadsWarpAtOnce) {
    ewa_test::announceDevice();
    cv::Mat img = ewa_test::randomImage(cv::Size(160, 120), CV_8UC3, 77);
    ewa::Source shared(img);
    const int kThreads = 4, kCallsEach = 6;
    // Different warps, border modes and channel counts per thread, so that several programs
    // are built and several kernels run concurrently.
    auto warpFor = [&](int t, int k, bool prepared) {
        cv::Matx33d M(0.5 + 0.1 * t, 0.05 * k, 3, -0.05 * k, 0.6, 2, 0.0005 * t, 0.0002 * k, 1);
        int border = (t + k) % 2 ? cv::BORDER_WRAP : cv::BORDER_REFLECT_101;
        cv::Mat dst;
        if (prepared) {
            ewa::warpPerspective(shared, dst, M, cv::Size(100, 80), 0, border);
        } else {
            ewa::warpPerspective(img, dst, M, cv::Size(100, 80), 0, border);
        }
        return dst;
    };
    std::vector<std::vector<cv::Mat>> got(kThreads, std::vector<cv::Mat>(2 * kCallsEach));
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
        threads.emplace_back([&, t] {
            for (int k = 0; k < kCallsEach; ++k) {
                got[t][2 * k] = warpFor(t, k, false);
                got[t][2 * k + 1] = warpFor(t, k, true);
            }
        });
    }
    for (auto& th : threads) th.join();
    for (int t = 0; t < kThreads; ++t) {
        for (int k = 0; k < kCallsEach; ++k) {
            cv::Mat alone = warpFor(t, k, false);
            EXPECT_TRUE(ewa_test::imagesNear(got[t][2 * k], alone, 0,
                                             cv::format("thread %d call %d", t, k)));
            EXPECT_TRUE(ewa_test::imagesNear(got[t][2 * k + 1], alone, 0,
                                             cv::format("thread %d call %d, Source", t, k)));
        }
    }
}

TEST(Threads, FourThreadsSplatAtOnce) {
    // The splat's kernels (set-up, accumulation) and reads from four threads interleave on
    // the one in-order queue; each result must equal the lone call's.
    ewa_test::announceDevice();
    cv::Mat img = ewa_test::randomImage(cv::Size(150, 110), CV_32FC4, 78);
    const int kThreads = 4, kCallsEach = 4;
    auto splatFor = [&](int t, int k) {
        cv::Matx33d M(0.7 + 0.2 * t, 0.05 * k, 3, -0.05 * k, 0.8, 2, 0.0005 * t, 0.0002 * k, 1);
        int border = (t + k) % 2 ? cv::BORDER_TRANSPARENT : cv::BORDER_REFLECT;
        cv::Mat dst(cv::Size(120, 90), img.type(), cv::Scalar::all(5)), coverage;
        ewa::splatPerspective(img, dst, M, dst.size(), 0, border, cv::Scalar(), {}, coverage);
        return std::make_pair(dst, coverage);
    };
    std::vector<std::vector<std::pair<cv::Mat, cv::Mat>>> got(kThreads);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
        threads.emplace_back([&, t] {
            for (int k = 0; k < kCallsEach; ++k) got[t].push_back(splatFor(t, k));
        });
    }
    for (auto& th : threads) th.join();
    for (int t = 0; t < kThreads; ++t) {
        for (int k = 0; k < kCallsEach; ++k) {
            auto alone = splatFor(t, k);
            EXPECT_TRUE(ewa_test::imagesNear(got[t][k].first, alone.first, 0,
                                             cv::format("thread %d call %d", t, k)));
            EXPECT_TRUE(ewa_test::imagesNear(got[t][k].second, alone.second, 0,
                                             cv::format("thread %d call %d coverage", t, k)));
        }
    }
}

}  // namespace
