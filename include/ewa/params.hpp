// ewa::Params: the filter's settings, each with its default and its trade-off.
#pragma once

#include <cstddef>

namespace ewa {

// Which implementation runs a call.
enum class Backend {
    OpenCL,     // the OpenCL kernels (default)
    Reference,  // the plain C++ double-precision reference: slow, for debugging and tests
};

// The gather's filter (Params::filter). The Gaussian is the EWA filter of Greene & Heckbert
// with V = K H K^T + R; the others are ImageMagick's cylindrical filters on the same
// elliptical footprint, whose ellipse is K with each singular value clamped up to 1 (one
// destination pixel, at least one source texel), so they stay interpolating when magnifying.
enum class Filter {
    Gaussian,  // default: smooth, no ringing; the splat's only filter
    Robidoux,  // Keys cubic B = 0.37821575509399867, C = 0.31089212245300067 (ImageMagick's
               // default EWA filter): sharper, with a small negative lobe; support 2
    Lanczos,   // Jinc-windowed Jinc, 3 lobes (ImageMagick's EWA Lanczos): sharpest, more
               // ringing; support 3.2383
};

// How 4-channel images treat their alpha (Params::alpha).
enum class Alpha {
    Independent,    // every channel filtered alone, as OpenCV does (library default)
    Premultiplied,  // colour weighted by alpha, so transparent pixels lend no colour (no dark
                    // fringe at transparent edges); the tool's default for images with alpha
};

struct Params {
    // Reconstruction kernel R = sigma_r^2 I in source texels. Keeps magnified output smooth;
    // larger blurs, smaller shows the texel grid. In [1e-3, 1e3].
    double sigma_r = 0.55;
    // Anti-alias prefilter H = sigma_h^2 I in destination pixels. Larger is softer and
    // aliases less; smaller is sharper and lets more moire through. In [1e-3, 1e3].
    double sigma_h = 0.4;
    // Mahalanobis cut-off r of the Gaussian (DESIGN.md 2); cost grows as r^2. In [0.5, 8].
    double cutoff = 2.0;
    // Gaussian pyramid with anisotropy clamp: bounded cost at any minification (DESIGN.md 5).
    // false gives the exact filter, whose cost grows without bound near a horizon
    // (warpPerspective refuses a call that would visit more than 4e9 texels, 10-20 s of work on
    // two cores).
    bool pyramid = true;  // gather only: the splat's cost is per source sample already
    // Largest ratio of the ellipse's axes before the minor one is raised (pyramid only).
    // Larger keeps more detail along strongly oblique directions and costs up to A times more.
    // In [1, 64].
    double max_anisotropy = 9.0;
    // Splat only: pixels whose coverage (the summed footprint weight of the source's own
    // samples; ~1 inside the warped image, ~0.5 on its edge) is below this get borderValue
    // (TRANSPARENT: stay as they were). CONSTANT gates on the total weight instead, border
    // samples included, so the silhouette fades into borderValue. 0.5 puts the edge where a
    // pixel centre leaves the image; lower keeps more of partly covered pixels. In [1e-6, 1].
    double min_coverage = 0.5;
    // Splat only: largest footprint side in destination pixels. A sample whose footprint
    // would be wider (with the default filter: magnified more than ~58 times) is skipped
    // rather than let one sample stall its band of rows. Larger allows more magnification at
    // more cost. >= 1.
    double max_footprint = 128.0;
    // Device memory one call may use, in bytes; 0: the device's own size. The gather keeps
    // its source, pyramid and map whole, the splat its source, map and footprints, and both
    // produce the destination in bands of rows that fit (bit-identical to one launch). A
    // call whose whole inputs do not fit is refused (StsNoMem) before anything is allocated.
    // Not used on the UMat path, whose buffers OpenCV owns.
    size_t device_memory_budget = 0;
    // Gather only: the filter (see Filter). The splat's footprint is always the Gaussian.
    Filter filter = Filter::Gaussian;
    // Robidoux and Lanczos: clamp each output channel to the range of the texels under the
    // filter's positive core (weight > 0), so the negative lobes sharpen without overshoot
    // (halos, ringing) at edges. No effect on the Gaussian, which has no negative lobe.
    bool anti_ringing = true;
    // Gather only: 4-channel images, independent channels or premultiplied alpha (Alpha).
    Alpha alpha = Alpha::Independent;
    // Gather only: 8- and 16-bit images hold sRGB-encoded values: decode them to linear light
    // (a table) before filtering and encode the result after, so averages are of light, not of
    // code values (a 1-pixel black/white checkerboard shrinks to sRGB 188, not 128). The 4th
    // channel of a 4-channel image is alpha and stays as it is. Float images are refused with
    // it (they are taken as linear already).
    bool linear_light = false;
    // Implementation to run.
    Backend backend = Backend::OpenCL;
};

}  // namespace ewa
