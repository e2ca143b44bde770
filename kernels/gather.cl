// Backward EWA gathering (DESIGN.md sections 3 and 5): EWA_GATHER_LANES consecutive output
// pixels per work-item (docs/design.md section 5).
// Build options, besides those of common.cl:
//   DST_T, CONVERT_DST  destination element type and its saturating conversion from float
//                       (CONVERT_DST3, CONVERT_DST4: from float3, float4)
//   MAP_KIND            EWA_MAP_HOMOGRAPHY or EWA_MAP_REMAP
//   PYRAMID             0: exact filter on the source (SRC_T = source type);
//                       1: levels of a float pyramid (SRC_T = float)
//   COUNT_TEXELS        1: also write the number of texels visited per pixel
//   FILTER              EWA_FILTER_GAUSSIAN (its weights read from the `table` argument) or
//                       EWA_FILTER_TABLE (Robidoux, Lanczos: signed weights, computed as
//                       TABLE_CUBIC or TABLE_POLY says; ellipse from K with singular values
//                       >= 1)
//   ANTI_RINGING        table filters, 1: clamp to the range of the positively weighted texels
//   LINEAR, PREMULTIPLY, ONE  the levels' colour space (pyramid.cl): undone at the store
//   RECORD              1: the program is ewa_gather_record's, which runs the gather and
//                       writes down its geometry for a plan (below); 0: ewa_gather and
//                       ewa_gather_replay
#include "common.cl"

#ifndef RECORD
#define RECORD 0
#endif

// A plan's record of the gather's geometry (docs/design.md, section 6): for a homography, the
// Gaussian on the pyramid (ewa_gather_lanes), the set-up's outcome per work-item as a list of
// the filter calls it made, with their arguments, so that ewa_gather_replay makes the same
// calls, in the same order, on another image: the same bits, without the set-up. Each op is
// a word (EWA_OP_*, then the lane in bits 4-6 and the op's flags from bit 8) and its operands.
enum {
    EWA_OP_LANES = 1,    // the work-item as ewa_gather_lanes does it (sky, affine lanes)
    EWA_OP_PIXEL = 2,    // lane l by ewa_gather_pixel
    EWA_OP_WINDOW = 3,   // lane l by ewa_filter_window4: L, x0, y0, u, v, a, b2, c
    EWA_OP_TALL = 4,     // lane l by ewa_filter_tall4: L, x0, y0, n4, u, v, a, b2, c
    EWA_OP_LEVEL = 5,    // lane l by the line path on level L: L; then its calls, then END
    EWA_OP_LWINDOW = 6,  // the line path's window: x0, y0, u, v, a, b2, c
    EWA_OP_LINES = 7,    // the lines' constants (flag 1: by columns): p, q, a, b, c, ratio
    EWA_OP_COLUMNS = 8,  // ewa_gauss_columns (flags: eight, then the lanes in bits 9-16):
                         // col, jb, s0, n_seg
    EWA_OP_RUN_VEC = 9,  // ewa_gauss_run_vec: offset, m, i, j
    EWA_OP_RUN = 10,     // ewa_gauss_run: offset, stride, m, its m weights
    EWA_OP_BORDER = 11,  // CONSTANT's unstored texels: m, i, j
    EWA_OP_END = 12,     // the line path's sums normalised and stored
    EWA_OP_EDGE = 13,    // ewa_gauss_edge: offset, s0, n, its n row weights
};
// Where ewa_gather_record writes: p (0: count only) and the words so far.
typedef struct {
    __global uint* p;
    uint n;
} ewa_rec;
#if RECORD
#define EWA_REC(rec, w)                                   \
    do {                                                  \
        if (rec) {                                        \
            if ((rec)->p) (rec)->p[(rec)->n] = (uint)(w); \
            ++(rec)->n;                                   \
        }                                                 \
    } while (0)
#else
#define EWA_REC(rec, w) ((void)0)
#endif
#define EWA_RECF(rec, f) EWA_REC(rec, as_uint((float)(f)))
#define EWA_OP(op, l, flags) ((uint)(op) | ((uint)(l) << 4) | ((uint)(flags) << 8))

// exp(x) for eight (sixteen) values, each clamped to [-87, 88], where it is a normal float:
// the Gaussian's weights and the differencing's starts and ratios. The algorithm of SLEEF's
// expf, which PoCL's exp compiles to on this CPU (x split as q ln 2 + s, a polynomial of
// degree 6 in s, then the scale 2^q), with the same operations in the same order: on [-87, 88]
// the same bits as exp (checked on 16.8 million arguments). Without exp's tests for NaN, for
// overflow and for underflow, its scale in two halves (for results below float's normal
// range) and its rounding by a conversion: a third fewer instructions. The rounding adds 1.5
// 2^23 (round to nearest even, as the conversion); the product x log2(e) is its own statement
// so that it is rounded first, as exp rounds it, not fused into that sum.
#define EWA_EXP(NAME, T, TI, AS_T)                         \
    inline T NAME(T x) {                                   \
        x = clamp(x, -87.f, 88.f);                         \
        T t = x * 1.442695040888963407359924681001892137f; \
        T m = t + 12582912.f;                              \
        TI q = as_##TI(m) - 0x4B400000;                    \
        T qf = m - 12582912.f;                             \
        T s = fma(qf, -0.693145751953125f, x);             \
        s = fma(qf, -1.428606765330187045e-06f, s);        \
        T u = 0.000198527617612853646278381f;              \
        u = fma(u, s, 0.00139304355252534151077271f);      \
        u = fma(u, s, 0.00833336077630519866943359f);      \
        u = fma(u, s, 0.0416664853692054748535156f);       \
        u = fma(u, s, 0.166666671633720397949219f);        \
        u = fma(u, s, 0.5f);                               \
        u = 1.0f + fma(s * s, u, s);                       \
        return u * AS_T((q << 23) + 0x3f800000);           \
    }
EWA_EXP(ewa_exp8, float8, int8, as_float8)
EWA_EXP(ewa_exp16, float16, int16, as_float16)

#ifndef TABLE_CUBIC
#define TABLE_CUBIC 0  // 1: the table filter is the Keys cubic of CUBIC_B, CUBIC_C (Robidoux)
#endif
#ifndef TABLE_POLY
#define TABLE_POLY 0  // 1: the table filter is the polynomial POLY_0 .. POLY_11 (Lanczos)
#endif

#if TABLE_CUBIC
// The Keys cubic (Mitchell and Netravali's B = CUBIC_B, C = CUBIC_C) at r = sqrt(q), 0 from
// r = 2 on, computed (a square root and a cubic) as the reference's filterWeight does. In the
// texel loops this spares a table's eight scattered loads per row of eight lanes.
#define EWA_CUBIC_NEAR(r)                                   \
    ((((12.f - 9.f * CUBIC_B - 6.f * CUBIC_C) / 6.f * (r) + \
       (-18.f + 12.f * CUBIC_B + 6.f * CUBIC_C) / 6.f) *    \
      (r)) *                                                \
         (r) +                                              \
     (6.f - 2.f * CUBIC_B) / 6.f)
#define EWA_CUBIC_FAR(r)                                                                        \
    ((((-CUBIC_B - 6.f * CUBIC_C) / 6.f * (r) + (6.f * CUBIC_B + 30.f * CUBIC_C) / 6.f) * (r) + \
      (-12.f * CUBIC_B - 48.f * CUBIC_C) / 6.f) *                                               \
         (r) +                                                                                  \
     (8.f * CUBIC_B + 24.f * CUBIC_C) / 6.f)

inline float ewa_cubic_weight(float q) {
    float r = sqrt(clamp(q, 0.f, 4.f));
    float w = r < 1.f ? EWA_CUBIC_NEAR(r) : EWA_CUBIC_FAR(r);
    return q < 4.f ? w : 0.f;
}

// ewa_cubic_weight for eight values.
inline float8 ewa_cubic_weight8(float8 q) {
    float8 r = sqrt(clamp(q, 0.f, 4.f));
    float8 w = select(EWA_CUBIC_FAR(r), EWA_CUBIC_NEAR(r), r < 1.f);
    return select((float8)(0.f), w, q < 4.f);
}
#endif

#if TABLE_POLY
#if EWA_WEIGHT_POLY_DEGREE != 11
#error "EWA_POLY evaluates a polynomial of degree 11"
#endif
// Lanczos's weight by its polynomial in x = q POLY_SCALE - 1 (src/gather/filters.cpp,
// lanczosPolynomial: within 5e-7 of jinc(r) jinc(r z1 / S) in float), 0 from the support on
// (x >= 1): fourteen multiply-adds instead of a table's scattered loads.
// Estrin's scheme (pairs, then the powers x^2 and x^4), so the chain is five multiply-adds deep
// instead of Horner's eleven (the column groups' rows wait on it).
#define EWA_POLY(T, x)                                                                      \
    T x2 = (x) * (x), x4 = x2 * x2;                                                         \
    T p0 = POLY_1 * (x) + POLY_0, p1 = POLY_3 * (x) + POLY_2, p2 = POLY_5 * (x) + POLY_4;   \
    T p3 = POLY_7 * (x) + POLY_6, p4 = POLY_9 * (x) + POLY_8, p5 = POLY_11 * (x) + POLY_10; \
    T q0 = p1 * x2 + p0, q1 = p3 * x2 + p2, q2 = p5 * x2 + p4;                              \
    T poly = (q2 * x4 + q1) * x4 + q0

inline float ewa_poly_weight(float q) {
    float x = fmax(q, 0.f) * POLY_SCALE - 1.f;
    EWA_POLY(float, x);
    return x < 1.f ? poly : 0.f;
}

// ewa_poly_weight for eight values.
inline float8 ewa_poly_weight8(float8 q) {
    float8 x = fmax(q, 0.f) * POLY_SCALE - 1.f;
    EWA_POLY(float8, x);
    return select((float8)(0.f), poly, x < 1.f);
}
#endif

// The filter's weight at q: a table filter's ewa_cubic_weight or ewa_poly_weight, the
// Gaussian's from the table.
inline float ewa_filter_weight(__global const float* table, float table_scale, float q) {
#if TABLE_CUBIC
    return ewa_cubic_weight(q);
#elif TABLE_POLY
    return ewa_poly_weight(q);
#else
    return ewa_table_weight(table, table_scale, EWA_FILTER_TABLE_SIZE - 1, q);
#endif
}

// The inverse map at output pixel (x, y): source position u and Jacobian K = du/dx.
// Returns false when the pixel has no source point (beyond the horizon, invalid map).
#if MAP_KIND == EWA_MAP_HOMOGRAPHY
inline bool ewa_inverse_map(const ewa_gather_args* args, __global const float2* map, int x, int y,
                            float2* u, float4* K) {
    // K = (du/dx, du/dy, dv/dx, dv/dy).
#if BORDER == EWA_BORDER_CONSTANT || BORDER == EWA_BORDER_TRANSPARENT
    return ewa_projective_map(args->N, (float)x, (float)y, u, K);
#else
    // In float where that is exact enough (positions within EWA_FOLD_FROM texels, the common
    // case), else in double and folded near the image.
    if (ewa_projective_map(args->N, (float)x, (float)y, u, K) && fabs(u->x) < EWA_FOLD_FROM &&
        fabs(u->y) < EWA_FOLD_FROM) {
        return true;
    }
    return ewa_projective_map_folded(args->N, args->N_lo, (double)x, (double)y, args->src_cols,
                                     args->src_rows, BORDER, u, K);
#endif
}
#else
inline bool ewa_inverse_map(const ewa_gather_args* args, __global const float2* map, int x, int y,
                            float2* u, float4* K) {
    return ewa_map_at(map, x, y, args->dst_cols, args->dst_rows, args->map_step, u, K);
}
#endif

// The Gaussian over n consecutive texels of a line, stored from t on at the given stride, the
// first at di = i - q from the ellipse's centre along the line (q(di) = (a di + bj) di + qj):
// adds the weighted texels to *sum and the weights to *wsum. Weights come from the table, the
// even and the odd texels are summed apart: nothing chains from texel to texel but two
// additions, so consecutive texels overlap.
// (Recording for a plan, it also writes down the weights, in order: ewa_gauss_run_replay.)
inline void ewa_gauss_run(__global const SRC_T* t, int stride, int n, float di, float a, float bj,
                          float qj, __global const float* table, float table_scale, float4* sum,
                          float* wsum, ewa_rec* rec) {
    float4 s0 = (float4)(0.f), s1 = (float4)(0.f);
    float ws0 = 0.f, ws1 = 0.f;
    int c = 0;
    for (; c + 1 < n; c += 2, di += 2.f) {
        float w0 = ewa_table_weight(table, table_scale, EWA_FILTER_TABLE_SIZE - 1,
                                    (a * di + bj) * di + qj);
        float d1 = di + 1.f;
        float w1 = ewa_table_weight(table, table_scale, EWA_FILTER_TABLE_SIZE - 1,
                                    (a * d1 + bj) * d1 + qj);
        EWA_RECF(rec, w0);
        EWA_RECF(rec, w1);
        s0 += w0 * ewa_load(t, c * stride);
        s1 += w1 * ewa_load(t, (c + 1) * stride);
        ws0 += w0;
        ws1 += w1;
    }
    if (c < n) {
        float w0 = ewa_table_weight(table, table_scale, EWA_FILTER_TABLE_SIZE - 1,
                                    (a * di + bj) * di + qj);
        EWA_RECF(rec, w0);
        s0 += w0 * ewa_load(t, c * stride);
        ws0 += w0;
    }
    *sum += s0 + s1;
    *wsum += ws0 + ws1;
}

#if !RECORD
// ewa_gauss_run with the weights it recorded (w, as floats' bits): the same sums.
inline void ewa_gauss_run_replay(__global const SRC_T* t, int stride, int n, __global const uint* w,
                                 float4* sum, float* wsum) {
    float4 s0 = (float4)(0.f), s1 = (float4)(0.f);
    float ws0 = 0.f, ws1 = 0.f;
    int c = 0;
    for (; c + 1 < n; c += 2) {
        float w0 = as_float(w[c]), w1 = as_float(w[c + 1]);
        s0 += w0 * ewa_load(t, c * stride);
        s1 += w1 * ewa_load(t, (c + 1) * stride);
        ws0 += w0;
        ws1 += w1;
    }
    if (c < n) {
        float w0 = as_float(w[c]);
        s0 += w0 * ewa_load(t, c * stride);
        ws0 += w0;
    }
    *sum += s0 + s1;
    *wsum += ws0 + ws1;
}
#endif

// Masks that spread three texels' weights over their channels as the texels lie in memory
// (with EWA_SPREAD4 of common.cl): the first eight elements and the last four.
#define EWA_SPREAD3_LO ((uint8)(0, 0, 0, 1, 1, 1, 2, 2))
#define EWA_SPREAD3_HI ((uint4)(2, 3, 3, 3))
// Three channels as sixteen elements, the last four weighing nothing (shuffle2 with a zero
// vector: indices from 16 on pick its zeros).
#define EWA_SPREAD3_16 ((uint16)(0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 16, 16, 16, 16))
// Eight texels of three channels as sixteen elements and eight.
#define EWA_SPREAD3_8_LO ((uint16)(0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 5))
#define EWA_SPREAD3_8_HI ((uint8)(5, 5, 6, 6, 6, 7, 7, 7))
// Texels a row of ewa_filter_window4 reads from its first: four, or with three channels the
// six that its sixteen elements reach into.
#if CN == 3
#define EWA_WINDOW_READ 6
#else
#define EWA_WINDOW_READ 4
#endif

// Texels per step of ewa_gauss_run_vec: eight single-channel texels fill a float8, four of
// three or four channels a float8 and a float4, or a float16.
#if CN == 1
#define EWA_RUN_STEP 8
typedef float8 ewa_run_weights;  // one weight per texel of a step
#else
#define EWA_RUN_STEP 4
typedef float4 ewa_run_weights;
#endif

// ewa_gauss_run over consecutive texels (stride CN) as vectors: EWA_RUN_STEP texels at a
// time, their CN channels loaded together, their weights exp(-q / 2) - gauss_cut as one
// vector (0 from the cut-off on, so lanes past the run's end weigh nothing). The Gaussian
// comes by forward differencing: q is quadratic along the line, so from one step to the next
// each lane's exp(-q / 2) is multiplied by a ratio that itself changes by one constant factor
// (two multiplications per step, where an exp costs about twenty instructions; the products
// drift from exp by a few float roundings per step, 1e-6 over a long run). Reads the run
// rounded up to a whole number of steps: the caller keeps that inside the stored line.
inline void ewa_gauss_run_vec(__global const SRC_T* t, int n, float di, float a, float bj, float qj,
                              float k, float gauss_cut, float4* sum, float* wsum) {
    const float S = (float)EWA_RUN_STEP;
#if CN == 1
    float8 d = di + (float8)(0.f, 1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f);
    float8 acc = (float8)(0.f), ws = (float8)(0.f);
#else
    float4 d = di + (float4)(0.f, 1.f, 2.f, 3.f);
    float4 ws = (float4)(0.f);
#if CN == 4
    float16 acc = (float16)(0.f);
#else
    float8 acc_a = (float8)(0.f);
    float4 acc_b = (float4)(0.f);
#endif
#endif
    // g: each lane's exp(-q / 2); r: its ratio to the next step's (one exp for both); k: r's
    // own ratio, exp(-a S^2), the same along every line.
#if CN == 1
    float16 e =
        ewa_exp16(-0.5f * (float16)((a * d + bj) * d + qj, a * (2.f * S * d + S * S) + bj * S));
#else
    float8 e =
        ewa_exp8(-0.5f * (float8)((a * d + bj) * d + qj, a * (2.f * S * d + S * S) + bj * S));
#endif
    ewa_run_weights g = e.lo, r = e.hi;
    for (int c = 0; c < n; c += EWA_RUN_STEP) {
        ewa_run_weights w = fmax(g - gauss_cut, 0.f);
        g *= r;
        r *= k;
        ws += w;
#if CN == 1
        acc += w * convert_float8(vload8(0, t + c));
#elif CN == 4
        acc += shuffle(w, EWA_SPREAD4) * convert_float16(vload16(0, t + c * 4));
#else
        // Four texels of three channels: twelve elements, as a float8 and a float4.
        __global const SRC_T* p = t + c * 3;
        acc_a += shuffle(w, EWA_SPREAD3_LO) * convert_float8(vload8(0, p));
        acc_b += shuffle(w, EWA_SPREAD3_HI) * convert_float4(vload4(0, p + 8));
#endif
    }
#if CN == 1
    float4 a4 = acc.lo + acc.hi, w4 = ws.lo + ws.hi;
    (*sum).x += (a4.x + a4.y) + (a4.z + a4.w);
    *wsum += (w4.x + w4.y) + (w4.z + w4.w);
#else
#if CN == 4
    *sum += (acc.s0123 + acc.s4567) + (acc.s89ab + acc.scdef);
#else
    *sum += (float4)(acc_a.s0 + acc_a.s3 + acc_a.s6 + acc_b.s1,
                     acc_a.s1 + acc_a.s4 + acc_a.s7 + acc_b.s2,
                     acc_a.s2 + acc_a.s5 + acc_b.s0 + acc_b.s3, 0.f);
#endif
    *wsum += (ws.s0 + ws.s1) + (ws.s2 + ws.s3);
#endif
}

