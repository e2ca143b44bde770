// Argument checks for the public entry points: each failure names the argument and the
// problem, as a cv::Exception with OpenCV's error code for it.
#include "api/validate.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "ewa/gather.hpp"
#include "geometry/geometry.hpp"
#include "runtime/scratch.hpp"

namespace ewa {
namespace detail {

namespace {

// Largest source side: texel indices and positions stay exact in float (EWA_COORD_LIMIT).
constexpr int kMaxSourceSide = 1 << 23;
// Largest source, in bytes: element offsets are 32-bit ints in the kernels.
constexpr double kMaxSourceBytes = 2147483647.0;
// Largest condition number of M accepted (its inverse then keeps ~3 significant digits more
// than the kernels' float needs).
constexpr double kMaxCondition = 1e12;

// Parameter ranges (docs/reliability.md, "Limits").
constexpr double kMinSigma = 1e-3, kMaxSigma = 1e3;  // texels / pixels
constexpr double kMinCutoff = 0.5, kMaxCutoff = 8;   // Mahalanobis radius; seed: 2 to 4
constexpr double kMaxAnisotropy = 64;
constexpr double kMinCoverage = 1e-6;
// Largest magnitude of a float source value or a border value: a weighted sum of up to ~1e6
// of them stays far below FLT_MAX (3.4e38).
constexpr double kMaxFloatValue = 1e30;

bool finite(double x) { return std::isfinite(x); }

}  // namespace

void checkImageSides(cv::Size size, const char* name) {
    if (size.width <= 0 || size.height <= 0 || size.height > kMaxSourceSide ||
        size.width > kMaxSourceSide) {
        CV_Error(cv::Error::StsBadSize, cv::format("ewa: %s %dx%d is empty or too large (at most "
                                                   "%d per side)",
                                                   name, size.width, size.height, kMaxSourceSide));
    }
}

void checkSourceShape(cv::Size size, int type, int dims) {
    if (size.width <= 0 || size.height <= 0) {
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: src is empty (%dx%d)", size.width, size.height));
    }
    int depth = CV_MAT_DEPTH(type);
    if (depth != CV_8U && depth != CV_16U && depth != CV_32F) {
        CV_Error(cv::Error::StsUnsupportedFormat,
                 cv::format("ewa: src depth %s is not supported; use CV_8U, CV_16U or CV_32F",
                            cv::depthToString(depth)));
    }
    int cn = CV_MAT_CN(type);
    if (cn != 1 && cn != 3 && cn != 4) {
        CV_Error(cv::Error::StsUnsupportedFormat,
                 cv::format("ewa: src has %d channels; 1, 3 or 4 are supported", cn));
    }
    if (dims != 2) CV_Error(cv::Error::StsBadArg, "ewa: src must be a 2D image");
    if (size.height > kMaxSourceSide || size.width > kMaxSourceSide ||
        static_cast<double>(size.width) * size.height * CV_ELEM_SIZE(type) > kMaxSourceBytes) {
        CV_Error(cv::Error::StsBadSize,
                 cv::format("ewa: src %dx%d is too large (at most %d per side and 2 GiB)",
                            size.width, size.height, kMaxSourceSide));
    }
}

void checkFloatValues(const cv::Mat& image, const char* name) {
    // The kernels sum weighted texels in float: one NaN or Inf would spread to every pixel
    // whose ellipse holds it, and values near FLT_MAX overflow the sums.
    cv::Point where;
    if (!cv::checkRange(image, true, &where, -kMaxFloatValue, kMaxFloatValue)) {
        const float* px = image.ptr<float>(where.y) + where.x * image.channels();
        float bad = px[0];
        for (int c = 0; c < image.channels(); ++c) {
            if (!(std::abs(px[c]) <= kMaxFloatValue)) bad = px[c];
        }
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: %s holds %g at pixel (%d, %d): float images must be finite "
                            "and within +-%g",
                            name, bad, where.x, where.y, kMaxFloatValue));
    }
}

void checkSource(const cv::Mat& src) {
    checkSourceShape(src.empty() ? cv::Size() : src.size(), src.type(), src.empty() ? 2 : src.dims);
    if (src.depth() == CV_32F) checkFloatValues(src, "src (CV_32F)");
}

