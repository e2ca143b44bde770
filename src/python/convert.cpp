// The module's shared argument conversions (convert.hpp).
#include "convert.hpp"

#include "arrays.hpp"

namespace ewa_python {

cv::Scalar scalarOf(nb::handle value, const char* name) {
    cv::Scalar s;
    if (PyFloat_Check(value.ptr()) || PyLong_Check(value.ptr())) {
        s[0] = nb::cast<double>(value);
        return s;
    }
    if (!PySequence_Check(value.ptr()) || PyUnicode_Check(value.ptr())) {
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: %s must be a number or a sequence of up to 4 numbers", name));
    }
    nb::sequence seq = nb::borrow<nb::sequence>(value);
    size_t n = nb::len(seq);
    if (n > 4) {
        CV_Error(cv::Error::StsBadArg, cv::format("ewa: %s has %zu entries; at most 4", name, n));
    }
    for (size_t i = 0; i < n; ++i) {
        double v;
        if (!nb::try_cast(seq[i], v)) {
            CV_Error(cv::Error::StsBadArg,
                     cv::format("ewa: %s entry %zu is not a number", name, i));
        }
        s[static_cast<int>(i)] = v;
    }
    return s;
}

cv::Size sizeOf(const std::optional<std::pair<int, int>>& dsize) {
    return dsize ? cv::Size(dsize->first, dsize->second) : cv::Size();
}

cv::Size outputSize(cv::Size dsize, cv::Size src_size) { return dsize.empty() ? src_size : dsize; }

const ewa::Params& paramsOr(const std::optional<ewa::Params>& params) {
    static const ewa::Params defaults;
    return params ? *params : defaults;
}

Destination::Destination(nb::handle dst, const char* name, cv::Size size, int type) {
    if (dst.is_none()) return;
    given = nb::borrow(dst);
    mat = matIntoArray(dst, name, size, type);
}

nb::object Destination::result() {
    if (given.is_valid()) return given;
    return arrayFromMat(mat);
}

}  // namespace ewa_python
