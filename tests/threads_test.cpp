// Calls from several threads at once: each result equals the same call made alone.
#include <gtest/gtest.h>

#include <thread>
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

}  // namespace
