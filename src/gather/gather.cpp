// Public gather entry points: validate, plan, execute the plan on its target.
#include "ewa/gather.hpp"

#include <opencv2/core/ocl.hpp>

#include "api/calls.hpp"
#include "api/validate.hpp"
#include "gather/gather_cl.hpp"
#include "gather/source_impl.hpp"
#include "gather/texel_counts.hpp"
#include "reference/reference.hpp"

namespace ewa {
namespace detail {

Target targetOf(const Params& params) {
    return params.backend == Backend::Reference ? Target::Reference : Target::Device;
}

void runGather(const GatherPlan& plan, const cv::Mat& src, cv::OutputArray dst_, cv::Mat* counts,
               Source::Impl* prepared, const GatherDeviceData* kept) {
    createDestination(dst_, plan.dsize, src.type(), plan.border, plan.border_value);
    cv::Mat dst = dst_.getMat();
    if (plan.target == Target::Reference) {
        gatherReference(plan, src, dst, counts);
    } else {
        gatherOpenCL(plan, src, dst, counts, prepared, kept);
    }
}

// UMat in and out with OpenCV's OpenCL on: the zero-copy path (docs/design.md, "cv::UMat").
bool useUMatPath(cv::InputArray src, cv::OutputArray dst, const Params& params) {
    return src.isUMat() && dst.isUMat() && params.backend == Backend::OpenCL &&
           cv::ocl::useOpenCL();
}

void runGatherUMat(const GatherPlan& plan, cv::InputArray src_, cv::OutputArray dst_) {
    cv::UMat src = src_.getUMat();
    createDestination(dst_, plan.dsize, src.type(), plan.border, plan.border_value);
    cv::UMat dst = dst_.getUMat();
    // In place: read the source from a device-side copy.
    if (dst.u == src.u) src = src.clone();
    gatherUMat(plan, src, dst);
}

GatherPlan perspectiveGatherCall(cv::Size src_size, int src_type, cv::InputArray M, cv::Size dsize,
                                 int flags, int borderMode, const cv::Scalar& borderValue,
                                 const Params& params, Target target, bool count_texels) {
    checkParams(params);
    checkColourParams(params, src_type);
    checkBorder(borderMode, borderValue);
    const cv::Size size = destinationSize(dsize, src_size);
    const cv::Matx33d N = inverseHomography(M, flags, src_size, size);
    return planHomographyGather(src_size, src_type, N, size, borderMode, borderValue, params,
                                target, count_texels);
}

GatherPlan remapGatherCall(cv::Size src_size, int src_type, cv::InputArray map1,
                           cv::InputArray map2, int interpolation, int borderMode,
                           const cv::Scalar& borderValue, const Params& params, Target target) {
    checkRemapInterpolation(interpolation);
    checkParams(params);
    checkColourParams(params, src_type);
    checkBorder(borderMode, borderValue);
    const cv::Mat map = packMap(map1, map2);  // on the host: uploaded once per call
    return planRemapGather(src_size, src_type, map, borderMode, borderValue, params, target);
}

void gatherTexelCounts(cv::InputArray src_, cv::OutputArray counts_, cv::InputArray M,
                       cv::Size dsize, int flags, int borderMode, const Params& params) {
    cv::Mat src = src_.getMat();
    checkSource(src);
    GatherPlan plan = perspectiveGatherCall(src.size(), src.type(), M, dsize, flags, borderMode,
                                            cv::Scalar(), params, targetOf(params), true);
    cv::Mat dst, counts;
    runGather(plan, src, dst, &counts);
    counts.copyTo(counts_);
}

}  // namespace detail

void warpPerspective(cv::InputArray src_, cv::OutputArray dst, cv::InputArray M, cv::Size dsize,
                     int flags, int borderMode, const cv::Scalar& borderValue,
                     const Params& params) {
    if (detail::useUMatPath(src_, dst, params)) {
        cv::UMat src = src_.getUMat();
        detail::checkSourceShape(src.empty() ? cv::Size() : src.size(), src.type(), src.dims);
        detail::runGatherUMat(
            detail::perspectiveGatherCall(src.size(), src.type(), M, dsize, flags, borderMode,
                                          borderValue, params, detail::Target::OpenCVDevice),
            src_, dst);
        return;
    }
    cv::Mat src = src_.getMat();
    detail::checkSource(src);
    detail::GatherPlan plan =
        detail::perspectiveGatherCall(src.size(), src.type(), M, dsize, flags, borderMode,
                                      borderValue, params, detail::targetOf(params));
    detail::runGather(plan, detail::sourceCopyIfAliased(src, dst), dst, nullptr);
}

void warpPerspective(const Source& src, cv::OutputArray dst, cv::InputArray M, cv::Size dsize,
                     int flags, int borderMode, const cv::Scalar& borderValue,
                     const Params& params) {
    const cv::Mat& image = src.image();
    detail::GatherPlan plan =
        detail::perspectiveGatherCall(image.size(), image.type(), M, dsize, flags, borderMode,
                                      borderValue, params, detail::targetOf(params));
    // dst cannot alias the Source's own copy, which no caller can reach.
    detail::runGather(plan, image, dst, nullptr, &detail::SourceAccess::impl(src));
}

void remap(cv::InputArray src_, cv::OutputArray dst, cv::InputArray map1, cv::InputArray map2,
           int interpolation, int borderMode, const cv::Scalar& borderValue, const Params& params) {
    const bool umat = detail::useUMatPath(src_, dst, params);
    cv::Size src_size = src_.size();
    detail::checkSourceShape(src_.empty() ? cv::Size() : src_size, src_.type(), src_.dims());
    const detail::Target target = umat ? detail::Target::OpenCVDevice : detail::targetOf(params);
    detail::GatherPlan plan = detail::remapGatherCall(
        src_size, src_.type(), map1, map2, interpolation, borderMode, borderValue, params, target);
    if (umat) {
        detail::runGatherUMat(plan, src_, dst);
        return;
    }
    cv::Mat src = src_.getMat();
    detail::runGather(plan, detail::sourceCopyIfAliased(src, dst), dst, nullptr);
}

}  // namespace ewa