void checkParams(const Params& p) {
    // Each in [lo, hi]: outside, the filter means nothing, and its cost (r^2 A texels per
    // pixel) would no longer be bounded.
    auto within = [](double v, double lo, double hi, const char* name) {
        if (!(finite(v) && v >= lo && v <= hi)) {
            CV_Error(cv::Error::StsOutOfRange,
                     cv::format("ewa: Params::%s = %g; it must be in [%g, %g]", name, v, lo, hi));
        }
    };
    within(p.sigma_r, kMinSigma, kMaxSigma, "sigma_r");
    within(p.sigma_h, kMinSigma, kMaxSigma, "sigma_h");
    within(p.cutoff, kMinCutoff, kMaxCutoff, "cutoff");
    within(p.max_anisotropy, 1, kMaxAnisotropy, "max_anisotropy");
    // At least kMinCoverage: a smaller value rounds to 0 in the kernels' float, and a pixel
    // with no weight at all would pass the gate (0 / 0).
    within(p.min_coverage, kMinCoverage, 1, "min_coverage");
    if (!(finite(p.max_footprint) && p.max_footprint >= 1)) {
        CV_Error(cv::Error::StsOutOfRange,
                 cv::format("ewa: Params::max_footprint = %g; it must be finite and >= 1",
                            p.max_footprint));
    }
    if (p.backend != Backend::OpenCL && p.backend != Backend::Reference) {
        CV_Error(cv::Error::StsBadArg, "ewa: Params::backend is not a known Backend");
    }
    if (p.filter != Filter::Gaussian && p.filter != Filter::Robidoux &&
        p.filter != Filter::Lanczos) {
        CV_Error(cv::Error::StsBadArg, "ewa: Params::filter is not a known Filter");
    }
    if (p.alpha != Alpha::Independent && p.alpha != Alpha::Premultiplied) {
        CV_Error(cv::Error::StsBadArg, "ewa: Params::alpha is not a known Alpha");
    }
}

void checkColourParams(const Params& p, int type) {
    if (p.alpha == Alpha::Premultiplied && CV_MAT_CN(type) != 4) {
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: Params::alpha = Premultiplied needs a 4-channel image (colour "
                            "and alpha); src has %d channels",
                            CV_MAT_CN(type)));
    }
    if (p.linear_light && CV_MAT_DEPTH(type) == CV_32F) {
        CV_Error(cv::Error::StsBadArg,
                 "ewa: Params::linear_light decodes sRGB 8- or 16-bit images; a CV_32F src is "
                 "taken as linear already (leave linear_light off)");
    }
}

void checkSplatParams(const Params& p) {
    if (p.filter != Filter::Gaussian) {
        CV_Error(cv::Error::StsBadArg,
                 "ewa: the splat's footprint is the Gaussian (J R J^T + H); Params::filter "
                 "Robidoux and Lanczos are for the gather (warpPerspective, remap)");
    }
    if (p.alpha != Alpha::Independent || p.linear_light) {
        CV_Error(cv::Error::StsBadArg,
                 "ewa: the splat filters channels independently in the image's own values; "
                 "Params::alpha = Premultiplied and linear_light are for the gather");
    }
}

void checkBorder(int borderMode, const cv::Scalar& borderValue) {
    switch (borderMode) {
        case cv::BORDER_CONSTANT:
        case cv::BORDER_REPLICATE:
        case cv::BORDER_REFLECT:
        case cv::BORDER_WRAP:
        case cv::BORDER_REFLECT_101:
        case cv::BORDER_TRANSPARENT:
            break;
        default:
            CV_Error(cv::Error::StsBadFlag,
                     cv::format("ewa: borderMode %d is not supported; use CONSTANT, REPLICATE, "
                                "REFLECT, REFLECT_101, WRAP or TRANSPARENT",
                                borderMode));
    }
    for (int c = 0; c < 4; ++c) {
        if (!finite(borderValue[c])) {
            CV_Error(cv::Error::StsBadArg, "ewa: borderValue has a NaN or infinite entry");
        }
        // The kernels sum it in float: near FLT_MAX those sums would overflow to Inf.
        if (std::abs(borderValue[c]) > kMaxFloatValue) {
            CV_Error(cv::Error::StsBadArg,
                     cv::format("ewa: borderValue entry %g is outside +-1e30, the range float sums "
                                "hold safely",
                                borderValue[c]));
        }
    }
}

void checkDstSize(cv::Size dsize) {
    if (dsize.width <= 0 || dsize.height <= 0) {
        CV_Error(cv::Error::StsBadSize,
                 cv::format("ewa: dsize %dx%d must be positive", dsize.width, dsize.height));
    }
    if (dsize.width > kMaxSide || dsize.height > kMaxSide ||
        static_cast<long long>(dsize.width) * dsize.height > kMaxPixels) {
        CV_Error(cv::Error::StsBadSize,
                 cv::format("ewa: dsize %dx%d is above the limit (%d per side, %lld pixels)",
                            dsize.width, dsize.height, kMaxSide, kMaxPixels));
    }
}

void checkRemapInterpolation(int interpolation) {
    switch (interpolation) {
        case cv::INTER_LINEAR:
        case cv::INTER_CUBIC:
        case cv::INTER_AREA:
            return;
        default:
            CV_Error(cv::Error::StsBadFlag,
                     cv::format("ewa: remap interpolation %d is not supported; ewa filters every "
                                "pixel with Params::filter: pass cv::INTER_LINEAR (or "
                                "INTER_CUBIC, INTER_AREA, which mean the same here)",
                                interpolation));
    }
}

