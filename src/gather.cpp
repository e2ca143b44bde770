// Public gather entry points: validate, describe the call as a GatherSpec, dispatch.
#include "ewa/gather.hpp"

#include <opencv2/core/ocl.hpp>

#include "gather_spec.hpp"
#include "source_impl.hpp"

namespace ewa {

namespace {

void run(const cv::Mat& src, cv::OutputArray dst_, const detail::GatherSpec& spec, cv::Mat* counts,
         Source::Impl* prepared = nullptr) {
    detail::createDestination(dst_, spec.dsize, src.type(), spec.border, spec.border_value);
    cv::Mat dst = dst_.getMat();
    if (spec.params.backend == Backend::Reference) {
        detail::gatherReference(src, dst, spec, counts);
    } else {
        detail::gatherOpenCL(src, dst, spec, counts, prepared);
    }
}

detail::GatherSpec homographySpec(cv::Size src_size, int src_type, cv::InputArray M, cv::Size dsize,
                                  int flags, int borderMode, const cv::Scalar& borderValue,
                                  const Params& params) {
    detail::checkParams(params);
    detail::checkColourParams(params, src_type);
    detail::checkBorder(borderMode, borderValue);
    detail::GatherSpec spec;
    spec.homography = true;
    spec.N = detail::inverseHomography(M, flags, src_size);
    spec.dsize = dsize.empty() ? src_size : dsize;
    if (dsize.width < 0 || dsize.height < 0) spec.dsize = dsize;  // refused just below
    detail::checkDstSize(spec.dsize);
    spec.border = borderMode;
    spec.border_value = borderValue;
    spec.params = params;
    spec.num_levels = detail::pyramidLevelsNeeded(spec, src_size);
    detail::checkExactCost(spec);
    return spec;
}

// UMat in and out with OpenCV's OpenCL on: the zero-copy path (README: "UMat").
bool useUMatPath(cv::InputArray src, cv::OutputArray dst, const Params& params) {
    return src.isUMat() && dst.isUMat() && params.backend == Backend::OpenCL &&
           cv::ocl::useOpenCL();
}

void runUMat(cv::InputArray src_, cv::OutputArray dst_, const detail::GatherSpec& spec) {
    cv::UMat src = src_.getUMat();
    detail::createDestination(dst_, spec.dsize, src.type(), spec.border, spec.border_value);
    cv::UMat dst = dst_.getUMat();
    // In place: read the source from a device-side copy.
    if (dst.u == src.u) src = src.clone();
    detail::gatherUMat(src, dst, spec);
}

}  // namespace

namespace detail {

void createDestination(cv::OutputArray dst, cv::Size size, int type, int border,
                       const cv::Scalar& border_value) {
    // TRANSPARENT keeps dst's pixels where nothing lands, so dst is only (re)created when its
    // size or type differs, as cv::warpPerspective does; a dst created here starts as
    // borderValue rather than as whatever the allocator returned (which may hold NaN).
    bool fresh = dst.empty() || dst.size() != size || dst.type() != type;
    dst.create(size, type);
    if (fresh && border == cv::BORDER_TRANSPARENT) dst.setTo(border_value);
}

// src may alias dst (in place): the source must then be read from a copy.
cv::Mat sourceCopyIfAliased(const cv::Mat& src, cv::OutputArray dst) {
    if (dst.kind() == cv::_InputArray::MAT || dst.kind() == cv::_InputArray::UMAT) {
        cv::Mat d = dst.getMat();
        if (!d.empty() && d.datastart == src.datastart) return src.clone();
    }
    return src;
}

}  // namespace detail

void warpPerspective(cv::InputArray src_, cv::OutputArray dst, cv::InputArray M, cv::Size dsize,
                     int flags, int borderMode, const cv::Scalar& borderValue,
                     const Params& params) {
    if (useUMatPath(src_, dst, params)) {
        cv::UMat src = src_.getUMat();
        detail::checkSourceShape(src.empty() ? cv::Size() : src.size(), src.type(), src.dims);
        runUMat(src_, dst,
                homographySpec(src.size(), src.type(), M, dsize, flags, borderMode, borderValue,
                               params));
        return;
    }
    cv::Mat src = src_.getMat();
    detail::checkSource(src);
    detail::GatherSpec spec =
        homographySpec(src.size(), src.type(), M, dsize, flags, borderMode, borderValue, params);
    run(detail::sourceCopyIfAliased(src, dst), dst, spec, nullptr);
}

void warpPerspective(const Source& src, cv::OutputArray dst, cv::InputArray M, cv::Size dsize,
                     int flags, int borderMode, const cv::Scalar& borderValue,
                     const Params& params) {
    const cv::Mat& image = src.image();
    detail::GatherSpec spec = homographySpec(image.size(), image.type(), M, dsize, flags,
                                             borderMode, borderValue, params);
    // dst cannot alias the Source's own copy, which no caller can reach.
    run(image, dst, spec, nullptr, &src.impl());
}

void remap(cv::InputArray src_, cv::OutputArray dst, cv::InputArray map1, cv::InputArray map2,
           int borderMode, const cv::Scalar& borderValue, const Params& params) {
    const bool umat = useUMatPath(src_, dst, params);
    cv::Size src_size = src_.size();
    detail::checkSourceShape(src_.empty() ? cv::Size() : src_size, src_.type(), src_.dims());
    detail::checkParams(params);
    detail::checkColourParams(params, src_.type());
    detail::checkBorder(borderMode, borderValue);
    detail::GatherSpec spec;
    spec.homography = false;
    spec.map = detail::packMap(map1, map2);  // on the host: the map is uploaded once per call
    spec.dsize = spec.map.size();
    spec.border = borderMode;
    spec.border_value = borderValue;
    spec.params = params;
    spec.num_levels = detail::pyramidLevelsNeeded(spec, src_size);
    if (umat) {
        runUMat(src_, dst, spec);
        return;
    }
    cv::Mat src = src_.getMat();
    run(detail::sourceCopyIfAliased(src, dst), dst, spec, nullptr);
}

void gatherTexelCounts(cv::InputArray src_, cv::OutputArray counts_, cv::InputArray M,
                       cv::Size dsize, int flags, int borderMode, const Params& params) {
    cv::Mat src = src_.getMat();
    detail::checkSource(src);
    detail::GatherSpec spec =
        homographySpec(src.size(), src.type(), M, dsize, flags, borderMode, cv::Scalar(), params);
    cv::Mat dst, counts;
    run(src, dst, spec, &counts);
    counts.copyTo(counts_);
}

}  // namespace ewa
