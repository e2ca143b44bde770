// ewa-warp IN.mp4 OUT.mp4: every frame of a video through one plan.
#pragma once

#include "options.hpp"

namespace ewa_cli {

// Decodes o.input, warps each frame through one plan (the first frame's size and type),
// encodes into o.output (frame rate kept, size from --size/--fit or the input's), decoding,
// warping and encoding overlapped on three threads. Written all or nothing: to a temporary
// file renamed at the end. Returns 0; throws UsageError or cv::Exception.
int runVideo(const Options& o);

}  // namespace ewa_cli
