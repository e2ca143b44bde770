// Procedural test scenes shared by the demo, the tests and the benchmarks.
#pragma once

#include <opencv2/core.hpp>

namespace ewa_scenes {

// A checkerboard of `square`-texel squares in two colours (BGR), size x size, CV_8UC3.
// Tiles seamlessly under BORDER_WRAP when size is a multiple of 2 * square.
cv::Mat checkerboard(int size, int square, cv::Scalar a = cv::Scalar(40, 40, 40),
                     cv::Scalar b = cv::Scalar(230, 230, 230));

// Destination -> source homography (use with cv::WARP_INVERSE_MAP) of an infinite ground
// plane seen by a pinhole camera at height 1: the horizon is the row horizon_y of a
// dsize image, the focal length is focal pixels, and one world unit spans texels_per_unit
// texels. Rows below the horizon see the plane; rows above see nothing.
cv::Matx33d groundPlane(cv::Size dsize, double horizon_y, double focal, double texels_per_unit);

// A page of text-like glyph rows, CV_8UC1, black on white.
cv::Mat textPage(cv::Size size);

// A smooth "photograph": sums of oriented sinusoids and blobs with fine detail, CV_8UC3.
cv::Mat photo(cv::Size size);

}  // namespace ewa_scenes
