// ewa.Params and its enums, and the module's constants (cv2's values).
#pragma once

#include <nanobind/nanobind.h>

namespace ewa_python {

void bindParams(nanobind::module_& m);
// BORDER_*, WARP_INVERSE_MAP, INTER_*, RANSAC and the other estimators, with cv2's values.
void bindConstants(nanobind::module_& m);

}  // namespace ewa_python
