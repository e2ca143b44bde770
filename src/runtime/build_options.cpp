#include "runtime/build_options.hpp"

#include <opencv2/core.hpp>

namespace ewa {
namespace detail {

std::string elementTypeName(int depth) {
    switch (depth) {
        case CV_8U:
            return "uchar";
        case CV_16U:
            return "ushort";
        default:
            return "float";
    }
}

std::string convertName(int depth, int n) {
    const std::string width = n > 1 ? std::to_string(n) : std::string();
    switch (depth) {
        case CV_8U:
            return "convert_uchar" + width + "_sat";
        case CV_16U:
            return "convert_ushort" + width + "_sat";
        default:
            return "";  // float: identity
    }
}

std::string pixelOptions(const std::string& src_t, int depth, int cn, int border) {
    return "-cl-std=CL1.2 -DSRC_T=" + src_t + " -DDST_T=" + elementTypeName(depth) +
           " -DCONVERT_DST=" + convertName(depth, 1) + " -DCONVERT_DST3=" + convertName(depth, 3) +
           " -DCONVERT_DST4=" + convertName(depth, 4) +
           (depth == CV_8U    ? " -DDST_MAX=255.f"
            : depth == CV_16U ? " -DDST_MAX=65535.f"
                              : "") +
           " -DCN=" + std::to_string(cn) + " -DBORDER=" + std::to_string(border);
}

}  // namespace detail
}  // namespace ewa
