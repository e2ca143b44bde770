// Throughput of the gather beside cv::warpPerspective INTER_LINEAR, in the same run.
// Each benchmark makes one untimed call first (kernel build, first upload) and checks its
// output, then times. Counters: Mpix/s end to end, and kernel_ms (the ewa_gather kernel's
// device time from OpenCL profiling events) for ewa.
// Run from bench/run_speed.sh, which sets POCL_CACHE_DIR and OPENCV_OPENCL_DEVICE and prints
// the ratios.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <opencv2/core/ocl.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "ewa/ewa.hpp"
#include "scenes.hpp"

namespace {

enum SceneId { kIdentity, kShrink, kRotate, kGroundPlane };
const char* const kSceneNames[] = {"identity", "shrink0.5", "rotate30", "ground_plane"};

struct Problem {
    cv::Mat src;
    cv::Matx33d N;  // destination -> source
    cv::Size dsize;
    int border;
};

Problem makeProblem(int scene, cv::Size dsize, int type) {
    Problem p;
    p.dsize = dsize;
    p.border = cv::BORDER_REFLECT_101;
    cv::Mat src8;
    double cx = 0.5 * (dsize.width - 1), cy = 0.5 * (dsize.height - 1);
    switch (scene) {
        case kIdentity:
            src8 = ewa_scenes::photo(dsize);
            p.N = cv::Matx33d::eye();
            break;
        case kShrink:
            src8 = ewa_scenes::photo(cv::Size(dsize.width * 2, dsize.height * 2));
            p.N = cv::Matx33d(2, 0, 0.5, 0, 2, 0.5, 0, 0, 1);
            break;
        case kRotate: {
            src8 = ewa_scenes::photo(dsize);
            cv::Matx23d A = cv::getRotationMatrix2D(cv::Point2f(cx, cy), 30.0, 1.0);
            p.N = cv::Matx33d(A(0, 0), A(0, 1), A(0, 2), A(1, 0), A(1, 1), A(1, 2), 0, 0, 1).inv();
            break;
        }
        default:
            src8 = ewa_scenes::checkerboard(1024, 32);
            p.N = ewa_scenes::groundPlane(dsize, 0.3 * dsize.height, 0.8 * dsize.width, 64.0);
            p.border = cv::BORDER_WRAP;
    }
    int cn = CV_MAT_CN(type);
    if (cn == 1) cv::cvtColor(src8, src8, cv::COLOR_BGR2GRAY);
    if (cn == 4) cv::cvtColor(src8, src8, cv::COLOR_BGR2BGRA);
    src8.convertTo(p.src, CV_MAT_DEPTH(type), CV_MAT_DEPTH(type) == CV_32F ? 1 / 255.0 : 1.0);
    return p;
}

void setCounters(benchmark::State& state, const Problem& p) {
    state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(p.dsize.area()) * 1e-6,
                                                  benchmark::Counter::kIsIterationInvariantRate);
}

void checkOutput(benchmark::State& state, const cv::Mat& out, const Problem& p) {
    if (out.size() != p.dsize || out.type() != p.src.type() || !cv::checkRange(out)) {
        state.SkipWithError("bad output");
    }
}

// ewa with the given filter (the Gaussian, ewa's default; Robidoux and Lanczos as
// ewa_robidoux and ewa_lanczos).
void timeEwa(benchmark::State& state, int scene, cv::Size dsize, int type, ewa::Filter filter) {
    Problem p = makeProblem(scene, dsize, type);
    ewa::Params params;
    params.filter = filter;
    cv::Mat out;
    ewa::warpPerspective(p.src, out, p.N, p.dsize, cv::WARP_INVERSE_MAP, p.border, cv::Scalar(),
                         params);
    checkOutput(state, out, p);
    double kernel_ms = 0, pyramid_ms = 0;
    for (auto _ : state) {
        ewa::warpPerspective(p.src, out, p.N, p.dsize, cv::WARP_INVERSE_MAP, p.border, cv::Scalar(),
                             params);
        ewa::Timings t = ewa::lastCallTimings();
        kernel_ms += t.kernel_ms;
        pyramid_ms += t.pyramid_ms;
    }
    setCounters(state, p);
    state.counters["kernel_ms"] = kernel_ms / state.iterations();
    state.counters["pyramid_ms"] = pyramid_ms / state.iterations();
}

void BM_ewa(benchmark::State& state, int scene, cv::Size dsize, int type) {
    timeEwa(state, scene, dsize, type, ewa::Filter::Gaussian);
}

// The same warp through an ewa::WarpPlan built once and applied three times (outside the
// timing: its record of the gather's calls is made over the second and third): per image,
// what a batch or a video pays.
void BM_ewa_plan(benchmark::State& state, int scene, cv::Size dsize, int type) {
    Problem p = makeProblem(scene, dsize, type);
    ewa::WarpPlan plan = ewa::WarpPlan::perspective(p.src.size(), p.src.type(), p.N, p.dsize,
                                                    cv::WARP_INVERSE_MAP, p.border);
    cv::Mat out;
    for (int i = 0; i < 3; ++i) plan.apply(p.src, out);
    state.counters["plan_MB"] = plan.memoryBytes() * 1e-6;
    checkOutput(state, out, p);
    for (auto _ : state) plan.apply(p.src, out);
    setCounters(state, p);
}

