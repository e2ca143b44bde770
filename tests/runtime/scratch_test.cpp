// The scratch pool (runtime/scratch.hpp): blocks huge page aligned and kept for the next
// take, large Mats from it, and calls whose buffers come from it agreeing with the reference
// and with themselves when one call reuses the memory of another.
#include "runtime/scratch.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "ewa/ewa.hpp"
#include "test_util.hpp"

namespace {

using ewa::detail::giveScratch;
using ewa::detail::takeScratch;

constexpr size_t kMiB = size_t{1} << 20;

bool hugeAligned(const void* p) { return reinterpret_cast<uintptr_t>(p) % (2 * kMiB) == 0; }

TEST(ScratchPool, KeepsAGivenBlockForTheNextTake) {
    ewa::detail::ScratchBlock a = takeScratch(40 * kMiB);
    ASSERT_NE(a.data, nullptr);
    EXPECT_TRUE(hugeAligned(a.data));
    std::memset(a.data, 7, 40 * kMiB);  // every byte asked for is there
    giveScratch(a);
    ewa::detail::ScratchBlock b = takeScratch(39 * kMiB);
    EXPECT_EQ(b.data, a.data);                             // the kept block, for less
    ewa::detail::ScratchBlock c = takeScratch(41 * kMiB);  // more than it holds: a new one
    ASSERT_NE(c.data, nullptr);
    EXPECT_NE(c.data, b.data);
    std::memset(c.data, 9, 41 * kMiB);
    giveScratch(b);
    giveScratch(c);
}

TEST(ScratchPool, LargeMatsComeFromThePoolSmallOnesFromOpenCV) {
    cv::Mat big;
    big.allocator = ewa::detail::scratchMatAllocator();
    big.create(4096, 4096, CV_32FC1);  // 64 MiB
    EXPECT_TRUE(hugeAligned(big.data));
    big.setTo(1.f);
    const uchar* data = big.data;
    cv::Mat view = big(cv::Rect(10, 10, 100, 100));
    big.release();
    EXPECT_EQ(view.at<float>(0, 0), 1.f);  // still held by the view
    view.release();                        // now back in the pool
    ewa::detail::ScratchBlock again = takeScratch(64 * kMiB);
    EXPECT_EQ(again.data, data);
    giveScratch(again);

    cv::Mat small;
    small.allocator = ewa::detail::scratchMatAllocator();
    small.create(16, 16, CV_8UC1);
    ASSERT_NE(small.u, nullptr);
    EXPECT_EQ(small.u->currAllocator, cv::Mat::getStdAllocator());
}

using ScratchCalls = ewa_test::DeviceTest;

// A splat of 1600 x 1600 samples: 61 MB of footprints and 41 MB of boxes, blocks of the pool.
// The second call on other samples reuses the first one's blocks, the third the second's.
TEST_F(ScratchCalls, LargeSplatsAgreeWithTheReferenceAcrossReusedMemory) {
    const cv::Size size(1600, 1600), dsize(400, 400);
    const cv::Matx33d M(0.25, 0.02, 3, -0.01, 0.25, 5, 0, 0, 1);  // a shrink, slightly rotated
    cv::Mat a = ewa_test::randomImage(size, CV_8UC1, 11),
            b = ewa_test::randomImage(size, CV_8UC1, 12);
    ewa::Params params;
    cv::Mat first, other, third, want;
    ewa::splatPerspective(a, first, M, dsize, 0, cv::BORDER_CONSTANT, cv::Scalar(), params);
    ewa::splatPerspective(b, other, M, dsize, 0, cv::BORDER_CONSTANT, cv::Scalar(), params);
    ewa::splatPerspective(a, third, M, dsize, 0, cv::BORDER_CONSTANT, cv::Scalar(), params);
    EXPECT_TRUE(ewa_test::bitIdentical(first, third));
    EXPECT_FALSE(ewa_test::bitIdentical(first, other));
    params.backend = ewa::Backend::Reference;
    ewa::splatPerspective(a, want, M, dsize, 0, cv::BORDER_CONSTANT, cv::Scalar(), params);
    EXPECT_TRUE(ewa_test::imagesNear(first, want, ewa_test::referenceTolerance(CV_8U), "splat"));
}

// A remap whose packed map (2100 x 2050 positions, 34 MB) is a pooled Mat, then a splat by
// the same maps (its forward map pooled too), each twice with the other call between: the
// same bits each time, and the remap as the reference gives it (on a strip of rows; the
// splat's agreement is the test above's).
TEST_F(ScratchCalls, LargeMapsAgreeWithTheReferenceAcrossReusedMemory) {
    const cv::Size size(2100, 2050);
    cv::Mat map_x(size, CV_32FC1), map_y(size, CV_32FC1);
    for (int y = 0; y < size.height; ++y) {
        for (int x = 0; x < size.width; ++x) {
            map_x.at<float>(y, x) = 0.2f * x + 0.01f * y;
            map_y.at<float>(y, x) = 0.2f * y - 0.01f * x + 25.f;
        }
    }
    cv::Mat src = ewa_test::randomImage(cv::Size(440, 440), CV_8UC1, 21);
    cv::Mat samples = ewa_test::randomImage(size, CV_8UC1, 22);
    ewa::Params params;
    cv::Mat gathered, splatted, gathered2, splatted2, want;
    ewa::remap(src, gathered, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REFLECT_101, cv::Scalar(),
               params);
    ewa::splat(samples, splatted, map_x, map_y, cv::Size(440, 440), cv::Scalar(), params);
    ewa::remap(src, gathered2, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REFLECT_101, cv::Scalar(),
               params);
    ewa::splat(samples, splatted2, map_x, map_y, cv::Size(440, 440), cv::Scalar(), params);
    EXPECT_TRUE(ewa_test::bitIdentical(gathered, gathered2));
    EXPECT_TRUE(ewa_test::bitIdentical(splatted, splatted2));
    params.backend = ewa::Backend::Reference;
    cv::Rect probe(0, 0, size.width, 64);  // the reference gather on a strip of rows
    ewa::remap(src, want, map_x(probe), map_y(probe), cv::INTER_LINEAR, cv::BORDER_REFLECT_101,
               cv::Scalar(), params);
    EXPECT_TRUE(
        ewa_test::imagesNear(gathered(probe), want, ewa_test::referenceTolerance(CV_8U), "remap"));
}

}  // namespace
