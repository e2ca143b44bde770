// ewa.WarpPlan.
#pragma once

#include <nanobind/nanobind.h>

namespace ewa_python {

void bindPlan(nanobind::module_& m);

}  // namespace ewa_python