// The Gaussian's weight of m consecutive texels of a line that the level does not store
// (CONSTANT: they all hold the border value), the first at di = i - q: exp(-q / 2) -
// gauss_cut, eight texels as one float8 exp (the lanes past m weigh nothing).
inline float ewa_gauss_border_weight(int m, float di, float a, float bj, float qj,
                                     float gauss_cut) {
    const float8 lane = (float8)(0.f, 1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f);
    float8 d = di + lane, ws = (float8)(0.f);
    for (int c = 0; c < m; c += 8, d += 8.f) {
        float8 w = fmax(ewa_exp8(-0.5f * ((a * d + bj) * d + qj)) - gauss_cut, 0.f);
        ws += select((float8)(0.f), w, convert_int8((float)c + lane) < (int8)(m));
    }
    float4 w4 = ws.lo + ws.hi;
    return (w4.x + w4.y) + (w4.z + w4.w);
}

// A table filter's weight w on texel value f: the positive part into *sum, *wsum and the
// range *low, *high (for the anti-ringing clamp), the negative lobes' part kept apart.
inline void ewa_add_signed(float w, float4 f, float4* sum, float* wsum, float4* low, float4* high,
                           float4* sum_neg, float* wneg) {
    if (w > 0.f) {
        *sum += w * f;
        *wsum += w;
        *low = fmin(*low, f);
        *high = fmax(*high, f);
    } else {
        *sum_neg += w * f;
        *wneg += w;
    }
}

// ewa_gauss_run for a table filter: its weights, signed (ewa_add_signed).
inline void ewa_table_run(__global const SRC_T* t, int stride, int n, float di, float a, float bj,
                          float qj, __global const float* table, float table_scale, float4* sum,
                          float* wsum, float4* low, float4* high, float4* sum_neg, float* wneg) {
    for (int c = 0; c < n; ++c, di += 1.f) {
        float w = ewa_filter_weight(table, table_scale, (a * di + bj) * di + qj);
        ewa_add_signed(w, ewa_load(t, c * stride), sum, wsum, low, high, sum_neg, wneg);
    }
}

#if BORDER == EWA_BORDER_REFLECT || BORDER == EWA_BORDER_REFLECT_101
// REFLECT's or REFLECT_101's period along a line of n texels (2n, 2n - 2), and *back, where
// a phase s >= n of it is stored: at back - s.
inline int ewa_reflect_period(int n, int* back) {
#if BORDER == EWA_BORDER_REFLECT
    *back = 2 * n - 1;
    return 2 * n;
#else
    *back = max(2 * n - 2, 1);
    return *back;
#endif
}
#endif

// A line's texels as runs stored at consecutive addresses: a run starts at stored texel k and
// steps by dir (1, -1, or 0 where REPLICATE repeats the edge texel); k = -1 for texels not
// stored (CONSTANT's, TRANSPARENT's outside). ewa_run_start finds the run of texel i (the one
// modulo of the line), ewa_run_next the one after a run that reached the image's edge; a run
// never crosses an edge or a reflection, so the loop over it needs no border logic.
inline void ewa_run_start(int i, int n, int* k, int* dir) {
#if BORDER == EWA_BORDER_REPLICATE
    *k = clamp(i, 0, n - 1);
    *dir = i >= 0 && i < n ? 1 : 0;
#elif BORDER == EWA_BORDER_WRAP
    *k = ewa_mod(i, n);
    *dir = 1;
#elif BORDER == EWA_BORDER_REFLECT || BORDER == EWA_BORDER_REFLECT_101
    int back, period = ewa_reflect_period(n, &back);
    int s = ewa_mod(i, period);
    *k = s < n ? s : back - s;
    *dir = n == 1 ? 0 : s < n ? 1 : -1;
#else
    bool inside = i >= 0 && i < n;
    *k = inside ? i : -1;
    *dir = inside ? 1 : 0;
#endif
}

inline void ewa_run_next(int n, int* k, int* dir) {
#if BORDER == EWA_BORDER_WRAP
    *k = 0;
#elif BORDER == EWA_BORDER_REFLECT
    *k = *dir > 0 ? n - 1 : 0;  // the edge texel again, the other way
    *dir = -*dir;
#elif BORDER == EWA_BORDER_REFLECT_101
    *k = *dir > 0 ? n - 2 : *dir < 0 ? 1 : 0;  // the edge texel once, the other way
    *dir = -*dir;
#else
    // From the left of the image into it, or from it past its right edge (i >= n from then).
#if BORDER == EWA_BORDER_REPLICATE
    *k = *dir == 0 ? 0 : n - 1;
#else
    *k = *dir == 0 ? 0 : -1;
#endif
    *dir = *dir == 0 ? 1 : 0;
#endif
}

// Texels of line position i on in the run at (k, dir) before it reaches the image's edge
// (dir 0: before i = 0 if i < 0), capped at left.
inline int ewa_run_length(int i, int n, int k, int dir, int left) {
    return dir > 0 ? min(left, n - k) : dir < 0 ? min(left, k + 1) : i < 0 ? min(left, -i) : left;
}

// Largest q at which ewa_gauss_columns starts or ends a lane: its forward differencing
// multiplies from exp(-q / 2), which must stay a normal float.
#define EWA_COLUMNS_MAX_Q 100.f

// The Gaussian at the first row of eight lines (di0 = first row - q along them), and its
// ratio to the next row's: the start of the forward differencing down their rows
// (ewa_gauss_columns, ewa_gauss_edge), 0 for the lanes not live.
inline void ewa_columns_start(float di0, float a, float8 bj, float8 qj, int8 live, float8* g,
                              float8* r) {
    float16 e = ewa_exp16(-0.5f * (float16)((a * di0 + bj) * di0 + qj, a * (2.f * di0 + 1.f) + bj));
    *g = select((float8)(0.f), e.lo, live);
    *r = select((float8)(0.f), e.hi, live);
}

// ewa_gauss_columns' sums of the columns' channels: acc (and acc2, unused with one channel).
#if CN == 1
#define EWA_COLUMNS_ACC float8
#define EWA_COLUMNS_ACC2 float
#elif CN == 3
#define EWA_COLUMNS_ACC float16
#define EWA_COLUMNS_ACC2 float8
#else
#define EWA_COLUMNS_ACC float16
#define EWA_COLUMNS_ACC2 float16
#endif

// Row i of ewa_gauss_columns (its texels from p): the lanes' weights from the differencing's
// *g, which then steps to the next row, added to *ws, the weighted texels to *acc and *acc2.
inline void ewa_columns_row(__global const SRC_T* p, bool eight, int i, int8 i0, int8 i1, float k,
                            float gauss_cut, float8* g, float8* r, float8* ws, EWA_COLUMNS_ACC* acc,
                            EWA_COLUMNS_ACC2* acc2) {
    float8 w = fmax(*g - gauss_cut, 0.f);
#if BORDER == EWA_BORDER_TRANSPARENT
    w = select((float8)(0.f), w, ((int8)(i) >= i0) & ((int8)(i) <= i1));
#endif
    *g *= *r;
    *r *= k;
    *ws += w;
#if CN == 1
    if (eight) {
        *acc += w * convert_float8(vload8(0, p));
    } else {
        (*acc).lo += w.lo * convert_float4(vload4(0, p));
    }
#elif CN == 3
    if (eight) {
        *acc += shuffle(w, EWA_SPREAD3_8_LO) * convert_float16(vload16(0, p));
        *acc2 += shuffle(w, EWA_SPREAD3_8_HI) * convert_float8(vload8(0, p + 16));
    } else {
        (*acc).lo += shuffle(w.lo, EWA_SPREAD3_LO) * convert_float8(vload8(0, p));
        (*acc2).lo += shuffle(w.lo, EWA_SPREAD3_HI) * convert_float4(vload4(0, p + 8));
    }
#else
    *acc += shuffle(w.lo, EWA_SPREAD4) * convert_float16(vload16(0, p));
    if (eight) *acc2 += shuffle(w.hi, EWA_SPREAD4) * convert_float16(vload16(1, p));
#endif
}

// Eight adjacent columns of a level (lines of an ellipse taller than wide) at once, or the
// first four (`eight` false), rows lo to lo + n - 1 of col (the group's first column): each
// row's texels of the columns lie at consecutive addresses, read as vectors, one lane per
// column. Lane l weighs its texels by exp(-q / 2) - gauss_cut, q = (a di + bj) di + qj with
// di = di0 + i at row lo + i, by forward differencing as ewa_gauss_run_vec (k = exp(-a)):
// rows outside its own line's interval have q beyond the cut-off and weigh nothing
// (TRANSPARENT's cut lines: rows [i0, i1] only). A lane that is not live weighs nothing;
// live lanes keep q <= EWA_COLUMNS_MAX_Q at rows lo and lo + n - 1 (the caller checks). Rows
// beyond the level's n_rows come as the border mode stores them (ewa_run_start: runs up, down
// or repeated); CONSTANT's unstored ones weigh the border value.
inline void ewa_gauss_columns(__global const SRC_T* col, int step, int n_rows, int lo, int n,
                              float di0, float a, float8 bj, float8 qj, int8 live, int8 i0, int8 i1,
                              bool eight, float k, float gauss_cut, float4 border, float4* sum,
                              float* wsum) {
    float8 g, r;
    ewa_columns_start(di0, a, bj, qj, live, &g, &r);
    float8 ws = (float8)(0.f), wb = (float8)(0.f);
    EWA_COLUMNS_ACC acc = (EWA_COLUMNS_ACC)(0.f);
    EWA_COLUMNS_ACC2 acc2 = (EWA_COLUMNS_ACC2)(0.f);
    int row = lo, dir = 1;
    bool inside = lo >= 0 && lo + n <= n_rows;
    if (!inside) ewa_run_start(lo, n_rows, &row, &dir);
    for (int i = 0; i < n;) {
        int end = i + (inside ? n : ewa_run_length(lo + i, n_rows, row, dir, n - i));
        if (row >= 0) {
            __global const SRC_T* p = col + row * step;
            int p_step = dir * step;
            // One loop for eight columns, one for four: no test of `eight` per row.
            if (eight) {
                for (; i < end; ++i, p += p_step) {
                    ewa_columns_row(p, true, i, i0, i1, k, gauss_cut, &g, &r, &ws, &acc, &acc2);
                }
            } else {
                for (; i < end; ++i, p += p_step) {
                    ewa_columns_row(p, false, i, i0, i1, k, gauss_cut, &g, &r, &ws, &acc, &acc2);
                }
            }
        } else {
            for (; i < end; ++i) {  // CONSTANT's unstored rows: the border value's weight
                wb += fmax(g - gauss_cut, 0.f);
                g *= r;
                r *= k;
            }
        }
        ewa_run_next(n_rows, &row, &dir);
    }
#if CN == 1
    float4 a4 = acc.lo + acc.hi;
    (*sum).x += (a4.x + a4.y) + (a4.z + a4.w);
#elif CN == 3
    if (eight) {
        *sum += (float4)((acc.s012 + acc.s345) + (acc.s678 + acc.s9ab) +
                             ((float3)(acc.scde) + (float3)(acc.sf, acc2.s01)) +
                             (acc2.s234 + acc2.s567),
                         0.f);
    } else {
        *sum += (float4)((acc.s012 + acc.s345) + ((float3)(acc.s67, acc2.s0) + acc2.s123), 0.f);
    }
#else
    acc += acc2;
    *sum += (acc.s0123 + acc.s4567) + (acc.s89ab + acc.scdef);
#endif
    float4 b4 = wb.lo + wb.hi, w4 = ws.lo + ws.hi;
    float b = (b4.x + b4.y) + (b4.z + b4.w);
    *sum += b * border;
    *wsum += (w4.x + w4.y) + (w4.z + w4.w) + b;
}

#if BORDER == EWA_BORDER_REPLICATE
// REPLICATE: up to eight lines past the level's left or right edge (by columns), which all
// read the edge column `col`: its rows lo to lo + n - 1 (beyond the level, the edge rows)
// weighed by the lines' weights summed per row, the Gaussian coming down each line by
// ewa_gauss_columns' differencing. One product a row where each line was a run of its own.
// (Recording for a plan, it also writes down the row weights: ewa_gauss_edge_replay.)
inline void ewa_gauss_edge(__global const SRC_T* col, int step, int n_rows, int lo, int n,
                           float di0, float a, float8 bj, float8 qj, int8 live, float k,
                           float gauss_cut, float4* sum, float* wsum, ewa_rec* rec) {
    float8 g, r;
    ewa_columns_start(di0, a, bj, qj, live, &g, &r);
    float4 s = (float4)(0.f);
    float ws = 0.f;
    for (int i = 0; i < n; ++i) {
        float8 w = fmax(g - gauss_cut, 0.f);
        g *= r;
        r *= k;
        float4 w4 = w.lo + w.hi;
        float wr = (w4.x + w4.y) + (w4.z + w4.w);
        EWA_RECF(rec, wr);
        s += wr * ewa_load(col, clamp(lo + i, 0, n_rows - 1) * step);
        ws += wr;
    }
    *sum += s;
    *wsum += ws;
}

#if !RECORD
// ewa_gauss_edge with the row weights it recorded (w, as floats' bits): the same sums.
inline void ewa_gauss_edge_replay(__global const SRC_T* col, int step, int n_rows, int lo, int n,
                                  __global const uint* w, float4* sum, float* wsum) {
    float4 s = (float4)(0.f);
    float ws = 0.f;
    for (int i = 0; i < n; ++i) {
        float wr = as_float(w[i]);
        s += wr * ewa_load(col, clamp(lo + i, 0, n_rows - 1) * step);
        ws += wr;
    }
    *sum += s;
    *wsum += ws;
}
#endif
#endif

#if FILTER == EWA_FILTER_TABLE
// ewa_filter_weight for eight values of q, lane by lane. The table filters' weights are
// always computed (filterWeightOptions sets TABLE_CUBIC or TABLE_POLY for each).
#if !TABLE_CUBIC && !TABLE_POLY
#error "a table filter needs TABLE_CUBIC or TABLE_POLY"
#endif
inline float8 ewa_filter_weight8(float8 q) {
#if TABLE_CUBIC
    return ewa_cubic_weight8(q);
#else
    return ewa_poly_weight8(q);
#endif
}

// A table filter's sums over rows of eight (`eight`) or four consecutive texels, lane by lane:
// the signed weights' sum of the texels (s: one element per channel of each lane's texel, as
// they lie in memory), the positive and the negative weights apart (wp, wn) and, for the
// anti-ringing clamp, the range of the texels of positive weight (lo, hi). The negative
// lobes' part of the texels is not kept apart: ewa_filter_level redoes the level without the
// vector paths where EWA_MAX_NEGATIVE_SHARE binds (only where a footprint is cut).
typedef struct {
#if CN == 1
    float8 s, lo, hi;
#elif CN == 3
    float16 s, lo, hi;  // the first sixteen of the 24 elements
    float8 s2, lo2, hi2;
#else
    float16 s, lo, hi;  // the first four texels, then the last four
    float16 s2, lo2, hi2;
#endif
    float8 wp, wn;
} ewa_table_sums;

inline void ewa_table_sums_init(ewa_table_sums* t) {
#if CN == 1
    t->s = (float8)(0.f);
    t->lo = (float8)(INFINITY);
    t->hi = (float8)(-INFINITY);
#else
    t->s = (float16)(0.f);
    t->lo = (float16)(INFINITY);
    t->hi = (float16)(-INFINITY);
#if CN == 3
    t->s2 = (float8)(0.f);
    t->lo2 = (float8)(INFINITY);
    t->hi2 = (float8)(-INFINITY);
#else
    t->s2 = (float16)(0.f);
    t->lo2 = (float16)(INFINITY);
    t->hi2 = (float16)(-INFINITY);
#endif
#endif
    t->wp = t->wn = (float8)(0.f);
}

// The range of the texels f (of vector type T) whose weights w are positive, into lo and hi.
// The other texels are made NaN first, so that each bound is a plain comparison's select,
// which x86 does in one instruction (minps, maxps keep the bound where the texel is NaN);
// fmin and fmax add two instructions for their NaN rule, and a mask on the comparison adds
// two. A NaN texel of positive weight leaves the range as it is too.
#define EWA_RANGE_ADD(T, lo, hi, f, w)                \
    do {                                              \
        T masked_ = select((T)(NAN), (f), (w) > 0.f); \
        lo = select(lo, masked_, masked_ < lo);       \
        hi = select(hi, masked_, masked_ > hi);       \
    } while (0)

// Adds the eight (or four) consecutive texels at p, lane l weighed by w[l] (signed; lanes past
// the four weigh nothing then). Always inlined: the sums stay in registers from row to row
// (a call kept them in memory, each row loading and storing all of them).
inline __attribute__((always_inline)) void ewa_table_sums_add(ewa_table_sums* t,
                                                              __global const SRC_T* p, bool eight,
                                                              float8 w) {
#if CN == 1
    float8 f = eight ? convert_float8(vload8(0, p))
                     : (float8)(convert_float4(vload4(0, p)), (float4)(0.f));
    t->s += w * f;
#if ANTI_RINGING
    EWA_RANGE_ADD(float8, t->lo, t->hi, f, w);
#endif
#elif CN == 3
    float16 f, w0 = shuffle(w, EWA_SPREAD3_8_LO);
    if (eight) {
        f = convert_float16(vload16(0, p));
        float8 f2 = convert_float8(vload8(0, p + 16)), w2 = shuffle(w, EWA_SPREAD3_8_HI);
        t->s2 += w2 * f2;
#if ANTI_RINGING
        EWA_RANGE_ADD(float8, t->lo2, t->hi2, f2, w2);
#endif
    } else {
        f = (float16)(convert_float8(vload8(0, p)), convert_float4(vload4(0, p + 8)),
                      (float4)(0.f));
    }
    t->s += w0 * f;
#if ANTI_RINGING
    EWA_RANGE_ADD(float16, t->lo, t->hi, f, w0);
#endif
#else
    float16 f = convert_float16(vload16(0, p)), w0 = shuffle(w.lo, EWA_SPREAD4);
    t->s += w0 * f;
#if ANTI_RINGING
    EWA_RANGE_ADD(float16, t->lo, t->hi, f, w0);
#endif
    if (eight) {
        float16 f2 = convert_float16(vload16(1, p)), w2 = shuffle(w.hi, EWA_SPREAD4);
        t->s2 += w2 * f2;
#if ANTI_RINGING
        EWA_RANGE_ADD(float16, t->lo2, t->hi2, f2, w2);
#endif
    }
#endif
}

// The channels' totals of ewa_table_sums' elements under the reduction OP (+, fmin, fmax), as
// a float4 (unused channels 0).
#if CN == 4
#define EWA_SUMS_FOLD(OP, a, b)                                \
    OP(OP(OP((a).s0123, (a).s4567), OP((a).s89ab, (a).scdef)), \
       OP(OP((b).s0123, (b).s4567), OP((b).s89ab, (b).scdef)))
#elif CN == 3
#define EWA_SUMS_FOLD(OP, a, b)                                                       \
    (float4)(OP(OP(OP((a).s012, (a).s345), OP((a).s678, (a).s9ab)),                   \
                OP(OP((a).scde, (float3)((a).sf, (b).s01)), OP((b).s234, (b).s567))), \
             0.f)
