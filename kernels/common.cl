// Helpers shared by the gather and pyramid kernels, inlined into each at embed time.
// Expects the build options to define:
//   SRC_T   element type read (uchar, ushort, float)
//   CN      channels (1, 3, 4)
//   BORDER  one of EWA_BORDER_*
// and, for ewa_store, DST_T and CONVERT_DST, CONVERT_DST3, CONVERT_DST4 (destination type, its
// saturating conversions from float, float3, float4), DST_MAX for integer destinations (their
// largest value). The geometry section's helpers have C++ twins in src/geometry/geometry.hpp.
#include "ewa_shared.h"
// On a device without AVX-512, clang notes at every float16 argument of a built-in that such
// a vector is passed differently with and without AVX-512 (-Wpsabi). That matters only between
// objects compiled for different targets; a program and its built-ins are compiled together
// for the one device. (PoCL takes no -W options but -w, which would hide every warning.)
#pragma clang diagnostic ignored "-Wpsabi"
// The wider type of the folded projective map: double where the device has it.
#ifdef cl_khr_fp64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double ewa_real;
typedef double4 ewa_real4;
#else
typedef float ewa_real;
typedef float4 ewa_real4;
#endif

// ceil(x) and floor(x) as int, for |x| < 2^31: the conversion truncates toward zero and one
// comparison corrects it. (PoCL's scalar ceil and floor compile to branchy emulations here.)
inline int ewa_ceil_int(float x) {
    int t = (int)x;
    return t + ((float)t < x);
}
inline int ewa_floor_int(float x) {
    int t = (int)x;
    return t - ((float)t > x);
}
// The same for eight values (a vector comparison is -1 where true).
inline int8 ewa_ceil_int8(float8 x) {
    int8 t = convert_int8(x);
    return t - (convert_float8(t) < x);
}
inline int8 ewa_floor_int8(float8 x) {
    int8 t = convert_int8(x);
    return t + (convert_float8(t) > x);
}

// i mod p in [0, p) for p > 0 and |i| < 2^26, by a float quotient (an integer division costs
// tens of cycles on CPUs): the quotient is off by at most one, which the two corrections fix.
inline int ewa_mod(int i, int p) {
    int k = i - p * ewa_floor_int((float)i / (float)p);
    k += k < 0 ? p : 0;
    k -= k >= p ? p : 0;
    return k;
}

// Masks that spread four texels' weights over their channels as the texels lie in memory
// (shuffle: one permute each, where the equivalent swizzle expressions compile to several),
// and, converted to float, a 4 x 4 window's row of each of its sixteen elements.
#define EWA_SPREAD4 ((uint16)(0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3))
// Four values repeated four times: a 4 x 4 window's column of each of its sixteen elements.
#define EWA_REPEAT4 ((uint16)(0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3))

// Loads the CN channels of the pixel whose first element is base[idx].
inline float4 ewa_load(__global const SRC_T* base, int idx) {
#if CN == 1
    return (float4)(convert_float(base[idx]), 0.f, 0.f, 0.f);
#elif CN == 3
    return (float4)(convert_float3(vload3(0, base + idx)), 0.f);
#else
    return convert_float4(vload4(0, base + idx));
#endif
}

// ---- Geometry: the twins of src/geometry/geometry.hpp (same names, argument order and order
// in the file; tests/geometry/twins_test.sh checks). ----

// Maps texel index i into [0, n) according to the border mode, or -1 when the texel
// lies outside the image and the mode does not fetch it (CONSTANT, TRANSPARENT). Called with
// BORDER: the branches fold away.
inline int ewa_border_index(int i, int n, int border) {
    if (border == EWA_BORDER_REPLICATE) return clamp(i, 0, n - 1);
    if (border == EWA_BORDER_REFLECT) {
        int period = 2 * n;
        int k = ewa_mod(i, period);
        return k < n ? k : period - 1 - k;
    }
    if (border == EWA_BORDER_REFLECT_101) {
        if (n == 1) return 0;
        int period = 2 * n - 2;
        int k = ewa_mod(i, period);
        return k < n ? k : period - k;
    }
    if (border == EWA_BORDER_WRAP) return ewa_mod(i, n);
    return (i >= 0 && i < n) ? i : -1;
}

