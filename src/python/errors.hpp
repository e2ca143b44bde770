// The Python exceptions of the module: cv::Exception from the library becomes ewa.error or one
// of its subclasses (defined in ewa/__init__.py, which hands them to the module), carrying the
// library's message and OpenCV's error code.
#pragma once

#include <nanobind/nanobind.h>

namespace ewa_python {

// Adds _set_error_classes(error, ArgumentError, FormatError, DeviceError) to m and translates
// cv::Exception into those classes (RuntimeError until they are set).
void bindErrors(nanobind::module_& m);

}  // namespace ewa_python
