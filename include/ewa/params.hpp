// ewa::Params: the filter's settings, each with its default and its trade-off.
#pragma once

namespace ewa {

// Which implementation runs a call.
enum class Backend {
    OpenCL,     // the OpenCL kernels (default)
    Reference,  // the plain C++ double-precision reference: slow, for debugging and tests
};

struct Params {
    // Reconstruction kernel R = sigma_r^2 I in source texels. Keeps magnified output smooth;
    // larger blurs, smaller shows the texel grid. Must be > 0.
    double sigma_r = 0.55;
    // Anti-alias prefilter H = sigma_h^2 I in destination pixels. Larger is softer and
    // aliases less; smaller is sharper and lets more moire through. Must be > 0.
    double sigma_h = 0.4;
    // Mahalanobis cut-off r of the Gaussian (DESIGN.md 2); cost grows as r^2. Must be > 0.
    double cutoff = 2.0;
    // Gaussian pyramid with anisotropy clamp: bounded cost at any minification (DESIGN.md 5).
    // false gives the exact filter, whose cost grows without bound near a horizon
    // (warpPerspective refuses a call that would visit more than 2e10 texels).
    bool pyramid = true;
    // Largest ratio of the ellipse's axes before the minor one is raised (pyramid only).
    // Larger keeps more detail along strongly oblique directions and costs up to A times more.
    double max_anisotropy = 9.0;
    // Implementation to run.
    Backend backend = Backend::OpenCL;
};

}  // namespace ewa