// The projective map H (row-major 3x3, sign-normalised) at (x, y): the mapped point and its
// exact Jacobian (DESIGN.md 3.2). False when p2 = (H (x, y, 1))_2 is not strictly on the
// visible side (DESIGN.md 3.1; relative to the terms that cancel) or the point lies beyond
// EWA_COORD_LIMIT. The gather calls it with N, the splat with M.
inline bool ewa_projective_map(const float* H, float x, float y, float2* p, float4* J) {
    float p2 = H[6] * x + H[7] * y + H[8];
    if (!(p2 > EWA_HORIZON_EPS * (fabs(H[6] * x) + fabs(H[7] * y) + fabs(H[8])))) return false;
    float px = (H[0] * x + H[1] * y + H[2]) / p2;
    float py = (H[3] * x + H[4] * y + H[5]) / p2;
    if (!(fabs(px) < EWA_COORD_LIMIT && fabs(py) < EWA_COORD_LIMIT)) return false;
    *p = (float2)(px, py);
    *J = (float4)(H[0] - px * H[6], H[1] - px * H[7], H[3] - py * H[6], H[4] - py * H[7]) / p2;
    return true;
}

// i mod p by whole periods: p shifted into [-0.5, n - 0.5) by a multiple of n.
inline ewa_real ewa_fold_period(ewa_real p, ewa_real n) { return p - n * floor((p + 0.5) / n); }

// A source position p along an axis of n texels, moved to where the border mode shows the
// same: by whole periods into [-0.5, period - 0.5) (WRAP: n, REFLECT: 2n, REFLECT_101:
// 2n - 2), or, REPLICATE, to at most EWA_REPLICATE_REACH texels beyond the edge by a whole
// number of texels. Only for the modes that define the image everywhere.
inline ewa_real ewa_fold_position(ewa_real p, int n, int border) {
    if (border == EWA_BORDER_WRAP) return ewa_fold_period(p, (ewa_real)n);
    if (border == EWA_BORDER_REFLECT) return ewa_fold_period(p, 2.0 * n);
    if (border == EWA_BORDER_REFLECT_101) return ewa_fold_period(p, n > 1 ? 2.0 * n - 2.0 : 1.0);
    ewa_real hi = (ewa_real)(n - 1) + EWA_REPLICATE_REACH, lo = -EWA_REPLICATE_REACH;
    return p > hi ? hi + (p - floor(p)) : p < lo ? lo - (ceil(p) - p) : p;
}

// ewa_projective_map for the border modes that define the image everywhere: H = hi + lo in
// double (float parts; ewa_real), each coordinate beyond EWA_FOLD_FROM folded by
// ewa_fold_position into a cols x rows image's range, the Jacobian exact. False only when p2 is not
// strictly on the visible side or the point is not finite.
inline bool ewa_projective_map_folded(const float* H_hi, const float* H_lo, ewa_real x, ewa_real y,
                                      int cols, int rows, int border, float2* p, float4* J) {
    ewa_real H[9];
    for (int i = 0; i < 9; ++i) H[i] = (ewa_real)H_hi[i] + (ewa_real)H_lo[i];
    ewa_real p2 = H[6] * x + H[7] * y + H[8];
    if (!(p2 > EWA_HORIZON_EPS * (fabs(H[6] * x) + fabs(H[7] * y) + fabs(H[8])))) return false;
    ewa_real px = (H[0] * x + H[1] * y + H[2]) / p2;
    ewa_real py = (H[3] * x + H[4] * y + H[5]) / p2;
    if (!(isfinite(px) && isfinite(py))) return false;
    ewa_real4 Jd =
        (ewa_real4)(H[0] - px * H[6], H[1] - px * H[7], H[3] - py * H[6], H[4] - py * H[7]);
    *J = convert_float4(Jd / p2);
    if (fabs(px) >= EWA_FOLD_FROM) px = ewa_fold_position(px, cols, border);
    if (fabs(py) >= EWA_FOLD_FROM) py = ewa_fold_position(py, rows, border);
    *p = (float2)((float)px, (float)py);
    return true;
}

// Remap-style maps (float2 per pixel): an entry is valid when finite and within
// EWA_COORD_LIMIT.
inline bool ewa_map_valid(float2 m) {
    return fabs(m.x) < EWA_COORD_LIMIT && fabs(m.y) < EWA_COORD_LIMIT;  // false for NaN
}

// One column of the map's Jacobian by central differences along one axis, one-sided where a
// neighbour is missing or invalid, zero where both are.
inline float2 ewa_map_derivative(__global const float2* map, int idx, int pos, int n, int stride,
                                 float2 centre) {
    bool has_prev = pos > 0 && ewa_map_valid(map[idx - stride]);
    bool has_next = pos + 1 < n && ewa_map_valid(map[idx + stride]);
    if (has_prev && has_next) return 0.5f * (map[idx + stride] - map[idx - stride]);
    if (has_next) return map[idx + stride] - centre;
    if (has_prev) return centre - map[idx - stride];
    return (float2)(0.f);
}

