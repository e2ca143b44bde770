// Source pyramid for the gather (DESIGN.md section 5).
// Build options: SRC_T, CN, BORDER (see common.cl), LINEAR, PREMULTIPLY and ONE (see
// ewa_pyr_convert). Levels are float, CN channels, continuous rows.
#include "common.cl"

// The CN channels of a float level texel.
inline float4 ewa_load_float(__global const float* p) {
#if CN == 1
    return (float4)(p[0], 0.f, 0.f, 0.f);
#elif CN == 3
    return (float4)(vload3(0, p), 0.f);
#else
    return vload4(0, p);
#endif
}

// Level 0: the source converted to float, element for element. With LINEAR (8/16-bit) the
// colour channels are decoded from sRGB by `decode` (one entry per code value, linear light
// in the same range); with PREMULTIPLY (4 channels) colour is then weighted by alpha / ONE
// (ONE: the depth's full scale, 255, 65535 or 1).
__kernel void ewa_pyr_convert(__global const SRC_T* src, int src_step, int src_offset, int rows,
                              int cols, __global float* dst, __global const float* decode) {
    int x = get_global_id(0);
    int y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    __global const SRC_T* s = src + src_offset + y * src_step + x * CN;
    __global float* d = dst + (y * cols + x) * CN;
    float f[CN];
    for (int c = 0; c < CN; ++c) {
#if LINEAR
        f[c] = (CN < 4 || c < 3) ? decode[s[c]] : convert_float(s[c]);
#else
        f[c] = convert_float(s[c]);
#endif
    }
#if PREMULTIPLY
    float a = f[3] * (1.f / ONE);
    for (int c = 0; c < 3; ++c) f[c] *= a;
#endif
    for (int c = 0; c < CN; ++c) d[c] = f[c];
}

// Level L+1 from level L: the 5x5 binomial [1 4 6 4 1]/16 (separable) centred on level-L
// texel (2x, 2y), honouring the border mode: CONSTANT taps read the border value,
// TRANSPARENT taps are dropped and the rest renormalised. A level's texel i is stored at
// index i + origin (its margin); the work-item ids are stored indices of level L+1.
__kernel void ewa_pyr_down(__global const float* src, __global float* dst,
                           const ewa_pyr_args args) {
    int dx = get_global_id(0);
    int dy = get_global_id(1);
    if (dx >= args.dst_cols || dy >= args.dst_rows) return;
    // The centre tap's stored index in level L.
    int cx = 2 * (dx - args.dst_origin) + args.src_origin;
    int cy = 2 * (dy - args.dst_origin) + args.src_origin;

    const float taps[5] = {1.f / 16, 4.f / 16, 6.f / 16, 4.f / 16, 1.f / 16};
    float4 border = vload4(0, args.border);
    float4 acc = (float4)(0.f);
    float wsum = 0.f;
    if (cx - 2 >= 0 && cy - 2 >= 0 && cx + 2 < args.src_cols && cy + 2 < args.src_rows) {
        // Interior: all 25 taps inside, no border logic.
        __global const float* p = src + args.src_offset + (cy - 2) * args.src_step + (cx - 2) * CN;
        for (int b = 0; b < 5; ++b, p += args.src_step) {
            float4 row = (float4)(0.f);
            for (int a = 0; a < 5; ++a) row += taps[a] * ewa_load_float(p + a * CN);
            acc += taps[b] * row;
        }
        wsum = 1.f;
    } else {
        for (int b = 0; b < 5; ++b) {
            int j = ewa_border_index(cy + b - 2, args.src_rows, BORDER);
            for (int a = 0; a < 5; ++a) {
                float w = taps[a] * taps[b];
                int i = ewa_border_index(cx + a - 2, args.src_cols, BORDER);
                if (i >= 0 && j >= 0) {
                    __global const float* p = src + args.src_offset + j * args.src_step + i * CN;
                    acc += w * ewa_load_float(p);
                    wsum += w;
                } else if (BORDER == EWA_BORDER_CONSTANT) {
                    acc += w * border;
                    wsum += w;
                }
            }
        }
    }
    // wsum > 0: TRANSPARENT has no margins, so its centre tap lies inside level L; CONSTANT
    // weighs every tap.
    acc /= wsum;
    __global float* d = dst + args.dst_offset + dy * args.dst_step + dx * CN;
    d[0] = acc.x;
    if (CN > 1) d[1] = acc.y;
    if (CN > 2) d[2] = acc.z;
    if (CN > 3) d[3] = acc.w;
}