#else
#define EWA_SUMS_FOLD(OP, a, b)                              \
    (float4)(OP(OP(OP((a).s0, (a).s1), OP((a).s2, (a).s3)),  \
                OP(OP((a).s4, (a).s5), OP((a).s6, (a).s7))), \
             0.f, 0.f, 0.f)
#endif
// The first four texels' elements alone: EWA_SUMS_FOLD where the last four were never added
// to (their half of its tree is then 0, or the range's identity, so the same values).
#if CN == 4
#define EWA_SUMS_FOLD_FOUR(OP, a) OP(OP((a).s0123, (a).s4567), OP((a).s89ab, (a).scdef))
#elif CN == 3
#define EWA_SUMS_FOLD_FOUR(OP, a) (float4)(OP(OP((a).s012, (a).s345), OP((a).s678, (a).s9ab)), 0.f)
#else
#define EWA_SUMS_FOLD_FOUR(OP, a) EWA_SUMS_FOLD(OP, a, a)
#endif
#define EWA_ADD(x, y) ((x) + (y))

// The sums folded over the lanes into ewa_filter_level's: the signed sum of the texels into
// *sum, the positive and negative weights into *wsum and *wneg, the range into *low, *high.
// eight: whether any row of eight texels was added (else only the first four texels' sums).
inline void ewa_table_sums_fold(const ewa_table_sums* t, bool eight, float4* sum, float* wsum,
                                float4* low, float4* high, float* wneg) {
    float4 p4 = t->wp.lo + t->wp.hi, n4 = t->wn.lo + t->wn.hi;
#if CN == 1
    *sum += EWA_SUMS_FOLD(EWA_ADD, t->s, t->s);
#else
    *sum += eight ? EWA_SUMS_FOLD(EWA_ADD, t->s, t->s2) : EWA_SUMS_FOLD_FOUR(EWA_ADD, t->s);
#endif
    *wsum += (p4.x + p4.y) + (p4.z + p4.w);
    *wneg += (n4.x + n4.y) + (n4.z + n4.w);
#if ANTI_RINGING
#if CN == 1
    *low = fmin(*low, EWA_SUMS_FOLD(fmin, t->lo, t->lo));
    *high = fmax(*high, EWA_SUMS_FOLD(fmax, t->hi, t->hi));
#else
    *low = fmin(*low, eight ? EWA_SUMS_FOLD(fmin, t->lo, t->lo2) : EWA_SUMS_FOLD_FOUR(fmin, t->lo));
    *high =
        fmax(*high, eight ? EWA_SUMS_FOLD(fmax, t->hi, t->hi2) : EWA_SUMS_FOLD_FOUR(fmax, t->hi));
#endif
#endif
}

// ewa_gauss_columns for a table filter: lane l weighs row lo + i of its column by
// ewa_filter_weight8 at q = (a di + bj) di + qj, di = di0 + i, inside its line's interval
// [i0, i1] (rows outside it weigh nothing), the texels' signed sum into *sum (ewa_table_sums).
// The rows go in chunks of EWA_TABLE_CHUNK: q computed afresh at a chunk's first row and by
// differencing from there (two additions a row, a few ulp off at most over a chunk), so any
// row span will do; the chunk's weights first, each row's a chain of its own from its q (the
// square root or the polynomial, then the mask) that overlaps with the others', then the
// sums, which then wait on no weight.
#define EWA_TABLE_CHUNK 16
inline void ewa_table_columns(__global const SRC_T* col, int step, int n_rows, int lo, int n,
                              float di0, float a, float8 bj, float8 qj, int8 live, int8 i0, int8 i1,
                              bool eight, float4 border, float4* sum, float* wsum, float4* low,
                              float4* high, float* wneg) {
    ewa_table_sums t;
    ewa_table_sums_init(&t);
    // CONSTANT's unstored rows: the border value's weight, and its largest.
    float8 wb = (float8)(0.f), bp = wb;
    int row = lo, dir = 1;
    bool inside = lo >= 0 && lo + n <= n_rows;
    if (!inside) ewa_run_start(lo, n_rows, &row, &dir);
    for (int i = 0; i < n;) {
        int end = i + (inside ? n : ewa_run_length(lo + i, n_rows, row, dir, n - i));
        __global const SRC_T* p = col + max(row, 0) * step;
        int p_step = dir * step;
        while (i < end) {
            int m = min(end - i, EWA_TABLE_CHUNK);
            float8 w[EWA_TABLE_CHUNK];
            // q at the chunk's first row, then by differencing (its step grows by 2a a row).
            // Rows outside a line's interval have q beyond the support, where the weight is 0:
            // only TRANSPARENT's cut lines need their interval's mask.
            float di = di0 + (float)i;
            float8 qr = (a * di + bj) * di + qj, dq = a * (2.f * di + 1.f) + bj;
            for (int r = 0; r < m; ++r) {
                float8 wr = ewa_filter_weight8(qr);
                qr += dq;
                dq += 2.f * a;
#if BORDER == EWA_BORDER_TRANSPARENT
                w[r] =
                    select((float8)(0.f), wr, live & ((int8)(i + r) >= i0) & ((int8)(i + r) <= i1));
#else
                w[r] = select((float8)(0.f), wr, live);
#endif
                t.wp += fmax(w[r], 0.f);
                t.wn += fmin(w[r], 0.f);
            }
            if (row >= 0) {
                // One loop per group width, so that each keeps its sums in registers.
                if (eight) {
                    for (int r = 0; r < m; ++r, p += p_step) ewa_table_sums_add(&t, p, true, w[r]);
                } else {
                    for (int r = 0; r < m; ++r, p += p_step) ewa_table_sums_add(&t, p, false, w[r]);
                }
            } else {
                for (int r = 0; r < m; ++r) {
                    wb += w[r];
                    bp = fmax(bp, w[r]);
                }
            }
            i += m;
        }
        ewa_run_next(n_rows, &row, &dir);
    }
    ewa_table_sums_fold(&t, true, sum, wsum, low, high, wneg);  // the border rows' weights too
    float4 b4 = wb.lo + wb.hi;
    *sum += ((b4.x + b4.y) + (b4.z + b4.w)) * border;
#if ANTI_RINGING
    if (any(bp > 0.f)) {
        *low = fmin(*low, border);
        *high = fmax(*high, border);
    }
#endif
}

// Rows [0, n) of ewa_table_window from p, eight texels each; with `second`, eight more from
// p + 8 texels, their weights from adx2 and bdx2.
inline __attribute__((always_inline)) void ewa_table_window_rows(__global const SRC_T* p, int step,
                                                                 int n, bool second, float dy,
                                                                 float8 adx, float8 bdx,
                                                                 float8 adx2, float8 bdx2, float c,
                                                                 ewa_table_sums* t) {
    for (int r = 0; r < n; ++r, p += step, dy += 1.f) {
        float8 w = ewa_filter_weight8(adx + (bdx + c * dy) * dy);
        t->wp += fmax(w, 0.f);
        t->wn += fmin(w, 0.f);
        ewa_table_sums_add(t, p, true, w);
        if (second) {
            float8 w2 = ewa_filter_weight8(adx2 + (bdx2 + c * dy) * dy);
            t->wp += fmax(w2, 0.f);
            t->wn += fmin(w2, 0.f);
            ewa_table_sums_add(t, p + 8 * CN, true, w2);
        }
    }
}

// Whether ewa_table_window takes an ellipse of half-extents hx, hy (level texels), |V| = det
// and cut-off r^2, whose window is `width` columns by n rows: up to 8 x 8 texels always, up
// to 16 x 16 where the window is at most three times the ellipse's area (beyond that the
// lines, which visit the ellipse's texels alone, cost less).
inline bool ewa_table_window_fits(float hx, float hy, int width, int n, float det, float cutoff2) {
    return hx <= 8.f && hy <= 8.f &&
           ((hx <= 4.f && hy <= 4.f) || (float)(width * n) <= 3.f * M_PI_F * cutoff2 * sqrt(det));
}

// ewa_table_window_fits for eight ellipses.
inline int8 ewa_table_window_fits8(float8 hx, float8 hy, int8 width, int8 n, float8 det,
                                   float cutoff2) {
    return (hx <= 8.f) & (hy <= 8.f) &
           (((hx <= 4.f) & (hy <= 4.f)) |
            (convert_float8(width * n) <= 3.f * M_PI_F * cutoff2 * sqrt(det)));
}

// Rows [0, n) of a four-wide ewa_table_window from p: two rows' weights as one float8 (lanes
// 0-3 row r, 4-7 row r + 1), each texel's weight as ewa_table_window_rows computes it.
inline __attribute__((always_inline)) void ewa_table_window_rows4(__global const SRC_T* p, int step,
                                                                  int n, float dy, float8 adx,
                                                                  float8 bdx, float c,
                                                                  ewa_table_sums* t) {
    const float8 pair = (float8)(0.f, 0.f, 0.f, 0.f, 1.f, 1.f, 1.f, 1.f);
    const int8 second = (int8)(0, 0, 0, 0, -1, -1, -1, -1);
    for (int r = 0; r < n; r += 2, p += 2 * step, dy += 2.f) {
        float8 d = dy + pair;
        float8 w = ewa_filter_weight8(adx + (bdx + c * d) * d);
        w = select(w, (float8)(0.f), second & (int8)(r + 1 >= n));  // no row r + 1
        t->wp += fmax(w, 0.f);
        t->wn += fmin(w, 0.f);
        // Each row's four weights in lanes 0-3, none beyond (a four-wide add may read them).
        ewa_table_sums_add(t, p, false, (float8)(w.lo, (float4)(0.f)));
        if (r + 1 < n) ewa_table_sums_add(t, p + step, false, (float8)(w.hi, (float4)(0.f)));
    }
}

// A table filter over the window of n rows from y0 and `width` columns (4, 8 or 16) from x0
// of a stored level (all inside it), with the ellipse q = (a dx + b2 dy) dx + c dy^2 around
// (u, v): each row's weights ewa_filter_weight8 as one vector per eight texels (0 beyond the
// support), its texels summed as ewa_table_row's, and the sums folded once. ewa_filter_level's
// path for the ellipses that fit (magnified, unwarped and mildly minified pixels: the clamp
// keeps the ellipse a texel wide, so its support spans four texels or more), with no per-line
// set-up and no fold per line.
inline void ewa_table_window(__global const SRC_T* level, int step, int x0, int y0, int n,
                             int width, float u, float v, float a, float b2, float c, float4* sum,
                             float* wsum, float4* low, float4* high, float* wneg) {
    ewa_table_sums t;
    ewa_table_sums_init(&t);
    const int8 lane = (int8)(0, 1, 2, 3, 4, 5, 6, 7);
    float8 dx = ((float)x0 - u) + convert_float8(lane), dx2 = dx + 8.f;
    float8 adx = a * dx * dx, bdx = b2 * dx;
    __global const SRC_T* p = level + y0 * step + x0 * CN;
    float dy = (float)y0 - v;
    // One loop per width, so that each keeps its sums in registers.
    if (width == 16) {
        ewa_table_window_rows(p, step, n, true, dy, adx, bdx, a * dx2 * dx2, b2 * dx2, c, &t);
        ewa_table_sums_fold(&t, true, sum, wsum, low, high, wneg);
    } else if (width == 8) {
        ewa_table_window_rows(p, step, n, false, dy, adx, bdx, adx, bdx, c, &t);
        ewa_table_sums_fold(&t, true, sum, wsum, low, high, wneg);
    } else {
        // Lanes 4-7 repeat columns 0-3, for the second row of each pair.
        float8 dx4 = ((float)x0 - u) + convert_float8(lane & 3);
        ewa_table_window_rows4(p, step, n, dy, a * dx4 * dx4, b2 * dx4, c, &t);
        ewa_table_sums_fold(&t, false, sum, wsum, low, high, wneg);
    }
}

// Whether a window's positive and negative weights wpos, wneg leave the negative lobes' bound
// unbound (it does not bind inside a level; the line path applies it): their sum into *wsum.
inline bool ewa_table_window_bound(float wpos, float wneg, float* wsum) {
    if (wneg < 0.f && -EWA_MAX_NEGATIVE_SHARE * wpos / wneg < 1.f) return false;
    *wsum = wpos + wneg;
    return true;
}

// ewa_table_window's sums as ewa_filter_level returns them (the signed sum into *acc, the range
// into *lo, *hi, the weight into *wsum), or false where the negative lobes' bound would bind
// (it does not inside a level; the line path then applies it).
inline bool ewa_table_window_level(__global const SRC_T* level, int step, int x0, int y0, int n,
                                   int width, float u, float v, float a, float b2, float c,
                                   float4* acc, float4* lo, float4* hi, float* wsum) {
    float4 sum = (float4)(0.f), low = (float4)(INFINITY), high = (float4)(-INFINITY);
    float wpos = 0.f, wneg = 0.f;
    ewa_table_window(level, step, x0, y0, n, width, u, v, a, b2, c, &sum, &wpos, &low, &high,
                     &wneg);
    if (!ewa_table_window_bound(wpos, wneg, wsum)) return false;
    *acc = sum;
    *lo = low;
    *hi = high;
    return true;
}

// ewa_table_run along a stored row, forwards, eight texels at a time (the last four where
// only they are left), as ewa_table_columns sums its rows: lane l weighs texel c + l. Reads
// n rounded up to a multiple of four texels from t.
inline void ewa_table_row(__global const SRC_T* t, int n, float di, float a, float bj, float qj,
                          float4* sum, float* wsum, float4* low, float4* high, float* wneg) {
    ewa_table_sums s;
    ewa_table_sums_init(&s);
    const int8 lane = (int8)(0, 1, 2, 3, 4, 5, 6, 7);
    for (int c = 0; c < n; c += 8) {
        float8 d = (di + (float)c) + convert_float8(lane);
        float8 w = ewa_filter_weight8((a * d + bj) * d + qj);
        w = select((float8)(0.f), w, lane < (int8)(n - c));
        s.wp += fmax(w, 0.f);
        s.wn += fmin(w, 0.f);
        ewa_table_sums_add(&s, t + c * CN, n - c > 4, w);
    }
    ewa_table_sums_fold(&s, true, sum, wsum, low, high, wneg);
}
#endif

// Whether any lane of a mask (each 0 or -1) is set, without a branch: PoCL compiles any() of
// an int8 to a test and a branch per pair of lanes.
inline bool ewa_any8(int8 m) {
    int4 a = m.lo | m.hi;
    int2 b = a.lo | a.hi;
    return (b.x | b.y) < 0;
}

// Which of eight lines (dj as bj = 2 b dj, qj = c dj^2) have q > EWA_COLUMNS_MAX_Q at row
// lo or at row lo + n - 1 (rows at di = row - q along them): too far for ewa_gauss_columns's
// differencing to start or end there.
inline int8 ewa_columns_far(int lo, int n, float q, float a, float8 bj, float8 qj) {
    float8 dlo = (float8)((float)lo - q), dhi = (float8)((float)(lo + n - 1) - q);
    return ((a * dlo + bj) * dlo + qj > EWA_COLUMNS_MAX_Q) |
           ((a * dhi + bj) * dhi + qj > EWA_COLUMNS_MAX_Q);
}

// The rows from the first to the last of the live lines' intervals [i0, i1].
inline void ewa_rows_of_lines(int8 i0, int8 i1, int8 live, int* lo, int* hi) {
    int8 lo8 = select((int8)(INT_MAX), i0, live), hi8 = select((int8)(INT_MIN), i1, live);
    int4 lo4 = min(lo8.lo, lo8.hi), hi4 = max(hi8.lo, hi8.hi);
    *lo = min(min(lo4.x, lo4.y), min(lo4.z, lo4.w));
    *hi = max(max(hi4.x, hi4.y), max(hi4.z, hi4.w));
}

// ewa_line_interval (common.cl) for the eight lines dj[0..7] at once, as vectors: each line's
// set-up is a dependent chain (square root, roundings) that then overlaps with the others'.
inline void ewa_line_intervals8(float8 dj, float q, float b_over_a, float a_r2, float inv_det,
                                float inv_a, int* i0s, int* i1s) {
    float8 disc = a_r2 - dj * dj * inv_det;
    float8 centre = q - b_over_a * dj, half_w = sqrt(fmax(disc, 0.f)) * inv_a;
    int8 i0v = ewa_ceil_int8(centre - half_w), i1v = ewa_floor_int8(centre + half_w);
    i1v = select(i1v, i0v - 1, disc < 0.f);  // no texel on that line
    vstore8(i0v, 0, i0s);
    vstore8(i1v, 0, i1s);
}

// A level position p along an axis of n stored texels moved where the border mode shows the
// same texels, the way the general path's runs index them (ewa_run_start): WRAP by whole
// periods n into [0, n); REFLECT, REFLECT_101 by whole periods (2n, 2n - 2), then mirrored
// into the image, which flips the sign of *flip. Other modes: p as it is. So that the
// window paths also take ellipses over the image's periodic copies.
inline float ewa_fold_level(float p, int n, float* flip) {
#if BORDER == EWA_BORDER_WRAP
    return p - (float)n * floor(p / (float)n);
#elif BORDER == EWA_BORDER_REFLECT || BORDER == EWA_BORDER_REFLECT_101
    int back, period = ewa_reflect_period(n, &back);
    float s = p - (float)period * floor(p / (float)period);
    if (s < (float)n) return s;
    *flip = -*flip;
    return (float)back - s;
#else
    return p;
#endif
}

// ewa_fold_level for eight positions, each with its own n; *flip is -1 where mirrored.
// Positions already on the image, [0, n), are their own fold: the divisions are skipped
// when every lane is.
inline float8 ewa_fold_level8(float8 p, float8 n, float8* flip) {
#if BORDER == EWA_BORDER_WRAP || BORDER == EWA_BORDER_REFLECT || BORDER == EWA_BORDER_REFLECT_101
    if (!any(p < 0.f | p >= n)) return p;
#endif
#if BORDER == EWA_BORDER_WRAP
    return p - n * floor(p / n);
#elif BORDER == EWA_BORDER_REFLECT || BORDER == EWA_BORDER_REFLECT_101
#if BORDER == EWA_BORDER_REFLECT
    float8 period = 2.f * n, back = period - 1.f;
#else
    float8 period = fmax(2.f * n - 2.f, 1.f), back = period;
#endif
    float8 s = p - period * floor(p / period);
    int8 mirrored = s >= n;
    *flip = select(*flip, -*flip, mirrored);
    return select(s, back - s, mirrored);
#else
    return p;
#endif
}

