// ewa::WarpPlan: one warp, validated and prepared once, applied to many images of one size
// and type (the frames of a fixed camera, the pages of a scanner, a batch of files).
#pragma once

#include <cstddef>
#include <memory>
#include <opencv2/core.hpp>

#include "ewa/params.hpp"

namespace ewa {

// A plan is built from the source's size and type and the arguments of the call it stands
// for (warpPerspective, remap, splatPerspective or splat, in their order), and checks them
// all then, so apply() only checks the image. What depends on the warp alone is decided and
// prepared once:
//   every plan  the arguments' checks, the filter's constants and weight table, the level
//               count, the exact filter's cost bound, the kernels' programs (built at the
//               first apply of a plan of that kind);
//   remap       the map, packed and uploaded to the device once;
//   splat       every footprint and its box of pixels on the device: apply() only
//               uploads the image, accumulates and downloads.
//   a homography's gather (the Gaussian on the pyramid, any border but TRANSPARENT, not an
//               affine warp): the per-pixel set-up's outcome, as the record of the filter
//               calls it makes, written by the plan's second and third applies and replayed
//               by every later one (docs/design.md, section 6). The first apply runs as the
//               one-shot call, so a plan applied once costs nothing more.
//
// apply() gives the bits the one-shot call gives on the same arguments. It may run from
// several threads at once (each call has its own buffers; the plan's are read-only, but for
// the record, which one apply at a time makes while the others run as before). A plan is
// cheap to copy (copies share their device data and their record).
//
// Memory: memoryBytes() is what the plan holds on the device between calls, the gather's
// record once made (36 MB for a 1280x720 ground plane; none is made where it would take more
// than a quarter of the device memory a call may use). A splat plan keeps its footprints
// whole (44 bytes a source sample) and, as the one-shot splat does, works through the
// destination in bands of rows that fit; one whose footprints would not fit
// Params::device_memory_budget (or the device) is refused with cv::Error::StsNoMem.
class WarpPlan {
  public:
    // warpPerspective's plan.
    static WarpPlan perspective(cv::Size src_size, int src_type, cv::InputArray M,
                                cv::Size dsize = cv::Size(), int flags = 0,
                                int borderMode = cv::BORDER_CONSTANT,
                                const cv::Scalar& borderValue = cv::Scalar(),
                                const Params& params = {});
    // remap's plan: the destination has the maps' size.
    static WarpPlan remap(cv::Size src_size, int src_type, cv::InputArray map1, cv::InputArray map2,
                          int interpolation, int borderMode = cv::BORDER_CONSTANT,
                          const cv::Scalar& borderValue = cv::Scalar(), const Params& params = {});
    // splatPerspective's plan.
    static WarpPlan splatPerspective(cv::Size src_size, int src_type, cv::InputArray M,
                                     cv::Size dsize = cv::Size(), int flags = 0,
                                     int borderMode = cv::BORDER_CONSTANT,
                                     const cv::Scalar& borderValue = cv::Scalar(),
                                     const Params& params = {});
    // splat's plan (map_x, map_y of src_size).
    static WarpPlan splat(cv::Size src_size, int src_type, cv::InputArray map_x,
                          cv::InputArray map_y, cv::Size dsize = cv::Size(),
                          const cv::Scalar& borderValue = cv::Scalar(), const Params& params = {});

    // Warps src, which must have the plan's size and type (cv::Mat, or cv::UMat for gather
    // plans with OpenCV's OpenCL on, as the one-shot calls take them), into dst; splat plans
    // also give the coverage. Throws cv::Exception (StsBadArg) for a src of another size or
    // type.
    void apply(cv::InputArray src, cv::OutputArray dst,
               cv::OutputArray coverage = cv::noArray()) const;

    cv::Size srcSize() const;
    int srcType() const;
    cv::Size dstSize() const;
    bool isSplat() const;
    // Bytes the plan holds on the device between calls (maps, footprints, pairs, tables, the
    // gather's record once its third apply has made it).
    std::size_t memoryBytes() const;

    struct Impl;

  private:
    explicit WarpPlan(std::shared_ptr<const Impl> impl);
    std::shared_ptr<const Impl> impl_;
};

}  // namespace ewa
