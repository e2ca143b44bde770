// ewa::Source: a source image prepared once for many warps.
#pragma once

#include <memory>
#include <opencv2/core.hpp>

#include "ewa/params.hpp"

namespace ewa {

namespace detail {
struct SourceAccess;
}

// Holds a copy of an image, uploaded to the device at first use, and its Gaussian pyramid,
// built once per border mode (and border value, for BORDER_CONSTANT) and kept. Warping the
// same image many times (video overlays, several views of one texture) then costs the
// kernel alone. Copying a Source shares its data; it may be used from several threads.
class Source {
  public:
    // Copies image (validated like warpPerspective's src: CV_8U/16U/32F, 1/3/4 channels).
    explicit Source(cv::InputArray image);

    cv::Size size() const;
    int type() const;
    const cv::Mat& image() const;

    struct Impl;

  private:
    friend struct detail::SourceAccess;
    std::shared_ptr<Impl> impl_;
};

// warpPerspective on a prepared source: the same result as on the plain image.
void warpPerspective(const Source& src, cv::OutputArray dst, cv::InputArray M,
                     cv::Size dsize = cv::Size(), int flags = 0,
                     int borderMode = cv::BORDER_CONSTANT,
                     const cv::Scalar& borderValue = cv::Scalar(), const Params& params = {});

}  // namespace ewa