// ewa on cv::UMat in and out (OpenCV's OpenCL context and queue): no host copy, so its time
// should be the kernel time (BM_ewa's kernel_ms) plus launch overhead.
void BM_ewa_UMat(benchmark::State& state, int scene, cv::Size dsize, int type) {
    if (!cv::ocl::useOpenCL()) {
        state.SkipWithError("OpenCV OpenCL off (set OPENCV_OPENCL_DEVICE=:CPU:)");
        return;
    }
    Problem p = makeProblem(scene, dsize, type);
    cv::UMat src = p.src.getUMat(cv::ACCESS_READ).clone(), out;
    ewa::warpPerspective(src, out, p.N, p.dsize, cv::WARP_INVERSE_MAP, p.border);
    checkOutput(state, out.getMat(cv::ACCESS_READ), p);
    for (auto _ : state) {
        ewa::warpPerspective(src, out, p.N, p.dsize, cv::WARP_INVERSE_MAP, p.border);
        cv::ocl::finish();
    }
    setCounters(state, p);
}

// The C++ double-precision reference: the same filter without OpenCL (one iteration; it is
// slow).
void BM_reference(benchmark::State& state, int scene, cv::Size dsize, int type) {
    Problem p = makeProblem(scene, dsize, type);
    ewa::Params params;
    params.backend = ewa::Backend::Reference;
    cv::Mat out;
    for (auto _ : state) {
        ewa::warpPerspective(p.src, out, p.N, p.dsize, cv::WARP_INVERSE_MAP, p.border, cv::Scalar(),
                             params);
    }
    checkOutput(state, out, p);
    setCounters(state, p);
}

void BM_cv_Mat(benchmark::State& state, int scene, cv::Size dsize, int type) {
    Problem p = makeProblem(scene, dsize, type);
    cv::Mat out;
    cv::warpPerspective(p.src, out, p.N, p.dsize, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                        p.border);
    checkOutput(state, out, p);
    for (auto _ : state) {
        cv::warpPerspective(p.src, out, p.N, p.dsize, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                            p.border);
    }
    setCounters(state, p);
}

void BM_cv_UMat(benchmark::State& state, int scene, cv::Size dsize, int type) {
    if (!cv::ocl::useOpenCL()) {
        state.SkipWithError("OpenCV OpenCL off (set OPENCV_OPENCL_DEVICE=:CPU:)");
        return;
    }
    Problem p = makeProblem(scene, dsize, type);
    cv::UMat src = p.src.getUMat(cv::ACCESS_READ), out;
    cv::warpPerspective(src, out, p.N, p.dsize, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, p.border);
    checkOutput(state, out.getMat(cv::ACCESS_READ), p);
    for (auto _ : state) {
        cv::warpPerspective(src, out, p.N, p.dsize, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                            p.border);
        cv::ocl::finish();
    }
    setCounters(state, p);
}

void registerAll() {
    const cv::Size sizes[] = {{1280, 720}, {1920, 1080}, {3840, 2160}};
    const int types[] = {CV_8UC1, CV_8UC3, CV_8UC4, CV_32FC1, CV_32FC4};
    for (cv::Size size : sizes) {
        for (int type : types) {
            for (int scene = kIdentity; scene <= kGroundPlane; ++scene) {
                std::string tag = std::string(kSceneNames[scene]) + "/" +
                                  std::to_string(size.width) + "x" + std::to_string(size.height) +
                                  "/" + cv::typeToString(type);
                using Fn = void (*)(benchmark::State&, int, cv::Size, int);
                const std::pair<const char*, Fn> impls[] = {{"ewa", BM_ewa},
                                                            {"ewa_plan", BM_ewa_plan},
                                                            {"ewa_UMat", BM_ewa_UMat},
                                                            {"cv_Mat", BM_cv_Mat},
                                                            {"cv_UMat", BM_cv_UMat}};
                for (const auto& impl : impls) {
                    benchmark::RegisterBenchmark((impl.first + ("/" + tag)).c_str(), impl.second,
                                                 scene, size, type)
                        ->Unit(benchmark::kMillisecond)
                        ->UseRealTime();
                }
                if (size.width == 1280 && CV_MAT_DEPTH(type) == CV_8U && CV_MAT_CN(type) > 1) {
                    // The sharp filters beside the Gaussian, on the 8-bit colour cases.
                    const std::pair<const char*, ewa::Filter> sharp[] = {
                        {"ewa_robidoux", ewa::Filter::Robidoux},
                        {"ewa_lanczos", ewa::Filter::Lanczos}};
                    for (const auto& [name, filter] : sharp) {
                        benchmark::RegisterBenchmark((name + ("/" + tag)).c_str(), timeEwa, scene,
                                                     size, type, filter)
                            ->Unit(benchmark::kMillisecond)
                            ->UseRealTime();
                    }
                }
                if (size.width == 1280) {
                    benchmark::RegisterBenchmark(("reference/" + tag).c_str(), BM_reference, scene,
                                                 size, type)
                        ->Unit(benchmark::kMillisecond)
                        ->UseRealTime()
                        ->Iterations(1);
                }
            }
        }
    }
}

}  // namespace

int main(int argc, char** argv) {
    registerAll();
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
