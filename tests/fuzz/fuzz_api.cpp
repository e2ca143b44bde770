// libFuzzer target: the public API with fuzzed homographies, maps, sizes, depths, channel
// counts, border modes and parameters, on small images. Every call must either throw
// cv::Exception or return an image of the promised size and type with finite values (and a
// finite coverage). The exact filter (Params::pyramid = false) is left out: its cost near a
// horizon is bounded only by the 4e9-texel refusal, 10-20 s of work per input.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>

#include "ewa/ewa.hpp"
#include "fuzz_input.hpp"

namespace {

void check(bool ok, const char* what) {
    if (ok) return;
    std::fprintf(stderr, "fuzz_api: %s\n", what);
    __builtin_trap();
}

// dst as promised: size, type, and finite values (checked for float; integer types are
// saturated by construction).
void checkOutput(const cv::Mat& dst, cv::Size dsize, int type) {
    if (dst.size() != dsize || dst.type() != type) {
        std::fprintf(stderr, "fuzz_api: dst is %dx%d %s, expected %dx%d %s\n", dst.cols, dst.rows,
                     cv::typeToString(dst.type()).c_str(), dsize.width, dsize.height,
                     cv::typeToString(type).c_str());
        __builtin_trap();
    }
    if (CV_MAT_DEPTH(type) == CV_32F) check(cv::checkRange(dst), "dst has NaN or Inf");
}

cv::Mat fuzzedMap(ewa_fuzz::Input& in, cv::Size size, int type) {
    cv::Mat map(size, type);
    // A few fuzzed values, repeated with a fuzzed stride over a smooth ramp: both sane maps
    // and pathological ones (NaN, 1e38, jumps).
    const double base = in.anyDouble(), slope = in.anyDouble(), odd = in.anyDouble();
    const int every = in.range(1, 64);
    float* p = map.ptr<float>();
    for (size_t i = 0; i < map.total() * map.channels(); ++i) {
        p[i] = static_cast<float>(i % every == 0 ? odd : base + slope * (i % (size.width + 1)));
    }
    return map;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    setenv("POCL_CACHE_DIR", "pocl_cache", 0);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    ewa_fuzz::Input in(data, size);
    const int op = in.range(0, 3);
    const cv::Size src_size(in.range(0, 24), in.range(0, 24));
    static const int kDepths[] = {CV_8U, CV_16U, CV_32F, CV_8S};
    const int depth = kDepths[in.range(0, 3)];
    const int cn = in.range(1, 5);
    const int type = CV_MAKETYPE(depth, cn);
    const int border = in.range(0, 7);
    cv::Scalar border_value;
    for (int c = 0; c < 4; ++c) border_value[c] = in.anyDouble();
    cv::Matx33d M;
    for (double& m : M.val) m = in.anyDouble();
    const int flags = in.byte() & 1 ? cv::WARP_INVERSE_MAP : 0;
    const cv::Size dsize(in.range(-1, 40), in.range(-1, 40));
    ewa::Params p;
    p.sigma_r = in.byte() & 1 ? in.anyDouble() : p.sigma_r;
    p.sigma_h = in.byte() & 1 ? in.anyDouble() : p.sigma_h;
    p.cutoff = in.byte() & 1 ? in.anyDouble() : p.cutoff;
    p.max_anisotropy = in.byte() & 1 ? in.anyDouble() * 4 : p.max_anisotropy;
    p.min_coverage = in.byte() & 1 ? in.anyDouble() : p.min_coverage;
    p.max_footprint = in.byte() & 1 ? in.anyDouble() * 64 : p.max_footprint;
    p.backend = in.byte() % 8 == 0 ? ewa::Backend::Reference : ewa::Backend::OpenCL;
    p.filter = static_cast<ewa::Filter>(in.range(0, 3));  // 3: not a Filter, refused
    p.anti_ringing = in.byte() & 1;
    p.alpha = static_cast<ewa::Alpha>(in.range(0, 2));  // 2: refused
    p.linear_light = in.byte() % 4 == 0;

    cv::Mat src(src_size, type);
    // Content from the input itself, not OpenCV's global RNG: each input must replay alike
    // whatever ran before it.
    cv::RNG rng(0x9e3779b97f4a7c15ULL ^ size);
    if (!src.empty()) rng.fill(src, cv::RNG::UNIFORM, 0, depth == CV_16U ? 65535 : 255);
    cv::Mat dst, coverage;
    try {
        switch (op) {
            case 0:
                ewa::warpPerspective(src, dst, M, dsize, flags, border, border_value, p);
                checkOutput(dst, dsize.empty() ? src_size : dsize, type);
                break;
            case 1: {
                cv::Mat map = fuzzedMap(in, cv::Size(in.range(0, 32), in.range(0, 32)), CV_32FC2);
                ewa::remap(src, dst, map, cv::noArray(), cv::INTER_LINEAR, border, border_value, p);
                checkOutput(dst, map.size(), type);
                break;
            }
            case 2:
                ewa::splatPerspective(src, dst, M, dsize, flags, border, border_value, p, coverage);
                checkOutput(dst, dsize.empty() ? src_size : dsize, type);
                check(cv::checkRange(coverage), "coverage has NaN or Inf");
                break;
            default: {
                cv::Mat map_x = fuzzedMap(in, src_size, CV_32FC1);
                cv::Mat map_y = fuzzedMap(in, src_size, CV_32FC1);
                ewa::splat(src, dst, map_x, map_y, dsize, border_value, p, coverage);
                checkOutput(dst, dsize.empty() ? src_size : dsize, type);
                check(cv::checkRange(coverage), "coverage has NaN or Inf");
            }
        }
    } catch (const cv::Exception&) {
        // refused: fine, as long as it is a cv::Exception
    }
    return 0;
}
