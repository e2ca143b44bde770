// ewa: an image too large for one call, warped in pieces (ewa.dask's way): the coarse levels of
// its pyramid built from windows of it, and warps that read a level instead of the image.
//
// Near a horizon a pixel's filter reaches far across the image, but only through its
// pyramid's coarse levels. pyramidLevel gives a level of an image, or of a window of a
// larger one; warpPerspectiveFromLevel warps from that level alone, so a tile of output
// that holds a horizon needs the image's coarse level (4^L times smaller), not the image.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "ewa/params.hpp"

namespace ewa {

// The stored size of level `level` (>= 0) of the pyramid ewa's gather builds for an image of
// image_size under borderMode: the image's size halved `level` times, rounding up, plus
// pyramidLevelMargin texels on each side.
cv::Size pyramidLevelSize(cv::Size image_size, int level, int borderMode);
// The texels a stored level keeps beyond each side of the image: 2 for levels >= 1 under
// BORDER_CONSTANT (the texels the image's edge still reaches), else 0.
int pyramidLevelMargin(int level, int borderMode);

// Level `level` (0 to the pyramid's last) of the pyramid that warpPerspective builds for
// `image` (validated like its src) with borderMode, borderValue and params (Params::pyramid
// on; its colour options decide the working space), as stored: pyramidLevelSize(image.size(),
// level, borderMode), CV_32FC(channels), in the working colour space (linear light with
// Params::linear, colour weighted by alpha with Params::premultiply). Its texel i (stored at
// i + margin) sits at image position i * 2^level.
// A window of a larger image whose origin is a multiple of 2^level gives that image's level
// bit for bit, but for the texels within pyramidLevelHalo of a window edge that is not the
// image's edge (and, under BORDER_WRAP and the REFLECT modes, of any edge not spanning the
// image's whole width or height).
cv::Mat pyramidLevel(cv::InputArray image, int level, int borderMode = cv::BORDER_CONSTANT,
                     const cv::Scalar& borderValue = cv::Scalar(), const Params& params = {});
// Levels first to last of that pyramid (0 <= first <= last), as pyramidLevel gives each, from
// one build of it.
std::vector<cv::Mat> pyramidLevels(cv::InputArray image, int first, int last,
                                   int borderMode = cv::BORDER_CONSTANT,
                                   const cv::Scalar& borderValue = cv::Scalar(),
                                   const Params& params = {});
// Level texels next to a window's cut edge that differ from the whole image's level.
constexpr int pyramidLevelHalo = 4;

// warpPerspective of an image of image_size and image_type, given only level `level` (>= 1)
// of its pyramid as pyramidLevel stores it (for the whole image); the coarser levels are
// built from it. Every pixel of dst whose filter uses `level` or coarser ones gets what
// warpPerspective of the whole image into a dst of that size gives it, bit for bit; a pixel
// that needs a finer level keeps dst's value. dst must be allocated (its size is dsize, its
// type image_type); M, flags, borderMode, borderValue and params as for warpPerspective
// (Params::pyramid on, the OpenCL backend).
void warpPerspectiveFromLevel(cv::InputArray level_image, int level, cv::Size image_size,
                              int image_type, cv::InputOutputArray dst, cv::InputArray M,
                              int flags = 0, int borderMode = cv::BORDER_CONSTANT,
                              const cv::Scalar& borderValue = cv::Scalar(),
                              const Params& params = {});

}  // namespace ewa
