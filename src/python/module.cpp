// ewa._ewa: the Python binding of ewa's public API (include/ewa/ewa.hpp), in cv2's manner:
// camelCase names, numpy arrays in and out, the result returned, an optional dst=, cv2's
// constants accepted as they are. Every call releases the GIL while the library runs.
#include <nanobind/nanobind.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include <ewa/ewa.hpp>
#include <optional>

#include "arrays.hpp"
#include "convert.hpp"
#include "errors.hpp"
#include "levels.hpp"
#include "params.hpp"
#include "plan.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace ewa_python {

namespace {

// warpPerspective on an array, or on a prepared Source (array unused).
nb::object warpPerspectiveOn(const ewa::Source* prepared, const cv::Mat& array, nb::handle M_,
                             std::optional<std::pair<int, int>> dsize, nb::handle dst_, int flags,
                             int borderMode, nb::handle borderValue,
                             const std::optional<ewa::Params>& params) {
    cv::Mat M = matFromArray(M_, "M", Depths::Matrix);
    cv::Scalar value = scalarOf(borderValue, "borderValue");
    const cv::Size src_size = prepared ? prepared->size() : array.size();
    const int src_type = prepared ? prepared->type() : array.type();
    Destination dst(dst_, "dst", outputSize(sizeOf(dsize), src_size), src_type);
    {
        nb::gil_scoped_release release;
        if (prepared) {
            ewa::warpPerspective(*prepared, dst.mat, M, sizeOf(dsize), flags, borderMode, value,
                                 paramsOr(params));
        } else {
            ewa::warpPerspective(array, dst.mat, M, sizeOf(dsize), flags, borderMode, value,
                                 paramsOr(params));
        }
    }
    return dst.result();
}

nb::object warpPerspectiveArray(nb::handle src, nb::handle M,
                                std::optional<std::pair<int, int>> dsize, nb::handle dst, int flags,
                                int borderMode, nb::handle borderValue,
                                std::optional<ewa::Params> params) {
    return warpPerspectiveOn(nullptr, matFromArray(src, "src", Depths::Image), M, dsize, dst, flags,
                             borderMode, borderValue, params);
}

nb::object warpPerspectiveSource(const ewa::Source& src, nb::handle M,
                                 std::optional<std::pair<int, int>> dsize, nb::handle dst,
                                 int flags, int borderMode, nb::handle borderValue,
                                 std::optional<ewa::Params> params) {
    return warpPerspectiveOn(&src, cv::Mat(), M, dsize, dst, flags, borderMode, borderValue,
                             params);
}

nb::object remap(nb::handle src_, nb::handle map1_, nb::handle map2_, int interpolation,
                 nb::handle dst_, int borderMode, nb::handle borderValue,
                 std::optional<ewa::Params> params) {
    cv::Mat src = matFromArray(src_, "src", Depths::Image);
    cv::Mat map1 = matFromArray(map1_, "map1", Depths::Map);
    cv::Mat map2 = map2_.is_none() ? cv::Mat() : matFromArray(map2_, "map2", Depths::Map);
    cv::Scalar value = scalarOf(borderValue, "borderValue");
    Destination dst(dst_, "dst", map1.size(), src.type());
    {
        nb::gil_scoped_release release;
        ewa::remap(src, dst.mat, map1, map2, interpolation, borderMode, value, paramsOr(params));
    }
    return dst.result();
}

nb::tuple splatPerspective(nb::handle src_, nb::handle M_, std::optional<std::pair<int, int>> dsize,
                           nb::handle dst_, int flags, int borderMode, nb::handle borderValue,
                           std::optional<ewa::Params> params, nb::handle coverage_) {
    cv::Mat src = matFromArray(src_, "src", Depths::Image);
    cv::Mat M = matFromArray(M_, "M", Depths::Matrix);
    cv::Scalar value = scalarOf(borderValue, "borderValue");
    cv::Size size = outputSize(sizeOf(dsize), src.size());
    Destination dst(dst_, "dst", size, src.type());
    Destination coverage(coverage_, "coverage", size, CV_32FC1);
    {
        nb::gil_scoped_release release;
        ewa::splatPerspective(src, dst.mat, M, sizeOf(dsize), flags, borderMode, value,
                              paramsOr(params), coverage.mat);
    }
    return nb::make_tuple(dst.result(), coverage.result());
}

nb::tuple splat(nb::handle src_, nb::handle map_x_, nb::handle map_y_,
                std::optional<std::pair<int, int>> dsize, nb::handle dst_, nb::handle borderValue,
                std::optional<ewa::Params> params, nb::handle coverage_) {
    cv::Mat src = matFromArray(src_, "src", Depths::Image);
    cv::Mat map_x = matFromArray(map_x_, "map_x", Depths::Map);
    cv::Mat map_y = matFromArray(map_y_, "map_y", Depths::Map);
    cv::Scalar value = scalarOf(borderValue, "borderValue");
    cv::Size size = outputSize(sizeOf(dsize), src.size());
    Destination dst(dst_, "dst", size, src.type());
    Destination coverage(coverage_, "coverage", size, CV_32FC1);
    {
        nb::gil_scoped_release release;
        ewa::splat(src, dst.mat, map_x, map_y, sizeOf(dsize), value, paramsOr(params),
                   coverage.mat);
    }
    return nb::make_tuple(dst.result(), coverage.result());
}

// Point pairs as cv2 takes them: Nx2 or Nx1x2, any numeric dtype, or nested sequences.
std::vector<cv::Point2d> pointsOf(nb::handle obj, const char* name) {
    nb::module_ np = nb::module_::import_("numpy");
    nb::object a;
    try {
        a = np.attr("asarray")(obj);
    } catch (const nb::python_error&) {
        a = nb::object();
    }
    // Real numbers only: numpy would drop a complex number's imaginary part without a word.
    const std::string kind =
        a.is_valid() ? nb::cast<std::string>(a.attr("dtype").attr("kind")) : std::string();
    if (kind != "i" && kind != "u" && kind != "f") {
        CV_Error(cv::Error::StsBadArg, cv::format("ewa: %s must be an Nx2 array of numbers", name));
    }
    const size_t ndim = nb::cast<size_t>(a.attr("ndim"));
    nb::tuple shape = nb::cast<nb::tuple>(a.attr("shape"));
    bool layout = (ndim == 2 || (ndim == 3 && nb::cast<size_t>(shape[1]) == 1)) &&
                  nb::cast<size_t>(shape[ndim - 1]) == 2;
    nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu> pts;
    if (!layout ||
        !nb::try_cast(np.attr("ascontiguousarray")(a.attr("reshape")(-1, 2), "dtype"_a = "float64"),
                      pts)) {
        CV_Error(cv::Error::StsBadArg, cv::format("ewa: %s must be Nx2 or Nx1x2", name));
    }
    std::vector<cv::Point2d> out(pts.shape(0));
    for (size_t i = 0; i < out.size(); ++i) out[i] = {pts(i, 0), pts(i, 1)};
    return out;
}

ewa::Estimator estimatorOf(int method) {
    switch (method) {
        case 0:
            return ewa::Estimator::LeastSquares;
        case cv::RANSAC:
            return ewa::Estimator::Ransac;
        case cv::LMEDS:
            return ewa::Estimator::Lmeds;
        case cv::RHO:
            return ewa::Estimator::Rho;
        case cv::USAC_MAGSAC:
            return ewa::Estimator::Magsac;
    }
    CV_Error(cv::Error::StsBadFlag,
             cv::format("ewa: method %d is not 0, RANSAC, LMEDS, RHO or USAC_MAGSAC", method));
}

nb::tuple fitHomography(nb::handle srcPoints, nb::handle dstPoints, int method,
                        double ransacReprojThreshold, double minInlierFraction) {
    std::vector<cv::Point2d> src = pointsOf(srcPoints, "srcPoints");
    std::vector<cv::Point2d> dst = pointsOf(dstPoints, "dstPoints");
    ewa::HomographyOptions options;
    options.estimator = estimatorOf(method);
    options.ransac_threshold = ransacReprojThreshold;
    options.min_inlier_fraction = minInlierFraction;
    ewa::HomographyFit fit;
    {
        nb::gil_scoped_release release;
        fit = ewa::fitHomography(src, dst, options);
    }
    cv::Mat H(fit.H, true), mask(static_cast<int>(fit.inliers.size()), 1, CV_8UC1);
    std::copy(fit.inliers.begin(), fit.inliers.end(), mask.data);
    return nb::make_tuple(arrayFromMat(H), arrayFromMat(mask),
                          nb::make_tuple(fit.rms_error, fit.max_error));
}

}  // namespace

}  // namespace ewa_python

