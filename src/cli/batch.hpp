// ewa-warp INPUT... --out-dir DIR: one warp for many files, in one process.
#pragma once

#include "options.hpp"

namespace ewa_cli {

// Warps every o.inputs file into o.out_dir through one plan per source size and type (one
// OpenCL context, kernels built once), reading the next file and writing the last while the
// current one warps. A file that fails (unreadable, undecodable, unwritable, refused by the
// warp) is reported on its own line and the others go on; each output is written all or
// nothing. Returns 0 when every file was written, else 2.
int runBatch(const Options& o);

}  // namespace ewa_cli
