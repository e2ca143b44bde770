// Backward EWA gathering: warpPerspective and remap with OpenCV's conventions.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "ewa/params.hpp"

namespace ewa {

// Largest destination accepted: each side at most kMaxSide (32767) pixels and at most
// kMaxPixels in all. Larger requests are refused with cv::Error::StsBadSize instead of being
// allocated.
constexpr int kMaxSide = 32767;
constexpr long long kMaxPixels = 1LL << 28;

// Warps src by the homography M (3x3, CV_32F or CV_64F) into dst of size dsize (empty: src's
// size), as cv::warpPerspective does, with an EWA Gaussian filter instead of point
// interpolation. M maps source to destination unless flags holds cv::WARP_INVERSE_MAP (then
// M maps destination to source); other flag bits are ignored. Pixels beyond the horizon get
// borderValue (TRANSPARENT: stay as they were); the side warped is the one on which dst sees
// the source image (a road seen from above shows the road, whatever the camera's image holds
// beyond its horizon), the side of the source's centre where dst sees none of it.
void warpPerspective(cv::InputArray src, cv::OutputArray dst, cv::InputArray M,
                     cv::Size dsize = cv::Size(), int flags = 0,
                     int borderMode = cv::BORDER_CONSTANT,
                     const cv::Scalar& borderValue = cv::Scalar(), const Params& params = {});

// Gathers dst(x, y) around the source position (map1(x, y), map2(x, y)), as cv::remap does,
// with cv::remap's arguments in cv::remap's order: map1 CV_32FC2 with an empty map2, or map1
// and map2 both CV_32FC1. The ellipse comes from central differences of the map. NaN or
// far-out map entries get borderValue.
// interpolation: cv::INTER_LINEAR, cv::INTER_CUBIC or cv::INTER_AREA, all meaning "filter
// with Params::filter" (EWA reconstructs and antialiases in one filter: there is no separate
// interpolation step to choose); INTER_NEAREST, INTER_LANCZOS4 and the rest are refused
// (StsBadFlag) rather than silently filtered otherwise.
void remap(cv::InputArray src, cv::OutputArray dst, cv::InputArray map1, cv::InputArray map2,
           int interpolation, int borderMode = cv::BORDER_CONSTANT,
           const cv::Scalar& borderValue = cv::Scalar(), const Params& params = {});

}  // namespace ewa