#define WARP_SIG(SRC)                                                          \
    "def warpPerspective(src: " SRC                                            \
    ", M: numpy.typing.ArrayLike, "                                            \
    "dsize: tuple[int, int] | None = None, dst: numpy.ndarray | None = None, " \
    "flags: int = 0, " COMMON_SIG ") -> numpy.ndarray"

NB_MODULE(_ewa, m) {
    using namespace ewa_python;
    m.doc() = "ewa: image warping without aliasing (Gaussian EWA filtering on OpenCL).";
    m.attr("__version__") = ewa::kVersion;
    bindErrors(m);
    bindParams(m);
    bindConstants(m);
    bindPlan(m);
    bindLevels(m);

    nb::class_<ewa::Source>(m, "Source",
                            "An image prepared once for many warps: its device copy and "
                            "pyramids are kept between calls. warpPerspective takes it as src.")
        .def(
            "__init__",
            [](ewa::Source* self, nb::handle image) {
                cv::Mat mat = matFromArray(image, "image", Depths::Image);
                new (self) ewa::Source(mat);
            },
            nb::sig("def __init__(self, image: numpy.typing.ArrayLike) -> None"), "image"_a,
            "Copies image (HxW or HxWxC; uint8, uint16 or float32; 1, 3 or 4 "
            "channels).")
        .def_prop_ro(
            "shape",
            [](const ewa::Source& s) {
                cv::Size size = s.size();
                int cn = CV_MAT_CN(s.type());
                return cn == 1 ? nb::make_tuple(size.height, size.width)
                               : nb::make_tuple(size.height, size.width, cn);
            },
            nb::sig("def shape(self) -> tuple[int, ...]"), "The image's shape, as numpy gives it.")
        .def_prop_ro(
            "dtype", [](const ewa::Source& s) { return dtypeName(CV_MAT_DEPTH(s.type())); },
            "The image's dtype name.");

    const char* warp_doc =
        "Warps src by the homography M (3x3; source -> destination unless flags holds "
        "WARP_INVERSE_MAP) into a dsize = (width, height) image (None: src's size), as "
        "cv2.warpPerspective does, with an EWA filter. src: HxW or HxWxC array (uint8, uint16, "
        "float32; 1, 3 or 4 channels) or an ewa.Source. dst: an array of the result's shape and "
        "dtype to write into (returned). borderMode: cv2.BORDER_CONSTANT, REPLICATE, REFLECT, "
        "REFLECT_101, WRAP or TRANSPARENT. borderValue: a number v (meaning (v, 0, 0, 0), as in "
        "cv2) or up to 4 numbers. params: ewa.Params. Returns the warped image.";
    // One signature per kind of src: an ewa.Source, or anything numpy reads as an array.
    auto defWarp = [&](auto fn, const char* sig) {
        m.def("warpPerspective", fn, nb::sig(sig), "src"_a, "M"_a, "dsize"_a = nb::none(),
              "dst"_a.none() = nb::none(), "flags"_a = 0,
              "borderMode"_a = static_cast<int>(cv::BORDER_CONSTANT), "borderValue"_a = 0,
              "params"_a = nb::none(), warp_doc);
    };
    defWarp(&warpPerspectiveSource, WARP_SIG("Source"));
    defWarp(&warpPerspectiveArray, WARP_SIG("numpy.typing.ArrayLike"));
    m.def("remap", &remap,
          nb::sig("def remap(src: numpy.typing.ArrayLike, map1: numpy.typing.ArrayLike, "
                  "map2: numpy.typing.ArrayLike | None, interpolation: int, "
                  "dst: numpy.ndarray | None = None, " COMMON_SIG ") -> numpy.ndarray"),
          "src"_a, "map1"_a, "map2"_a.none(), "interpolation"_a, "dst"_a.none() = nb::none(),
          "borderMode"_a = static_cast<int>(cv::BORDER_CONSTANT), "borderValue"_a = 0,
          "params"_a = nb::none(),
          "Gathers dst[y, x] around the source position (map1[y, x], map2[y, x]), as cv2.remap "
          "does, with cv2.remap's arguments in its order: map1 HxWx2 float32 with map2 None, or "
          "map1 and map2 HxW float32. The ellipse comes from central differences of the map; "
          "NaN entries get borderValue. interpolation: cv2.INTER_LINEAR, INTER_CUBIC or "
          "INTER_AREA, all meaning 'filter with params.filter'; others are refused. Returns "
          "dst.");
    m.def("splatPerspective", &splatPerspective,
          nb::sig("def splatPerspective(src: numpy.typing.ArrayLike, M: numpy.typing.ArrayLike, "
                  "dsize: tuple[int, int] | None = None, dst: numpy.ndarray | None = None, "
                  "flags: int = 0, " COMMON_SIG ", coverage: numpy.ndarray | None = None) "
                  "-> tuple[numpy.ndarray, numpy.ndarray]"),
          "src"_a, "M"_a, "dsize"_a = nb::none(), "dst"_a.none() = nb::none(), "flags"_a = 0,
          "borderMode"_a = static_cast<int>(cv::BORDER_CONSTANT), "borderValue"_a = 0,
          "params"_a = nb::none(), "coverage"_a.none() = nb::none(),
          "Forward EWA splatting of src by the homography M (conventions of warpPerspective): "
          "each source sample throws a Gaussian footprint, the footprints summed and "
          "normalised. Returns (dst, coverage); coverage (HxW float32) is ~1 inside the warped "
          "image, ~0.5 on its edge, 0 outside. dst= and coverage= write into given arrays.");
    m.def("splat", &splat,
          nb::sig("def splat(src: numpy.typing.ArrayLike, map_x: numpy.typing.ArrayLike, "
                  "map_y: numpy.typing.ArrayLike, dsize: tuple[int, int] | None = None, "
                  "dst: numpy.ndarray | None = None, "
                  "borderValue: float | collections.abc.Sequence[float] = 0, "
                  "params: Params | None = None, coverage: numpy.ndarray | None = None) "
                  "-> tuple[numpy.ndarray, numpy.ndarray]"),
          "src"_a, "map_x"_a, "map_y"_a, "dsize"_a = nb::none(), "dst"_a.none() = nb::none(),
          "borderValue"_a = 0, "params"_a = nb::none(), "coverage"_a.none() = nb::none(),
          "Forward warp where map_x, map_y (HxW float32, src's size) give each source pixel's "
          "position in the destination (size dsize; None: src's size). NaN positions are "
          "skipped. Returns (dst, coverage).");
    m.def("fitHomography", &fitHomography,
          nb::sig("def fitHomography(srcPoints: numpy.typing.ArrayLike, "
                  "dstPoints: numpy.typing.ArrayLike, method: int = RANSAC, "
                  "ransacReprojThreshold: float = 3.0, minInlierFraction: float = 0.3) "
                  "-> tuple[numpy.ndarray, numpy.ndarray, tuple[float, float]]"),
          "srcPoints"_a, "dstPoints"_a, "method"_a = static_cast<int>(cv::RANSAC),
          "ransacReprojThreshold"_a = 3.0, "minInlierFraction"_a = 0.3,
          "Fits H with H * src[i] ~ dst[i] (points Nx2 or Nx1x2), validated: degenerate, "
          "badly conditioned or poorly supported fits raise ArgumentError. method: 0 (least "
          "squares), cv2.RANSAC (default), cv2.LMEDS, cv2.RHO or cv2.USAC_MAGSAC; exactly 4 "
          "pairs give the exact solution. Returns (H as 3x3 float64, inlier mask Nx1 uint8, "
          "(rms_error, max_error) of the inliers in destination pixels).");
    m.def(
        "deviceName", [] { return ewa::Context::instance().deviceName(); },
        "The OpenCL device the calls run on (EWA_DEVICE chooses; default: the first).");
    m.def(
        "lastCallTimings",
        [] {
            ewa::Timings t = ewa::lastCallTimings();
            nb::dict d;
            d["upload_ms"] = t.upload_ms;
            d["pyramid_ms"] = t.pyramid_ms;
            d["kernel_ms"] = t.kernel_ms;
            d["download_ms"] = t.download_ms;
            d["bands"] = t.bands;
            return d;
        },
        "Device time of the stages of the calling thread's last call, in milliseconds.");
}
