// ewa-warp --demo: the built-in ground-plane scene, rendered by ewa and by OpenCV.
#pragma once

#include <string>

#include "options.hpp"

namespace ewa_cli {

// Writes DIR/demo_ewa.png, DIR/demo_bilinear.png and DIR/demo_side_by_side.png, and the
// worked examples' inputs DIR/demo_checkerboard.png and DIR/demo_page_photo.png; prints
// what it wrote and the time each renderer took. Returns the exit status.
int runDemo(const Options& options);

}  // namespace ewa_cli
