// Public splat entry points: validate, describe the call as a SplatSpec, dispatch.
#include "ewa/splat.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "gather_spec.hpp"
#include "kernels.hpp"
#include "reference.hpp"
#include "splat_spec.hpp"

namespace ewa {
namespace detail {

namespace {

// Points per source edge at which the ring's reach is measured.
constexpr int kRingProbes = 65;

}  // namespace

double splatWeightScale(double cutoff) {
    double r2 = cutoff * cutoff;
    double mass = 1 - std::exp(-0.5 * r2) * (1 + 0.5 * r2);
    return 1 / (2 * CV_PI * mass);
}

int splatRing(const cv::Matx33d& M, cv::Size src_size, int border, const Params& params) {
    if (border == cv::BORDER_TRANSPARENT) return 0;
    // A footprint centred on an edge sample reaches r sqrt(lmax) texels back into the source,
    // lmax the largest eigenvalue of J^-1 V J^-T = R + sigma_h^2 (J^T J)^-1.
    const double sr2 = params.sigma_r * params.sigma_r, sh2 = params.sigma_h * params.sigma_h;
    double reach2 = sr2;
    const double w = src_size.width - 1.0, h = src_size.height - 1.0;
    for (int n = 0; n < kRingProbes; ++n) {
        double t = n / (kRingProbes - 1.0);
        const double probes[4][2] = {{t * w, 0}, {t * w, h}, {0, t * h}, {w, t * h}};
        for (const auto& p : probes) {
            double x[2], J[4];
            if (!ewa_inverse_map_homography(M, p[0], p[1], x, J)) continue;  // behind
            double a = J[0] * J[0] + J[2] * J[2], b = J[0] * J[1] + J[2] * J[3];
            double c = J[1] * J[1] + J[3] * J[3];
            double smax2 = 0.5 * (a + c) + std::hypot(0.5 * (a - c), b);
            double detJ = J[0] * J[3] - J[1] * J[2];
            double smin2 = smax2 > 0 ? detJ * detJ / smax2 : 0;
            reach2 = smin2 > 0 ? std::max(reach2, sr2 + sh2 / smin2) : HUGE_VAL;
        }
    }
    double ring = std::ceil(params.cutoff * std::sqrt(reach2));
    return static_cast<int>(std::min(std::max(ring, 1.0), static_cast<double>(kMaxRing)));
}

}  // namespace detail

namespace {

void run(const cv::Mat& src, cv::OutputArray dst_, const detail::SplatSpec& spec,
         cv::OutputArray coverage_) {
    long long samples =
        static_cast<long long>(src.rows + 2 * spec.ring) * (src.cols + 2 * spec.ring);
    if (samples > kMaxSplatSamples) {
        CV_Error(cv::Error::StsBadSize,
                 cv::format("ewa: splatting %lld samples (src %dx%d and a %d-texel border ring) "
                            "is above the limit of %lld",
                            samples, src.cols, src.rows, spec.ring, kMaxSplatSamples));
    }
    detail::createDestination(dst_, spec.dsize, src.type(), spec.border, spec.border_value);
    cv::Mat dst = dst_.getMat();
    cv::Mat coverage;
    cv::Mat* cov = coverage_.needed() ? &coverage : nullptr;
    if (spec.params.backend == Backend::Reference) {
        detail::splatReference(src, dst, spec, cov);
    } else {
        detail::splatOpenCL(src, dst, spec, cov);
    }
    if (cov) coverage.copyTo(coverage_);
}

// The destination size: dsize, or src's size when empty.
cv::Size splatSize(cv::Size dsize, cv::Size src_size) {
    cv::Size size = dsize.empty() ? src_size : dsize;
    if (dsize.width < 0 || dsize.height < 0) size = dsize;  // refused by checkDstSize
    detail::checkDstSize(size);
    return size;
}

// map_x, map_y checked against src and each other, interleaved as CV_32FC2.
cv::Mat forwardMap(cv::InputArray map_x_, cv::InputArray map_y_, cv::Size src_size) {
    cv::Mat map_x = map_x_.getMat(), map_y = map_y_.getMat();
    if (map_x.empty() || map_y.empty())
        CV_Error(cv::Error::StsBadArg, "ewa: map_x or map_y is empty");
    if (map_x.type() != CV_32FC1 || map_y.type() != CV_32FC1) {
        CV_Error(cv::Error::StsUnsupportedFormat,
                 cv::format("ewa: map_x and map_y must be CV_32FC1, got %s and %s",
                            cv::typeToString(map_x.type()).c_str(),
                            cv::typeToString(map_y.type()).c_str()));
    }
    if (map_x.size() != src_size || map_y.size() != src_size) {
        CV_Error(cv::Error::StsUnmatchedSizes,
                 cv::format("ewa: map_x (%dx%d) and map_y (%dx%d) must have src's size (%dx%d)",
                            map_x.cols, map_x.rows, map_y.cols, map_y.rows, src_size.width,
                            src_size.height));
    }
    cv::Mat map;
    cv::merge(std::vector<cv::Mat>{map_x, map_y}, map);
    bool any_valid = false;
    for (auto it = map.begin<cv::Vec2f>(); it != map.end<cv::Vec2f>() && !any_valid; ++it) {
        any_valid = detail::ewa_map_valid(*it);
    }
    if (!any_valid) {
        CV_Error(cv::Error::StsBadArg,
                 "ewa: map_x/map_y hold no valid position (all NaN, infinite or beyond 2^24): "
                 "nothing to splat");
    }
    return map;
}

}  // namespace

void splatPerspective(cv::InputArray src_, cv::OutputArray dst, cv::InputArray M, cv::Size dsize,
                      int flags, int borderMode, const cv::Scalar& borderValue,
                      const Params& params, cv::OutputArray coverage) {
    cv::Mat src = src_.getMat();
    detail::checkSource(src);
    detail::checkParams(params);
    detail::checkSplatParams(params);
    detail::checkBorder(borderMode, borderValue);
    detail::SplatSpec spec;
    spec.homography = true;
    spec.M = detail::forwardHomography(M, flags, src.size());
    spec.dsize = splatSize(dsize, src.size());
    spec.border = borderMode;
    spec.border_value = borderValue;
    spec.params = params;
    spec.ring = detail::splatRing(spec.M, src.size(), borderMode, params);
    run(detail::sourceCopyIfAliased(src, dst), dst, spec, coverage);
}

void splat(cv::InputArray src_, cv::OutputArray dst, cv::InputArray map_x, cv::InputArray map_y,
           cv::Size dsize, const cv::Scalar& borderValue, const Params& params,
           cv::OutputArray coverage) {
    cv::Mat src = src_.getMat();
    detail::checkSource(src);
    detail::checkParams(params);
    detail::checkSplatParams(params);
    detail::checkBorder(cv::BORDER_CONSTANT, borderValue);
    detail::SplatSpec spec;
    spec.homography = false;
    spec.map = forwardMap(map_x, map_y, src.size());
    spec.dsize = splatSize(dsize, src.size());
    spec.border = cv::BORDER_CONSTANT;  // no ring: the maps say nothing beyond the source
    spec.border_value = borderValue;
    spec.params = params;
    run(detail::sourceCopyIfAliased(src, dst), dst, spec, coverage);
}

}  // namespace ewa
