// OpenCL C sources of kernels/, embedded at build time (cmake/EmbedKernel.cmake).
#pragma once

extern const char* const ewa_kernel_gather;
extern const char* const ewa_kernel_pyramid;
extern const char* const ewa_kernel_splat;

#include "../../kernels/ewa_shared.h"

static_assert(sizeof(ewa_gather_args) ==
                  (9 + 9 + 4 + 9 + 11 + 5 * EWA_MAX_LEVELS + 2 + EWA_UNIFORM_FIELDS) * 4,
              "ewa_gather_args must have no padding: the kernels read it as laid out here");
static_assert(sizeof(ewa_pyr_args) == (4 + 10) * 4, "ewa_pyr_args must have no padding");
static_assert(sizeof(ewa_splat_args) == (9 + 4 + 7 + 14) * 4,
              "ewa_splat_args must have no padding");
