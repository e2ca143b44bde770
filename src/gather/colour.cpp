#include "gather/colour.hpp"

#include <algorithm>
#include <cmath>

namespace ewa {
namespace detail {

ColourSpace colourSpace(const Params& p, int type) {
    ColourSpace cs;
    cs.linear = p.linear_light && CV_MAT_DEPTH(type) != CV_32F;
    cs.premultiplied = p.alpha == Alpha::Premultiplied && CV_MAT_CN(type) == 4;
    return cs;
}

double fullScale(int depth) { return depth == CV_8U ? 255.0 : depth == CV_16U ? 65535.0 : 1.0; }

double srgbDecode(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

double srgbEncode(double l) {
    l = std::min(std::max(l, 0.0), 1.0);
    return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
}

std::vector<float> srgbDecodeTable(int depth) {
    if (depth != CV_8U && depth != CV_16U) return std::vector<float>(1, 0.f);
    const double one = fullScale(depth);
    std::vector<float> table(static_cast<size_t>(one) + 1);
    for (size_t k = 0; k < table.size(); ++k) {
        table[k] = static_cast<float>(one * srgbDecode(k / one));
    }
    return table;
}

std::string colourOptions(const ColourSpace& cs, int depth) {
    return " -DLINEAR=" + std::to_string(cs.linear ? 1 : 0) +
           " -DPREMULTIPLY=" + std::to_string(cs.premultiplied ? 1 : 0) +
           cv::format(" -DONE=%.1ff", fullScale(depth));
}

cv::Scalar toWorkingSpace(const cv::Scalar& v, const ColourSpace& cs, int depth, int cn) {
    cv::Scalar w = v;
    const double one = fullScale(depth);
    const int colour = cn == 4 ? 3 : cn;
    if (cs.linear) {
        for (int c = 0; c < colour; ++c)
            w[c] = one * srgbDecode(std::min(std::max(v[c] / one, 0.0), 1.0));
    }
    if (cs.premultiplied) {
        for (int c = 0; c < 3; ++c) w[c] *= v[3] / one;
    }
    return w;
}

cv::Scalar fromWorkingSpace(const cv::Scalar& v, const ColourSpace& cs, int depth, int cn) {
    cv::Scalar f = v;
    const double one = fullScale(depth);
    const int colour = cn == 4 ? 3 : cn;
    if (cs.premultiplied) {
        double a = v[3] / one;
        for (int c = 0; c < 3; ++c) f[c] = a > 0 ? v[c] / a : 0.0;
    }
    if (cs.linear) {
        for (int c = 0; c < colour; ++c) f[c] = one * srgbEncode(f[c] / one);
    }
    return f;
}

}  // namespace detail
}  // namespace ewa
