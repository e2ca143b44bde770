// Helpers shared by the gather and pyramid kernels, inlined into each at embed time.
// Expects the build options to define:
//   SRC_T   element type read (uchar, ushort, float)
//   CN      channels (1, 3, 4)
//   BORDER  one of EWA_BORDER_*
// and, for ewa_store, DST_T and CONVERT_DST (destination type, saturating conversion).
// Each helper has a C++ twin of the same name in src/reference.cpp.
#include "ewa_shared.h"

// i mod p in [0, p) for p > 0 and |i| < 2^26, by a float quotient (an integer division costs
// tens of cycles on CPUs): the quotient is off by at most one, which the two corrections fix.
inline int ewa_mod(int i, int p) {
    int k = i - p * (int)floor((float)i / (float)p);
    k += k < 0 ? p : 0;
    k -= k >= p ? p : 0;
    return k;
}

// Maps texel index i into [0, n) according to the border mode, or -1 when the texel
// lies outside the image and the mode does not fetch it (CONSTANT, TRANSPARENT).
inline int ewa_border_index(int i, int n) {
#if BORDER == EWA_BORDER_REPLICATE
    return clamp(i, 0, n - 1);
#elif BORDER == EWA_BORDER_REFLECT
    int period = 2 * n;
    int k = ewa_mod(i, period);
    return k < n ? k : period - 1 - k;
#elif BORDER == EWA_BORDER_REFLECT_101
    if (n == 1) return 0;
    int period = 2 * n - 2;
    int k = ewa_mod(i, period);
    return k < n ? k : period - k;
#elif BORDER == EWA_BORDER_WRAP
    return ewa_mod(i, n);
#else
    return (i >= 0 && i < n) ? i : -1;
#endif
}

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

// Remap-style maps (float2 per pixel): an entry is valid when finite and within
// EWA_COORD_LIMIT.
inline bool ewa_map_valid(float2 m) {
    return fabs(m.x) < EWA_COORD_LIMIT && fabs(m.y) < EWA_COORD_LIMIT;  // false for NaN
}

// One column of K by central differences along one axis, one-sided where a neighbour is
// missing or invalid, zero where both are.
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

#ifdef DST_T
inline void ewa_store(__global DST_T* dst, int idx, float4 f) {
    dst[idx] = CONVERT_DST(f.x);
#if CN > 1
    dst[idx + 1] = CONVERT_DST(f.y);
    dst[idx + 2] = CONVERT_DST(f.z);
#endif
#if CN > 3
    dst[idx + 3] = CONVERT_DST(f.w);
#endif
}
#endif
