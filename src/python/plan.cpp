// ewa.WarpPlan: ewa::WarpPlan (include/ewa/plan.hpp) for numpy arrays, built from the source's
// shape and dtype.
#include "plan.hpp"

#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include <ewa/ewa.hpp>
#include <optional>

#include "arrays.hpp"
#include "convert.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace ewa_python {

namespace {

// (H, W) or (H, W, C) and a dtype, as an OpenCV size and type.
std::pair<cv::Size, int> shapeAndType(nb::handle shape_, nb::handle dtype_) {
    nb::tuple shape;
    if (!nb::try_cast(shape_, shape) || (nb::len(shape) != 2 && nb::len(shape) != 3)) {
        CV_Error(cv::Error::StsBadArg, "ewa: srcShape must be (H, W) or (H, W, C)");
    }
    int h = 0, w = 0, c = 1;
    bool ints = nb::try_cast(shape[0], h) && nb::try_cast(shape[1], w) &&
                (nb::len(shape) == 2 || nb::try_cast(shape[2], c));
    if (!ints || h < 0 || w < 0 || c < 1 || c > CV_CN_MAX) {
        CV_Error(cv::Error::StsBadArg, "ewa: srcShape must hold non-negative whole numbers");
    }
    std::string name;
    try {
        name =
            nb::cast<std::string>(nb::module_::import_("numpy").attr("dtype")(dtype_).attr("name"));
    } catch (const nb::python_error&) {
        CV_Error(cv::Error::StsUnsupportedFormat,
                 "ewa: dtype must name a numpy dtype: uint8, uint16 or float32");
    }
    int depth = name == "uint8"     ? CV_8U
                : name == "uint16"  ? CV_16U
                : name == "float32" ? CV_32F
                                    : -1;
    if (depth < 0) {
        CV_Error(cv::Error::StsUnsupportedFormat,
                 "ewa: dtype " + name + " is not supported; use uint8, uint16 or float32");
    }
    return {cv::Size(w, h), CV_MAKETYPE(depth, c)};
}

// warpPerspective's or splatPerspective's plan (make), from Python's arguments.
using HomographyPlanFn = ewa::WarpPlan (*)(cv::Size, int, cv::InputArray, cv::Size, int, int,
                                           const cv::Scalar&, const ewa::Params&);
template <HomographyPlanFn make>
ewa::WarpPlan homographyPlan(nb::handle srcShape, nb::handle dtype, nb::handle M,
                             std::optional<std::pair<int, int>> dsize, int flags, int borderMode,
                             nb::handle borderValue, std::optional<ewa::Params> params) {
    auto [size, type] = shapeAndType(srcShape, dtype);
    return make(size, type, matFromArray(M, "M", Depths::Matrix), sizeOf(dsize), flags, borderMode,
                scalarOf(borderValue, "borderValue"), paramsOr(params));
}

nb::object apply(const ewa::WarpPlan& plan, nb::handle src_, nb::handle dst_,
                 nb::handle coverage_) {
    cv::Mat src = matFromArray(src_, "src", Depths::Image);
    Destination dst(dst_, "dst", plan.dstSize(), plan.srcType());
    if (!plan.isSplat()) {
        if (!coverage_.is_none()) {
            CV_Error(cv::Error::StsBadArg, "ewa: WarpPlan.apply: coverage is for splat plans");
        }
        {
            nb::gil_scoped_release release;
            plan.apply(src, dst.mat);
        }
        return dst.result();
    }
    Destination coverage(coverage_, "coverage", plan.dstSize(), CV_32FC1);
    {
        nb::gil_scoped_release release;
        plan.apply(src, dst.mat, coverage.mat);
    }
    return nb::make_tuple(dst.result(), coverage.result());
}

}  // namespace

