// The Python exceptions of the module: cv::Exception from the library becomes ewa.error or one
// of its subclasses, carrying the library's message and OpenCV's error code.
#pragma once

#include <nanobind/nanobind.h>

namespace ewa_python {

// Creates ewa.error, ArgumentError (also a ValueError), FormatError (also a TypeError) and
// DeviceError (also a RuntimeError) in m, and translates cv::Exception into them.
void bindErrors(nanobind::module_& m);

}  // namespace ewa_python
