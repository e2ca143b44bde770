// Debug and test hook, not part of the public API: the texels each output pixel visits.
#pragma once

#include <opencv2/core.hpp>

#include "ewa/params.hpp"

namespace ewa {
namespace detail {

// The number of texels each output pixel of warpPerspective visits (CV_32SC1, dsize),
// counted by the kernel (or the reference). Proves the pyramid's bound.
void gatherTexelCounts(cv::InputArray src, cv::OutputArray counts, cv::InputArray M,
                       cv::Size dsize = cv::Size(), int flags = 0,
                       int borderMode = cv::BORDER_CONSTANT, const Params& params = {});

}  // namespace detail
}  // namespace ewa
