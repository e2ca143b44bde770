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

// Stores the CN channels of v as a float level texel at p.
inline void ewa_store_float(float4 v, __global float* p) {
    p[0] = v.x;
    if (CN > 1) p[1] = v.y;
    if (CN > 2) p[2] = v.z;
    if (CN > 3) p[3] = v.w;
}

// Level 0: the source converted to float, element for element, EWA_PYR_OUT texels of a row
// per work-item (the work-item ids: the first texel's column / EWA_PYR_OUT, the row). With
// LINEAR (8/16-bit) the colour channels are decoded from sRGB by `decode` (one entry per code
// value, linear light in the same range); with PREMULTIPLY (4 channels) colour is then
// weighted by alpha / ONE (ONE: the depth's full scale, 255, 65535 or 1). Without either, four
// whole texels are converted as one vector.
__kernel void ewa_pyr_convert(__global const SRC_T* src, int src_step, int src_offset, int rows,
                              int cols, __global float* dst, __global const float* decode) {
    int x0 = get_global_id(0) * EWA_PYR_OUT;
    int y = get_global_id(1);
    if (x0 >= cols || y >= rows) return;
    __global const SRC_T* s = src + src_offset + y * src_step + x0 * CN;
    __global float* d = dst + (y * cols + x0) * CN;
    int n = min(EWA_PYR_OUT, cols - x0);
#if !LINEAR && !PREMULTIPLY
    if (n == EWA_PYR_OUT) {
#if CN == 4
        vstore16(convert_float16(vload16(0, s)), 0, d);
#elif CN == 3
        vstore8(convert_float8(vload8(0, s)), 0, d);
        vstore4(convert_float4(vload4(0, s + 8)), 0, d + 8);
#else
        vstore4(convert_float4(vload4(0, s)), 0, d);
#endif
        return;
    }
#endif
    for (int k = 0; k < n; ++k, s += CN, d += CN) {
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
}

// The 5-tap binomial [1 4 6 4 1] / 16.
__constant float ewa_pyr_taps[5] = {1.f / 16, 4.f / 16, 6.f / 16, 4.f / 16, 1.f / 16};

// The level-L texels each row of ewa_pyr_down's EWA_PYR_OUT texels reads, and the float16
// vectors that hold those.
#define EWA_PYR_SPAN (2 * EWA_PYR_OUT + 3)
#define EWA_PYR_VECS ((EWA_PYR_SPAN * CN + 15) / 16)

// The CN channels of a source texel, as float.
inline float4 ewa_load_source(__global const SRC_T* p) {
#if CN == 1
    return (float4)(convert_float(p[0]), 0.f, 0.f, 0.f);
#elif CN == 3
    return (float4)(convert_float3(vload3(0, p)), 0.f);
#else
    return convert_float4(vload4(0, p));
#endif
}

// The CN channels of texel `index` (in elements) of level L: of the float level `level`, or
// where that is 0, of the source `source` (converted: the values of its level 0).
inline float4 ewa_pyr_tap(__global const float* level, __global const SRC_T* source, int index) {
    return level ? ewa_load_float(level + index) : ewa_load_source(source + index);
}

// ewa_pyr_tap's sixteen elements from `index`.
inline float16 ewa_pyr_tap16(__global const float* level, __global const SRC_T* source, int index) {
    return level ? vload16(0, level + index) : convert_float16(vload16(0, source + index));
}

// One level-(L+1) texel, stored index (dx, dy), from level L (ewa_pyr_tap's `level` or
// `source`): the 5x5 binomial (separable) centred on level-L stored texel (cx, cy), honouring
// the border mode where a tap lies outside: CONSTANT taps read the border value, TRANSPARENT
// taps are dropped and the rest renormalised. Inside, the columns' vertical sums first, then
// the row of them, as ewa_pyr_down's vectors sum them: the same bits either way (LevelsTest).
// Outside, each tap's weight is the product of its row's and column's, the five rows' and
// columns' indices found once.
inline void ewa_pyr_down_texel(__global const float* level, __global const SRC_T* source,
                               __global float* dst, const ewa_pyr_args* args, int dx, int dy,
                               int cx, int cy) {
    float4 border = vload4(0, args->border);
    float4 acc = (float4)(0.f);
    float wsum = 0.f;
    if (cx - 2 >= 0 && cy - 2 >= 0 && cx + 2 < args->src_cols && cy + 2 < args->src_rows) {
        int p = args->src_offset + (cy - 2) * args->src_step + (cx - 2) * CN;
        for (int a = 0; a < 5; ++a) {
            float4 column = (float4)(0.f);
            for (int b = 0; b < 5; ++b) {
                column +=
                    ewa_pyr_taps[b] * ewa_pyr_tap(level, source, p + b * args->src_step + a * CN);
            }
            acc += ewa_pyr_taps[a] * column;
        }
        wsum = 1.f;
    } else {
        int cols[5], rows[5];
        for (int k = 0; k < 5; ++k) {
            cols[k] = ewa_border_index(cx + k - 2, args->src_cols, BORDER);
            rows[k] = ewa_border_index(cy + k - 2, args->src_rows, BORDER);
        }
        for (int b = 0; b < 5; ++b) {
            int j = rows[b];
            for (int a = 0; a < 5; ++a) {
                float w = ewa_pyr_taps[a] * ewa_pyr_taps[b];
                int i = cols[a];
                if (i >= 0 && j >= 0) {
                    acc += w * ewa_pyr_tap(level, source,
                                           args->src_offset + j * args->src_step + i * CN);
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
    ewa_store_float(acc, dst + args->dst_offset + dy * args->dst_step + dx * CN);
}

// Level L+1 from level L (ewa_pyr_tap's `level` or `source`), EWA_PYR_OUT consecutive texels
// of a row (ewa_pyr_down_texel) per work-item. A level's texel i is stored at index i + origin
// (its margin); the work-item ids are stored indices of level L+1 (the first of its texels)
// and rows. Where the taps of all of them lie inside level L, their 5 rows of EWA_PYR_SPAN
// texels are read as float16 vectors and summed down the columns once, the row filter then
// reading those sums: 5 x 3 vector loads for four texels, where each alone read 25 texels.
inline void ewa_pyr_down_item(__global const float* level, __global const SRC_T* source,
                              __global float* dst, const ewa_pyr_args* args) {
    int dx0 = get_global_id(0) * EWA_PYR_OUT;
    int dy = get_global_id(1);
    if (dx0 >= args->dst_cols || dy >= args->dst_rows) return;
    // The first texel's centre tap, a stored index of level L.
    int cx0 = 2 * (dx0 - args->dst_origin) + args->src_origin;
    int cy = 2 * (dy - args->dst_origin) + args->src_origin;
    if (dx0 + EWA_PYR_OUT <= args->dst_cols && cx0 - 2 >= 0 && cy - 2 >= 0 &&
        cy + 2 < args->src_rows && (cx0 - 2) * CN + 16 * EWA_PYR_VECS <= args->src_cols * CN) {
        int p = args->src_offset + (cy - 2) * args->src_step + (cx0 - 2) * CN;
        float16 v[EWA_PYR_VECS];
        for (int i = 0; i < EWA_PYR_VECS; ++i) v[i] = (float16)(0.f);
        for (int b = 0; b < 5; ++b) {
            for (int i = 0; i < EWA_PYR_VECS; ++i) {
                v[i] +=
                    ewa_pyr_taps[b] * ewa_pyr_tap16(level, source, p + b * args->src_step + 16 * i);
            }
        }
        float sums[16 * EWA_PYR_VECS];
        for (int i = 0; i < EWA_PYR_VECS; ++i) vstore16(v[i], i, sums);
        __global float* d = dst + args->dst_offset + dy * args->dst_step + dx0 * CN;
        for (int k = 0; k < EWA_PYR_OUT; ++k) {
            float4 acc = (float4)(0.f);
            for (int a = 0; a < 5; ++a) {
                const float* column = sums + (2 * k + a) * CN;
#if CN == 1
                acc.x += ewa_pyr_taps[a] * column[0];
#elif CN == 3
                acc.xyz += ewa_pyr_taps[a] * vload3(0, column);
#else
                acc += ewa_pyr_taps[a] * vload4(0, column);
#endif
            }
            ewa_store_float(acc, d + k * CN);
        }
        return;
    }
    int n = min(EWA_PYR_OUT, args->dst_cols - dx0);
    for (int k = 0; k < n; ++k) {
        ewa_pyr_down_texel(level, source, dst, args, dx0 + k, dy, cx0 + 2 * k, cy);
    }
}

// Level L+1 from the float level L (ewa_pyr_down_item).
__kernel void ewa_pyr_down(__global const float* src, __global float* dst,
                           const ewa_pyr_args args) {
    ewa_pyr_down_item(src, 0, dst, &args);
}

// Level 1 from the source, whose conversion is level 0 (neither LINEAR nor PREMULTIPLY):
// ewa_pyr_down's texels, from the source's elements (a quarter of level 0's bytes for 8-bit
// images) where ewa_pyr_down would read ewa_pyr_convert's floats. Steps and offsets in
// elements of the source type.
__kernel void ewa_pyr_down_source(__global const SRC_T* src, __global float* dst,
                                  const ewa_pyr_args args) {
    ewa_pyr_down_item(0, src, dst, &args);
}
