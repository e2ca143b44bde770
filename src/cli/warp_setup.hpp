// What every run of ewa-warp derives from its options before its first image, shared by the
// one-file run, the batch (--out-dir) and the video run: the homography, the output size,
// the parameters for a source type, the plan; and its one-line error messages.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "ewa/ewa.hpp"
#include "options.hpp"

namespace ewa_cli {

// The warp's homography: --matrix, or fitted from the point pairs (reported unless --quiet).
cv::Matx33d runHomography(const Options& o);

// --fit: the output size that holds the warped source, and M shifted into view. Throws
// UsageError when the warped source is unbounded or too large.
cv::Size fitOutput(cv::Matx33d& M, cv::Size src_size);

// The output size for a source of src_size (--size, --fit or the source's), M shifted by --fit.
cv::Size outputSize(const Options& o, cv::Matx33d& M, cv::Size src_size);

// o.params for a source of this type: images with alpha premultiplied in backward mode
// unless --alpha says otherwise.
ewa::Params imageParams(const Options& o, int src_type);

// The plan of the run's warp (gather or splat by --mode) for sources of this size and type.
ewa::WarpPlan makePlan(const Options& o, const cv::Matx33d& M, cv::Size src_size, int src_type);

// An error as the tool prints it: one line, without the library's "ewa: " prefix.
std::string oneLine(const std::exception& e);

}  // namespace ewa_cli