// ewa_filter_window4's sums for its sixteen weights w (row by row): adds the weighted texels
// to *acc and returns the weights' sum.
inline float ewa_window4_sum(__global const SRC_T* level, int step, int x0, int y0, float16 w,
                             float4* acc) {
    __global const SRC_T* p = level + y0 * step + x0 * CN;
#if CN == 4
    float16 s = shuffle(w, EWA_SPREAD4) * convert_float16(vload16(0, p));
    s += shuffle(w, EWA_SPREAD4 + 4u) * convert_float16(vload16(0, p + step));
    s += shuffle(w, EWA_SPREAD4 + 8u) * convert_float16(vload16(0, p + 2 * step));
    s += shuffle(w, EWA_SPREAD4 + 12u) * convert_float16(vload16(0, p + 3 * step));
    *acc += (s.s0123 + s.s4567) + (s.s89ab + s.scdef);
#elif CN == 3
    // Each row of twelve elements read as sixteen (EWA_WINDOW_READ keeps them in the row),
    // the last four weighing nothing; the four texels' sums folded at the end.
    const float16 none = (float16)(0.f);
    float16 s = shuffle2(w, none, EWA_SPREAD3_16) * convert_float16(vload16(0, p));
    s += shuffle2(w, none, EWA_SPREAD3_16 + 4u) * convert_float16(vload16(0, p + step));
    s += shuffle2(w, none, EWA_SPREAD3_16 + 8u) * convert_float16(vload16(0, p + 2 * step));
    s += shuffle2(w, none, EWA_SPREAD3_16 + 12u) * convert_float16(vload16(0, p + 3 * step));
    *acc += (float4)((s.s012 + s.s345) + (s.s678 + s.s9ab), 0.f);
#else
    float16 t =
        (float16)(convert_float4(vload4(0, p)), convert_float4(vload4(0, p + step)),
                  convert_float4(vload4(0, p + 2 * step)), convert_float4(vload4(0, p + 3 * step)));
    float16 s = w * t;
    float8 s8 = s.lo + s.hi;
    float4 s4 = s8.lo + s8.hi;
    (*acc).x += (s4.x + s4.y) + (s4.z + s4.w);
#endif
    float8 w8 = w.lo + w.hi;
    float4 w4 = w8.lo + w8.hi;
    return (w4.x + w4.y) + (w4.z + w4.w);
}

// The texel (0 to 7) of each element of elements 8 j to 8 j + 7 of a run of eight texels.
inline __attribute__((always_inline)) uint8 ewa_run_texel(int j) {
    return (uint8)((8 * j) / CN, (8 * j + 1) / CN, (8 * j + 2) / CN, (8 * j + 3) / CN,
                   (8 * j + 4) / CN, (8 * j + 5) / CN, (8 * j + 6) / CN, (8 * j + 7) / CN);
}

// Which of two alternating weights (0 or 1) each element of run j of eight elements weighs
// with, where a run's texels alternate k = 2 taps; all 0 for k = 1.
inline __attribute__((always_inline)) uint8 ewa_run_parity(int j, int k) {
    return ewa_run_texel(j) & (uint8)((uint)(k - 1));
}

// Elements 8 j to 8 j + 7 of a run of eight texels whose first four start at a, the last four
// at b.
inline __attribute__((always_inline)) float8 ewa_split_run(__global const SRC_T* a,
                                                           __global const SRC_T* b, int j) {
    int e = 8 * j, four = 4 * CN;  // the first four texels' elements
    if (e + 8 <= four) return convert_float8(vload8(0, a + e));
    if (e >= four) return convert_float8(vload8(0, b + e - four));
    // Odd CN: the first four texels end, and the last four start, half-way through.
    return (float8)(convert_float4(vload4(0, a + e)), convert_float4(vload4(0, b)));
}

// Where the eight lanes' 4 x 4 windows have the same sixteen weights w (an unrotated affine
// warp whose lanes sit at the same fraction of a texel: the identity, integer shifts, exact
// halvings) and lie k = 1 or 2 texels apart on one row: lane l's window starts at texel k l
// from p. Tap (r, c) of the eight lanes is then a run of texels along row r. For k = 1 each
// tap weighs eight consecutive texels; for k = 2 the taps (c, c + 1) weigh sixteen, lane l's
// two at texels 2 l and 2 l + 1, folded at the end. Each row is read as runs of eight
// elements (vload8) and summed with one weight, or two alternating, per element; sums[l]
// gets lane l's weighted sum (the weights' sum is w's, the same for every lane).
#define EWA_WINDOW_LANES(NAME, K)                                                             \
    inline void NAME(__global const SRC_T* p, int step, float16 w, float4* sums) {            \
        float8 acc[K * CN];                                                                   \
        _Pragma("unroll") for (int j = 0; j < K * CN; ++j) acc[j] = (float8)(0.f);            \
        float wr[16];                                                                         \
        vstore16(w, 0, wr);                                                                   \
        _Pragma("unroll") for (int r = 0; r < 4; ++r) {                                       \
            _Pragma("unroll") for (int m = 0; m < 4 / K; ++m) {                               \
                __global const SRC_T* run = p + r * step + m * K * CN;                        \
                float2 pair = (float2)(wr[4 * r + m * K], wr[4 * r + m * K + K - 1]);         \
                /* Element e of run j of eight belongs to texel (8 j + e) / CN. */            \
                _Pragma("unroll") for (int j = 0; j < K * CN; ++j) {                          \
                    acc[j] +=                                                                 \
                        shuffle(pair, ewa_run_parity(j, K)) * convert_float8(vload8(j, run)); \
                }                                                                             \
            }                                                                                 \
        }                                                                                     \
        float s[K * 8 * CN];                                                                  \
        _Pragma("unroll") for (int j = 0; j < K * CN; ++j) vstore8(acc[j], j, s);             \
        _Pragma("unroll") for (int l = 0; l < EWA_GATHER_LANES; ++l) {                        \
            float4 sum = (float4)(0.f);                                                       \
            _Pragma("unroll") for (int t = 0; t < K; ++t) {                                   \
                sum += ewa_lane_texel(s + (K * l + t) * CN);                                  \
            }                                                                                 \
            sums[l] = sum;                                                                    \
        }                                                                                     \
    }
// A texel's CN floats from private memory, as float4 (channels beyond CN zero).
inline float4 ewa_lane_texel(const float* e) {
#if CN == 4
    return vload4(0, e);
#elif CN == 3
    return (float4)(vload3(0, e), 0.f);
#else
    return (float4)(e[0], 0.f, 0.f, 0.f);
#endif
}
EWA_WINDOW_LANES(ewa_window_lanes1, 1)
EWA_WINDOW_LANES(ewa_window_lanes2, 2)

// An affine warp's sixteen weights of a 4 x 4 window without a cross term, exp(-a dx^2 / 2)
// exp(-c dy^2 / 2) - gauss_cut (0 below), for the columns' offsets dx from the centre and the
// rows' factors `row` (spread over the columns), and their sum into *wsum.
inline float16 ewa_separable_weights(const ewa_gather_args* args, float4 dx, float16 row,
                                     float* wsum) {
    float4 col = exp(-0.5f * args->uniform_ellipse[0] * dx * dx);
    float16 w = fmax(shuffle(col, EWA_REPEAT4) * row - args->gauss_cut, 0.f);
    float8 w8 = w.lo + w.hi;
    float4 w4 = w8.lo + w8.hi;
    *wsum = (w4.x + w4.y) + (w4.z + w4.w);
    return w;
}

// How eight lanes' windows on one row, starting at texels x0, at offsets dx from their
// lanes' centres, share their weights: EWA_SHARE_ONE_APART or EWA_SHARE_TWO_APART where every
// lane sits at one fraction of a texel, one or two texels apart (the identity, integer
// shifts, exact halvings); EWA_SHARE_TWO where the even lanes sit at one fraction and the odd
// lanes at another, each set one texel apart (exact doublings); 0 otherwise.
enum { EWA_SHARE_ONE_APART = 1, EWA_SHARE_TWO_APART = 2, EWA_SHARE_TWO = 3 };
inline int ewa_lanes_share(int8 x0, float8 dx) {
    const int8 lane = (int8)(0, 1, 2, 3, 4, 5, 6, 7);
    int8 apart = x0 - (int8)(x0.s0);
    int k = apart.s1;
    if ((k == 1 || k == 2) && all(apart == k * lane) && all(dx == (float8)(dx.s0))) return k;
    if (all(x0.even - (int4)(x0.s0) == lane.lo) && all(x0.odd - (int4)(x0.s1) == lane.lo) &&
        all(dx.even == (float4)(dx.s0)) && all(dx.odd == (float4)(dx.s1))) {
        return EWA_SHARE_TWO;
    }
    return 0;
}

// ewa_window_lanes for an exact doubling: the even lanes' 4 x 4 windows have the weights we
// and lie one texel apart from pe, the odd lanes' have wo, one texel apart from po (all on one
// row). Tap (r, c) of the eight lanes is the even lanes' run of four texels, then the odd
// lanes' (ewa_split_run), each four with its set's weight; sums[l] gets lane l's weighted sum.
inline void ewa_window_lanes_split(__global const SRC_T* pe, __global const SRC_T* po, int step,
                                   float16 we, float16 wo, float4* sums) {
    float8 acc[CN];
#pragma unroll
    for (int j = 0; j < CN; ++j) acc[j] = (float8)(0.f);
    float wr[2][16];
    vstore16(we, 0, wr[0]);
    vstore16(wo, 0, wr[1]);
#pragma unroll
    for (int r = 0; r < 4; ++r) {
#pragma unroll
        for (int c = 0; c < 4; ++c) {
            float2 pair = (float2)(wr[0][4 * r + c], wr[1][4 * r + c]);
#pragma unroll
            for (int j = 0; j < CN; ++j) {
                acc[j] += shuffle(pair, ewa_run_texel(j) >> 2) *
                          ewa_split_run(pe + r * step + c * CN, po + r * step + c * CN, j);
            }
        }
    }
    float s[8 * CN];
#pragma unroll
    for (int j = 0; j < CN; ++j) vstore8(acc[j], j, s);
#pragma unroll
    for (int i = 0; i < 8; ++i) sums[i < 4 ? 2 * i : 2 * (i - 4) + 1] = ewa_lane_texel(s + i * CN);
}

#if FILTER == EWA_FILTER_TABLE

// A window's weights (ewa_table_window: n rows by `width` columns, the ellipse
// q = (a dx + b2 dy) dx + c dy^2, (dx0, dy0) the first tap's offset from the centre) as
// ewa_table_window computes them, row r's at wt + 16 r (0 past `width`), and their positive
// and negative sums.
inline __attribute__((always_inline)) void ewa_table_window_weights(int n, int width, float dx0,
                                                                    float dy0, float a, float b2,
                                                                    float c, float* wt, float* wpos,
                                                                    float* wneg) {
    const int8 lane = (int8)(0, 1, 2, 3, 4, 5, 6, 7);
    float8 dx = dx0 + convert_float8(lane), dx2 = dx + 8.f;
    float8 adx = a * dx * dx, bdx = b2 * dx, adx2 = a * dx2 * dx2, bdx2 = b2 * dx2;
    int8 in = lane < (int8)(width);  // a four-wide window's columns
    float8 wp = (float8)(0.f), wn = (float8)(0.f);
    float dy = dy0;
    for (int r = 0; r < n; ++r, dy += 1.f) {
        float8 w = select((float8)(0.f), ewa_filter_weight8(adx + (bdx + c * dy) * dy), in);
        vstore8(w, 2 * r, wt);
        wp += fmax(w, 0.f);
        wn += fmin(w, 0.f);
        if (width == 16) {
            float8 w2 = ewa_filter_weight8(adx2 + (bdx2 + c * dy) * dy);
            vstore8(w2, 2 * r + 1, wt);
            wp += fmax(w2, 0.f);
            wn += fmin(w2, 0.f);
        }
    }
    float4 p4 = wp.lo + wp.hi, n4 = wn.lo + wn.hi;
    *wpos = (p4.x + p4.y) + (p4.z + p4.w);
    *wneg = (n4.x + n4.y) + (n4.z + n4.w);
}

// Where the eight lanes' windows (ewa_table_window: n rows by `width` columns, one ellipse
// q = (a dx + b2 dy) dx + c dy^2) lie on one row and fall into sets that share their weights,
// the eight lanes' taps (r, c) are runs of texels along row r, summed with one weight per set
// (an affine warp's identity, integer shifts and exact halvings and doublings):
// - phases 1: every lane at one fraction of a texel, k = 1 or 2 texels apart; lane l's window
//   starts at texel k l from p, and (dx0, dy0) is its first tap's offset from its centre. Each
//   tap's eight lanes are one run of eight texels (k = 2: two passes of four lanes, taps c
//   and c + 1 alternating, lane l's pair at the run's texels 2 l and 2 l + 1, added at the
//   end).
// - phases 2 (k = 1): the even lanes at one fraction, one texel apart from p, and the odd
//   lanes at another, one texel apart from p2 (dx1 their offset): each tap's run is the even
//   lanes' four texels, then the odd lanes' four, each four with its set's weight.
// Each set's weights are computed once, as ewa_table_window computes them; a tap past the
// support (its weights 0) is skipped, and where a tap's weights are positive every texel of
// its run joins the anti-ringing range by a plain compare-select. Writes each lane's signed
// sum and range of positively weighted texels (sums, lows, highs) and its set's weight sum;
// false where the negative lobes' bound would bind or nothing weighs in a set (with nothing
// written: the lanes then go one by one).
inline __attribute__((always_inline)) bool ewa_table_window_lanes(
    __global const SRC_T* p, __global const SRC_T* p2, int step, int n, int width, int k,
    int phases, float dx0, float dx1, float dy0, float a, float b2, float c, float4* sums,
    float4* lows, float4* highs, float* wsums) {
    float wt[2][16 * 16], wsum[2], wpos, wneg;
    for (int f = 0; f < phases; ++f) {
        ewa_table_window_weights(n, width, f ? dx1 : dx0, dy0, a, b2, c, wt[f], &wpos, &wneg);
        if (!ewa_table_window_bound(wpos, wneg, &wsum[f]) || !(wsum[f] > 0.f)) return false;
    }
    for (int g = 0; g < k; ++g) {  // lanes 8 g / k on: texels 8 g of each run on
        float8 acc[CN], lo[CN], hi[CN];
#pragma unroll
        for (int j = 0; j < CN; ++j) {
            acc[j] = (float8)(0.f);
            lo[j] = (float8)(INFINITY);
            hi[j] = (float8)(-INFINITY);
        }
        __global const SRC_T* row = p + 8 * g * CN;
        __global const SRC_T* row2 = p2;
        for (int r = 0; r < n; ++r, row += step, row2 += step) {
            const float* wr = wt[0] + 16 * r;
            const float* wr2 = wt[phases - 1] + 16 * r;
            for (int t = 0; t < width; t += k) {
                // The run's two weights: alternating taps (phases 1), or the two sets'.
                float2 pair = (float2)(wr[t], phases == 2 ? wr2[t] : wr[t + k - 1]);
                if (pair.x == 0.f && pair.y == 0.f) continue;  // past the support
                __global const SRC_T* run = row + t * CN;
                __global const SRC_T* run2 = row2 + t * CN;
#if ANTI_RINGING
                if (pair.x > 0.f && pair.y > 0.f) {  // every texel in the range: plain bounds
#pragma unroll
                    for (int j = 0; j < CN; ++j) {
                        float8 f = phases == 2 ? ewa_split_run(run, run2, j)
                                               : convert_float8(vload8(j, run));
                        acc[j] += shuffle(pair, phases == 2 ? ewa_run_texel(j) >> 2
                                                            : ewa_run_parity(j, k)) *
                                  f;
                        lo[j] = select(lo[j], f, f < lo[j]);
                        hi[j] = select(hi[j], f, f > hi[j]);
                    }
                    continue;
                }
#endif
#pragma unroll
                for (int j = 0; j < CN; ++j) {
                    float8 f = phases == 2 ? ewa_split_run(run, run2, j)
                                           : convert_float8(vload8(j, run)),
                           w = shuffle(pair,
                                       phases == 2 ? ewa_run_texel(j) >> 2 : ewa_run_parity(j, k));
                    acc[j] += w * f;
#if ANTI_RINGING
                    EWA_RANGE_ADD(float8, lo[j], hi[j], f, w);
#endif
                }
            }
        }
        float s[8 * CN], sl[8 * CN], sh[8 * CN];
#pragma unroll
        for (int j = 0; j < CN; ++j) {
            vstore8(acc[j], j, s);
            vstore8(lo[j], j, sl);
            vstore8(hi[j], j, sh);
        }
        for (int i = 0; i < 8 / k; ++i) {
            // Lane l's texels in the run: k of them from texel k i (phases 1), or one (phases
            // 2: the even lanes' first, then the odd lanes').
            int l = phases == 2 ? (i < 4 ? 2 * i : 2 * (i - 4) + 1) : 8 * g / k + i;
            int e = k * i * CN;
            float4 sum = ewa_lane_texel(s + e), low = ewa_lane_texel(sl + e),
                   high = ewa_lane_texel(sh + e);
            if (k == 2) {
                sum += ewa_lane_texel(s + e + CN);
                low = fmin(low, ewa_lane_texel(sl + e + CN));
                high = fmax(high, ewa_lane_texel(sh + e + CN));
            }
            sums[l] = sum;
            lows[l] = low;
            highs[l] = high;
            wsums[l] = wsum[phases == 2 ? l & 1 : 0];
        }
    }
    return true;
}
#endif

// The Gaussian over the 4 x 4 texels of a stored level from (x0, y0) (all inside it, and each
// row's EWA_WINDOW_READ texels from x0 too), with the ellipse
// q = (a dx + b2 dy) dx + c dy^2 (b2 = 2 b) around (u, v): the sixteen weights
// exp(-q / 2) - gauss_cut, 0 outside the ellipse, as one vector, and each row of four texels
// as one load. ewa_filter_level's path for the ellipses that fit (the common case: the
// pyramid keeps ellipses near a texel wide, and unwarped pixels have small ones), with no
// per-line set-up and no branch per texel. Adds to *acc, returns the weight sum.
inline float ewa_filter_window4(__global const SRC_T* level, int step, int x0, int y0, float u,
                                float v, float a, float b2, float c, float gauss_cut, float cutoff2,
                                float4* acc, int* texels) {
    const float16 col = convert_float16(EWA_REPEAT4), row = convert_float16(EWA_SPREAD4);
    float16 dx = ((float)x0 - u) + col, dy = ((float)y0 - v) + row;
    float16 q = (a * dx + b2 * dy) * dx + c * dy * dy;
    float16 w = fmax(ewa_exp16(-0.5f * q) - gauss_cut, 0.f);
#if COUNT_TEXELS
    int16 inside = q <= cutoff2;  // -1 per texel inside
    int8 i8 = inside.lo + inside.hi;
    int4 i4 = i8.lo + i8.hi;
    *texels -= (i4.x + i4.y) + (i4.z + i4.w);
#endif
    return ewa_window4_sum(level, step, x0, y0, w, acc);
}

// Rows of ewa_filter_tall4's window at most: an ellipse up to EWA_TALL_MAX_ROWS / 2 texels
// high (and four wide) goes there.
#define EWA_TALL_MAX_ROWS 32

