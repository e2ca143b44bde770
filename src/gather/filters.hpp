// The gather's filters (Params::filter): their radial weights, the build options with which
// the kernels compute them, and the constants the pyramid path needs on coarse levels.
#pragma once

#include <string>
#include <vector>

#include "ewa/params.hpp"

namespace ewa {
namespace detail {

// Radius beyond which the filter is 0, in units of the (clamped) ellipse: one destination
// pixel, at least one source texel. The Gaussian's is Params::cutoff (in sigmas).
double filterSupport(Filter f, const Params& p);

// The radial weight of a table filter (Robidoux, Lanczos) at radius r >= 0, to 1e-9 (the
// reference's; the kernels compute it by filterWeightOptions' formulas, within 5e-7).
double filterWeight(Filter f, double r);

// Lanczos's weight as a polynomial of degree EWA_WEIGHT_POLY_DEGREE in x = 2 q / S^2 - 1
// (q the squared radius, S the support; coefficient i of x^i), Chebyshev interpolation of
// jinc(r) jinc(r z1 / S) over q in [0, S^2]: within 1e-7 of it, 5e-7 evaluated in float by
// Horner's rule (the table's linear interpolation: 1e-5).
std::vector<double> lanczosPolynomial();

// The kernels' build options for the table filters, whose weights they compute rather than
// read from the table: TABLE_CUBIC with CUBIC_B, CUBIC_C for Robidoux (the Keys cubic with
// ImageMagick's B and C, as filterWeight), TABLE_POLY with POLY_SCALE (2 / S^2) and POLY_0 ..
// for Lanczos (lanczosPolynomial); both 0 for the Gaussian.
std::string filterWeightOptions(Filter f);

// How much of the pyramid's own blur (variance (1 - 4^-L) / 3 level texels^2) the level's
// ellipse gives up: all of it for the Gaussian (variances add), none for a table filter
// (the sharp filters have next to no second moment to trade; they rely on a level target
// high enough that the blur stays small beside them).
double filterPrefilterScale(Filter f);

// Level selection target: the level is the one where the minor axis of V is about this many
// level texels^2 (the Gaussian: EWA_LEVEL_TARGET_VAR; Robidoux 36 and Lanczos 16, so that
// their passband stays far below a level's Nyquist, where the binomial levels alias a little).
double filterLevelTarget(Filter f);

// Smallest eigenvalue V may keep on a level once the pyramid's blur is taken out: the
// Gaussian's reconstruction variance sigma_r^2, or 1 for a table filter (interpolating on
// that level's texels).
double filterLevelFloor(Filter f, const Params& p);

}  // namespace detail
}  // namespace ewa
