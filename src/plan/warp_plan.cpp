// ewa::WarpPlan: a call's checks and plan made once (api/calls.hpp), its device data kept, and
// the same execution as the one-shot call for each image.
#include <optional>

#include "api/calls.hpp"
#include "api/validate.hpp"
#include "ewa/plan.hpp"
#include "gather/gather_cl.hpp"
#include "splat/splat_cl.hpp"

namespace ewa {

struct WarpPlan::Impl {
    std::optional<detail::GatherPlan> gather;  // gather plans
    std::optional<detail::SplatPlan> splat;    // splat plans
    const Params params;
    detail::GatherDeviceData gather_data;        // OpenCL gathers on ewa's context
    detail::SplatDeviceGeometry splat_geometry;  // OpenCL splats

    explicit Impl(const Params& p) : params(p) {}

    const detail::CallShape& shape() const {
        return gather ? static_cast<const detail::CallShape&>(*gather) : *splat;
    }
};

namespace {

void checkShape(cv::Size src_size, int src_type) {
    detail::checkSourceShape(src_size, src_type, 2);
}

std::shared_ptr<const WarpPlan::Impl> gatherImpl(detail::GatherPlan plan, const Params& params) {
    auto impl = std::make_shared<WarpPlan::Impl>(params);
    if (plan.target == detail::Target::Device) {
        impl->gather_data = detail::uploadGatherData(plan, params.device_memory_budget);
    }
    impl->gather = std::move(plan);
    return impl;
}

std::shared_ptr<const WarpPlan::Impl> splatImpl(detail::SplatPlan plan, const Params& params) {
    auto impl = std::make_shared<WarpPlan::Impl>(params);
    if (!plan.reference) impl->splat_geometry = detail::splatGeometryOpenCL(plan);
    impl->splat = std::move(plan);
    return impl;
}

}  // namespace

WarpPlan::WarpPlan(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

WarpPlan WarpPlan::perspective(cv::Size src_size, int src_type, cv::InputArray M, cv::Size dsize,
                               int flags, int borderMode, const cv::Scalar& borderValue,
                               const Params& params) {
    checkShape(src_size, src_type);
    return WarpPlan(
        gatherImpl(detail::perspectiveGatherCall(src_size, src_type, M, dsize, flags, borderMode,
                                                 borderValue, params, detail::targetOf(params)),
                   params));
}

WarpPlan WarpPlan::remap(cv::Size src_size, int src_type, cv::InputArray map1, cv::InputArray map2,
                         int interpolation, int borderMode, const cv::Scalar& borderValue,
                         const Params& params) {
    checkShape(src_size, src_type);
    return WarpPlan(gatherImpl(
        detail::remapGatherCall(src_size, src_type, map1, map2, interpolation, borderMode,
                                borderValue, params, detail::targetOf(params)),
        params));
}

WarpPlan WarpPlan::splatPerspective(cv::Size src_size, int src_type, cv::InputArray M,
                                    cv::Size dsize, int flags, int borderMode,
                                    const cv::Scalar& borderValue, const Params& params) {
    checkShape(src_size, src_type);
    return WarpPlan(splatImpl(detail::perspectiveSplatCall(src_size, src_type, M, dsize, flags,
                                                           borderMode, borderValue, params),
                              params));
}

WarpPlan WarpPlan::splat(cv::Size src_size, int src_type, cv::InputArray map_x,
                         cv::InputArray map_y, cv::Size dsize, const cv::Scalar& borderValue,
                         const Params& params) {
    checkShape(src_size, src_type);
    return WarpPlan(splatImpl(
        detail::mapSplatCall(src_size, src_type, map_x, map_y, dsize, borderValue, params),
        params));
}

void WarpPlan::apply(cv::InputArray src_, cv::OutputArray dst, cv::OutputArray coverage) const {
    const Impl& impl = *impl_;
    const detail::CallShape& shape = impl.shape();
    const cv::Size size = src_.empty() ? cv::Size() : src_.size();
    if (size != shape.src_size || src_.type() != shape.src_type) {
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: WarpPlan::apply: src is %dx%d %s; the plan is for %dx%d %s",
                            size.width, size.height, cv::typeToString(src_.type()).c_str(),
                            shape.src_size.width, shape.src_size.height,
                            cv::typeToString(shape.src_type).c_str()));
    }
    if (impl.splat) {
        cv::Mat src = src_.getMat();
        detail::checkSource(src);
        detail::runSplat(*impl.splat, detail::sourceCopyIfAliased(src, dst), dst, coverage,
                         impl.splat->reference ? nullptr : &impl.splat_geometry);
        return;
    }
    if (coverage.needed()) {
        CV_Error(cv::Error::StsBadArg, "ewa: WarpPlan::apply: coverage is for splat plans");
    }
    if (detail::useUMatPath(src_, dst, impl.params)) {
        // OpenCV's context: the plan's decisions, its own buffers (ewa's are on ewa's context).
        detail::GatherPlan plan = *impl.gather;
        plan.target = detail::Target::OpenCVDevice;
        plan.band_rows = plan.dsize.height;
        detail::runGatherUMat(plan, src_, dst);
        return;
    }
    cv::Mat src = src_.getMat();
    detail::checkSource(src);
    const detail::GatherPlan& plan = *impl.gather;
    detail::runGather(plan, detail::sourceCopyIfAliased(src, dst), dst, nullptr, nullptr,
                      plan.target == detail::Target::Device ? &impl.gather_data : nullptr);
}

cv::Size WarpPlan::srcSize() const { return impl_->shape().src_size; }
int WarpPlan::srcType() const { return impl_->shape().src_type; }
cv::Size WarpPlan::dstSize() const { return impl_->shape().dsize; }
bool WarpPlan::isSplat() const { return impl_->splat.has_value(); }

std::size_t WarpPlan::memoryBytes() const {
    if (impl_->splat) return impl_->splat_geometry.bytes;
    const detail::GatherDeviceData& d = impl_->gather_data;
    return d.bytes + (d.recorder ? d.recorder->bytes.load() : 0);
}

}  // namespace ewa