// ewa_filter_window4 for an ellipse that fits four columns but not four rows: the four
// columns from x0 over n4 rows from y0 (a multiple of four, all inside the stored level, each
// row's EWA_WINDOW_READ texels too), four rows at a time through ewa_window4_sum. The weights
// exp(-q / 2) - gauss_cut, 0 outside the ellipse, come down the columns by forward
// differencing (q's step from row to row grows by 2c), the four columns as the lanes.
// Returns false, having summed nothing, when a column's q at the first or the last row
// exceeds EWA_COLUMNS_MAX_Q (the differencing would start or end below float's normal range).
inline bool ewa_filter_tall4(__global const SRC_T* level, int step, int x0, int y0, int n4, float u,
                             float v, float a, float b2, float c, float gauss_cut, float4* acc,
                             float* wsum) {
    float4 dx = ((float)x0 - u) + (float4)(0.f, 1.f, 2.f, 3.f);
    float dy0 = (float)y0 - v, dy1 = dy0 + (float)(n4 - 1);
    float4 q0 = (a * dx + b2 * dy0) * dx + c * dy0 * dy0;
    float4 q1 = (a * dx + b2 * dy1) * dx + c * dy1 * dy1;
    if (any(fmax(q0, q1) > EWA_COLUMNS_MAX_Q)) return false;
    float8 e = ewa_exp8(-0.5f * (float8)(q0, b2 * dx + c * (2.f * dy0 + 1.f)));
    float4 g = e.lo, r = e.hi;
    float k = exp(-c);
    float4 sum = (float4)(0.f);
    float ws = 0.f;
    for (int y = y0; y < y0 + n4; y += 4) {
        float4 g1 = g * r, r1 = r * k;
        float4 g2 = g1 * r1, r2 = r1 * k;
        float4 g3 = g2 * r2, r3 = r2 * k;
        float16 w = fmax((float16)(g, g1, g2, g3) - gauss_cut, 0.f);
        g = g3 * r3;
        r = r3 * k;
        ws += ewa_window4_sum(level, step, x0, y, w, &sum);
    }
    *acc += sum;
    *wsum = ws;
    return true;
}

// The line path's terms of q along line j, dj = j - p across from the ellipse's centre:
// q(di) = (a di + bj) di + qj, bj = 2 b dj, qj = c dj^2; for one line, and for eight lines
// from jb on, the eight offsets as well. ewa_filter_level and a plan's replay
// (ewa_gather_replay) both take them from here, so that they have the same bits.
inline void ewa_line_terms(int j, float p, float b, float c, float* bj, float* qj) {
    float dj = (float)j - p;
    *qj = c * dj * dj;
    *bj = 2.f * b * dj;
}

inline float8 ewa_block_offsets(int jb, float p) {
    return ((float)jb - p) + (float8)(0.f, 1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f);
}

inline void ewa_group_terms(float8 djv, int l, float b, float c, float8* bj, float8* qj) {
    float8 dj = djv + (float)l;
    *bj = 2.f * b * dj;
    *qj = c * dj * dj;
}

