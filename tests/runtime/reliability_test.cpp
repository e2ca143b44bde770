// Failure paths and limits: the destination produced in bands under a memory budget
// equals one launch bit for bit; calls that cannot fit are refused before allocating; OpenCL
// allocation and build failures become clear errors; adversarial warps finish in bounded time
// with finite output.
#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>

#include "api/validate.hpp"
#include "ewa/ewa.hpp"
#include "gather/gather_plan.hpp"
#include "gather/pyramid.hpp"
#include "gather/texel_counts.hpp"
#include "runtime/cl_runtime.hpp"
#include "scenes.hpp"
#include "splat/splat_plan.hpp"
#include "test_util.hpp"

namespace {

using ewa_test::expectRefused;

using ewa_test::bitIdentical;

using Reliability = ewa_test::DeviceTest;

TEST_F(Reliability, BandedGatherEqualsOneLaunch) {
    // Budgets that leave room for the source (and its full pyramid) plus a few output rows:
    // the destination comes in bands of 3 to 7 rows, and every result must be the same bits.
    cv::Size size(160, 120);
    cv::Mat src = ewa_test::randomImage(size, CV_8UC4, 21);
    const size_t src_bytes = src.total() * src.elemSize();
    const size_t pyramid_bytes =
        ewa::detail::pyramidLayout(size, 4, ewa::detail::fullPyramidDepth(size), cv::BORDER_REFLECT)
            .total_floats *
        sizeof(float);
    const size_t row_bytes = size.width * src.elemSize();
    for (const auto& warp : ewa_test::standardWarps(size)) {
        for (int border : {cv::BORDER_REFLECT, cv::BORDER_TRANSPARENT}) {
            cv::Mat prior = ewa_test::randomImage(size, src.type(), 22);
            cv::Mat whole = prior.clone(), banded = prior.clone();
            ewa::warpPerspective(src, whole, warp.M, size, warp.flags, border);
            // Room for 5 rows beside the source; beside its full pyramid too when the warp
            // needs one (the tight budget without it is then refused).
            ewa::Params tight;
            tight.device_memory_budget = src_bytes + 5 * row_bytes;
            try {
                ewa::warpPerspective(src, banded, warp.M, size, warp.flags, border, cv::Scalar(),
                                     tight);
            } catch (const cv::Exception& e) {
                ASSERT_EQ(e.code, cv::Error::StsNoMem) << e.err;
                tight.device_memory_budget += pyramid_bytes;
                ewa::warpPerspective(src, banded, warp.M, size, warp.flags, border, cv::Scalar(),
                                     tight);
            }
            EXPECT_GT(ewa::lastCallTimings().bands, 3) << warp.name;
            EXPECT_TRUE(bitIdentical(whole, banded)) << warp.name << " border " << border;
        }
    }
    // remap: the map stays whole, so the budget counts it too.
    cv::Mat map_x(size, CV_32FC1), map_y(size, CV_32FC1);
    for (int y = 0; y < size.height; ++y) {
        for (int x = 0; x < size.width; ++x) {
            map_x.at<float>(y, x) = 0.7f * x + 0.2f * y + 3;
            map_y.at<float>(y, x) = 0.9f * y - 0.1f * x + 9;
        }
    }
    cv::Mat whole, banded;
    ewa::remap(src, whole, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_WRAP);
    ewa::Params tight;
    tight.device_memory_budget = src_bytes + pyramid_bytes + map_x.total() * 8 + 3 * row_bytes;
    ewa::remap(src, banded, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_WRAP, cv::Scalar(), tight);
    EXPECT_GE(ewa::lastCallTimings().bands, size.height / 3);
    EXPECT_TRUE(bitIdentical(whole, banded)) << "remap";
    // The texel counts come back band by band too.
    cv::Mat counts_whole, counts_banded;
    cv::Matx33d shrink(0.4, 0, 5, 0, 0.4, 5, 0, 0, 1);
    ewa::detail::gatherTexelCounts(src, counts_whole, shrink, size);
    tight.device_memory_budget = src_bytes + pyramid_bytes + 4 * (row_bytes + 4 * size.width);
    ewa::detail::gatherTexelCounts(src, counts_banded, shrink, size, 0, cv::BORDER_CONSTANT, tight);
    EXPECT_GT(ewa::lastCallTimings().bands, 1);
    EXPECT_TRUE(bitIdentical(counts_whole, counts_banded)) << "texel counts";
}

TEST_F(Reliability, BandedSplatEqualsOneLaunch) {
    // The splat keeps its source and footprints whole (44 bytes a sample, and its chunks'
    // rows and costs) and runs the destination in launches of whole 32-row bands with their
    // scratch planes: a budget for those plus part of the rows gives several launches, each
    // result the same bits as one launch.
    cv::Size size(150, 130);
    cv::Mat src = ewa_test::randomImage(size, CV_32FC3, 26);
    for (const auto& warp : ewa_test::standardWarps(size)) {
        for (int border : {cv::BORDER_CONSTANT, cv::BORDER_TRANSPARENT}) {
            SCOPED_TRACE(warp.name + " border " + std::to_string(border));
            cv::Mat prior = ewa_test::randomImage(size, src.type(), 27);
            cv::Mat whole = prior.clone(), banded = prior.clone(), cov_whole, cov_banded;
            ewa::splatPerspective(src, whole, warp.M, size, warp.flags, border, cv::Scalar(), {},
                                  cov_whole);
            // Whole: the source and the footprints of source and ring; then room for bands
            // of dst, coverage and scratch, from 50 KB up in steps of 1.25 until the call
            // fits: the first budget that fits is too small for one launch, so every warp
            // runs in several.
            int ring = ewa::detail::planHomographySplat(
                           size, src.type(),
                           ewa::detail::forwardHomography(warp.M, warp.flags, size, size), size,
                           border, cv::Scalar(), {})
                           .ring;
            size_t samples = size_t(size.width + 2 * ring) * (size.height + 2 * ring);
            bool fitted = false;
            for (double room = 5e4; room < 1e8 && !fitted; room *= 1.25) {
                ewa::Params tight;
                tight.device_memory_budget =
                    src.total() * src.elemSize() + samples * 44 + 8 + static_cast<size_t>(room);
                banded = prior.clone();
                try {
                    ewa::splatPerspective(src, banded, warp.M, size, warp.flags, border,
                                          cv::Scalar(), tight, cov_banded);
                    fitted = true;
                } catch (const cv::Exception& e) {
                    ASSERT_EQ(e.code, cv::Error::StsNoMem) << e.what();
                }
            }
            ASSERT_TRUE(fitted);
            EXPECT_GT(ewa::lastCallTimings().bands, 1) << warp.name << " border " << border;
            EXPECT_TRUE(bitIdentical(whole, banded)) << warp.name << " border " << border;
            EXPECT_TRUE(bitIdentical(cov_whole, cov_banded)) << warp.name << " coverage";
        }
    }
}

TEST_F(Reliability, CallsThatCannotFitAreRefusedBeforeAllocating) {
    cv::Mat src = ewa_test::randomImage(cv::Size(200, 100), CV_32FC4, 23), dst;
    ewa::Params p;
    p.device_memory_budget = 100 * 1024;  // the source alone is 312.5 KiB
    expectRefused(
        [&] {
            ewa::warpPerspective(src, dst, cv::Matx33d::eye(), {}, 0, cv::BORDER_CONSTANT,
                                 cv::Scalar(), p);
        },
        cv::Error::StsNoMem, "Params::device_memory_budget");
    expectRefused(
        [&] {
            ewa::splatPerspective(src, dst, cv::Matx33d::eye(), {}, 0, cv::BORDER_CONSTANT,
                                  cv::Scalar(), p);
        },
        cv::Error::StsNoMem, "device memory");
    // Room for the inputs but not one output row.
    p.device_memory_budget = src.total() * src.elemSize() + 100;
    expectRefused(
        [&] {
            ewa::warpPerspective(src, dst, cv::Matx33d::eye(), cv::Size(200, 100), 0,
                                 cv::BORDER_CONSTANT, cv::Scalar(), p);
        },
        cv::Error::StsNoMem, "per output row");
}

TEST_F(Reliability, DeviceAllocationFailureIsAClearError) {
    // More than the device has: CL_INVALID_BUFFER_SIZE or CL_MEM_OBJECT_ALLOCATION_FAILURE,
    // as a cv::Exception that says so, never an abort.
    ewa::Context::Impl& ctx = ewa::detail::defaultContext();
    size_t too_much = ctx.device.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>() * 4;
    expectRefused(
        [&] {
            ewa::detail::withClErrors([&] {
                cl::Buffer b(ctx.context, CL_MEM_READ_WRITE, too_much);
                ctx.queue.enqueueFillBuffer(b, cl_uchar(0), 0, too_much);
                ctx.queue.finish();
            });
        },
        cv::Error::OpenCLApiCallError, "out of memory");
}

TEST_F(Reliability, KernelBuildFailureCarriesTheLog) {
    ewa::Context::Impl& ctx = ewa::detail::defaultContext();
    static const char* const kBroken = "__kernel void broken(__global float* x) { x[0] = ; }";
    expectRefused([&] { ctx.program(kBroken, "-cl-std=CL1.2"); }, cv::Error::OpenCLApiCallError,
                  "build log");
    expectRefused([&] { ctx.program(kBroken, "-cl-std=CL1.2"); }, cv::Error::OpenCLApiCallError,
                  "CL_BUILD_PROGRAM_FAILURE");
}

TEST_F(Reliability, AdversarialWarpsFinishWithFiniteOutput) {
    // Each call must end (the bounded-cost design: the pyramid for the gather, max_footprint
    // for the splat) and give finite output. kGuard only catches a hang: these calls take
    // milliseconds; it is no speed test.
    constexpr double kGuardSeconds = 60;
    cv::Size size(96, 64);
    cv::Mat src = ewa_test::randomImage(size, CV_32FC3, 24);
    const std::pair<const char*, cv::Matx33d> warps[] = {
        {"horizon through the image", cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0.02, -0.6)},
        {"1e6 minification", cv::Matx33d(1e-6, 0, 40, 0, 1e-6, 30, 0, 0, 1)},
        {"1e6 magnification", cv::Matx33d(1e6, 0, -4.7e7, 0, 1e6, -3.1e7, 0, 0, 1)},
        {"mirror flip", cv::Matx33d(-1, 0, 95, 0, -1, 63, 0, 0, 1)},
        {"p2 ~ 0 along row 20", cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 1, -20).inv()},
        {"near-singular shear", cv::Matx33d(1, 1e5, 0, 0, 1, 0, 0, 0, 1)},
    };
    for (const auto& [name, M] : warps) {
        for (int border : {cv::BORDER_CONSTANT, cv::BORDER_WRAP, cv::BORDER_TRANSPARENT}) {
            auto t0 = std::chrono::steady_clock::now();
            cv::Mat gathered(size, src.type(), cv::Scalar::all(1)), splatted = gathered.clone();
            cv::Mat coverage;
            ewa::warpPerspective(src, gathered, M, size, 0, border);
            ewa::splatPerspective(src, splatted, M, size, 0, border, cv::Scalar(), {}, coverage);
            double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            EXPECT_LT(seconds, kGuardSeconds) << name;
            EXPECT_TRUE(ewa_test::allFinite(gathered)) << name << " gather, border " << border;
            EXPECT_TRUE(ewa_test::allFinite(splatted)) << name << " splat, border " << border;
            EXPECT_TRUE(ewa_test::allFinite(coverage)) << name << " coverage";
        }
    }
    // Forward maps: huge, alternating and mostly-NaN positions.
    cv::Mat mx(size, CV_32FC1), my(size, CV_32FC1);
    cv::RNG rng(25);
    rng.fill(mx, cv::RNG::UNIFORM, -1e7, 1e7);
    rng.fill(my, cv::RNG::UNIFORM, -1e7, 1e7);
    mx.at<float>(10, 10) = 40;  // one sample in view
    my.at<float>(10, 10) = 30;
    cv::Mat out, coverage;
    ewa::splat(src, out, mx, my, size, cv::Scalar(), {}, coverage);
    EXPECT_TRUE(ewa_test::allFinite(out));
    mx.setTo(std::numeric_limits<float>::quiet_NaN());
    mx.at<float>(5, 5) = 20;
    ewa::splat(src, out, mx, my, size, cv::Scalar(), {}, coverage);
    EXPECT_TRUE(ewa_test::allFinite(out));
}

}  // namespace
