// ewa: image warping without aliasing, by Gaussian EWA (Elliptical Weighted Average)
// filtering on OpenCL.
//
// What it does: warps an image by a homography (warpPerspective) or a general inverse map
// (remap) and filters every output pixel with a Gaussian whose ellipse follows the local
// Jacobian of the warp (Greene & Heckbert 1986, Heckbert 1989). Minified regions are
// antialiased (no moire at the horizon), magnified regions are smoothly reconstructed.
// A Gaussian source pyramid bounds the cost per pixel at any minification.
// Forward warps (splatPerspective, splat) throw one Gaussian footprint per source sample
// (Zwicker et al.'s EWA splatting), summed by bands of destination rows on the device in a
// fixed order (the same bits every run), with a coverage output.
// Filters: the Gaussian (default), ImageMagick's Robidoux and Lanczos; premultiplied alpha and
// linear light (sRGB decoded) as working colour spaces.
// What it does not do: colour management beyond sRGB; 2-channel or 64-bit images.
//
// Example:
//     #include <ewa/ewa.hpp>
//     cv::Mat src = cv::imread("in.png", cv::IMREAD_UNCHANGED), dst;
//     cv::Matx33d M = cv::getPerspectiveTransform(from_pts, to_pts);
//     ewa::Params params;                       // Gaussian, pyramid on
//     ewa::warpPerspective(src, dst, M, cv::Size(1280, 720), 0, cv::BORDER_CONSTANT,
//                          cv::Scalar(), params);
//     cv::imwrite("out.png", dst);
//
// cv::remap's replacement: ewa::remap(src, dst, map1, map2, cv::INTER_LINEAR, borderMode, ...),
// cv::remap's arguments in cv::remap's order.
// Warping one image many times: ewa::Source keeps its device copy and pyramid between calls.
// Many images by one warp: ewa::WarpPlan checks and prepares the warp once, then apply()s it.
// Homographies from point pairs: ewa::fitHomography (validated; OpenCV's estimators).
//
// Coordinates: OpenCV's. Pixel (i, j) has its centre at (x = i, y = j), so ewa and
// cv::warpPerspective put the same content at the same place for the same M.
//
// Errors: every bad argument throws cv::Exception (StsBadArg, StsBadSize,
// StsUnsupportedFormat, StsOutOfRange, StsBadFlag) naming the problem; OpenCL failures
// throw cv::Exception(OpenCLApiCallError) naming the call and the error (and, for kernel
// builds, the build log); a machine with no OpenCL platform gets OpenCLInitError saying how
// to install PoCL. No NaN or Inf ever reaches dst: float sources must be finite and within
// +-1e30 (cv::Mat and ewa::Source; a UMat is not scanned, which would cost its zero copy).
//
// Threads: calls may run from several threads at once; they share one context and its
// in-order queue, each call with its own kernel objects and buffers.
#pragma once

#include "ewa/context.hpp"
#include "ewa/gather.hpp"
#include "ewa/homography.hpp"
#include "ewa/levels.hpp"
#include "ewa/params.hpp"
#include "ewa/plan.hpp"
#include "ewa/source.hpp"
#include "ewa/splat.hpp"

namespace ewa {
// Library version, as the CLI's --version prints it.
constexpr const char* kVersion = "0.1.0";
}  // namespace ewa