// Map entry (x, y) of a cols x rows map (step in float2) and its Jacobian by central
// differences, J = (dmx/dx, dmx/dy, dmy/dx, dmy/dy); false when the entry is not valid.
inline bool ewa_map_at(__global const float2* map, int x, int y, int cols, int rows, int step,
                       float2* m, float4* J) {
    int idx = y * step + x;
    float2 c = map[idx];
    if (!ewa_map_valid(c)) return false;
    *m = c;
    float2 d_dx = ewa_map_derivative(map, idx, x, cols, 1, c);
    float2 d_dy = ewa_map_derivative(map, idx, y, rows, step, c);
    *J = (float4)(d_dx.x, d_dy.x, d_dx.y, d_dy.y);
    return true;
}

// The larger eigenvalue of the symmetric (V00 V01; V01 V11); the smaller is its determinant
// divided by this, which does not cancel.
inline float ewa_max_eigenvalue(float V00, float V01, float V11) {
    float d = 0.5f * (V00 - V11);
    // sqrt(d^2 + V01^2), as hypot but cheaper; hypot only where the squares could overflow.
    float r = fmax(fabs(d), fabs(V01)) < 1e18f ? sqrt(d * d + V01 * V01) : hypot(d, V01);
    return 0.5f * (V00 + V11) + r;
}

// The smaller eigenvalue, directly: for a V known to be bounded and well conditioned (a
// level's V, after the anisotropy clamp), where the squares cannot overflow.
inline float ewa_min_eigenvalue(float V00, float V01, float V11) {
    float mean = 0.5f * (V00 + V11);
    float d = 0.5f * (V00 - V11);
    return mean - sqrt(d * d + V01 * V01);
}

// Replaces the eigenvalues l1 >= l2 of the symmetric V by c1, c2, keeping its eigenvectors:
// V' = c2 I + s (V - l2 I) with s = (c1 - c2) / (l1 - l2) (0 when l1 = l2, where c1 = c2).
inline void ewa_set_eigenvalues(float* V00, float* V01, float* V11, float l1, float l2, float c1,
                                float c2) {
    float s = l1 > l2 ? (c1 - c2) / (l1 - l2) : 0.f;
    *V00 = c2 + s * (*V00 - l2);
    *V01 = s * *V01;
    *V11 = c2 + s * (*V11 - l2);
}

// V = s2 J J^T + t2 I, a Gaussian of variance s2 I carried through J and widened by t2 I, and
// |V| without cancellation: s2^2 |J|^2 + t2 (s2 |J|_F^2 + t2). The gather's K H K^T + R
// (DESIGN.md 3.3) and the splat's J R J^T + H (DESIGN.md 4.3).
inline void ewa_gaussian_variance(float4 J, float s2, float t2, float* V00, float* V01, float* V11,
                                  float* detV) {
    *V00 = s2 * (J.x * J.x + J.y * J.y) + t2;
    *V01 = s2 * (J.x * J.z + J.y * J.w);
    *V11 = s2 * (J.z * J.z + J.w * J.w) + t2;
    float detJ = J.x * J.w - J.y * J.z;
    *detV = s2 * s2 * detJ * detJ + t2 * (*V00 + *V11 - t2);
}

// The gather's source-space variance for its filter (called with FILTER: the branch folds
// away): the Gaussian's K H K^T + R, or a table filter's ImageMagick ellipse K K^T with each
// eigenvalue (a singular value of K, squared) raised to at least 1, so the filter never gets
// narrower than one source texel. False when V or |V| is not finite.
inline bool ewa_source_variance(int filter, float4 K, float sigma_h2, float sigma_r2, float* V00,
                                float* V01, float* V11, float* detV) {
    if (filter == EWA_FILTER_TABLE) {
        *V00 = K.x * K.x + K.y * K.y;
        *V01 = K.x * K.z + K.y * K.w;
        *V11 = K.z * K.z + K.w * K.w;
        float detK = K.x * K.w - K.y * K.z;
        float l1 = ewa_max_eigenvalue(*V00, *V01, *V11);
        float l2 = l1 > 0.f ? detK * detK / l1 : 0.f;  // without cancellation
        float c1 = fmax(l1, 1.f), c2 = fmax(l2, 1.f);
        ewa_set_eigenvalues(V00, V01, V11, l1, l2, c1, c2);
        *detV = c1 * c2;
    } else {
        ewa_gaussian_variance(K, sigma_h2, sigma_r2, V00, V01, V11, detV);
    }
    return isfinite(*V00 + *V11 + *detV);
}

