// The ellipse maths of EWA (DESIGN.md 3 and 4) in double precision: the twin of the section
// "Geometry" of kernels/common.cl, function for function, with the same names, the same
// argument order and the same order in the file (tests/geometry/twins_test.sh checks it).
// Planning (level choice, exact-filter cost, the splat's ring) and the CPU reference both
// use these, so the host decides exactly as the kernels compute.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "runtime/kernels.hpp"

namespace ewa {
namespace detail {

// Texel index i mapped into [0, n) by the border mode (EWA_BORDER_*), or -1 when the mode
// does not fetch it (CONSTANT, TRANSPARENT outside the image).
int ewa_border_index(int i, int n, int border);

// The projective map H (sign-normalised so that visible <=> p2 > 0) at (x, y): the mapped
// point p and its exact Jacobian J = (dp0/dx, dp0/dy, dp1/dx, dp1/dy) (DESIGN.md 3.2). False
// when p2 is not strictly on the visible side (relative to the terms that cancel,
// EWA_HORIZON_EPS) or p lies beyond EWA_COORD_LIMIT. The gather calls it with N, the splat
// with M.
bool ewa_projective_map(const cv::Matx33d& H, double x, double y, double p[2], double J[4]);

// p shifted into [-0.5, n - 0.5) by a multiple of n.
double ewa_fold_period(double p, double n);

// A source position p along an axis of n texels moved to where the border mode shows the
// same: by whole periods into [-0.5, period - 0.5) (WRAP: n, REFLECT: 2n, REFLECT_101:
// 2n - 2), or, REPLICATE, to at most EWA_REPLICATE_REACH texels beyond the edge by a whole
// number of texels. Only for the modes that define the image everywhere.
double ewa_fold_position(double p, int n, int border);

// ewa_projective_map for the border modes that define the image everywhere: each coordinate
// beyond EWA_FOLD_FROM folded by ewa_fold_position into a cols x rows image's range, so no
// position is too far to sample (nearer ones stay: the pyramid's coarse levels are periodic
// only approximately, so a fold there would change them). False only when p2 is not strictly on the
// visible side or the point is not finite.
bool ewa_projective_map_folded(const cv::Matx33d& H, double x, double y, int cols, int rows,
                               int border, double p[2], double J[4]);

// Whether a border mode defines the image everywhere (REPLICATE, REFLECT, REFLECT_101, WRAP):
// the gather then maps with ewa_projective_map_folded.
inline bool borderDefinesEverywhere(int border) {
    return border != EWA_BORDER_CONSTANT && border != EWA_BORDER_TRANSPARENT;
}

// Whether a map entry is a position (finite, within EWA_COORD_LIMIT).
bool ewa_map_valid(const cv::Vec2f& m);

// One column of a map's Jacobian at element idx (line position pos of n, neighbours
// `stride` elements away) by central differences, one-sided where a neighbour is missing or
// invalid, zero where both are.
cv::Vec2d ewa_map_derivative(const cv::Vec2f* map, int idx, int pos, int n, int stride,
                             const cv::Vec2d& centre);

// Map entry (x, y) of a cols x rows map (step in elements) and its Jacobian by central
// differences, J = (dmx/dx, dmx/dy, dmy/dx, dmy/dy); false when the entry is not valid.
bool ewa_map_at(const cv::Vec2f* map, int x, int y, int cols, int rows, int step, double m[2],
                double J[4]);

// The larger eigenvalue of the symmetric (V00 V01; V01 V11); the smaller is the determinant
// divided by it, which does not cancel.
double ewa_max_eigenvalue(double V00, double V01, double V11);

// The smaller eigenvalue, directly: for a V known to be bounded and well conditioned (a
// level's V, after the anisotropy clamp).
double ewa_min_eigenvalue(double V00, double V01, double V11);

// Replaces the eigenvalues l1 >= l2 of the symmetric V by c1, c2, keeping its eigenvectors:
// V' = c2 I + s (V - l2 I), s = (c1 - c2) / (l1 - l2) (0 when l1 = l2, where c1 = c2).
void ewa_set_eigenvalues(double* V00, double* V01, double* V11, double l1, double l2, double c1,
                         double c2);

// V = s2 J J^T + t2 I: a Gaussian of variance s2 I carried through J, widened by t2 I, and
// |V| = s2^2 |J|^2 + t2 (s2 |J|_F^2 + t2), without cancellation. The gather's source
// variance K H K^T + R (s2 = sigma_h^2, t2 = sigma_r^2) and the splat's footprint
// J R J^T + H (s2 = sigma_r^2, t2 = sigma_h^2).
void ewa_gaussian_variance(const double J[4], double s2, double t2, double* V00, double* V01,
                           double* V11, double* detV);

// The gather's source-space variance for its filter (EWA_FILTER_*): the Gaussian's
// K H K^T + R, or a table filter's ImageMagick ellipse K K^T with its eigenvalues raised to
// at least 1 (never narrower than one texel). False when V or |V| is not finite.
bool ewa_source_variance(int filter, const double K[4], double sigma_h2, double sigma_r2,
                         double* V00, double* V01, double* V11, double* detV);

// The anisotropy clamp: where lmax > max_aniso2 lmin, V's smaller eigenvalue is raised to
// lmax / max_aniso2, keeping the major axis and its direction, and |V| with it. Returns the
// smaller eigenvalue after the clamp; *lmin0 gets it before.
double ewa_clamp_anisotropy(double* V00, double* V01, double* V11, double* detV, double max_aniso2,
                            double* lmin0);

// The fractional pyramid level of a footprint whose smaller eigenvalue is lmin before the
// anisotropy clamp and lmin_c after it: the level where lmin_c is target / rho level
// texels^2, rho = lmin_c / lmin the clamp's widening, and target / rho not below
// min(EWA_LEVEL_TARGET_MIN, target). Negative where the footprint is smaller than the target.
double ewa_pyramid_level(double lmin, double lmin_c, double target);

// V (level-0 texels^2) on pyramid level L, in that level's texels: V / 4^L less the share
// prefilter_scale of the blur the pyramid already applied ((1 - 4^-L) / 3), its smallest
// eigenvalue floored at level_floor.
void ewa_level_variance(double V00, double V01, double V11, int L, double prefilter_scale,
                        double level_floor, double* v00, double* v01, double* v11);

// Half the side of the ellipse d^T V^-1 d <= cutoff2 's bounding box along an axis whose
// variance is Vaa: sqrt(cutoff2 Vaa).
double ewa_half_extent(double cutoff2, double Vaa);

// Whether the bounding box of an ellipse at (u, v) with half-extents hx, hy lies beyond an
// image of cols x rows texels by more than a texel, on some side (CONSTANT: every texel it
// weighs then holds the border value).
bool ewa_beyond_image(double u, double v, double hx, double hy, int cols, int rows);

// The texels of one line of the ellipse a di^2 + 2 b dj di + c dj^2 <= r^2 (di along the
// line, dj across it, ac - b^2 = 1 / |V|): [i0, i1] around the along-line position q, from
// b / a, a r^2, 1 / |V| and 1 / a; i1 < i0 when the line misses the ellipse.
void ewa_line_interval(double dj, double q, double b_over_a, double a_r2, double inv_det,
                       double inv_a, int* i0, int* i1);

// A weight table's value at q (entries over q in [0, support^2], `table_scale` entries per
// unit q, linearly interpolated; `last` the index of the entry at the support, which holds 0,
// as does the one after it): q clamped into the table, so 0 from the support on.
double ewa_table_weight(const float* table, double table_scale, int last, double q);

// The shifted Gaussian cut off at r = cutoff (in sigmas), max(exp(-q/2) - exp(-r^2/2), 0),
// as `size` entries over q in [0, r^2] (entry k at q = k r^2 / (size - 1), the last exactly
// 0) and one 0 past the end: the gather's (EWA_FILTER_TABLE_SIZE) and the splat's
// (EWA_SPLAT_TABLE_SIZE) weights. Linear interpolation errs by at most
// (r^2 / (size - 1))^2 / 32 relative (5e-7 at r = 2 with 1024 entries).
std::vector<float> gaussianTable(double cutoff, int size);

}  // namespace detail
}  // namespace ewa