cv::Size destinationSize(cv::Size dsize, cv::Size src_size) {
    cv::Size size = dsize.empty() ? src_size : dsize;
    if (dsize.width < 0 || dsize.height < 0) size = dsize;  // refused just below
    checkDstSize(size);
    return size;
}

void createDestination(cv::OutputArray dst, cv::Size size, int type, int border,
                       const cv::Scalar& border_value) {
    // TRANSPARENT keeps dst's pixels where nothing lands, so dst is only (re)created when its
    // size or type differs, as cv::warpPerspective does; a dst created here starts as
    // borderValue rather than as whatever the allocator returned (which may hold NaN).
    bool fresh = dst.empty() || dst.size() != size || dst.type() != type;
    dst.create(size, type);
    if (fresh && border == cv::BORDER_TRANSPARENT) dst.setTo(border_value);
}

cv::Mat sourceCopyIfAliased(const cv::Mat& src, cv::OutputArray dst) {
    if (dst.kind() == cv::_InputArray::MAT || dst.kind() == cv::_InputArray::UMAT) {
        cv::Mat d = dst.getMat();
        // Any shared byte: the same image, ROIs of one, or headers over overlapping memory
        // (the kernels may read the source in place, on a device that works in host memory).
        if (!d.empty() && src.datastart < d.dataend && d.datastart < src.dataend) {
            return src.clone();
        }
    }
    return src;
}

namespace {

// M validated (3x3, float, finite, not singular) as both directions, N (destination ->
// source) and fwd (source -> destination), and the sign of the visible side: sign * p2 > 0
// there, p2 = (N (x, y, 1))_2 = 1 / w, w = (fwd (u, v, 1))_2.
struct HomographyPair {
    cv::Matx33d N, fwd;
    double sign = 1;
};

// Destination points per axis (edges included) at which visibleSign looks for the source.
constexpr int kVisibleGrid = 33;

// The visible side of the horizon: the side on which the destination sees the source image,
// most of it where it sees some on both (a grid of destination points, each counted for the
// sign of its p2 where its source point lies on the image). A view of a road from above sees
// the part of a camera's image below its horizon, whatever the image holds above it. Where
// the grid sees no point of the image (a view of the periodic copies of a plane, or past
// the image), the side of the source's own points: the sign of w at its centre, or at the
// corner farthest from the horizon when the centre lies on it.
double visibleSign(const HomographyPair& pair, cv::Size src_size, cv::Size dst_size) {
    int seen[2] = {0, 0};  // p2 < 0, p2 > 0
    for (int gy = 0; gy < kVisibleGrid; ++gy) {
        for (int gx = 0; gx < kVisibleGrid; ++gx) {
            const double x = (dst_size.width - 1) * gx / double(kVisibleGrid - 1);
            const double y = (dst_size.height - 1) * gy / double(kVisibleGrid - 1);
            for (int side = 0; side < 2; ++side) {  // the map with N, then with -N
                double u[2], J[4];
                if (ewa_projective_map(side ? pair.N : pair.N * -1.0, x, y, u, J) && u[0] >= 0 &&
                    u[0] <= src_size.width - 1.0 && u[1] >= 0 && u[1] <= src_size.height - 1.0) {
                    ++seen[side];
                }
            }
        }
    }
    if (seen[0] != seen[1]) return seen[1] > seen[0] ? 1.0 : -1.0;
    double cu = 0.5 * (src_size.width - 1), cv_ = 0.5 * (src_size.height - 1);
    const cv::Matx33d& fwd = pair.fwd;
    auto w_at = [&](double u, double v) { return fwd(2, 0) * u + fwd(2, 1) * v + fwd(2, 2); };
    double w = w_at(cu, cv_);
    const double corners[4][2] = {{0, 0},
                                  {src_size.width - 1.0, 0},
                                  {0, src_size.height - 1.0},
                                  {src_size.width - 1.0, src_size.height - 1.0}};
    for (const auto& c : corners) {
        double wc = w_at(c[0], c[1]);
        if (std::abs(w) < 1e-9 * std::abs(wc)) w = wc;
    }
    return w < 0 ? -1.0 : 1.0;
}

HomographyPair validatedHomography(cv::InputArray M_, int flags, cv::Size src_size,
                                   cv::Size dst_size) {
    cv::Mat M = M_.getMat();
    if (M.empty()) CV_Error(cv::Error::StsBadArg, "ewa: M is empty");
    if (M.rows != 3 || M.cols != 3 || M.channels() != 1) {
        CV_Error(cv::Error::StsBadSize,
                 cv::format("ewa: M must be 3x3 single-channel, got %dx%dx%d", M.rows, M.cols,
                            M.channels()));
    }
    if (M.depth() != CV_32F && M.depth() != CV_64F) {
        CV_Error(
            cv::Error::StsUnsupportedFormat,
            cv::format("ewa: M must be CV_32F or CV_64F, got %s", cv::depthToString(M.depth())));
    }
    cv::Matx33d given;
    M.convertTo(cv::Mat(given, false), CV_64F);
    for (int i = 0; i < 9; ++i) {
        if (!finite(given.val[i])) CV_Error(cv::Error::StsBadArg, "ewa: M has a NaN or Inf entry");
    }
    // A homography and any nonzero multiple of it are the same warp: scale the largest entry
    // to 1 before anything else, so that neither the condition number nor the inverse under-
    // or overflows (M scaled by 1e-200 warps as M does).
    double largest = 0;
    for (int i = 0; i < 9; ++i) largest = std::max(largest, std::abs(given.val[i]));
    if (largest == 0) CV_Error(cv::Error::StsBadArg, "ewa: M is all zeros (singular)");
    for (int i = 0; i < 9; ++i) given.val[i] /= largest;
    // Singular or nearly so: the condition number says how many of double's 16 digits the
    // inverse loses; past kMaxCondition, N would be noise.
    cv::Vec3d sv;
    cv::SVD::compute(cv::Mat(given), sv, cv::SVD::NO_UV);
    double condition = sv[2] > 0 ? sv[0] / sv[2] : HUGE_VAL;
    if (!(condition < kMaxCondition)) {
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: M is singular or too badly conditioned to invert (condition "
                            "number %.3g): it maps the plane to a line or a point",
                            condition));
    }
    bool inverse_given = (flags & cv::WARP_INVERSE_MAP) != 0;
    HomographyPair pair;
    pair.N = inverse_given ? given : given.inv();
    pair.fwd = inverse_given ? given.inv() : given;