// The anisotropy clamp: where lmax > max_aniso2 lmin, V's smaller eigenvalue is raised to
// lmax / max_aniso2 (blur more, never alias), keeping the major axis and its direction, and
// |V| with it. Returns the smaller eigenvalue after the clamp; *lmin0 gets it before.
inline float ewa_clamp_anisotropy(float* V00, float* V01, float* V11, float* detV, float max_aniso2,
                                  float* lmin0) {
    float lmax = ewa_max_eigenvalue(*V00, *V01, *V11);
    float lmin = *detV / lmax;
    *lmin0 = lmin;
    if (lmax > max_aniso2 * lmin) {
        float lmin_new = lmax / max_aniso2;
        ewa_set_eigenvalues(V00, V01, V11, lmax, lmin, lmax, lmin_new);
        lmin = lmin_new;
        *detV = lmax * lmin_new;  // the clamped V's eigenvalues are lmax and lmin'
    }
    return lmin;
}

// The fractional pyramid level of a footprint whose smaller eigenvalue is lmin before the
// anisotropy clamp and lmin_c after it: the level where lmin_c is target / rho level
// texels^2, rho = lmin_c / lmin the clamp's widening, and target / rho not below
// min(EWA_LEVEL_TARGET_MIN, target). Unclamped (rho = 1): the level target itself. Negative
// where the footprint is smaller than the target.
inline float ewa_pyramid_level(float lmin, float lmin_c, float target) {
    float aim = fmax(target * (lmin / lmin_c), fmin(EWA_LEVEL_TARGET_MIN, target));
    return 0.5f * log2(lmin_c / aim);
}

// V (level-0 texels^2) on pyramid level L, in that level's texels: V / 4^L less the share
// prefilter_scale of the blur the pyramid already applied ((1 - 4^-L) / 3), its smallest
// eigenvalue floored at level_floor.
inline void ewa_level_variance(float V00, float V01, float V11, int L, float prefilter_scale,
                               float level_floor, float* v00, float* v01, float* v11) {
    float scale = ldexp(1.f, -2 * L);  // 4^-L
    float prefiltered = (1.f - scale) / 3.f * prefilter_scale;
    *v00 = V00 * scale - prefiltered;
    *v01 = V01 * scale;
    *v11 = V11 * scale - prefiltered;
    float lift = fmax(level_floor - ewa_min_eigenvalue(*v00, *v01, *v11), 0.f);
    *v00 += lift;
    *v11 += lift;
}

// Half the side of the bounding box of the ellipse d^T V^-1 d <= cutoff2 along an axis whose
// variance is Vaa.
inline float ewa_half_extent(float cutoff2, float Vaa) { return sqrt(cutoff2 * Vaa); }

// Whether the bounding box of an ellipse at (u, v) with half-extents hx, hy lies beyond an
// image of cols x rows texels by more than a texel, on some side (CONSTANT: every texel it
// weighs then holds the border value).
inline bool ewa_beyond_image(float u, float v, float hx, float hy, int cols, int rows) {
    return u + hx < -1.f || u - hx > (float)cols || v + hy < -1.f || v - hy > (float)rows;
}

// The texels [i0, i1] of one line of the ellipse a di^2 + 2 b dj di + c dj^2 <= r^2 (di along
// the line from its position q, dj across it; ac - b^2 = 1 / |V|), from b / a, a r^2,
// 1 / |V| and 1 / a; i1 < i0 when the line misses the ellipse. (The gather sets up eight
// lines at once with ewa_line_intervals8, the same arithmetic as vectors.)
inline void ewa_line_interval(float dj, float q, float b_over_a, float a_r2, float inv_det,
                              float inv_a, int* i0, int* i1) {
    // Roots di = (-b dj +- sqrt(a r^2 - dj^2 / |V|)) / a.
    float disc = a_r2 - dj * dj * inv_det;
    float centre = q - b_over_a * dj, half_w = sqrt(fmax(disc, 0.f)) * inv_a;
    *i0 = ewa_ceil_int(centre - half_w);
    *i1 = disc < 0.f ? *i0 - 1 : ewa_floor_int(centre + half_w);
}

