// Throughput of the splat beside the gather and cv::warpPerspective INTER_LINEAR on the same
// output, in the same run. Each benchmark makes one untimed call first (kernel build) and
// checks its output, then times. Counters: Msplat/s (source samples per second) end to end,
// and kernel_ms (all of the splat's kernels, from OpenCL profiling events).
// Also the swath-to-grid problem of bench/run_splat.sh's pyresample comparison
// (`swath/...`): ewa::splat with forward maps.
// Run from bench/run_splat.sh, which sets POCL_CACHE_DIR and prints the ratios.
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "ewa/ewa.hpp"
#include "scenes.hpp"

namespace {

enum SceneId { kIdentity, kShrink, kMagnify, kPerspective };
const char* const kSceneNames[] = {"identity", "shrink0.5", "magnify3", "perspective"};

struct Problem {
    cv::Mat src;
    cv::Matx33d M;  // source -> destination
    cv::Size dsize;
};

Problem makeProblem(int scene, int side, int type) {
    Problem p;
    cv::Mat src8 = ewa_scenes::photo(cv::Size(side, side));
    int cn = CV_MAT_CN(type);
    if (cn == 1) cv::cvtColor(src8, src8, cv::COLOR_BGR2GRAY);
    if (cn == 4) cv::cvtColor(src8, src8, cv::COLOR_BGR2BGRA);
    src8.convertTo(p.src, CV_MAT_DEPTH(type), CV_MAT_DEPTH(type) == CV_32F ? 1 / 255.0 : 1.0);
    double s = side, c = 0.5 * (side - 1);
    p.dsize = cv::Size(side, side);
    switch (scene) {
        case kIdentity:
            p.M = cv::Matx33d::eye();
            break;
        case kShrink:
            p.M = cv::Matx33d(0.5, 0, -0.25, 0, 0.5, -0.25, 0, 0, 1);
            p.dsize = cv::Size(side / 2, side / 2);
            break;
        case kMagnify:  // the centre, 3x: the destination shows a third of the source
            p.M = cv::Matx33d(3, 0, c - 3 * c, 0, 3, c - 3 * c, 0, 0, 1);
            break;
        default: {
            // Moderate perspective: the square seen obliquely, its far side 0.6 of its near one.
            const cv::Point2f from[] = {{0, 0}, {float(s), 0}, {float(s), float(s)}, {0, float(s)}};
            const cv::Point2f to[] = {{float(0.2 * s), float(0.1 * s)},
                                      {float(0.8 * s), float(0.1 * s)},
                                      {float(s), float(0.95 * s)},
                                      {0, float(0.95 * s)}};
            p.M = cv::Matx33d(cv::getPerspectiveTransform(from, to));
        }
    }
    return p;
}

void checkOutput(benchmark::State& state, const cv::Mat& out, const Problem& p) {
    if (out.size() != p.dsize || out.type() != p.src.type() || !cv::checkRange(out)) {
        state.SkipWithError("bad output");
    }
}

void setCounters(benchmark::State& state, const Problem& p, double kernel_ms) {
    state.counters["Msplat/s"] = benchmark::Counter(static_cast<double>(p.src.total()) * 1e-6,
                                                    benchmark::Counter::kIsIterationInvariantRate);
    state.counters["kernel_ms"] = kernel_ms / std::max<double>(1, state.iterations());
}

void BM_splat(benchmark::State& state, int scene, int side, int type) {
    Problem p = makeProblem(scene, side, type);
    cv::Mat out;
    ewa::splatPerspective(p.src, out, p.M, p.dsize, 0, cv::BORDER_REFLECT_101);
    checkOutput(state, out, p);
    double kernel_ms = 0;
    for (auto _ : state) {
        ewa::splatPerspective(p.src, out, p.M, p.dsize, 0, cv::BORDER_REFLECT_101);
        kernel_ms += ewa::lastCallTimings().kernel_ms;
    }
    setCounters(state, p, kernel_ms);
}

// The same splat through an ewa::WarpPlan built once (outside the timing): footprints and
// their sorted pairs kept on the device, so each image pays its upload, accumulation and
// download only.
void BM_splat_plan(benchmark::State& state, int scene, int side, int type) {
    Problem p = makeProblem(scene, side, type);
    ewa::WarpPlan plan = ewa::WarpPlan::splatPerspective(p.src.size(), p.src.type(), p.M, p.dsize,
                                                         0, cv::BORDER_REFLECT_101);
    cv::Mat out;
    plan.apply(p.src, out);
    checkOutput(state, out, p);
    double kernel_ms = 0;
    for (auto _ : state) {
        plan.apply(p.src, out);
        kernel_ms += ewa::lastCallTimings().kernel_ms;
    }
    setCounters(state, p, kernel_ms);
}

void BM_gather(benchmark::State& state, int scene, int side, int type) {
    Problem p = makeProblem(scene, side, type);
    cv::Mat out;
    ewa::warpPerspective(p.src, out, p.M, p.dsize, 0, cv::BORDER_REFLECT_101);
    checkOutput(state, out, p);
    double kernel_ms = 0;
    for (auto _ : state) {
        ewa::warpPerspective(p.src, out, p.M, p.dsize, 0, cv::BORDER_REFLECT_101);
        ewa::Timings t = ewa::lastCallTimings();
        kernel_ms += t.kernel_ms + t.pyramid_ms;
    }
    setCounters(state, p, kernel_ms);
}

void BM_cv_Mat(benchmark::State& state, int scene, int side, int type) {
    Problem p = makeProblem(scene, side, type);
    cv::Mat out;
    cv::warpPerspective(p.src, out, p.M, p.dsize, cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
    checkOutput(state, out, p);
    for (auto _ : state) {
        cv::warpPerspective(p.src, out, p.M, p.dsize, cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
    }
    setCounters(state, p, 0);
}

// The swath of bench/pyresample_swath.py, built by the same formulas: a side x side scan
// whose rows fan out and bow (an instrument sweeping across a curved track), onto a
// side x side grid. Its maps give each swath pixel's grid column and row.
void swathMaps(int side, cv::Mat& map_x, cv::Mat& map_y) {
    map_x.create(side, side, CV_32FC1);
    map_y.create(side, side, CV_32FC1);
    for (int r = 0; r < side; ++r) {
        for (int c = 0; c < side; ++c) {
            double s = (c - 0.5 * side) / side, t = static_cast<double>(r) / side;
            double fan = 0.8 + 0.4 * t;
            map_x.at<float>(r, c) = static_cast<float>(side * (0.5 + 0.45 * fan * s));
            map_y.at<float>(r, c) =
                static_cast<float>(side * (0.05 + 0.9 * t + 0.08 * (4 * s * s - 1)));
        }
    }
}

void BM_swath(benchmark::State& state, int side) {
    cv::Mat src = ewa_scenes::photo(cv::Size(side, side)), gray, data;
    cv::cvtColor(src, gray, cv::COLOR_BGR2GRAY);
    gray.convertTo(data, CV_32F);
    cv::Mat map_x, map_y, out;
    swathMaps(side, map_x, map_y);
    ewa::splat(data, out, map_x, map_y, cv::Size(side, side));
    if (!cv::checkRange(out)) state.SkipWithError("bad output");
    double kernel_ms = 0;
    for (auto _ : state) {
        ewa::splat(data, out, map_x, map_y, cv::Size(side, side));
        kernel_ms += ewa::lastCallTimings().kernel_ms;
    }
    state.counters["Msplat/s"] = benchmark::Counter(static_cast<double>(data.total()) * 1e-6,
                                                    benchmark::Counter::kIsIterationInvariantRate);
    state.counters["kernel_ms"] = kernel_ms / std::max<double>(1, state.iterations());
}

void registerAll() {
    const int sides[] = {1024, 4096};
    const int types[] = {CV_8UC1, CV_8UC4};
    using Fn = void (*)(benchmark::State&, int, int, int);
    const std::pair<const char*, Fn> impls[] = {{"splat", BM_splat},
                                                {"splat_plan", BM_splat_plan},
                                                {"gather", BM_gather},
                                                {"cv_Mat", BM_cv_Mat}};
    for (int side : sides) {
        for (int type : types) {
            for (int scene = kIdentity; scene <= kPerspective; ++scene) {
                std::string tag = std::string(kSceneNames[scene]) + "/" + std::to_string(side) +
                                  "/" + cv::typeToString(type);
                for (const auto& impl : impls) {
                    benchmark::RegisterBenchmark((impl.first + ("/" + tag)).c_str(), impl.second,
                                                 scene, side, type)
                        ->Unit(benchmark::kMillisecond)
                        ->UseRealTime();
                }
            }
        }
        benchmark::RegisterBenchmark(("swath/" + std::to_string(side)).c_str(), BM_swath, side)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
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
