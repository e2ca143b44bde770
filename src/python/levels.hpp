// ewa.pyramidLevel, ewa.warpPerspectiveFromLevel and their helpers (include/ewa/levels.hpp).
#pragma once

#include <nanobind/nanobind.h>

namespace ewa_python {

void bindLevels(nanobind::module_& m);

}  // namespace ewa_python
