// An image warped in pieces: its pyramid's levels from windows, warps from one level on.
#include "ewa/levels.hpp"

#include <vector>

#include "api/calls.hpp"
#include "api/validate.hpp"
#include "gather/gather_cl.hpp"
#include "gather/pyramid.hpp"

namespace ewa {
namespace detail {
namespace {

// What both calls need of params: the pyramid, on ewa's OpenCL context.
void checkLevelParams(const Params& params, const char* call) {
    if (!params.pyramid) {
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: %s needs Params::pyramid (the levels are the pyramid's)", call));
    }
    if (params.backend != Backend::OpenCL) {
        CV_Error(cv::Error::StsBadArg, cv::format("ewa: %s runs on the OpenCL backend only", call));
    }
}

}  // namespace
}  // namespace detail

int pyramidLevelMargin(int level, int borderMode) {
    return detail::pyramidMargin(level, borderMode);
}

cv::Size pyramidLevelSize(cv::Size image_size, int level, int borderMode) {
    detail::checkImageSides(image_size, "image_size");
    const int depth = detail::fullPyramidDepth(image_size);
    if (level < 0 || level >= depth) {
        CV_Error(cv::Error::StsOutOfRange,
                 cv::format("ewa: level %d: the pyramid of a %dx%d image has levels 0 to %d", level,
                            image_size.width, image_size.height, depth - 1));
    }
    // The layout the gather stores its levels in (one channel: only the sizes are read).
    return detail::pyramidLayout(image_size, 1, level + 1, borderMode).sizes[level];
}

std::vector<cv::Mat> pyramidLevels(cv::InputArray image_, int first, int last, int borderMode,
                                   const cv::Scalar& borderValue, const Params& params) {
    cv::Mat image = image_.getMat();
    detail::checkSource(image);
    detail::checkParams(params);
    detail::checkColourParams(params, image.type());
    detail::checkBorder(borderMode, borderValue);
    detail::checkLevelParams(params, "pyramidLevel");
    pyramidLevelSize(image.size(), last, borderMode);  // checks last against the depth
    if (first < 0 || first > last) {
        CV_Error(
            cv::Error::StsOutOfRange,
            cv::format("ewa: levels %d to %d: the first must be from 0 to the last", first, last));
    }
    // The plan of a warp of this image (for its colour space, border and kernels' options)
    // and the layout of its levels 0 to `last`.
    detail::GatherPlan plan =
        detail::planHomographyGather(image.size(), image.type(), cv::Matx33d::eye(), cv::Size(1, 1),
                                     borderMode, borderValue, params, detail::Target::Device);
    const int cn = image.channels();
    const detail::PyramidLayout layout =
        detail::pyramidLayout(image.size(), cn, last + 1, borderMode);
    std::vector<cv::Mat> out;
    for (int L = first; L <= last; ++L) out.emplace_back(layout.sizes[L], CV_32FC(cn));
    detail::withClErrors([&] {
        Context::Impl& ctx = detail::defaultContext();
        const cv::Mat src = image.isContinuous() ? image : image.clone();
        cl::Buffer buf = ctx.inputBuffer(src.data, src.total() * src.elemSize(), nullptr);
        cl::Buffer levels = detail::buildPyramid(ctx, plan, buf, src.cols * cn, 0, layout, nullptr);
        for (int L = first; L <= last; ++L) {
            cv::Mat& m = out[L - first];
            cv::Mat rows(m.rows, layout.steps[L], CV_32F);  // the stored rows, padding included
            ctx.queue.enqueueReadBuffer(levels, CL_TRUE, layout.offsets[L] * sizeof(float),
                                        rows.total() * rows.elemSize(), rows.data);
            rows.colRange(0, m.cols * cn).copyTo(m.reshape(1));
        }
    });
    return out;
}

cv::Mat pyramidLevel(cv::InputArray image, int level, int borderMode, const cv::Scalar& borderValue,
                     const Params& params) {
    return pyramidLevels(image, level, level, borderMode, borderValue, params)[0];
}

void warpPerspectiveFromLevel(cv::InputArray level_image, int level, cv::Size image_size,
                              int image_type, cv::InputOutputArray dst_, cv::InputArray M,
                              int flags, int borderMode, const cv::Scalar& borderValue,
                              const Params& params) {
    detail::checkSourceShape(cv::Size(1, 1), image_type, 2);  // the type alone
    detail::checkImageSides(image_size, "image_size");
    if (dst_.empty() || dst_.type() != image_type || dst_.dims() != 2) {
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: warpPerspectiveFromLevel's dst must be an allocated 2D image "
                            "of image_type %s (it keeps the pixels that need finer levels)",
                            cv::typeToString(image_type).c_str()));
    }
    detail::checkLevelParams(params, "warpPerspectiveFromLevel");
    detail::GatherPlan plan =
        detail::perspectiveGatherCall(image_size, image_type, M, dst_.size(), flags, borderMode,
                                      borderValue, params, detail::Target::Device);
    if (level < 1 || level >= plan.float_levels) {
        CV_Error(cv::Error::StsOutOfRange,
                 cv::format("ewa: level %d: this warp reads levels 0 to %d of the image's "
                            "pyramid, and a warp from a level starts at 1 or above (level 0 is "
                            "the image: use warpPerspective)",
                            level, plan.num_levels - 1));
    }
    cv::Mat stored = level_image.getMat();
    const int cn = CV_MAT_CN(image_type);
    if (stored.type() != CV_32FC(cn) || stored.size() != plan.layout.sizes[level]) {
        CV_Error(cv::Error::StsBadSize,
                 cv::format("ewa: level_image is %dx%d %s; level %d of a %dx%d image is stored "
                            "as %dx%d CV_32FC%d (pyramidLevelSize, pyramidLevel)",
                            stored.cols, stored.rows, cv::typeToString(stored.type()).c_str(),
                            level, image_size.width, image_size.height,
                            plan.layout.sizes[level].width, plan.layout.sizes[level].height, cn));
    }
    // Float levels hold the working space's values: finite, as a float source must be.
    detail::checkFloatValues(stored, "level_image");
    detail::startAtLevel(plan, level, params.device_memory_budget);
    cv::Mat dst = dst_.getMat();
    detail::gatherOpenCL(plan, stored, dst, nullptr);
}

}  // namespace ewa
