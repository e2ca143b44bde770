// Each public call's checks and plan, and the execution of a plan on cv::Mat or cv::UMat:
// shared by the one-shot functions (gather.cpp, splat.cpp) and ewa::WarpPlan, so a plan
// built once decides exactly what the one-shot call decides.
#pragma once

#include <opencv2/core.hpp>

#include "ewa/params.hpp"
#include "ewa/source.hpp"
#include "gather/gather_plan.hpp"
#include "splat/splat_plan.hpp"

namespace ewa {
namespace detail {

struct GatherDeviceData;
struct SplatDeviceGeometry;

Target targetOf(const Params& params);

// warpPerspective's and remap's checks (all but the source's pixels) and plans.
GatherPlan perspectiveGatherCall(cv::Size src_size, int src_type, cv::InputArray M, cv::Size dsize,
                                 int flags, int borderMode, const cv::Scalar& borderValue,
                                 const Params& params, Target target, bool count_texels = false);
GatherPlan remapGatherCall(cv::Size src_size, int src_type, cv::InputArray map1,
                           cv::InputArray map2, int interpolation, int borderMode,
                           const cv::Scalar& borderValue, const Params& params, Target target);

// splatPerspective's and splat's.
SplatPlan perspectiveSplatCall(cv::Size src_size, int src_type, cv::InputArray M, cv::Size dsize,
                               int flags, int borderMode, const cv::Scalar& borderValue,
                               const Params& params);
SplatPlan mapSplatCall(cv::Size src_size, int src_type, cv::InputArray map_x, cv::InputArray map_y,
                       cv::Size dsize, const cv::Scalar& borderValue, const Params& params);

// Runs a gather plan on a checked cv::Mat source: dst created as the plan says, then the
// reference or the launcher (with a prepared Source's device data, or a WarpPlan's).
void runGather(const GatherPlan& plan, const cv::Mat& src, cv::OutputArray dst, cv::Mat* counts,
               Source::Impl* prepared = nullptr, const GatherDeviceData* kept = nullptr);
// The UMat path (useUMatPath): src and dst on OpenCV's context, no host copy.
bool useUMatPath(cv::InputArray src, cv::OutputArray dst, const Params& params);
void runGatherUMat(const GatherPlan& plan, cv::InputArray src, cv::OutputArray dst);

// Runs a splat plan on a checked cv::Mat source (with a WarpPlan's device geometry, or none).
void runSplat(const SplatPlan& plan, const cv::Mat& src, cv::OutputArray dst,
              cv::OutputArray coverage, const SplatDeviceGeometry* kept = nullptr);

}  // namespace detail
}  // namespace ewa
