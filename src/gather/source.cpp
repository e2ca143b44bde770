#include "ewa/source.hpp"

#include "api/validate.hpp"
#include "gather/source_impl.hpp"

namespace ewa {

Source::Source(cv::InputArray image) : impl_(std::make_shared<Impl>()) {
    cv::Mat m = image.getMat();
    detail::checkSource(m);
    impl_->image = m.clone();  // clone() is continuous
}

cv::Size Source::size() const { return impl_->image.size(); }
int Source::type() const { return impl_->image.type(); }
const cv::Mat& Source::image() const { return impl_->image; }

cl::Buffer Source::Impl::deviceImage(Context::Impl& ctx, std::vector<cl::Event>* events) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!uploaded_) {
        size_t bytes = image.total() * image.elemSize();
        device_ = cl::Buffer(ctx.context, CL_MEM_READ_ONLY, bytes);
        ctx.queue.enqueueWriteBuffer(device_, CL_TRUE, 0, bytes, image.data, nullptr,
                                     ctx.newEvent(events));
        uploaded_ = true;
    }
    return device_;
}

const Source::Impl::Pyramid& Source::Impl::pyramid(Context::Impl& ctx,
                                                   const detail::GatherPlan& plan,
                                                   std::vector<cl::Event>* events) {
    cl::Buffer src = deviceImage(ctx, events);
    std::lock_guard<std::mutex> lock(mutex_);
    // The border value shapes the levels only under CONSTANT.
    const int border = plan.border;
    cv::Scalar bv = border == cv::BORDER_CONSTANT ? plan.working_border : cv::Scalar();
    const detail::ColourSpace& cs = plan.colour;
    auto key = std::make_tuple(border, bv[0], bv[1], bv[2], bv[3], cs.linear, cs.premultiplied);
    auto it = pyramids_.find(key);
    if (it != pyramids_.end()) return it->second;
    Pyramid p;
    int cn = image.channels();
    p.layout =
        detail::pyramidLayout(image.size(), cn, detail::fullPyramidDepth(image.size()), border);
    p.levels = detail::buildPyramid(ctx, plan, src, image.cols * cn, 0, p.layout, events);
    ctx.queue.finish();  // later calls, from any thread, read it without waiting on events
    return pyramids_.emplace(key, std::move(p)).first->second;
}

}  // namespace ewa
