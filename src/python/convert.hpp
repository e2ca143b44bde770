// Argument conversions every call of the module shares: cv2's scalars and sizes, the default
// Params, and the destination a call writes (a given array or a new one).
#pragma once

#include <nanobind/nanobind.h>

#include <ewa/params.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <utility>

// The stubs' spelling of the arguments every warp shares (nb::sig strings).
#define COMMON_SIG                        \
    "borderMode: int = BORDER_CONSTANT, " \
    "borderValue: float | collections.abc.Sequence[float] = 0, params: Params | None = None"

namespace ewa_python {

namespace nb = nanobind;

// cv2's Scalar conversion: a number v is (v, 0, 0, 0), a sequence of up to 4 numbers fills
// the first entries; anything else throws cv::Exception naming `name`.
cv::Scalar scalarOf(nb::handle value, const char* name);

// dsize as cv2 takes it: (width, height); None is (0, 0), the source's size.
cv::Size sizeOf(const std::optional<std::pair<int, int>>& dsize);

// dsize, or src_size when dsize is empty.
cv::Size outputSize(cv::Size dsize, cv::Size src_size);

const ewa::Params& paramsOr(const std::optional<ewa::Params>& params);

// The destination a call writes: into the given array (returned as it is), or a new Mat
// returned as a new array.
struct Destination {
    nb::object given;
    cv::Mat mat;

    // dst None: a new one; else dst must be a writable array of size and type.
    Destination(nb::handle dst, const char* name, cv::Size size, int type);
    nb::object result();
};

}  // namespace ewa_python
