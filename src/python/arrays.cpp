// numpy <-> cv::Mat for the Python module (arrays.hpp).
#include "arrays.hpp"

#include <climits>
#include <cstring>
#include <string>

namespace ewa_python {

namespace {

using ConstArray = nb::ndarray<nb::ro, nb::device::cpu>;
using WritableArray = nb::ndarray<nb::device::cpu>;

std::string typeName(nb::handle obj) { return nb::type_name(obj.type()).c_str(); }

std::string dtypeName(nb::dlpack::dtype t) {
    using nb::dlpack::dtype_code;
    const char* kind = "other";
    switch (static_cast<dtype_code>(t.code)) {
        case dtype_code::Int:
            kind = "int";
            break;
        case dtype_code::UInt:
            kind = "uint";
            break;
        case dtype_code::Float:
            kind = "float";
            break;
        case dtype_code::Complex:
            kind = "complex";
            break;
        case dtype_code::Bool:
            return "bool";
        default:
            break;
    }
    return std::string(kind) + std::to_string(t.bits);
}

// The OpenCV depth of an array's dtype, or -1.
int depthOf(nb::dlpack::dtype t) {
    using nb::dlpack::dtype_code;
    if (t.lanes != 1) return -1;
    if (t.code == static_cast<uint8_t>(dtype_code::UInt) && t.bits == 8) return CV_8U;
    if (t.code == static_cast<uint8_t>(dtype_code::UInt) && t.bits == 16) return CV_16U;
    if (t.code == static_cast<uint8_t>(dtype_code::Float) && t.bits == 32) return CV_32F;
    if (t.code == static_cast<uint8_t>(dtype_code::Float) && t.bits == 64) return CV_64F;
    return -1;
}

bool accepted(int depth, Depths depths) {
    switch (depths) {
        case Depths::Image:
            return depth == CV_8U || depth == CV_16U || depth == CV_32F;
        case Depths::Map:
            return depth == CV_32F;
        case Depths::Matrix:
            return depth == CV_32F || depth == CV_64F;
    }
    return false;
}

const char* acceptedNames(Depths depths) {
    switch (depths) {
        case Depths::Image:
            return "uint8, uint16 or float32";
        case Depths::Map:
            return "float32";
        case Depths::Matrix:
            return "float32 or float64";
    }
    return "";
}

// obj as an array: itself when it is one, else numpy.asarray(obj).
ConstArray asArray(nb::handle obj, const char* name) {
    ConstArray a;
    if (nb::try_cast(obj, a)) return a;
    nb::object converted;
    try {
        converted = nb::module_::import_("numpy").attr("asarray")(obj);
    } catch (const nb::python_error&) {
        converted = nb::object();
    }
    if (!converted.is_valid() || !nb::try_cast(converted, a)) {
        CV_Error(cv::Error::StsUnsupportedFormat,
                 cv::format("ewa: %s must be a numpy array, got %s", name, typeName(obj).c_str()));
    }
    return a;
}

struct Layout {
    int rows = 0, cols = 0, channels = 1, depth = -1;
};

Layout layoutOf(const ConstArray& a, const char* name, Depths depths) {
    if (a.ndim() != 2 && a.ndim() != 3) {
        CV_Error(cv::Error::StsBadArg, cv::format("ewa: %s must be HxW or HxWxC, got %d dimensions",
                                                  name, static_cast<int>(a.ndim())));
    }
    Layout l;
    l.depth = depthOf(a.dtype());
    if (!accepted(l.depth, depths)) {
        CV_Error(cv::Error::StsUnsupportedFormat,
                 cv::format("ewa: %s has dtype %s; use %s", name, dtypeName(a.dtype()).c_str(),
                            acceptedNames(depths)));
    }
    if (a.shape(0) > INT_MAX || a.shape(1) > INT_MAX) {
        CV_Error(cv::Error::StsBadSize, cv::format("ewa: %s is too large", name));
    }
    l.rows = static_cast<int>(a.shape(0));
    l.cols = static_cast<int>(a.shape(1));
    if (a.ndim() == 3) {
        if (a.shape(2) < 1 || a.shape(2) > CV_CN_MAX) {
            CV_Error(
                cv::Error::StsUnsupportedFormat,
                cv::format("ewa: %s has %zu channels; 1, 3 or 4 are supported", name, a.shape(2)));
        }
        l.channels = static_cast<int>(a.shape(2));
    }
    return l;
}

// Whether a's rows hold whole pixels of consecutive channels, at a positive row step.
bool pixelRows(const ConstArray& a, const Layout& l) {
    if (l.rows == 0 || l.cols == 0) return true;
    const int64_t cn = l.channels;
    bool channels = a.ndim() == 2 || cn == 1 || a.stride(2) == 1;
    bool pixels = l.cols == 1 || a.stride(1) == cn;
    bool rows = l.rows == 1 || a.stride(0) >= cn * l.cols;
    return channels && pixels && rows;
}

}  // namespace

const char* dtypeName(int depth) {
    switch (depth) {
        case CV_8U:
            return "uint8";
        case CV_16U:
            return "uint16";
        case CV_32F:
            return "float32";
        case CV_64F:
            return "float64";
    }
    return "?";
}

cv::Mat matFromArray(nb::handle obj, const char* name, Depths depths) {
    ConstArray a = asArray(obj, name);
    Layout l = layoutOf(a, name, depths);
    const int type = CV_MAKETYPE(l.depth, l.channels);
    const size_t esz = CV_ELEM_SIZE1(type);
    if (l.rows == 0 || l.cols == 0) return cv::Mat();
    auto* data = const_cast<uint8_t*>(static_cast<const uint8_t*>(a.data()));
    if (pixelRows(a, l)) {
        size_t step = l.rows == 1 ? l.cols * l.channels * esz : a.stride(0) * esz;
        return cv::Mat(l.rows, l.cols, type, data, step);
    }
    // Any other strides: copied element by element into a continuous Mat.
    cv::Mat copy(l.rows, l.cols, type);
    const int64_t s0 = a.stride(0), s1 = a.stride(1), s2 = a.ndim() == 3 ? a.stride(2) : 0;
    for (int y = 0; y < l.rows; ++y) {
        uint8_t* out = copy.ptr(y);
        for (int x = 0; x < l.cols; ++x) {
            for (int c = 0; c < l.channels; ++c, out += esz) {
                const uint8_t* in = data + (y * s0 + x * s1 + c * s2) * static_cast<int64_t>(esz);
                std::memcpy(out, in, esz);
            }
        }
    }
    return copy;
}

cv::Mat matIntoArray(nb::handle obj, const char* name, cv::Size size, int type) {
    const int cn = CV_MAT_CN(type), depth = CV_MAT_DEPTH(type);
    std::string expected = cn == 1 ? cv::format("(%d, %d)", size.height, size.width)
                                   : cv::format("(%d, %d, %d)", size.height, size.width, cn);
    WritableArray w;
    if (!nb::try_cast(obj, w)) {
        ConstArray r;
        if (nb::try_cast(obj, r)) {
            CV_Error(cv::Error::StsBadArg, cv::format("ewa: %s is read-only", name));
        }
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: %s must be a writable numpy array %s of %s, got %s", name,
                            expected.c_str(), dtypeName(depth), typeName(obj).c_str()));
    }
    ConstArray a(w);
    bool shape_ok = (a.ndim() == 3 || (a.ndim() == 2 && cn == 1)) &&
                    a.shape(0) == static_cast<size_t>(size.height) &&
                    a.shape(1) == static_cast<size_t>(size.width) &&
                    (a.ndim() == 2 || a.shape(2) == static_cast<size_t>(cn));
    if (!shape_ok || depthOf(a.dtype()) != depth) {
        std::string got = "(";
        for (size_t i = 0; i < a.ndim(); ++i) {
            got += std::to_string(a.shape(i)) + (i + 1 < a.ndim() ? ", " : "");
        }
        got += a.ndim() == 1 ? ",)" : ")";
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: %s must be %s of %s, got %s of %s", name, expected.c_str(),
                            dtypeName(depth), got.c_str(), dtypeName(a.dtype()).c_str()));
    }
    Layout l{size.height, size.width, cn, depth};
    if (!pixelRows(a, l)) {
        CV_Error(cv::Error::StsBadArg,
                 cv::format("ewa: %s must hold whole pixels per row (a C-contiguous array or "
                            "a slice of rows); pass a copy",
                            name));
    }
    const size_t esz = CV_ELEM_SIZE1(type);
    size_t step = size.height == 1 ? size.width * cn * esz : a.stride(0) * esz;
    return cv::Mat(size.height, size.width, type, w.data(), step);
}

nb::object arrayFromMat(cv::Mat mat) {
    const int cn = mat.channels();
    const size_t esz = mat.elemSize1();
    nb::dlpack::dtype dtype;
    switch (mat.depth()) {
        case CV_8U:
            dtype = nb::dtype<uint8_t>();
            break;
        case CV_16U:
            dtype = nb::dtype<uint16_t>();
            break;
        case CV_32F:
            dtype = nb::dtype<float>();
            break;
        case CV_64F:
            dtype = nb::dtype<double>();
            break;
        default:
            CV_Error(cv::Error::StsUnsupportedFormat, "ewa: result of an unexpected depth");
    }
    auto* owned = new cv::Mat(std::move(mat));
    nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<cv::Mat*>(p); });
    size_t shape[3] = {static_cast<size_t>(owned->rows), static_cast<size_t>(owned->cols),
                       static_cast<size_t>(cn)};
    int64_t strides[3] = {static_cast<int64_t>(owned->step[0] / esz), cn, 1};
    nb::ndarray<nb::numpy> array(owned->data, cn == 1 ? 2 : 3, shape, owner, strides, dtype);
    return array.cast();
}

}  // namespace ewa_python
