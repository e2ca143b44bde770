// The binding of include/ewa/levels.hpp: an image warped in pieces (what ewa.dask does).
#include "levels.hpp"

#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>

#include <ewa/ewa.hpp>
#include <optional>
#include <vector>

#include "arrays.hpp"
#include "convert.hpp"
#include "params.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace ewa_python {

namespace {

cv::Size sizeFrom(std::pair<int, int> size) { return cv::Size(size.first, size.second); }

nb::object pyramidLevel(nb::handle image_, int level, int borderMode, nb::handle borderValue,
                        std::optional<ewa::Params> params) {
    cv::Mat image = matFromArray(image_, "image", Depths::Image);
    cv::Scalar value = scalarOf(borderValue, "borderValue");
    cv::Mat out;
    {
        nb::gil_scoped_release release;
        out = ewa::pyramidLevel(image, level, borderMode, value, paramsOr(params));
    }
    return arrayFromMat(out);
}

nb::list pyramidLevels(nb::handle image_, int first, int last, int borderMode,
                       nb::handle borderValue, std::optional<ewa::Params> params) {
    cv::Mat image = matFromArray(image_, "image", Depths::Image);
    cv::Scalar value = scalarOf(borderValue, "borderValue");
    std::vector<cv::Mat> levels;
    {
        nb::gil_scoped_release release;
        levels = ewa::pyramidLevels(image, first, last, borderMode, value, paramsOr(params));
    }
    nb::list out;
    for (cv::Mat& m : levels) out.append(arrayFromMat(m));
    return out;
}

nb::object warpPerspectiveFromLevel(nb::handle level_, int level, std::pair<int, int> imageSize,
                                    nb::handle dst_, nb::handle M_, int flags, int borderMode,
                                    nb::handle borderValue, std::optional<ewa::Params> params) {
    cv::Mat level_image = matFromArray(level_, "level_image", Depths::Image);
    cv::Mat M = matFromArray(M_, "M", Depths::Matrix);
    cv::Scalar value = scalarOf(borderValue, "borderValue");
    // dst gives the image's type and the output's size, and keeps what the call leaves.
    const cv::Mat seen = matFromArray(dst_, "dst", Depths::Image);
    cv::Mat dst = matIntoArray(dst_, "dst", seen.size(), seen.type());
    {
        nb::gil_scoped_release release;
        ewa::warpPerspectiveFromLevel(level_image, level, sizeFrom(imageSize), dst.type(), dst, M,
                                      flags, borderMode, value, paramsOr(params));
    }
    return nb::borrow(dst_);
}

}  // namespace

void bindLevels(nb::module_& m) {
    m.attr("pyramidLevelHalo") = ewa::pyramidLevelHalo;
    m.def(
        "pyramidLevelSize",
        [](std::pair<int, int> imageSize, int level, int borderMode) {
            cv::Size s = ewa::pyramidLevelSize(sizeFrom(imageSize), level, borderMode);
            return std::make_pair(s.width, s.height);
        },
        "imageSize"_a, "level"_a, "borderMode"_a = static_cast<int>(cv::BORDER_CONSTANT),
        "The stored size (width, height) of level `level` of the pyramid of an image of "
        "imageSize = (width, height): halved `level` times, rounding up, plus "
        "pyramidLevelMargin(level, borderMode) texels on each side.");
    m.def("pyramidLevelMargin", &ewa::pyramidLevelMargin, "level"_a,
          "borderMode"_a = static_cast<int>(cv::BORDER_CONSTANT),
          "Texels a stored level keeps beyond each side of the image: 2 for levels >= 1 "
          "under BORDER_CONSTANT, else 0.");
    m.def("pyramidLevel", &pyramidLevel,
          nb::sig("def pyramidLevel(image: numpy.typing.ArrayLike, level: int, " COMMON_SIG
                  ") -> numpy.ndarray"),
          "image"_a, "level"_a, "borderMode"_a = static_cast<int>(cv::BORDER_CONSTANT),
          "borderValue"_a = 0, "params"_a = nb::none(),
          "Level `level` of the pyramid warpPerspective builds for image, as stored "
          "(float32, HxW or HxWxC, pyramidLevelSize; texel i at image position i * 2^level, "
          "stored at i + pyramidLevelMargin). A window of a larger image whose origin is a "
          "multiple of 2^level gives that image's level, bit for bit, but within "
          "pyramidLevelHalo texels of a window edge that is not the image's.");
    m.def("pyramidLevels", &pyramidLevels,
          nb::sig(
              "def pyramidLevels(image: numpy.typing.ArrayLike, first: int, last: int, " COMMON_SIG
              ") -> list[numpy.ndarray]"),
          "image"_a, "first"_a, "last"_a, "borderMode"_a = static_cast<int>(cv::BORDER_CONSTANT),
          "borderValue"_a = 0, "params"_a = nb::none(),
          "Levels first to last of that pyramid, as pyramidLevel gives each, from one build.");
    m.def("warpPerspectiveFromLevel", &warpPerspectiveFromLevel,
          nb::sig("def warpPerspectiveFromLevel(level_image: numpy.typing.ArrayLike, level: int, "
                  "imageSize: tuple[int, int], dst: numpy.ndarray, M: numpy.typing.ArrayLike, "
                  "flags: int = 0, " COMMON_SIG ") -> numpy.ndarray"),
          "level_image"_a, "level"_a, "imageSize"_a, "dst"_a, "M"_a, "flags"_a = 0,
          "borderMode"_a = static_cast<int>(cv::BORDER_CONSTANT), "borderValue"_a = 0,
          "params"_a = nb::none(),
          "warpPerspective of an image of imageSize = (width, height) and dst's dtype and "
          "channels, given only its pyramid's level `level` (>= 1) as pyramidLevel stores it. "
          "Writes into dst (its shape gives dsize) every pixel whose filter uses that level "
          "or coarser ones, bit for bit as warpPerspective of the whole image; the pixels "
          "that need a finer level keep dst's values. Returns dst.");
}

}  // namespace ewa_python