void bindPlan(nb::module_& m) {
    nb::class_<ewa::WarpPlan>(
        m, "WarpPlan",
        "One warp checked and prepared once, applied to many images of one shape and dtype "
        "(video frames, scanned pages). Build it with WarpPlan.perspective, .remap, "
        ".splatPerspective or .splat (the arguments of the calls of those names, with the "
        "source's shape and dtype in place of the source); apply() gives the bits the call "
        "gives. Splat plans keep their footprints on the device. apply() "
        "may run from several threads at once.")
        .def_static("perspective", &homographyPlan<&ewa::WarpPlan::perspective>, "srcShape"_a,
                    "dtype"_a, "M"_a, "dsize"_a = nb::none(), "flags"_a = 0,
                    "borderMode"_a = static_cast<int>(cv::BORDER_CONSTANT), "borderValue"_a = 0,
                    "params"_a = nb::none(), "warpPerspective's plan.")
        .def_static(
            "remap",
            [](nb::handle srcShape, nb::handle dtype, nb::handle map1, nb::handle map2,
               int interpolation, int borderMode, nb::handle borderValue,
               std::optional<ewa::Params> params) {
                auto [size, type] = shapeAndType(srcShape, dtype);
                cv::Mat m1 = matFromArray(map1, "map1", Depths::Map);
                cv::Mat m2 = map2.is_none() ? cv::Mat() : matFromArray(map2, "map2", Depths::Map);
                return ewa::WarpPlan::remap(size, type, m1, m2, interpolation, borderMode,
                                            scalarOf(borderValue, "borderValue"), paramsOr(params));
            },
            "srcShape"_a, "dtype"_a, "map1"_a, "map2"_a.none(), "interpolation"_a,
            "borderMode"_a = static_cast<int>(cv::BORDER_CONSTANT), "borderValue"_a = 0,
            "params"_a = nb::none(), "remap's plan (the map is uploaded once).")
        .def_static("splatPerspective", &homographyPlan<&ewa::WarpPlan::splatPerspective>,
                    "srcShape"_a, "dtype"_a, "M"_a, "dsize"_a = nb::none(), "flags"_a = 0,
                    "borderMode"_a = static_cast<int>(cv::BORDER_CONSTANT), "borderValue"_a = 0,
                    "params"_a = nb::none(), "splatPerspective's plan.")
        .def_static(
            "splat",
            [](nb::handle srcShape, nb::handle dtype, nb::handle map_x, nb::handle map_y,
               std::optional<std::pair<int, int>> dsize, nb::handle borderValue,
               std::optional<ewa::Params> params) {
                auto [size, type] = shapeAndType(srcShape, dtype);
                return ewa::WarpPlan::splat(size, type, matFromArray(map_x, "map_x", Depths::Map),
                                            matFromArray(map_y, "map_y", Depths::Map),
                                            sizeOf(dsize), scalarOf(borderValue, "borderValue"),
                                            paramsOr(params));
            },
            "srcShape"_a, "dtype"_a, "map_x"_a, "map_y"_a, "dsize"_a = nb::none(),
            "borderValue"_a = 0, "params"_a = nb::none(), "splat's plan.")
        .def("apply", &apply, "src"_a, "dst"_a.none() = nb::none(),
             "coverage"_a.none() = nb::none(),
             "Warps src (the plan's shape and dtype) and returns dst; splat plans return "
             "(dst, coverage). dst= and coverage= write into given arrays.")
        .def_prop_ro(
            "memoryBytes", [](const ewa::WarpPlan& p) { return p.memoryBytes(); },
            "Bytes the plan holds on the device between calls.")
        .def_prop_ro(
            "dsize",
            [](const ewa::WarpPlan& p) {
                return std::make_pair(p.dstSize().width, p.dstSize().height);
            },
            "The destination's (width, height).")
        .def_prop_ro(
            "isSplat", [](const ewa::WarpPlan& p) { return p.isSplat(); },
            "Whether apply() splats (and returns the coverage too).");
}

}  // namespace ewa_python