// A weight table's value at q (entries over q in [0, support^2], table_scale entries per unit
// q, linearly interpolated; `last` the index of the entry at the support, which holds 0, as
// does the one after it): q clamped into the table, so the weight is 0 from the support on,
// without a branch in the texel loops. No exp per texel, and nothing to drift.
inline float ewa_table_weight(__global const float* table, float table_scale, int last, float q) {
    float t = clamp(q * table_scale, 0.f, (float)last);
    int k = (int)t;
    return mix(table[k], table[k + 1], t - (float)k);
}

// ---- End of the geometry. ----

#ifdef DST_T
#ifdef DST_MAX
#define EWA_WHOLE(f) convert_int(f)
#define EWA_WHOLE3(f) convert_int3(f)
#define EWA_WHOLE4(f) convert_int4(f)
// Integer destinations: clamped into [0, DST_MAX] (NaN to 0), rounded to nearest, ties to
// even, by adding and subtracting 1.5 * 2^23 (exact below 2^22, in the default rounding
// mode), to be converted as whole numbers through int: the same results as the _sat_rte
// conversions from float, which PoCL (like its rint) emulates in about twenty instructions
// per vector.
#define EWA_ROUND_DST(f)                   \
    do {                                   \
        f = fmin(fmax(f, 0.f), DST_MAX);   \
        f = (f + 12582912.f) - 12582912.f; \
    } while (0)
#else
#define EWA_WHOLE(f) (f)
#define EWA_WHOLE3(f) (f)
#define EWA_WHOLE4(f) (f)
#define EWA_ROUND_DST(f) \
    do {                 \
    } while (0)
#endif
// Four consecutive elements f into p, rounded and converted together (the same saturating
// rounding as one by one).
inline __attribute__((always_inline)) void ewa_store_four(__global DST_T* p, float4 f) {
    EWA_ROUND_DST(f);
    vstore4(CONVERT_DST4(EWA_WHOLE4(f)), 0, p);
}

// A pixel's colour f into dst at idx, its channels rounded as ewa_store_four rounds them.
inline void ewa_store(__global DST_T* dst, int idx, float4 f) {
#if CN == 4
    ewa_store_four(dst + idx, f);
#elif CN == 3
    EWA_ROUND_DST(f);
    vstore3(CONVERT_DST3(EWA_WHOLE3(f.xyz)), 0, dst + idx);
#else
    EWA_ROUND_DST(f);
    dst[idx] = CONVERT_DST(EWA_WHOLE(f.x));
#endif
}

// Eight consecutive pixels' colours c0 to c7 into dst from idx on, each element rounded as
// ewa_store_four rounds it, four elements a store: a pixel's with four channels, else the run's 8
// CN elements four at a time, where a three-element store takes several instructions and eight
// one-element stores take eight conversions. (A store of eight or sixteen 8-bit elements
// PoCL writes byte by byte; one of four is one instruction.)
inline __attribute__((always_inline)) void ewa_store8(__global DST_T* dst, int idx, float4 c0,
                                                      float4 c1, float4 c2, float4 c3, float4 c4,
                                                      float4 c5, float4 c6, float4 c7) {
    __global DST_T* p = dst + idx;
#if CN == 4
    ewa_store_four(p, c0);
    ewa_store_four(p + 4, c1);
    ewa_store_four(p + 8, c2);
    ewa_store_four(p + 12, c3);
    ewa_store_four(p + 16, c4);
    ewa_store_four(p + 20, c5);
    ewa_store_four(p + 24, c6);
    ewa_store_four(p + 28, c7);
#elif CN == 3
    ewa_store_four(p, (float4)(c0.xyz, c1.x));
    ewa_store_four(p + 4, (float4)(c1.yz, c2.xy));
    ewa_store_four(p + 8, (float4)(c2.z, c3.xyz));
    ewa_store_four(p + 12, (float4)(c4.xyz, c5.x));
    ewa_store_four(p + 16, (float4)(c5.yz, c6.xy));
    ewa_store_four(p + 20, (float4)(c6.z, c7.xyz));
#else
    ewa_store_four(p, (float4)(c0.x, c1.x, c2.x, c3.x));
    ewa_store_four(p + 4, (float4)(c4.x, c5.x, c6.x, c7.x));
#endif
}

// ewa_store8 of the colours c[0] to c[7]. The loops that compute them are unrolled, so that
// they stay in registers: a vector read of an array that was written four floats at a time
// waits for those writes to reach the cache.
#define EWA_STORE8(dst, idx, c) ewa_store8(dst, idx, c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7])
#endif
