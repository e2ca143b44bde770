// Public splat entry points: validate, plan, execute the plan.
#include "ewa/splat.hpp"

#include "api/calls.hpp"
#include "api/validate.hpp"
#include "geometry/geometry.hpp"
#include "reference/reference.hpp"
#include "splat/splat_cl.hpp"
#include "splat/splat_plan.hpp"

namespace ewa {

namespace detail {

void runSplat(const SplatPlan& plan, const cv::Mat& src, cv::OutputArray dst_,
              cv::OutputArray coverage_, const SplatDeviceGeometry* kept) {
    createDestination(dst_, plan.dsize, src.type(), plan.border, plan.border_value);
    cv::Mat dst = dst_.getMat();
    cv::Mat coverage;
    cv::Mat* cov = coverage_.needed() ? &coverage : nullptr;
    if (plan.reference) {
        splatReference(plan, src, dst, cov);
    } else {
        splatOpenCL(plan, src, dst, cov, kept);
    }
    if (cov) coverage.copyTo(coverage_);
}

}  // namespace detail

namespace {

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
    cv::Mat map = detail::interleavedMaps(map_x, map_y);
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

namespace detail {

SplatPlan perspectiveSplatCall(cv::Size src_size, int src_type, cv::InputArray M, cv::Size dsize,
                               int flags, int borderMode, const cv::Scalar& borderValue,
                               const Params& params) {
    checkParams(params);
    checkSplatParams(params);
    checkBorder(borderMode, borderValue);
    const cv::Size size = destinationSize(dsize, src_size);
    const cv::Matx33d fwd = forwardHomography(M, flags, src_size, size);
    return planHomographySplat(src_size, src_type, fwd, size, borderMode, borderValue, params);
}

SplatPlan mapSplatCall(cv::Size src_size, int src_type, cv::InputArray map_x, cv::InputArray map_y,
                       cv::Size dsize, const cv::Scalar& borderValue, const Params& params) {
    checkParams(params);
    checkSplatParams(params);
    checkBorder(cv::BORDER_CONSTANT, borderValue);
    const cv::Mat map = forwardMap(map_x, map_y, src_size);
    const cv::Size size = destinationSize(dsize, src_size);
    return planMapSplat(src_size, src_type, map, size, borderValue, params);
}

}  // namespace detail

void splatPerspective(cv::InputArray src_, cv::OutputArray dst, cv::InputArray M, cv::Size dsize,
                      int flags, int borderMode, const cv::Scalar& borderValue,
                      const Params& params, cv::OutputArray coverage) {
    cv::Mat src = src_.getMat();
    detail::checkSource(src);
    detail::SplatPlan plan = detail::perspectiveSplatCall(src.size(), src.type(), M, dsize, flags,
                                                          borderMode, borderValue, params);
    detail::runSplat(plan, detail::sourceCopyIfAliased(src, dst), dst, coverage);
}

void splat(cv::InputArray src_, cv::OutputArray dst, cv::InputArray map_x, cv::InputArray map_y,
           cv::Size dsize, const cv::Scalar& borderValue, const Params& params,
           cv::OutputArray coverage) {
    cv::Mat src = src_.getMat();
    detail::checkSource(src);
    detail::SplatPlan plan =
        detail::mapSplatCall(src.size(), src.type(), map_x, map_y, dsize, borderValue, params);
    detail::runSplat(plan, detail::sourceCopyIfAliased(src, dst), dst, coverage);
}

}  // namespace ewa
