// What every planned call starts from, gather or splat: the source's size and type, the
// destination's size and the border.
#pragma once

#include <opencv2/core.hpp>

namespace ewa {
namespace detail {

struct CallShape {
    cv::Size src_size;
    int src_type = 0;
    cv::Size dsize;
    int border = cv::BORDER_CONSTANT;
    cv::Scalar border_value;  // in the source's own values
};

}  // namespace detail
}  // namespace ewa