// Sums w * f over the texels of one level inside the ellipse q = d^T Vinv d <= r^2, with
// Vinv = (a b; b c) from V and its determinant det (passed in: the caller knows it without
// cancellation). The Gaussian's weight is shifted to reach zero at the cut-off
// (exp(-q/2) - exp(-r^2/2)), so it is continuous there: computed as vectors in the window
// and the vector paths (column groups, row runs, CONSTANT's unstored texels), elsewhere read
// from the table (ewa_table_weight), as every table filter's is; a table filter's negative
// part is limited to EWA_MAX_NEGATIVE_SHARE of the positive. Adds to *acc and returns the
// weight sum; *lo, *hi get the range of the texels of positive weight (table filters; for the
// anti-ringing clamp). Level texel (i, j) sits at (u, v) = (i, j) in the level's own units.
inline float ewa_filter_level(__global const SRC_T* level, int rows, int cols, int step, float u,
                              float v, float V00, float V01, float V11, float det, float cutoff2,
                              float4 border, __global const float* table, float table_scale,
                              float gauss_cut, float4* acc, float4* lo, float4* hi, int* texels,
                              ewa_rec* rec) {
    // Positions on the image's periodic copies moved onto the image (a mirror flips the
    // ellipse's tilt): its lines then mostly lie inside it, where the fast paths apply.
    float flip = 1.f;
    u = ewa_fold_level(u, cols, &flip);
    v = ewa_fold_level(v, rows, &flip);
    V01 *= flip;
#if BORDER == EWA_BORDER_CONSTANT
    {
        // The whole ellipse beyond the stored level, by more than a texel (a CONSTANT image
        // seen from outside, the far side of a plane beyond its image): every texel it weighs
        // holds the border value, which is then the normalised sum, without the lines.
        if (ewa_beyond_image(u, v, ewa_half_extent(cutoff2, V00), ewa_half_extent(cutoff2, V11),
                             cols, rows)) {
            *acc = border;
            *lo = border;
            *hi = border;
            return 1.f;
        }
    }
#endif
    // Lines run along the ellipse's longer extent (rows when it is wider than tall, columns
    // otherwise): fewer lines, each longer, and the per-line set-up is what costs.
    bool by_columns = V11 > V00;
    float p = by_columns ? u : v, q = by_columns ? v : u;  // line axis, along-line axis
    float Vpp = by_columns ? V00 : V11, Vqq = by_columns ? V11 : V00;
    int n_lines = by_columns ? cols : rows, n_along = by_columns ? rows : cols;
    int line_stride = by_columns ? CN : step, along_stride = by_columns ? step : CN;

    float inv_det = 1.f / det;
#if FILTER == EWA_FILTER_GAUSSIAN
    {
        // An ellipse within 4 x 4 texels of the stored level: ewa_filter_window4.
        float hx = ewa_half_extent(cutoff2, V00), hy = ewa_half_extent(cutoff2, V11);
        int x0 = ewa_ceil_int(u - hx), y0 = ewa_ceil_int(v - hy);
        if (hx < 2.f && hy < 2.f && x0 >= 0 && y0 >= 0 && x0 + EWA_WINDOW_READ - 1 < cols &&
            y0 + 3 < rows) {
            float4 sum = (float4)(0.f);
            float wa = V11 * inv_det, wb2 = -2.f * V01 * inv_det, wc = V00 * inv_det;
            EWA_REC(rec, EWA_OP(EWA_OP_LWINDOW, 0, 0));
            EWA_REC(rec, x0);
            EWA_REC(rec, y0);
            EWA_RECF(rec, u);
            EWA_RECF(rec, v);
            EWA_RECF(rec, wa);
            EWA_RECF(rec, wb2);
            EWA_RECF(rec, wc);
            float wsum = ewa_filter_window4(level, step, x0, y0, u, v, wa, wb2, wc, gauss_cut,
                                            cutoff2, &sum, texels);
            *acc = sum;
            *lo = sum;
            *hi = sum;
            return wsum;
        }
    }
#endif
#if FILTER == EWA_FILTER_TABLE
    {
        // A small ellipse (ewa_table_window_fits) inside the stored level: ewa_table_window,
        // unless the negative lobes' bound would bind (it does not inside a level). Its
        // texels strictly inside the bounding box, as the weight is 0 from the support on: an
        // unwarped pixel's circle of radius 2 (Robidoux) spans 3 x 3 texels, not 5 x 5.
        float hx = ewa_half_extent(cutoff2, V00), hy = ewa_half_extent(cutoff2, V11);
        int x0 = ewa_floor_int(u - hx) + 1, y0 = ewa_floor_int(v - hy) + 1;
        int nx = ewa_ceil_int(u + hx) - x0, ny = ewa_ceil_int(v + hy) - y0;
        int width = nx > 8 ? 16 : nx > 4 ? 8 : 4;
        float wsum;
        if (ewa_table_window_fits(hx, hy, width, ny, det, cutoff2) && x0 >= 0 && y0 >= 0 &&
            x0 + width <= cols && y0 + ny <= rows &&
            ewa_table_window_level(level, step, x0, y0, ny, width, u, v, V11 * inv_det,
                                   -2.f * V01 * inv_det, V00 * inv_det, acc, lo, hi, &wsum)) {
#if COUNT_TEXELS
            *texels += nx * ny;
#endif
            return wsum;
        }
    }
#endif
    float a = Vpp * inv_det, b = -V01 * inv_det, c = Vqq * inv_det;
#if FILTER == EWA_FILTER_GAUSSIAN
    // The differencing's ratio: ewa_gauss_columns' k (by columns), else ewa_gauss_run_vec's.
    float ratio = exp(-a * (by_columns ? 1.f : (float)(EWA_RUN_STEP * EWA_RUN_STEP)));
    EWA_REC(rec, EWA_OP(EWA_OP_LINES, 0, by_columns));
    EWA_RECF(rec, p);
    EWA_RECF(rec, q);
    EWA_RECF(rec, a);
    EWA_RECF(rec, b);
    EWA_RECF(rec, c);
    EWA_RECF(rec, ratio);
#endif
    float inv_a = 1.f / a, b_over_a = b * inv_a, a_r2 = a * cutoff2;
    float half_p = ewa_half_extent(cutoff2, Vpp);
    int j0 = ewa_ceil_int(p - half_p), j1 = ewa_floor_int(p + half_p);
#if BORDER == EWA_BORDER_TRANSPARENT
    j0 = max(j0, 0);
    j1 = min(j1, n_lines - 1);
#endif
    float wsum, wneg;
    float4 sum, low, high, sum_neg;  // table filters: the negative lobes' part, kept apart
    // Table filters: a second pass without the column groups, whose sums do not keep the
    // negative lobes' part apart, where EWA_MAX_NEGATIVE_SHARE binds after the first.
    int texels0 = *texels;
    bool groups = true;
    for (int pass = 0; pass < 2; ++pass, groups = false) {
        wsum = wneg = 0.f;
        sum = sum_neg = (float4)(0.f);
        low = (float4)(INFINITY);
        high = (float4)(-INFINITY);
        *texels = texels0;
        bool any_grouped = false;
        for (int jb = j0; jb <= j1; jb += 8) {
            // The texels of line j inside the ellipse: a di^2 + 2 b dj di + c dj^2 <= r^2, with
            // di along the line and dj across; eight lines at a time, as vectors (the set-up's
            // latency chain, from the square root to the rounding, then overlaps).
            float8 djv = ewa_block_offsets(jb, p);
            // Eight lines' intervals, then eight empty ones for the columns' shifted read.
            int i0s[16], i1s[16];
            ewa_line_intervals8(djv, q, b_over_a, a_r2, inv_det, inv_a, i0s, i1s);
            vstore8((int8)(1), 1, i0s);
            vstore8((int8)(0), 1, i1s);
            int n_block = min(8, j1 - jb + 1);
            int grouped = 0;  // the block's lines that the column groups filtered, one bit each
            // The block's columns as stored runs of adjacent columns (WRAP: up to the edge, then
            // on from column 0; other modes: those inside the level), eight at a time (or four,
            // where only they are stored or the run has no more), each row's texels of them read
            // as vectors (ewa_gauss_columns, ewa_table_columns), unless a line's Gaussian would
            // start too small for the differencing. The others go line by line.
#if BORDER == EWA_BORDER_WRAP
            for (int l = 0; groups && by_columns && l < n_block;) {
                int col = ewa_mod(jb + l, n_lines);
#elif BORDER == EWA_BORDER_REPLICATE && FILTER == EWA_FILTER_GAUSSIAN
            // REPLICATE: the lines past either edge, which all read the edge column, are a
            // group too (ewa_gauss_edge).
            for (int l = 0; groups && by_columns && l < n_block;) {
                int col = clamp(jb + l, 0, n_lines - 1);
#else
            for (int l = max(-jb, 0); groups && by_columns && l < n_block && jb + l < n_lines;) {
                int col = jb + l;
#endif
                int avail = n_lines - col;
                int n_live = min(n_block - l, avail);
                bool eight = n_live > 4 && avail >= 8;
                n_live = min(n_live, eight ? 8 : 4);
                bool edge = false;  // the lines past an edge (REPLICATE)
#if BORDER == EWA_BORDER_REPLICATE && FILTER == EWA_FILTER_GAUSSIAN
                if (jb + l < 0 || jb + l >= n_lines) {
                    edge = true;
                    n_live = jb + l < 0 ? min(-(jb + l), n_block - l) : n_block - l;
                }
#endif
                if (!edge && !eight && avail < 4) {  // too near the edge for a vector read
                    l += n_live;
                    continue;
                }
                int8 gi0 = vload8(0, i0s + l), gi1 = vload8(0, i1s + l);
#if BORDER == EWA_BORDER_TRANSPARENT
                gi0 = max(gi0, 0);  // as the line path: only the image's texels
                gi1 = min(gi1, n_along - 1);
#endif
                int8 live = ((int8)(0, 1, 2, 3, 4, 5, 6, 7) < (int8)(n_live)) & (gi1 >= gi0);
                float8 bj, qj;
                ewa_group_terms(djv, l, b, c, &bj, &qj);
                int lo, hi;
                ewa_rows_of_lines(gi0, gi1, live, &lo, &hi);
                // Its rows in segments: one where every line's Gaussian stays in float's normal
                // range at the group's first and last row (ewa_columns_far), else segments of
                // 8 / sqrt(a) rows, each for the lines whose rows meet it (the others weigh
                // nothing there): at the default cut-off (r = 2) a line's q is then at most
                // (r + 8)^2 = 100 at the segment's ends. Where even that fails (larger cut-offs)
                // the group goes line by line.
                int seg = ewa_any8(live) ? hi - lo + 1 : 1;  // no line: nothing to read
#if FILTER == EWA_FILTER_GAUSSIAN
                if (ewa_any8(live & ewa_columns_far(lo, seg, q, a, bj, qj))) {
                    seg = clamp((int)(8.f * rsqrt(a)), 4, seg);
                    for (int s0 = lo; s0 <= hi; s0 += seg) {
                        int n_seg = min(seg, hi - s0 + 1);
                        int8 meets = live & (gi0 < s0 + n_seg) & (gi1 >= s0);
                        if (ewa_any8(meets & ewa_columns_far(s0, n_seg, q, a, bj, qj))) {
                            seg = 0;  // line by line
                            break;
                        }
                    }
                }
#endif
                if (seg > 0) {
                    grouped |= ((1 << n_live) - 1) << l;
                    any_grouped = true;
                    for (int s0 = lo; s0 <= hi; s0 += seg) {
                        int n_seg = min(seg, hi - s0 + 1);
                        int8 meets = live & (gi0 < s0 + n_seg) & (gi1 >= s0);
                        if (!ewa_any8(meets)) continue;
#if FILTER == EWA_FILTER_TABLE
                        ewa_table_columns(level + col * CN, along_stride, n_along, s0, n_seg,
                                          (float)s0 - q, a, bj, qj, meets, gi0 - s0, gi1 - s0,
                                          eight, border, &sum, &wsum, &low, &high, &wneg);
#else
#if BORDER == EWA_BORDER_REPLICATE
                        if (edge) {
                            EWA_REC(rec, EWA_OP(EWA_OP_EDGE, 0, 0));
                            EWA_REC(rec, col * CN);
                            EWA_REC(rec, s0);
                            EWA_REC(rec, n_seg);
                            ewa_gauss_edge(level + col * CN, along_stride, n_along, s0, n_seg,
                                           (float)s0 - q, a, bj, qj, meets, ratio, gauss_cut, &sum,
                                           &wsum, rec);
                            continue;
                        }
#endif
#if RECORD
                        int8 bit = meets & (int8)(1, 2, 4, 8, 16, 32, 64, 128);
                        int4 bit4 = bit.lo | bit.hi;
                        int bits = (bit4.x | bit4.y) | (bit4.z | bit4.w);
                        EWA_REC(rec, EWA_OP(EWA_OP_COLUMNS, l, (eight ? 1 : 0) | (bits << 1)));
                        EWA_REC(rec, col);
                        EWA_REC(rec, jb);
                        EWA_REC(rec, s0);
                        EWA_REC(rec, n_seg);
#endif
                        ewa_gauss_columns(level + col * CN, along_stride, n_along, s0, n_seg,
                                          (float)s0 - q, a, bj, qj, meets, gi0 - s0, gi1 - s0,
                                          eight, ratio, gauss_cut, border, &sum, &wsum);
#endif
                    }
#if COUNT_TEXELS
                    int8 n8 = select((int8)(0), gi1 - gi0 + 1, live);
                    int4 n4 = n8.lo + n8.hi;
                    *texels += (n4.x + n4.y) + (n4.z + n4.w);
#endif
                }
                l += n_live;
            }
            for (int l = 0; l < n_block; ++l) {
                if (grouped & (1 << l)) continue;
                int j = jb + l;
                int i0 = i0s[l], i1 = i1s[l];
                if (i1 < i0) continue;
                int line = ewa_border_index(j, n_lines, BORDER);
#if BORDER == EWA_BORDER_TRANSPARENT
                i0 = max(i0, 0);
                i1 = min(i1, n_along - 1);
#endif
                float bj, qj;
                ewa_line_terms(j, p, b, c, &bj, &qj);
                __global const SRC_T* linep = level + (line >= 0 ? line : 0) * line_stride;
                // The line's texels as runs of consecutive stored texels: one run when the line
                // lies inside the image (no modulo then).
                bool inside = line >= 0 && i0 >= 0 && i1 < n_along;
                int k = i0, dir = 1;
                if (!inside) ewa_run_start(i0, n_along, &k, &dir);
                for (int i = i0; i <= i1;) {
                    int m = inside ? i1 - i0 + 1 : ewa_run_length(i, n_along, k, dir, i1 - i + 1);
                    float di = (float)i - q;
                    if (line >= 0 && k >= 0) {
#if FILTER == EWA_FILTER_TABLE
                        // Along a stored row, forwards, with room for the vector reads (and
                        // the negative lobes not needed apart: groups): vectors; otherwise one
                        // texel at a time.
                        if (groups && along_stride == CN && dir > 0 &&
                            k + (m + 3) / 4 * 4 <= n_along) {
                            ewa_table_row(linep + k * CN, m, di, a, bj, qj, &sum, &wsum, &low,
                                          &high, &wneg);
                            any_grouped = true;
                        } else {
                            ewa_table_run(linep + k * along_stride, dir * along_stride, m, di, a,
                                          bj, qj, table, table_scale, &sum, &wsum, &low, &high,
                                          &sum_neg, &wneg);
                        }
#else
                        // Along a stored row, forwards, with room for the last step's lanes:
                        // vectors; otherwise one texel at a time.
                        int span = (m + EWA_RUN_STEP - 1) / EWA_RUN_STEP * EWA_RUN_STEP;
                        if (along_stride == CN && dir > 0 && k + span <= n_along) {
                            EWA_REC(rec, EWA_OP(EWA_OP_RUN_VEC, 0, 0));
                            EWA_REC(rec, (linep - level) + k * CN);
                            EWA_REC(rec, m);
                            EWA_REC(rec, i);
                            EWA_REC(rec, j);
                            ewa_gauss_run_vec(linep + k * CN, m, di, a, bj, qj, ratio, gauss_cut,
                                              &sum, &wsum);
                        } else {
                            EWA_REC(rec, EWA_OP(EWA_OP_RUN, 0, 0));
                            EWA_REC(rec, (linep - level) + k * along_stride);
                            EWA_REC(rec, dir * along_stride);
                            EWA_REC(rec, m);
                            ewa_gauss_run(linep + k * along_stride, dir * along_stride, m, di, a,
                                          bj, qj, table, table_scale, &sum, &wsum, rec);
                        }
#endif
                    } else if (BORDER == EWA_BORDER_CONSTANT) {
                        EWA_REC(rec, EWA_OP(EWA_OP_BORDER, 0, 0));
                        EWA_REC(rec, m);
                        EWA_REC(rec, i);
                        EWA_REC(rec, j);
#if FILTER == EWA_FILTER_TABLE
                        for (int c = 0; c < m; ++c, di += 1.f) {  // the border value's weight
                            float w =
                                ewa_filter_weight(table, table_scale, (a * di + bj) * di + qj);
                            ewa_add_signed(w, border, &sum, &wsum, &low, &high, &sum_neg, &wneg);
                        }
#else
                        float wb = ewa_gauss_border_weight(m, di, a, bj, qj, gauss_cut);
                        sum += wb * border;
                        wsum += wb;
#endif
                    }
                    i += m;
                    ewa_run_next(n_along, &k, &dir);
                }
#if COUNT_TEXELS
                *texels += max(i1 - i0 + 1, 0);
#endif
            }
        }
#if FILTER == EWA_FILTER_TABLE
        // The negative lobes weigh at most EWA_MAX_NEGATIVE_SHARE of the positive weight: where
        // the footprint is cut (TRANSPARENT's edge) they could otherwise cancel it and the
        // normalisation blow up. Continuous in the weights; inside an image it never binds.
        float lambda = wneg < 0.f ? fmin(1.f, -EWA_MAX_NEGATIVE_SHARE * wsum / wneg) : 1.f;
        if (lambda < 1.f && any_grouped) continue;  // the column groups summed both parts
        sum += lambda * sum_neg;
        wsum += lambda * wneg;
#endif
        break;
    }
    *acc = sum;
    *lo = low;
    *hi = high;
    return wsum;
}

// A level's sums normalised by their weight (with ANTI_RINGING, table filters, clamped to the
// range lo..hi of the texels of positive weight): writes *out and returns true, or returns
// false when no texel had weight.
inline bool ewa_normalise(float4 acc, float wsum, float4 lo, float4 hi, float4* out) {
    if (!(wsum > 0.f)) return false;
    *out = acc / wsum;
#if FILTER == EWA_FILTER_TABLE && ANTI_RINGING
    *out = clamp(*out, lo, hi);  // lo <= hi: a positive sum has a positive weight
#endif
    return true;
}

// ewa_filter_level on level L at (u, v) in that level's texels, normalised by the weight:
// writes *out and returns true, or returns false when no texel had weight.
// With ANTI_RINGING (table filters) the result is clamped to the range of the texels of
// positive weight, so the negative lobes cannot overshoot an edge.
inline bool ewa_filter_normalised(__global const SRC_T* levels, const ewa_gather_args* args, int L,
                                  float u, float v, float V00, float V01, float V11, float det,
                                  float4 border, __global const float* table, float4* out,
                                  int* texels, ewa_rec* rec) {
    float4 acc, lo, hi;
    float wsum =
        ewa_filter_level(levels + args->level_offset[L], args->level_rows[L], args->level_cols[L],
                         args->level_step[L], u, v, V00, V01, V11, det, args->cutoff2, border,
                         table, args->table_scale, args->gauss_cut, &acc, &lo, &hi, texels, rec);
    return ewa_normalise(acc, wsum, lo, hi, out);
}

// Filters level L with V given in level-0 texels^2 (pyramid path): V_L = V / 4^L minus the
// variance the pyramid already applied (Gaussian; a table filter keeps its ellipse,
// prefilter_scale 0), floored at args->level_floor.
// Writes the normalised result to *out; returns false when no texel had weight.
inline bool ewa_sample_level(__global const SRC_T* levels, const ewa_gather_args* args, int L,
                             float2 u, float V00, float V01, float V11, float4 border,
                             __global const float* table, float4* out, int* texels) {
    float v00, v01, v11;
    ewa_level_variance(V00, V01, V11, L, args->prefilter_scale, args->level_floor, &v00, &v01,
                       &v11);
    float inv = ldexp(1.f, -L);
    float origin = (float)args->level_origin[L];  // level texel i is stored at i + origin
    return ewa_filter_normalised(levels, args, L, u.x * inv + origin, u.y * inv + origin, v00, v01,
                                 v11, v00 * v11 - v01 * v01, border, table, out, texels, 0);
}

// The two neighbouring levels' results blended by the fractional level t, or the one that had
// weight: writes *result and returns true, or returns false when neither had any.
inline bool ewa_blend_levels(bool has_fine, float4 fine, bool has_coarse, float4 coarse, float t,
                             float4* result) {
    if (has_fine && has_coarse) {
        *result = mix(fine, coarse, t);
    } else if (has_fine || has_coarse) {
        *result = has_fine ? fine : coarse;
    }
    return has_fine || has_coarse;
}

// The fractional level `level` (>= 0; L0 its floor, t the blend towards L0 + 1) filtered for a
// pixel at u with V (and |V|, level-0 texels): level 0 as it is where there is no
// minification, else levels L0 and (t > 0) L0 + 1 blended. Writes *result and returns true,
// or returns false when no texel had weight.
inline bool ewa_sample_levels(__global const SRC_T* levels, const ewa_gather_args* args, float2 u,
                              float V00, float V01, float V11, float detV, float level, int L0,
                              float t, float4 border, __global const float* table, float4* result,
                              int* texels) {
    if (level == 0.f) {
        // No minification to speak of: level 0 as it is (its blur is 0 and V >= R there, so
        // ewa_sample_level would change nothing), without the level set-up.
        return ewa_filter_normalised(levels, args, 0, u.x, u.y, V00, V01, V11, detV, border, table,
                                     result, texels, 0);
    }
    float4 fine, coarse;
    bool has_fine =
        ewa_sample_level(levels, args, L0, u, V00, V01, V11, border, table, &fine, texels);
    bool has_coarse = t > 0.f && ewa_sample_level(levels, args, L0 + 1, u, V00, V01, V11, border,
                                                  table, &coarse, texels);
    return ewa_blend_levels(has_fine, fine, has_coarse, coarse, t, result);
}

// The pyramid path (DESIGN.md 5) for one pixel with source-space variance V (and |V|):
// anisotropy clamp, level choice, the two neighbouring levels blended (EWA_BLENDS_LEVELS;
// else the finer alone). Writes *result and
// returns true, or returns false when no texel had weight; sets *finer, and reads nothing,
// when the level choice needs a level below args->first_level.
inline bool ewa_sample_pyramid(__global const SRC_T* levels, const ewa_gather_args* args, float2 u,
                               float V00, float V01, float V11, float detV, float4 border,
                               __global const float* table, float4* result, int* texels,
                               bool* finer) {
    float lmin;
    float lmin_c = ewa_clamp_anisotropy(&V00, &V01, &V11, &detV, args->max_aniso2, &lmin);
    // Level where the minor axis variance is ~args->level_target texels^2 (less where the
    // clamp widened it: ewa_pyramid_level).
    int top = args->num_levels - 1;
    float level = fmax(ewa_pyramid_level(lmin, lmin_c, args->level_target), 0.f);
    int L0 = min((int)floor(level), top);
    float t = EWA_BLENDS_LEVELS(FILTER) && L0 < top ? level - (float)L0 : 0.f;
    *finer = L0 < args->first_level;
    if (*finer) return false;
    if (L0 == top && level > (float)top) {
        // Past the top level: shrink the ellipse to the size level `top` would have
        // at its finest use; there is no coarser average to fetch.
        float shrink = exp2(2.f * ((float)top - level));
        V00 *= shrink;
        V01 *= shrink;
        V11 *= shrink;
    }
    return ewa_sample_levels(levels, args, u, V00, V01, V11, detV, level, L0, t, border, table,
                             result, texels);
}

// The filtered value back from the levels' colour space (pyramid.cl's ewa_pyr_convert):
// PREMULTIPLY divides colour by alpha (0 where alpha is 0), LINEAR encodes linear light to
// sRGB (once per pixel, exactly; the decoding, per texel, came from a table).
inline float ewa_srgb_encode(float v) {
    float l = clamp(v * (1.f / ONE), 0.f, 1.f);
    l = l <= 0.0031308f ? 12.92f * l : 1.055f * pow(l, 1.f / 2.4f) - 0.055f;
    return l * ONE;
}

inline float4 ewa_encode_colour(float4 f) {
#if PREMULTIPLY
    float a = f.w * (1.f / ONE);
    f.xyz = a > 0.f ? f.xyz / a : (float3)(0.f);
#endif
#if LINEAR
    f.x = ewa_srgb_encode(f.x);
#if CN > 1
    f.y = ewa_srgb_encode(f.y);
    f.z = ewa_srgb_encode(f.z);
#endif
#endif
    return f;
}

// One output pixel (x, band_y) of the band, by the general path: every map, border, filter
// and level case.
inline void ewa_gather_pixel(__global const SRC_T* levels, __global DST_T* dst,
                             __global const float2* map, __global int* texel_counts,
                             const ewa_gather_args* args, __global const float* table, int x,
                             int band_y) {
    int y = args->dst_y0 + band_y;  // the row in the whole destination
    int dst_idx = args->dst_offset + band_y * args->dst_step + x * CN;
    float4 border = vload4(0, args->border);
    int texels = 0;

    // Inverse map and its Jacobian.
    float2 u;
    float4 K;
    bool have = ewa_inverse_map(args, map, x, y, &u, &K);
#if BORDER == EWA_BORDER_TRANSPARENT
    // As cv::warpPerspective: a pixel whose source point falls outside the area the image
    // covers, [-0.5, cols - 0.5) x [-0.5, rows - 0.5), is left alone. (That also keeps the
    // normalisation well conditioned: a good part of the ellipse's weight lies inside.)
    have = have && u.x >= -0.5f && u.y >= -0.5f && u.x < (float)args->src_cols - 0.5f &&
           u.y < (float)args->src_rows - 0.5f;
#endif

    // Source-space variance V (DESIGN.md 3.3; the table filters' ellipse).
    float V00, V01, V11, detV;
    have = have &&
           ewa_source_variance(FILTER, K, args->sigma_h2, args->sigma_r2, &V00, &V01, &V11, &detV);

    float4 result = border;
    bool hit = false;
#if PYRAMID
    bool finer = false;
    hit = have && ewa_sample_pyramid(levels, args, u, V00, V01, V11, detV, border, table, &result,
                                     &texels, &finer);
    if (finer) return;  // a level that is not stored: dst keeps its pixel
#else
    hit = have && ewa_half_extent(args->cutoff2, V00) < EWA_COORD_LIMIT &&
          ewa_half_extent(args->cutoff2, V11) < EWA_COORD_LIMIT &&
          ewa_filter_normalised(levels, args, 0, u.x, u.y, V00, V01, V11, detV, border, table,
                                &result, &texels, 0);
#endif
#if COUNT_TEXELS
    texel_counts[band_y * args->dst_cols + x] = texels;
#endif
#if BORDER == EWA_BORDER_TRANSPARENT
    if (!hit) return;  // a pixel with no weight keeps what dst held
#endif
    ewa_store(dst, dst_idx, ewa_encode_colour(result));
}

#if MAP_KIND == EWA_MAP_HOMOGRAPHY && PYRAMID
// How far below zero, relative to its terms, p2 is where every lane is taken as beyond the
// horizon at once (ewa_lanes_sky): ~100x float's rounding error in it, so ewa_gather_pixel's
// double-precision map agrees.
#define EWA_SKY_MARGIN 1e-3f

// The map's denominator p2 = N20 x + N21 y + N22 at EWA_GATHER_LANES pixels (x, y) of a row,
// and the scale of its terms (ewa_projective_map as vectors).
inline void ewa_lanes_denominator(const float* N, float8 x, float y, float8* p2, float8* p2_scale) {
    *p2 = N[6] * x + N[7] * y + N[8];
    *p2_scale = fabs(N[6] * x) + fabs(N[7] * y) + fabs(N[8]);
}

#if !COUNT_TEXELS
// Every lane far beyond the horizon (the sky of a ground plane): no source point, in float or
// in ewa_gather_pixel's double (p2 is negative by far more than float's error in it). Stores
// the border value in the n lanes from x0 (TRANSPARENT: dst as it is), without the set-up,
// and returns true; false otherwise.
inline bool ewa_lanes_sky(__global DST_T* dst, const ewa_gather_args* args, int x0, int band_y,
                          int n, float8 p2, float8 p2_scale) {
    if (!all(p2 < -EWA_SKY_MARGIN * p2_scale)) return false;
#if BORDER != EWA_BORDER_TRANSPARENT
    float4 sky = ewa_encode_colour(vload4(0, args->border));
    int idx = args->dst_offset + band_y * args->dst_step + x0 * CN;
    if (n == EWA_GATHER_LANES) {
        ewa_store8(dst, idx, sky, sky, sky, sky, sky, sky, sky, sky);
    } else {
        for (int l = 0; l < n; ++l) ewa_store(dst, idx + l * CN, sky);
    }
#endif
    return true;
}
#endif

// The lanes' source points (ux, uy) and which lanes have one that the vector set-up takes: in
// front of the horizon, within EWA_FOLD_FROM texels (the others go to ewa_gather_pixel, whose
// map folds in double) and, TRANSPARENT, on the image (ewa_gather_pixel's test).
inline int8 ewa_lanes_position(const ewa_gather_args* args, float8 x, float y, float8 p2,
                               float8 p2_scale, float8* ux, float8* uy) {
    const float* N = args->N;
    int8 ok = p2 > EWA_HORIZON_EPS * p2_scale;
    *ux = (N[0] * x + N[1] * y + N[2]) / p2;
    *uy = (N[3] * x + N[4] * y + N[5]) / p2;
    ok &= (fabs(*ux) < EWA_FOLD_FROM) & (fabs(*uy) < EWA_FOLD_FROM);
#if BORDER == EWA_BORDER_TRANSPARENT
    ok &= (*ux >= -0.5f) & (*uy >= -0.5f) & (*ux < (float)args->src_cols - 0.5f) &
          (*uy < (float)args->src_rows - 0.5f);
#endif
    return ok;
}

// The anisotropy clamp (ewa_clamp_anisotropy) for eight ellipses: returns the smaller
// eigenvalue after it, *lmin0 before; d = (V00 - V11) / 2.
inline float8 ewa_clamp_anisotropy8(float8* V00, float8* V01, float8* V11, float8* detV, float8 d,
                                    float max_aniso2, float8* lmin0) {
    float8 lmax = 0.5f * (*V00 + *V11) + sqrt(d * d + *V01 * *V01);
    float8 lmin = *detV / lmax;
    int8 clamped = lmax > max_aniso2 * lmin;
    float8 lmin_new = lmax / max_aniso2;
    float8 s = (lmax - lmin_new) / (lmax - lmin);
    *V00 = select(*V00, lmin_new + s * (*V00 - lmin), clamped);
    *V01 = select(*V01, s * *V01, clamped);
    *V11 = select(*V11, lmin_new + s * (*V11 - lmin), clamped);
    *detV = select(*detV, lmax * lmin_new, clamped);
    *lmin0 = lmin;
    return select(lmin, lmin_new, clamped);
}
#endif

#if MAP_KIND == EWA_MAP_HOMOGRAPHY && PYRAMID && FILTER == EWA_FILTER_GAUSSIAN
// 2^e for eight integer exponents within float's normal range (-126 to 127), from its
// exponent bits: exp2's values at these integers, without its polynomial.
inline float8 ewa_pow2i8(int8 e) { return as_float8((e + 127) << 23); }

// A level's ellipse for EWA_GATHER_LANES pixels at level L (as ewa_sample_level): V / 4^L less
// the pyramid's blur, its smallest eigenvalue floored; the inverse's coefficients (a, b2, c)
// of q = (a dx + b2 dy) dx + c dy^2, the bounding half-extents and the position in the level.
// Level 0 keeps V and its determinant as they are (as ewa_sample_pyramid does).
inline void ewa_level_ellipse8(const ewa_gather_args* args, int8 L, float8 ux, float8 uy,
                               float8 V00, float8 V01, float8 V11, float8 detV, float8* a,
                               float8* b2, float8* c, float8* hx, float8* hy, float8* px,
                               float8* py, float8* V) {
    float8 scale = ewa_pow2i8(-2 * L);  // 4^-L
    float8 pre = (1.f - scale) * (args->prefilter_scale / 3.f);
    float8 v00 = V00 * scale - pre, v01 = V01 * scale, v11 = V11 * scale - pre;
    float8 mean = 0.5f * (v00 + v11), d = 0.5f * (v00 - v11);
    float8 lift = fmax(args->level_floor - (mean - sqrt(d * d + v01 * v01)), 0.f);
    v00 += lift;
    v11 += lift;
    int8 base = L == 0;
    v00 = select(v00, V00, base);
    v01 = select(v01, V01, base);
    v11 = select(v11, V11, base);
    float8 det = select(v00 * v11 - v01 * v01, detV, base);
    V[0] = v00;  // the level's V and |V|, for ewa_filter_normalised
    V[1] = v01;
    V[2] = v11;
    V[3] = det;
    float8 inv_det = 1.f / det;
    *a = v11 * inv_det;
    *b2 = -2.f * v01 * inv_det;
    *c = v00 * inv_det;
    *hx = sqrt(args->cutoff2 * v00);
    *hy = sqrt(args->cutoff2 * v11);
    float8 inv = ewa_pow2i8(-L);
    float8 o;
    if (all(L == (int8)(L.s0))) {  // the common case: one level for the eight lanes
        o = (float8)((float)args->level_origin[L.s0]);
    } else {
        float origin[EWA_GATHER_LANES];
        for (int l = 0; l < EWA_GATHER_LANES; ++l) origin[l] = (float)args->level_origin[L[l]];
        o = vload8(0, origin);
    }
    *px = ux * inv + o;
    *py = uy * inv + o;
}

// The host's ellipse of an affine warp (ewa_gather_args.uniform) at its level, as
// ewa_level_ellipse8 gives it, at the lanes' positions (ux, uy).
inline void ewa_uniform_ellipse8(const ewa_gather_args* args, float8 ux, float8 uy, float8* a,
                                 float8* b2, float8* c, float8* hx, float8* hy, float8* px,
                                 float8* py, float8* V) {
    const float* e = args->uniform_ellipse;
    *a = (float8)(e[0]);
    *b2 = (float8)(e[1]);
    *c = (float8)(e[2]);
    *hx = (float8)(e[3]);
    *hy = (float8)(e[4]);
    for (int i = 0; i < 4; ++i) V[i] = (float8)(e[5 + i]);
    *px = ux * e[9] + e[10];
    *py = uy * e[9] + e[10];
}

// Whether each lane's ellipse at level L fits ewa_filter_window4's window inside the stored
// level; *x0, *y0 its first texel.
inline int8 ewa_window_fits8(const ewa_gather_args* args, int8 L, float8 hx, float8 hy, float8* px,
                             float8* py, float8* b2, int8* x0, int8* y0, int8* tall_rows) {
    float8 c, r, flip = (float8)(1.f);
    if (args->uniform || all(L == (int8)(L.s0))) {  // every lane at the same level
        c = (float8)((float)args->level_cols[L.s0]);
        r = (float8)((float)args->level_rows[L.s0]);
    } else {
        float cols[EWA_GATHER_LANES], rows[EWA_GATHER_LANES];
        for (int l = 0; l < EWA_GATHER_LANES; ++l) {
            cols[l] = (float)args->level_cols[L[l]];
            rows[l] = (float)args->level_rows[L[l]];
        }
        c = vload8(0, cols);
        r = vload8(0, rows);
    }
    *px = ewa_fold_level8(*px, c, &flip);  // onto the image, as ewa_fold_level
    *py = ewa_fold_level8(*py, r, &flip);
    *b2 *= flip;
    *x0 = ewa_ceil_int8(*px - hx);
    *y0 = ewa_ceil_int8(*py - hy);
    int8 columns =
        (hx < 2.f) & (*x0 >= 0) & (convert_float8(*x0) + (float)(EWA_WINDOW_READ - 1) < c);
    // ewa_filter_tall4's rows (a multiple of four) where the ellipse is narrow but taller than
    // four rows and they lie inside the level; 0 elsewhere.
    int8 n4 = (ewa_floor_int8(*py + hy) - *y0 + 4) & ~3;
    *tall_rows = select((int8)(0), n4,
                        columns & (hy >= 2.f) & (hy < (float)(EWA_TALL_MAX_ROWS / 2)) & (*y0 >= 0) &
                            (convert_float8(*y0 + n4) <= r));
    return columns & (hy < 2.f) & (*y0 >= 0) & (convert_float8(*y0) + 3.f < r);
}

// The lanes from x0 on that a window path summed (bit l of windowed), normalised and stored
// (ewa_gather_lanes, after its other pixels; a plan's replay the same).
inline void ewa_store_windowed(__global DST_T* dst, const ewa_gather_args* args, int x0, int band_y,
                               int windowed, const float4* sums, const float* weights) {
    int idx = args->dst_offset + band_y * args->dst_step + x0 * CN;
    if (windowed == (1 << EWA_GATHER_LANES) - 1) {  // every lane: one run of pixels
        float4 c[EWA_GATHER_LANES];
#pragma unroll
        for (int l = 0; l < EWA_GATHER_LANES; ++l) c[l] = ewa_encode_colour(sums[l] / weights[l]);
        EWA_STORE8(dst, idx, c);
        return;
    }
    for (int l = 0; l < EWA_GATHER_LANES; ++l) {
        if (windowed & (1 << l)) {
            ewa_store(dst, idx + l * CN, ewa_encode_colour(sums[l] / weights[l]));
        }
    }
}

// EWA_GATHER_LANES consecutive pixels from x0 on (the Gaussian on the pyramid, homography):
// eight lanes far beyond the horizon take the border value at once; otherwise the per-pixel set-up
// (map, variance, anisotropy clamp, level choice, the level's ellipse) as vectors, one pixel per
// lane, then each pixel whose ellipse fits a 4 x 4 window of its level filtered there
// (ewa_filter_window4), or four columns of it (ewa_filter_tall4); the others by the line path on
// their level, and any pixel near a case the set-up leaves out (far positions, the horizon, past
// the top level) by ewa_gather_pixel. The Gaussian filters one level (EWA_BLENDS_LEVELS): nothing
// here blends.
inline void ewa_gather_lanes(__global const SRC_T* levels, __global DST_T* dst,
                             __global const float2* map, __global int* texel_counts,
                             const ewa_gather_args* args, __global const float* table, int x0,
                             int band_y, ewa_rec* rec) {
    const float* N = args->N;
    float8 x = (float)x0 + (float8)(0.f, 1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f);
    float y = (float)(args->dst_y0 + band_y);
    // The map and its Jacobian (ewa_projective_map).
    float8 p2, p2_scale;
    ewa_lanes_denominator(N, x, y, &p2, &p2_scale);
    int n = min(EWA_GATHER_LANES, args->dst_cols - x0);
#if !COUNT_TEXELS
    if (ewa_lanes_sky(dst, args, x0, band_y, n, p2, p2_scale)) {
        EWA_REC(rec, EWA_OP(EWA_OP_LANES, 0, 0));
        return;
    }
#endif
    float8 ux, uy;
    int8 ok = ewa_lanes_position(args, x, y, p2, p2_scale, &ux, &uy);
    int top = args->num_levels - 1;
    int8 L0;
    // The level's ellipse: window coefficients, half-extents, position, V and |V|.
    float8 fa, fb, fc, fhx, fhy, fpx, fpy, fV[4];
    if (args->uniform) {
        // An affine warp: one ellipse for every pixel, planned on the host.
        L0 = (int8)(args->uniform_level);
        ewa_uniform_ellipse8(args, ux, uy, &fa, &fb, &fc, &fhx, &fhy, &fpx, &fpy, fV);
    } else {
        float8 K0 = (N[0] - ux * N[6]) / p2, K1 = (N[1] - ux * N[7]) / p2;
        float8 K2 = (N[3] - uy * N[6]) / p2, K3 = (N[4] - uy * N[7]) / p2;
        // V = s2 K K^T + t2 I and |V| (ewa_gaussian_variance).
        float s2 = args->sigma_h2, t2 = args->sigma_r2;
        float8 V00 = s2 * (K0 * K0 + K1 * K1) + t2, V01 = s2 * (K0 * K2 + K1 * K3);
        float8 V11 = s2 * (K2 * K2 + K3 * K3) + t2;
        float8 detK = K0 * K3 - K1 * K2;
        float8 detV = s2 * s2 * detK * detK + t2 * (V00 + V11 - t2);
        float8 d = 0.5f * (V00 - V11);
        ok &= isfinite(V00 + V11 + detV) & (fmax(fabs(d), fabs(V01)) < 1e18f);
        // Anisotropy clamp and level choice (ewa_sample_pyramid).
        float8 lmin;
        float8 lmin_c = ewa_clamp_anisotropy8(&V00, &V01, &V11, &detV, d, args->max_aniso2, &lmin);
        // ewa_pyramid_level: the level target, divided by the clamp's widening (floored).
        float target = args->level_target;
        float8 aim = fmax(target * (lmin / lmin_c), fmin(EWA_LEVEL_TARGET_MIN, target));
        // The level, floor(max(log2(lmin_c / aim) / 2, 0)) (the Gaussian filters one level),
        // from the ratio's exponent bits: exact, where a float log2 can round up to the next
        // integer just below a power of 4, and cheap, where log2 cost 3% of the ground plane's
        // kernel time. Past the top level (the ratio above 4^top; NaN is not, as its log2 was
        // not): the general path shrinks the ellipse.
        float8 ratio = lmin_c / aim;
        ok &= ~isgreater(ratio, ewa_pow2i8((int8)(2 * top)));
        // Clamped into [0, top] in every lane, also where the set-up failed (a lane beyond the
        // horizon can hold an infinite or NaN ratio): the lanes' level arrays are indexed by it.
        // Below 1 (NaN too) the level is 0.
        L0 = select((int8)(0), clamp(((as_int8(ratio) >> 23) - 127) >> 1, 0, top), ratio >= 1.f);
        ewa_level_ellipse8(args, L0, ux, uy, V00, V01, V11, detV, &fa, &fb, &fc, &fhx, &fhy, &fpx,
                           &fpy, fV);
    }
    // Whether it fits the window.
    int8 fx0, fy0, tall;
    float8 fu = fpx, fv = fpy;  // before the window's fold, for the line path
    int8 fits = ewa_window_fits8(args, L0, fhx, fhy, &fpx, &fpy, &fb, &fx0, &fy0, &tall);
#if !COUNT_TEXELS
    // An affine warp without a cross term whose eight lanes fit their windows on one row in
    // sets that share their weights (ewa_lanes_share: the identity, integer shifts, exact
    // halvings and doublings): a set of sixteen weights for each set, the rows read as runs of
    // texels (ewa_window_lanes1, ewa_window_lanes2, ewa_window_lanes_split).
    if (args->uniform && args->uniform_ellipse[1] == 0.f && n == EWA_GATHER_LANES) {
        float8 fdx = convert_float8(fx0) - fpx;
        int share = ewa_lanes_share(fx0, fdx);
        if (share && all(ok & fits) && L0.s0 >= args->first_level && all(fy0 == (int8)(fy0.s0)) &&
            all(fpy == (float8)(fpy.s0))) {
            const float4 tap = (float4)(0.f, 1.f, 2.f, 3.f);
            float4 dy = ((float)fy0.s0 - fpy.s0) + tap;
            float16 row = shuffle(exp(-0.5f * args->uniform_ellipse[2] * dy * dy), EWA_SPREAD4);
            float wsum0, wsum1;
            float16 w0 = ewa_separable_weights(args, fdx.s0 + tap, row, &wsum0), w1 = w0;
            wsum1 = wsum0;
            if (share == EWA_SHARE_TWO) w1 = ewa_separable_weights(args, fdx.s1 + tap, row, &wsum1);
            if (wsum0 > 0.f && wsum1 > 0.f) {
                int L = L0.s0, step = args->level_step[L];
                __global const SRC_T* p = levels + args->level_offset[L] + fy0.s0 * step;
                float4 sums[EWA_GATHER_LANES];
                if (share == EWA_SHARE_ONE_APART) {
                    ewa_window_lanes1(p + fx0.s0 * CN, step, w0, sums);
                } else if (share == EWA_SHARE_TWO_APART) {
                    ewa_window_lanes2(p + fx0.s0 * CN, step, w0, sums);
                } else {
                    ewa_window_lanes_split(p + fx0.s0 * CN, p + fx0.s1 * CN, step, w0, w1, sums);
                }
                float inv0 = 1.f / wsum0, inv1 = share == EWA_SHARE_TWO ? 1.f / wsum1 : inv0;
                float4 c[EWA_GATHER_LANES];
#pragma unroll
                for (int l = 0; l < EWA_GATHER_LANES; ++l) {
                    c[l] = ewa_encode_colour(sums[l] * (l & 1 ? inv1 : inv0));
                }
                EWA_STORE8(dst, args->dst_offset + band_y * args->dst_step + x0 * CN, c);
                return;
            }
        }
    }
#endif

    // Each pixel: one row of lanes per quantity, the window's position and coefficients
    // (folded onto the image), the line path's position and V.
    int oks[EWA_GATHER_LANES], fitss[EWA_GATHER_LANES], Ls[EWA_GATHER_LANES], fxs[EWA_GATHER_LANES],
        fys[EWA_GATHER_LANES], talls[EWA_GATHER_LANES];
    enum { WX, WY, WA, WB2, WC, PX, PY, V00_, V01_, V11_, DET_, ROWS };
    float f[ROWS][EWA_GATHER_LANES];
    vstore8(ok, 0, oks);
    vstore8(fits, 0, fitss);
    vstore8(tall, 0, talls);
    vstore8(fu, 0, f[PX]);
    vstore8(fv, 0, f[PY]);
    for (int k = 0; k < 4; ++k) vstore8(fV[k], 0, f[V00_ + k]);
    vstore8(L0, 0, Ls);
    vstore8(fx0, 0, fxs);
    vstore8(fy0, 0, fys);
    vstore8(fpx, 0, f[WX]);
    vstore8(fpy, 0, f[WY]);
    vstore8(fa, 0, f[WA]);
    vstore8(fb, 0, f[WB2]);
    vstore8(fc, 0, f[WC]);
    float4 border = vload4(0, args->border);
    // An affine warp without a cross term (the identity, scalings, rotations of an isotropic
    // ellipse): a window's weights are exp(-a dx^2 / 2) exp(-c dy^2 / 2), a column factor
    // times a row factor. The eight lanes' column factors come as two float16 exps, their row
    // factors as two more, or one float4 where the lanes share their row (no rotation), where
    // each window took a float16 exp.
    bool separable = !COUNT_TEXELS && args->uniform && args->uniform_ellipse[1] == 0.f;
    bool shared_row = separable && all(fpy == (float8)(fpy.s0)) && all(fy0 == (int8)(fy0.s0));
    float col_factors[4 * EWA_GATHER_LANES], row_factors[4 * EWA_GATHER_LANES];
    if (separable) {
        // Lanes 0-3, then 4-7, each spread over four columns (or rows).
        const float16 col = convert_float16(EWA_REPEAT4);
        const uint16 lo = EWA_SPREAD4, hi = EWA_SPREAD4 + 4u;
        float a = args->uniform_ellipse[0], c = args->uniform_ellipse[2];
        // Each lane's first column and row, from its centre.
        float8 dx = convert_float8(fx0) - fpx, dy = convert_float8(fy0) - fpy;
        float16 d = shuffle(dx, lo) + col;
        vstore16(ewa_exp16(-0.5f * a * d * d), 0, col_factors);
        d = shuffle(dx, hi) + col;
        vstore16(ewa_exp16(-0.5f * a * d * d), 1, col_factors);
        if (shared_row) {
            float4 e = dy.s0 + col.s0123;
            vstore4(exp(-0.5f * c * e * e), 0, row_factors);
        } else {
            d = shuffle(dy, lo) + col;
            vstore16(ewa_exp16(-0.5f * c * d * d), 0, row_factors);
            d = shuffle(dy, hi) + col;
            vstore16(ewa_exp16(-0.5f * c * d * d), 1, row_factors);
        }
    }
    // The window paths' sums per lane, and which lanes took them.
    float4 sums[EWA_GATHER_LANES];
    float weights[EWA_GATHER_LANES];
    int windowed = 0;
    for (int l = 0; l < n; ++l) {
        int texels = 0;
        if (oks[l] && Ls[l] < args->first_level) continue;  // as ewa_sample_pyramid's *finer
        if (!oks[l]) {
            EWA_REC(rec, EWA_OP(EWA_OP_PIXEL, l, 0));
            ewa_gather_pixel(levels, dst, map, texel_counts, args, table, x0 + l, band_y);
            continue;
        }
        int L = Ls[l];
        float4 sum = (float4)(0.f);
        float wsum = 0.f;
#if !COUNT_TEXELS
        // Narrow but tall: ewa_filter_tall4, normalised and stored after the loop, as the
        // windows.
        if (!fitss[l] && talls[l] > 0 &&
            ewa_filter_tall4(levels + args->level_offset[L], args->level_step[L], fxs[l], fys[l],
                             talls[l], f[WX][l], f[WY][l], f[WA][l], f[WB2][l], f[WC][l],
                             args->gauss_cut, &sum, &wsum) &&
            wsum > 0.f) {
            EWA_REC(rec, EWA_OP(EWA_OP_TALL, l, 0));
            EWA_REC(rec, L);
            EWA_REC(rec, fxs[l]);
            EWA_REC(rec, fys[l]);
            EWA_REC(rec, talls[l]);
            for (int k = WX; k <= WC; ++k) EWA_RECF(rec, f[k][l]);
            sums[l] = sum;
            weights[l] = wsum;
            windowed |= 1 << l;
            continue;
        }
#endif
        if (!fitss[l]) {
            // Set up, but wider than the window: the level by the line path (without
            // ewa_sample_pyramid's set-up).
            float4 result = border;
            EWA_REC(rec, EWA_OP(EWA_OP_LEVEL, l, 0));
            EWA_REC(rec, L);
            bool hit =
                ewa_filter_normalised(levels, args, L, f[PX][l], f[PY][l], f[V00_][l], f[V01_][l],
                                      f[V11_][l], f[DET_][l], border, table, &result, &texels, rec);
            EWA_REC(rec, EWA_OP(EWA_OP_END, l, 0));
#if COUNT_TEXELS
            texel_counts[band_y * args->dst_cols + x0 + l] = texels;
#endif
#if BORDER == EWA_BORDER_TRANSPARENT
            if (!hit) continue;  // no weight: dst keeps its pixel
#endif
            ewa_store(dst, args->dst_offset + band_y * args->dst_step + (x0 + l) * CN,
                      ewa_encode_colour(result));
            continue;
        }
        if (separable) {
            float16 w = shuffle(vload4(l, col_factors), EWA_REPEAT4) *
                        shuffle(vload4(shared_row ? 0 : l, row_factors), EWA_SPREAD4);
            wsum = ewa_window4_sum(levels + args->level_offset[L], args->level_step[L], fxs[l],
                                   fys[l], fmax(w - args->gauss_cut, 0.f), &sum);
        } else {
            EWA_REC(rec, EWA_OP(EWA_OP_WINDOW, l, 0));
            EWA_REC(rec, L);
            EWA_REC(rec, fxs[l]);
            EWA_REC(rec, fys[l]);
            for (int k = WX; k <= WC; ++k) EWA_RECF(rec, f[k][l]);
            wsum = ewa_filter_window4(levels + args->level_offset[L], args->level_step[L], fxs[l],
                                      fys[l], f[WX][l], f[WY][l], f[WA][l], f[WB2][l], f[WC][l],
                                      args->gauss_cut, args->cutoff2, &sum, &texels);
        }
        if (wsum > 0.f) {
#if COUNT_TEXELS
            texel_counts[band_y * args->dst_cols + x0 + l] = texels;
#endif
            // Normalised and stored after the loop, apart from the next pixel's window.
            sums[l] = sum;
            weights[l] = wsum;
            windowed |= 1 << l;
        } else {
            ewa_gather_pixel(levels, dst, map, texel_counts, args, table, x0 + l, band_y);
        }
    }
    ewa_store_windowed(dst, args, x0, band_y, windowed, sums, weights);
}
#endif

#if MAP_KIND == EWA_MAP_HOMOGRAPHY && PYRAMID && FILTER == EWA_FILTER_TABLE
// A table filter's eight lanes from dst index idx on, each normalised from its sums
// (ewa_normalise) and stored as one run (ewa_store8), or nothing stored and false where a
// lane has no weight.
inline __attribute__((always_inline)) bool ewa_store_normalised8(__global DST_T* dst, int idx,
                                                                 float4 border, const float4* sums,
                                                                 const float* wsums,
                                                                 const float4* lows,
                                                                 const float4* highs) {
    float4 c[EWA_GATHER_LANES];
    bool normalised = true;
#pragma unroll
    for (int l = 0; l < EWA_GATHER_LANES; ++l) {
        float4 result = border;
        normalised &= ewa_normalise(sums[l], wsums[l], lows[l], highs[l], &result);
        c[l] = ewa_encode_colour(result);
    }
    if (normalised) EWA_STORE8(dst, idx, c);
    return normalised;
}

// EWA_GATHER_LANES consecutive pixels from x0 on (a table filter on the pyramid, homography):
// the per-pixel set-up of ewa_gather_pixel and ewa_sample_pyramid (map, the table filters'
// ellipse, anisotropy clamp, fractional level) as vectors, one pixel per lane, where a chain
// of scalar square roots, divisions and a log2 per pixel took most of a magnified pixel's
// time; then each pixel's one or two levels filtered and blended as ewa_sample_pyramid does.
// Lanes beyond the horizon, at far positions or past the top level go to ewa_gather_pixel.
inline void ewa_table_lanes(__global const SRC_T* levels, __global DST_T* dst,
                            __global const float2* map, __global int* texel_counts,
                            const ewa_gather_args* args, __global const float* table, int x0,
                            int band_y) {
    const float* N = args->N;
    float8 x = (float)x0 + (float8)(0.f, 1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f);
    float y = (float)(args->dst_y0 + band_y);
    float8 p2, p2_scale;
    ewa_lanes_denominator(N, x, y, &p2, &p2_scale);
    int n = min(EWA_GATHER_LANES, args->dst_cols - x0);
#if !COUNT_TEXELS
    if (ewa_lanes_sky(dst, args, x0, band_y, n, p2, p2_scale)) return;
#endif
    float8 ux, uy;
    int8 ok = ewa_lanes_position(args, x, y, p2, p2_scale, &ux, &uy);
    float8 V00, V01, V11, detV, level;
    int top = args->num_levels - 1;
    if (args->uniform) {
        // An affine warp: the ellipse and the level the host planned (setUniformEllipse).
        const float* e = args->uniform_ellipse;
        V00 = (float8)(e[0]);
        V01 = (float8)(e[1]);
        V11 = (float8)(e[2]);
        detV = (float8)(e[3]);
        level = (float8)(e[4]);
    } else {
        float8 K0 = (N[0] - ux * N[6]) / p2, K1 = (N[1] - ux * N[7]) / p2;
        float8 K2 = (N[3] - uy * N[6]) / p2, K3 = (N[4] - uy * N[7]) / p2;
        // K K^T with its eigenvalues raised to at least 1 (ewa_source_variance).
        V00 = K0 * K0 + K1 * K1;
        V01 = K0 * K2 + K1 * K3;
        V11 = K2 * K2 + K3 * K3;
        float8 detK = K0 * K3 - K1 * K2;
        float8 d = 0.5f * (V00 - V11);
        ok &= fmax(fabs(d), fabs(V01)) < 1e18f;  // else ewa_max_eigenvalue's hypot
        float8 l1 = 0.5f * (V00 + V11) + sqrt(d * d + V01 * V01);
        float8 l2 = select((float8)(0.f), detK * detK / l1, l1 > 0.f);
        float8 c1 = fmax(l1, 1.f), c2 = fmax(l2, 1.f);
        float8 s = select((float8)(0.f), (c1 - c2) / (l1 - l2), l1 > l2);
        V00 = c2 + s * (V00 - l2);
        V01 = s * V01;
        V11 = c2 + s * (V11 - l2);
        detV = c1 * c2;
        ok &= isfinite(V00 + V11 + detV);
        // The anisotropy clamp and the fractional level (ewa_sample_pyramid,
        // ewa_pyramid_level).
        float8 lmin;
        float8 lmin_c = ewa_clamp_anisotropy8(&V00, &V01, &V11, &detV, 0.5f * (V00 - V11),
                                              args->max_aniso2, &lmin);
        float target = args->level_target;
        float8 aim = fmax(target * (lmin / lmin_c), fmin(EWA_LEVEL_TARGET_MIN, target));
        level = fmax(0.5f * log2(lmin_c / aim), 0.f);
        ok &= ~isgreater(level, (float8)((float)top));  // past the top: the general path shrinks
    }
    // Level 0's small ellipses (ewa_filter_level's ewa_table_window, decided as it decides):
    // the position folded onto the level, the window's first texel, rows and width, and the
    // ellipse's coefficients.
    float8 flip = (float8)(1.f);
    float8 c0 = (float8)((float)args->level_cols[0]), r0 = (float8)((float)args->level_rows[0]);
    float8 px = ewa_fold_level8(ux, c0, &flip), py = ewa_fold_level8(uy, r0, &flip);
    float8 hx = sqrt(args->cutoff2 * V00), hy = sqrt(args->cutoff2 * V11);
    int8 wx0 = ewa_floor_int8(px - hx) + 1, wy0 = ewa_floor_int8(py - hy) + 1;
    int8 nx = ewa_ceil_int8(px + hx) - wx0, ny = ewa_ceil_int8(py + hy) - wy0;
    int8 width = select(select((int8)(4), (int8)(8), nx > 4), (int8)(16), nx > 8);
    // (Counting texels, the general path counts them.)
    int8 fits = ok & (level == 0.f) & (args->first_level == 0) &
                ewa_table_window_fits8(hx, hy, width, ny, detV, args->cutoff2) & (wx0 >= 0) &
                (wy0 >= 0) & (convert_float8(wx0 + width) <= c0) &
                (convert_float8(wy0 + ny) <= r0) & (int8)(COUNT_TEXELS ? 0 : -1);
    float8 inv_det = 1.f / detV;
    int oks[EWA_GATHER_LANES], fitss[EWA_GATHER_LANES], wxs[EWA_GATHER_LANES],
        wys[EWA_GATHER_LANES], nys[EWA_GATHER_LANES], widths[EWA_GATHER_LANES];
    float f[12][EWA_GATHER_LANES];
    vstore8(ok, 0, oks);
    vstore8(fits, 0, fitss);
    vstore8(wx0, 0, wxs);
    vstore8(wy0, 0, wys);
    vstore8(ny, 0, nys);
    vstore8(width, 0, widths);
    vstore8(ux, 0, f[0]);
    vstore8(uy, 0, f[1]);
    vstore8(V00, 0, f[2]);
    vstore8(V01, 0, f[3]);
    vstore8(V11, 0, f[4]);
    vstore8(detV, 0, f[5]);
    vstore8(level, 0, f[6]);
    vstore8(px, 0, f[7]);
    vstore8(py, 0, f[8]);
    vstore8(V11 * inv_det, 0, f[9]);
    vstore8(-2.f * (V01 * flip) * inv_det, 0, f[10]);
    vstore8(V00 * inv_det, 0, f[11]);
    float4 border = vload4(0, args->border);
    float4 sums[EWA_GATHER_LANES], lows[EWA_GATHER_LANES], highs[EWA_GATHER_LANES];
    float wsums[EWA_GATHER_LANES];
#if !COUNT_TEXELS
    // An affine warp whose eight lanes fit their windows on one row in sets that share their
    // weights (ewa_lanes_share): the rows read as runs of texels (ewa_table_window_lanes).
    if (args->uniform && n == EWA_GATHER_LANES) {
        float8 wdx = convert_float8(wx0) - px, wdy = convert_float8(wy0) - py;
        int share = ewa_lanes_share(wx0, wdx);
        if (share && all(fits != 0) && all(wy0 == (int8)(wy0.s0)) && all(ny == (int8)(ny.s0)) &&
            all(width == (int8)(width.s0)) && all(flip == (float8)(flip.s0)) &&
            all(wdy == (float8)(wdy.s0))) {
            int step = args->level_step[0];
            __global const SRC_T* p = levels + wy0.s0 * step + wx0.s0 * CN;
            __global const SRC_T* p2 = levels + wy0.s0 * step + wx0.s1 * CN;
            // The ellipse's coefficients, as the lane-by-lane windows take them (below).
            float a = (V11 * inv_det).s0, b2 = (-2.f * (V01 * flip) * inv_det).s0,
                  c = (V00 * inv_det).s0;
            // One call per kind, so that each run's weights are a shuffle by a constant mask.
            bool done =
                share == EWA_SHARE_ONE_APART
                    ? ewa_table_window_lanes(p, p2, step, ny.s0, width.s0, 1, 1, wdx.s0, wdx.s1,
                                             wdy.s0, a, b2, c, sums, lows, highs, wsums)
                : share == EWA_SHARE_TWO_APART
                    ? ewa_table_window_lanes(p, p2, step, ny.s0, width.s0, 2, 1, wdx.s0, wdx.s1,
                                             wdy.s0, a, b2, c, sums, lows, highs, wsums)
                    : ewa_table_window_lanes(p, p2, step, ny.s0, width.s0, 1, 2, wdx.s0, wdx.s1,
                                             wdy.s0, a, b2, c, sums, lows, highs, wsums);
            // wsums[l] > 0 in every lane: the eight are normalised and stored.
            if (done &&
                ewa_store_normalised8(dst, args->dst_offset + band_y * args->dst_step + x0 * CN,
                                      border, sums, wsums, lows, highs)) {
                return;
            }
        }
    }
#endif
    // Level 0's windows first (as ewa_filter_level and ewa_filter_normalised), their sums
    // kept: each is normalised and stored after all of them, so that no pixel's chain from
    // the window's last sum to its store holds up the next window.
    int summed = 0;  // bit l: lane l's window summed (the negative lobes' bound did not bind)
    for (int l = 0; l < n; ++l) {
        if (oks[l] && fitss[l] &&
            ewa_table_window_level(levels, args->level_step[0], wxs[l], wys[l], nys[l], widths[l],
                                   f[7][l], f[8][l], f[9][l], f[10][l], f[11][l], &sums[l],
                                   &lows[l], &highs[l], &wsums[l])) {
            summed |= 1 << l;
        }
    }
    if (summed == (1 << EWA_GATHER_LANES) - 1 &&  // every lane: one run of pixels
        ewa_store_normalised8(dst, args->dst_offset + band_y * args->dst_step + x0 * CN, border,
                              sums, wsums, lows, highs)) {
        return;
    }
    for (int l = 0; l < n; ++l) {
        if (!oks[l]) {
            ewa_gather_pixel(levels, dst, map, texel_counts, args, table, x0 + l, band_y);
            continue;
        }
        float4 result = border;
        // Where the negative lobes' bound binds, or nothing weighs, the general path below.
        if ((summed >> l & 1) && ewa_normalise(sums[l], wsums[l], lows[l], highs[l], &result)) {
            ewa_store(dst, args->dst_offset + band_y * args->dst_step + (x0 + l) * CN,
                      ewa_encode_colour(result));
            continue;
        }
        float lv = f[6][l];
        int L0 = min((int)lv, top);            // lv >= 0: the truncation is the floor
        if (L0 < args->first_level) continue;  // as ewa_sample_pyramid's *finer
        int texels = 0;
        bool hit = ewa_sample_levels(levels, args, (float2)(f[0][l], f[1][l]), f[2][l], f[3][l],
                                     f[4][l], f[5][l], lv, L0, L0 < top ? lv - (float)L0 : 0.f,
                                     border, table, &result, &texels);
#if COUNT_TEXELS
        texel_counts[band_y * args->dst_cols + x0 + l] = texels;
#endif
#if BORDER == EWA_BORDER_TRANSPARENT
        if (!hit) continue;  // a pixel with no weight keeps what dst held
#endif
        ewa_store(dst, args->dst_offset + band_y * args->dst_step + (x0 + l) * CN,
                  ewa_encode_colour(result));
    }
}
#endif

// EWA_GATHER_LANES consecutive output pixels per work-item (docs/design.md section 5).
__kernel void ewa_gather(__global const SRC_T* levels, __global DST_T* dst,
                         __global const float2* map, __global int* texel_counts,
                         const ewa_gather_args args, __global const float* table) {
    int x0 = get_global_id(0) * EWA_GATHER_LANES;
    int band_y = get_global_id(1);
    if (x0 >= args.dst_cols || band_y >= args.band_rows) return;
#if MAP_KIND == EWA_MAP_HOMOGRAPHY && PYRAMID && FILTER == EWA_FILTER_GAUSSIAN
    ewa_gather_lanes(levels, dst, map, texel_counts, &args, table, x0, band_y, 0);
#elif MAP_KIND == EWA_MAP_HOMOGRAPHY && PYRAMID && FILTER == EWA_FILTER_TABLE
    ewa_table_lanes(levels, dst, map, texel_counts, &args, table, x0, band_y);
#else
    int n = min(EWA_GATHER_LANES, args.dst_cols - x0);
    for (int l = 0; l < n; ++l) {
        ewa_gather_pixel(levels, dst, map, texel_counts, &args, table, x0 + l, band_y);
    }
#endif
}

#if MAP_KIND == EWA_MAP_HOMOGRAPHY && PYRAMID && FILTER == EWA_FILTER_GAUSSIAN && !COUNT_TEXELS && \
    BORDER != EWA_BORDER_TRANSPARENT
// The work-item's index in a plan's records: one per EWA_GATHER_LANES pixels of each row of the
// whole destination. records[index] is where its ops start, records[index + 1] where they end.
inline int ewa_record_index(const ewa_gather_args* args, int band_y) {
    return (args->dst_y0 + band_y) * ((args->dst_cols + EWA_GATHER_LANES - 1) / EWA_GATHER_LANES) +
           (int)get_global_id(0);
}

#if RECORD
// ewa_gather on the plan's geometry, writing down the filter calls of each work-item (the
// image it reads is immaterial: no decision depends on a texel). write 0: records[index]
// gets the work-item's count of words; 1: its words go from records[records[index]] on.
__kernel void ewa_gather_record(__global const SRC_T* levels, __global DST_T* dst,
                                __global const float2* map, __global int* texel_counts,
                                const ewa_gather_args args, __global const float* table,
                                __global uint* records, int write) {
    int x0 = get_global_id(0) * EWA_GATHER_LANES;
    int band_y = get_global_id(1);
    if (x0 >= args.dst_cols || band_y >= args.band_rows) return;
    int index = ewa_record_index(&args, band_y);
    ewa_rec rec = {write ? records + records[index] : 0, 0};
    if (args.uniform) {  // an affine warp's lanes: cheap as they are
        EWA_REC(&rec, EWA_OP(EWA_OP_LANES, 0, 0));
        ewa_gather_lanes(levels, dst, map, texel_counts, &args, table, x0, band_y, 0);
    } else {
        ewa_gather_lanes(levels, dst, map, texel_counts, &args, table, x0, band_y, &rec);
    }
    if (!write) records[index] = rec.n;
}
#else
// The float stored in a record's word.
#define EWA_RF(k) as_float(r[k])

// ewa_gather from a plan's records (ewa_gather_record): each work-item makes the filter calls
// its record lists, with their arguments, in their order, and stores as ewa_gather_lanes
// does: the bits of ewa_gather, without the per-pixel set-up.
__kernel void ewa_gather_replay(__global const SRC_T* levels, __global DST_T* dst,
                                __global const float2* map, __global int* texel_counts,
                                const ewa_gather_args args, __global const float* table,
                                __global const uint* records) {
    int x0 = get_global_id(0) * EWA_GATHER_LANES;
    int band_y = get_global_id(1);
    if (x0 >= args.dst_cols || band_y >= args.band_rows) return;
    int index = ewa_record_index(&args, band_y);
    __global const uint* r = records + records[index];
    __global const uint* end = records + records[index + 1];
    float4 border = vload4(0, args.border);
    float4 sums[EWA_GATHER_LANES];
    float weights[EWA_GATHER_LANES];
    int windowed = 0, texels = 0;
    // The line path's pixel: its level, constants and sums.
    int lane = 0, L = 0;
    bool by_columns = false;
    float p = 0.f, q = 0.f, a = 0.f, b = 0.f, c = 0.f, ratio = 0.f;
    float4 sum = (float4)(0.f);
    float wsum = 0.f;
    __global const SRC_T* level = levels;
    int n_along = 0, along_stride = 0;
    while (r < end) {
        uint op = r[0] & 15u;
        int l = (int)((r[0] >> 4) & 7u);
        uint flags = r[0] >> 8;
        if (op == EWA_OP_LANES) {
            ewa_gather_lanes(levels, dst, map, texel_counts, &args, table, x0, band_y, 0);
            return;
        } else if (op == EWA_OP_PIXEL) {
            ewa_gather_pixel(levels, dst, map, texel_counts, &args, table, x0 + l, band_y);
            r += 1;
        } else if (op == EWA_OP_WINDOW || op == EWA_OP_TALL) {
            int Lw = (int)r[1];
            bool tall = op == EWA_OP_TALL;
            float4 s = (float4)(0.f);
            float w = 0.f;
            if (tall) {
                ewa_filter_tall4(levels + args.level_offset[Lw], args.level_step[Lw], (int)r[2],
                                 (int)r[3], (int)r[4], EWA_RF(5), EWA_RF(6), EWA_RF(7), EWA_RF(8),
                                 EWA_RF(9), args.gauss_cut, &s, &w);
                r += 10;
            } else {
                w = ewa_filter_window4(levels + args.level_offset[Lw], args.level_step[Lw],
                                       (int)r[2], (int)r[3], EWA_RF(4), EWA_RF(5), EWA_RF(6),
                                       EWA_RF(7), EWA_RF(8), args.gauss_cut, args.cutoff2, &s,
                                       &texels);
                r += 9;
            }
            if (w > 0.f) {
                sums[l] = s;
                weights[l] = w;
                windowed |= 1 << l;
            } else {
                ewa_gather_pixel(levels, dst, map, texel_counts, &args, table, x0 + l, band_y);
            }
        } else if (op == EWA_OP_LEVEL) {
            lane = l;
            L = (int)r[1];
            level = levels + args.level_offset[L];
            sum = (float4)(0.f);
            wsum = 0.f;
            r += 2;
        } else if (op == EWA_OP_LWINDOW) {
            wsum = ewa_filter_window4(level, args.level_step[L], (int)r[1], (int)r[2], EWA_RF(3),
                                      EWA_RF(4), EWA_RF(5), EWA_RF(6), EWA_RF(7), args.gauss_cut,
                                      args.cutoff2, &sum, &texels);
            r += 8;
        } else if (op == EWA_OP_LINES) {
            by_columns = flags & 1u;
            p = EWA_RF(1);
            q = EWA_RF(2);
            a = EWA_RF(3);
            b = EWA_RF(4);
            c = EWA_RF(5);
            ratio = EWA_RF(6);
            n_along = by_columns ? args.level_rows[L] : args.level_cols[L];
            along_stride = by_columns ? args.level_step[L] : CN;
            r += 7;
        } else if (op == EWA_OP_COLUMNS) {
            int col = (int)r[1], jb = (int)r[2], s0 = (int)r[3], n_seg = (int)r[4];
            int8 meets = ((int8)((int)(flags >> 1)) & (int8)(1, 2, 4, 8, 16, 32, 64, 128)) != 0;
            float8 bj, qj;
            ewa_group_terms(ewa_block_offsets(jb, p), l, b, c, &bj, &qj);
            ewa_gauss_columns(level + col * CN, along_stride, n_along, s0, n_seg, (float)s0 - q, a,
                              bj, qj, meets, (int8)(0), (int8)(0), (flags & 1u) != 0, ratio,
                              args.gauss_cut, border, &sum, &wsum);
            r += 5;
        } else if (op == EWA_OP_RUN) {
            int m = (int)r[3];
            ewa_gauss_run_replay(level + (int)r[1], (int)r[2], m, r + 4, &sum, &wsum);
            r += 4 + m;
#if BORDER == EWA_BORDER_REPLICATE
        } else if (op == EWA_OP_EDGE) {
            int m = (int)r[3];
            ewa_gauss_edge_replay(level + (int)r[1], along_stride, n_along, (int)r[2], m, r + 4,
                                  &sum, &wsum);
            r += 4 + m;
#endif
        } else if (op == EWA_OP_RUN_VEC || op == EWA_OP_BORDER) {
            int k = op == EWA_OP_RUN_VEC ? 2 : 1;  // m's word
            int m = (int)r[k], i = (int)r[k + 1], j = (int)r[k + 2];
            float bj, qj;
            ewa_line_terms(j, p, b, c, &bj, &qj);
            float di = (float)i - q;
            if (op == EWA_OP_RUN_VEC) {
                ewa_gauss_run_vec(level + (int)r[1], m, di, a, bj, qj, ratio, args.gauss_cut, &sum,
                                  &wsum);
            } else {
                float wb = ewa_gauss_border_weight(m, di, a, bj, qj, args.gauss_cut);
                sum += wb * border;
                wsum += wb;
            }
            r += k + 3;
        } else {  // EWA_OP_END: as ewa_filter_normalised, then ewa_gather_lanes' store
            float4 result = border;
            if (wsum > 0.f) result = sum / wsum;
            ewa_store(dst, args.dst_offset + band_y * args.dst_step + (x0 + lane) * CN,
                      ewa_encode_colour(result));
            r += 1;
        }
    }
    ewa_store_windowed(dst, &args, x0, band_y, windowed, sums, weights);
}
#endif
#endif
