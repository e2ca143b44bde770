// Argument checks and conversions shared by the public entry points: each failure names the
// argument and the problem, as a cv::Exception with OpenCV's error code for it. Everything
// here runs before a call is planned.
#pragma once

#include <opencv2/core.hpp>

#include "ewa/params.hpp"

namespace ewa {
namespace detail {

// Checks src and params; throws cv::Exception naming the problem.
void checkSource(const cv::Mat& src);
// A CV_32F image (name it in the message) finite and within +-1e30, or StsBadArg naming the
// pixel and its value.
void checkFloatValues(const cv::Mat& image, const char* name);
void checkSourceShape(cv::Size size, int type, int dims);
// An image's sides (named `name`): positive and within the kernels' coordinate limit.
void checkImageSides(cv::Size size, const char* name);
void checkParams(const Params& p);
// The gather's colour options against the source type: premultiplied alpha needs 4 channels,
// linear light an 8- or 16-bit source.
void checkColourParams(const Params& p, int type);
// What the splat does not support: the table filters, premultiplied alpha, linear light.
void checkSplatParams(const Params& p);
void checkBorder(int borderMode, const cv::Scalar& borderValue);
void checkDstSize(cv::Size dsize);
// cv::remap's interpolation argument: INTER_LINEAR, INTER_AREA or INTER_CUBIC (ewa filters
// with Params::filter whatever the value; the public header says why); throws StsBadFlag for any
// other.
void checkRemapInterpolation(int interpolation);

// dsize, or src's size when empty; checked.
cv::Size destinationSize(cv::Size dsize, cv::Size src_size);

// N from M (source -> destination, or destination -> source with WARP_INVERSE_MAP),
// validated (3x3, float, finite, not singular) and normalised for the kernels: p2 =
// (N (x, y, 1))_2 > 0 on the visible side of the horizon, where a destination of dst_size
// sees the source image (validate.cpp, visibleSign).
cv::Matx33d inverseHomography(cv::InputArray M, int flags, cv::Size src_size, cv::Size dst_size);

// M (or, with WARP_INVERSE_MAP, M's inverse) validated as for the gather and normalised so
// that w = (M (u, v, 1))_2 > 0 on the visible side (the same side as inverseHomography's).
cv::Matx33d forwardHomography(cv::InputArray M, int flags, cv::Size src_size, cv::Size dst_size);

// One CV_32FC2 map from remap's (map1, map2) pair; validated against each other.
cv::Mat packMap(cv::InputArray map1, cv::InputArray map2);

// Two CV_32FC1 maps of one size (checked by the caller) interleaved as CV_32FC2, a large one
// in the scratch pool's memory (runtime/scratch.hpp): packMap's pair and the splat's map.
cv::Mat interleavedMaps(const cv::Mat& map_x, const cv::Mat& map_y);

// dst.create(size, type); under TRANSPARENT a dst this allocates (it was empty or of another
// size or type) is filled with border_value, so no pixel holds uninitialised memory.
void createDestination(cv::OutputArray dst, cv::Size size, int type, int border,
                       const cv::Scalar& border_value);

// src, or a copy of it when it shares memory with dst (in place calls, and headers over
// overlapping memory, read the source from the copy).
cv::Mat sourceCopyIfAliased(const cv::Mat& src, cv::OutputArray dst);

}  // namespace detail
}  // namespace ewa
