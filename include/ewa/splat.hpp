// Forward EWA splatting: each source sample throws a Gaussian footprint onto the destination
// (DESIGN.md 4), the footprints are summed and normalised. Deterministic: the same call gives
// the same bits every time (no atomics: each band of destination rows sums its samples in
// sample order on its own).
#pragma once

#include <opencv2/core.hpp>

#include "ewa/params.hpp"

namespace ewa {

// Most vector steps (a footprint's row of up to 8 destination pixels) one call may sum, over
// all its footprints: about 10 s on two cores at the limit. Calls past it are refused with
// cv::Error::StsOutOfRange after the footprints are set up, before any is summed.
constexpr long long kMaxSplatSteps = 1LL << 30;
// Most source samples (ring included) one call may splat: 52 bytes each on the device.
constexpr long long kMaxSplatSamples = 1LL << 26;

// Forward warp of src by the homography M (3x3, CV_32F or CV_64F; with cv::WARP_INVERSE_MAP
// in flags M maps destination to source), into dst of size dsize (empty: src's size), with
// the conventions of ewa::warpPerspective. Each sample u_k splats
// rho_k(x) = |det J_k| g_{V_k}(x - m(u_k)), V_k = J_k R J_k^T + H, cut at Params::cutoff;
// dst = sum rho_k f_k / sum rho_k. Samples behind the camera are skipped.
// borderMode extends the source by a ring of samples as wide as the footprints reach
// (at most 64 texels), which count in the normalisation but not in the coverage:
//   CONSTANT      the ring holds borderValue: the silhouette fades into it, as the gather's
//                 does; pixels whose total weight is below Params::min_coverage get it;
//   REPLICATE, REFLECT, REFLECT_101, WRAP
//                 the ring holds the extended image, so edge pixels get full support;
//                 pixels whose coverage is below min_coverage get borderValue;
//   TRANSPARENT   no ring; pixels whose coverage is below min_coverage stay as they were.
// coverage, when given, receives the sum of the source's own footprint weights per pixel
// (CV_32FC1, dsize): ~1 inside the warped image, ~0.5 on its edge, 0 outside; an alpha for
// compositing with antialiased edges.
void splatPerspective(cv::InputArray src, cv::OutputArray dst, cv::InputArray M,
                      cv::Size dsize = cv::Size(), int flags = 0,
                      int borderMode = cv::BORDER_CONSTANT,
                      const cv::Scalar& borderValue = cv::Scalar(), const Params& params = {},
                      cv::OutputArray coverage = cv::noArray());

// Forward warp where map_x, map_y (CV_32FC1, src's size) give each source pixel's position in
// dst (size dsize; empty: src's size): optical-flow forward warping, swath-to-grid
// resampling. J_k comes from central differences of the maps (one-sided next to an edge or a
// missing neighbour). NaN (or beyond 2^24) positions mean "no sample" and are skipped; maps
// with no valid position at all are refused. Pixels whose coverage is below
// Params::min_coverage get borderValue. coverage as for splatPerspective.
void splat(cv::InputArray src, cv::OutputArray dst, cv::InputArray map_x, cv::InputArray map_y,
           cv::Size dsize = cv::Size(), const cv::Scalar& borderValue = cv::Scalar(),
           const Params& params = {}, cv::OutputArray coverage = cv::noArray());

}  // namespace ewa