    pair.sign = visibleSign(pair, src_size, dst_size);
    return pair;
}

// H * sign / max |H_ij|: entries of order 1 for the kernels' float.
cv::Matx33d normalised(const cv::Matx33d& H, double sign) {
    double scale = 0;
    for (int i = 0; i < 9; ++i) scale = std::max(scale, std::abs(H.val[i]));
    return H * (sign / scale);
}

}  // namespace

cv::Matx33d inverseHomography(cv::InputArray M, int flags, cv::Size src_size, cv::Size dst_size) {
    // For x = M u / w, (N x)_2 = 1 / w, so the sign that makes w > 0 on the source makes
    // "visible" mean p2 > 0 for N.
    HomographyPair pair = validatedHomography(M, flags, src_size, dst_size);
    return normalised(pair.N, pair.sign);
}

cv::Matx33d forwardHomography(cv::InputArray M, int flags, cv::Size src_size, cv::Size dst_size) {
    HomographyPair pair = validatedHomography(M, flags, src_size, dst_size);
    return normalised(pair.fwd, pair.sign);
}

cv::Mat packMap(cv::InputArray map1_, cv::InputArray map2_) {
    cv::Mat map1 = map1_.getMat(), map2 = map2_.getMat();
    if (map1.empty()) CV_Error(cv::Error::StsBadArg, "ewa: map1 is empty");
    cv::Mat packed;
    if (map2.empty()) {
        if (map1.type() != CV_32FC2) {
            CV_Error(cv::Error::StsUnsupportedFormat,
                     cv::format("ewa: a single map must be CV_32FC2, got %s",
                                cv::typeToString(map1.type()).c_str()));
        }
        packed = map1.isContinuous() ? map1 : map1.clone();
    } else {
        if (map1.type() != CV_32FC1 || map2.type() != CV_32FC1) {
            CV_Error(cv::Error::StsUnsupportedFormat,
                     cv::format("ewa: a map pair must be two CV_32FC1, got %s and %s",
                                cv::typeToString(map1.type()).c_str(),
                                cv::typeToString(map2.type()).c_str()));
        }
        if (map1.size() != map2.size()) {
            CV_Error(cv::Error::StsUnmatchedSizes,
                     cv::format("ewa: map1 is %dx%d but map2 is %dx%d", map1.cols, map1.rows,
                                map2.cols, map2.rows));
        }
        packed = interleavedMaps(map1, map2);
    }
    checkDstSize(packed.size());
    return packed;
}

cv::Mat interleavedMaps(const cv::Mat& map_x, const cv::Mat& map_y) {
    cv::Mat map;
    map.allocator = scratchMatAllocator();
    map.create(map_x.size(), CV_32FC2);
    cv::merge(std::vector<cv::Mat>{map_x, map_y}, map);
    return map;
}

}  // namespace detail
}  // namespace ewa
