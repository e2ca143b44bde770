// Backward EWA gathering (DESIGN.md sections 3 and 5): one work-item per output pixel.
// Build options, besides those of common.cl:
//   DST_T, CONVERT_DST  destination element type and its saturating conversion from float
//   MAP_KIND            EWA_MAP_HOMOGRAPHY or EWA_MAP_REMAP
//   PYRAMID             0: exact filter on the source (SRC_T = source type);
//                       1: levels of a float pyramid (SRC_T = float)
//   COUNT_TEXELS        1: also write the number of texels visited per pixel
//   FILTER              EWA_FILTER_GAUSSIAN or EWA_FILTER_TABLE (Robidoux, Lanczos: signed
//                       weights, ellipse from K with singular values >= 1); both read their
//                       weights from the `table` argument
//   ANTI_RINGING        table filters, 1: clamp to the range of the positively weighted texels
//   LINEAR, PREMULTIPLY, ONE  the levels' colour space (pyramid.cl): undone at the store
#include "common.cl"

// The inverse map at output pixel (x, y): source position u and Jacobian K = du/dx.
// Returns false when the pixel has no source point (beyond the horizon, invalid map).
#if MAP_KIND == EWA_MAP_HOMOGRAPHY
inline bool ewa_inverse_map(const ewa_gather_args* args, __global const float2* map, int x, int y,
                            float2* u, float4* K) {
    // K = (du/dx, du/dy, dv/dx, dv/dy).
#if BORDER == EWA_BORDER_CONSTANT || BORDER == EWA_BORDER_TRANSPARENT
    return ewa_projective_map(args->N, (float)x, (float)y, u, K);
#else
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
inline void ewa_gauss_run(__global const SRC_T* t, int stride, int n, float di, float a, float bj,
                          float qj, __global const float* table, float table_scale, float4* sum,
                          float* wsum) {
    float4 s0 = (float4)(0.f), s1 = (float4)(0.f);
    float ws0 = 0.f, ws1 = 0.f;
    int c = 0;
    for (; c + 1 < n; c += 2, di += 2.f) {
        float w0 = ewa_table_weight(table, table_scale, EWA_FILTER_TABLE_SIZE - 1,
                                    (a * di + bj) * di + qj);
        float d1 = di + 1.f;
        float w1 = ewa_table_weight(table, table_scale, EWA_FILTER_TABLE_SIZE - 1,
                                    (a * d1 + bj) * d1 + qj);
        s0 += w0 * ewa_load(t, c * stride);
        s1 += w1 * ewa_load(t, (c + 1) * stride);
        ws0 += w0;
        ws1 += w1;
    }
    if (c < n) {
        float w0 = ewa_table_weight(table, table_scale, EWA_FILTER_TABLE_SIZE - 1,
                                    (a * di + bj) * di + qj);
        s0 += w0 * ewa_load(t, c * stride);
        ws0 += w0;
    }
    *sum += s0 + s1;
    *wsum += ws0 + ws1;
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
        float w = ewa_table_weight(table, table_scale, EWA_FILTER_TABLE_SIZE - 1,
                                   (a * di + bj) * di + qj);
        ewa_add_signed(w, ewa_load(t, c * stride), sum, wsum, low, high, sum_neg, wneg);
    }
}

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
#if BORDER == EWA_BORDER_REFLECT
    int period = 2 * n, back = period - 1;  // phase s >= n is stored at back - s
#else
    int period = max(2 * n - 2, 1), back = period;
#endif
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

// ewa_line_interval (common.cl) for the eight lines dj[0..7] at once, as vectors: each line's
// set-up is a dependent chain (square root, roundings) that then overlaps with the others'.
inline void ewa_line_intervals8(float8 dj, float q, float b_over_a, float a_r2, float inv_det,
                                float inv_a, int* i0s, int* i1s) {
    float8 disc = a_r2 - dj * dj * inv_det;
    float8 centre = q - b_over_a * dj, half_w = sqrt(fmax(disc, 0.f)) * inv_a;
    int8 i0v = convert_int8(ceil(centre - half_w)), i1v = convert_int8(floor(centre + half_w));
    i1v = select(i1v, i0v - 1, disc < 0.f);  // no texel on that line
    vstore8(i0v, 0, i0s);
    vstore8(i1v, 0, i1s);
}

// Sums w * f over the texels of one level inside the ellipse q = d^T Vinv d <= r^2, with
// Vinv = (a b; b c) from V and its determinant det (passed in: the caller knows it without
// cancellation). Every filter's weight is table(q) (ewa_table_weight): the Gaussian's is
// shifted to reach zero at the cut-off (exp(-q/2) - exp(-r^2/2)), so it is continuous
// there; a table filter's negative part is limited to EWA_MAX_NEGATIVE_SHARE of the
// positive. Adds to *acc and returns the weight sum; *lo, *hi get the range of the texels of
// positive weight (table filters; for the anti-ringing clamp). Level texel (i, j) sits at
// (u, v) = (i, j) in the level's own units.
inline float ewa_filter_level(__global const SRC_T* level, int rows, int cols, int step, float u,
                              float v, float V00, float V01, float V11, float det, float cutoff2,
                              float4 border, __global const float* table, float table_scale,
                              float4* acc, float4* lo, float4* hi, int* texels) {
    // Lines run along the ellipse's longer extent (rows when it is wider than tall, columns
    // otherwise): fewer lines, each longer, and the per-line set-up is what costs.
    bool by_columns = V11 > V00;
    float p = by_columns ? u : v, q = by_columns ? v : u;  // line axis, along-line axis
    float Vpp = by_columns ? V00 : V11, Vqq = by_columns ? V11 : V00;
    int n_lines = by_columns ? cols : rows, n_along = by_columns ? rows : cols;
    int line_stride = by_columns ? CN : step, along_stride = by_columns ? step : CN;

    float inv_det = 1.f / det;
    float a = Vpp * inv_det, b = -V01 * inv_det, c = Vqq * inv_det;
    float inv_a = 1.f / a, b_over_a = b * inv_a, a_r2 = a * cutoff2;
    float half_p = ewa_half_extent(cutoff2, Vpp);
    int j0 = (int)ceil(p - half_p), j1 = (int)floor(p + half_p);
#if BORDER == EWA_BORDER_TRANSPARENT
    j0 = max(j0, 0);
    j1 = min(j1, n_lines - 1);
#endif
    float wsum = 0.f;
    float4 sum = (float4)(0.f);
    float4 low = (float4)(INFINITY), high = (float4)(-INFINITY);
    float4 sum_neg = (float4)(0.f);  // table filters: the negative lobes' part, kept apart
    float wneg = 0.f;
    for (int jb = j0; jb <= j1; jb += 8) {
        // The texels of line j inside the ellipse: a di^2 + 2 b dj di + c dj^2 <= r^2, with
        // di along the line and dj across; eight lines at a time, as vectors (the set-up's
        // latency chain, from the square root to the rounding, then overlaps).
        float8 djv = ((float)jb - p) + (float8)(0.f, 1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f);
        int i0s[8], i1s[8];
        ewa_line_intervals8(djv, q, b_over_a, a_r2, inv_det, inv_a, i0s, i1s);
        int n_block = min(8, j1 - jb + 1);
        for (int l = 0; l < n_block; ++l) {
            int j = jb + l;
            float dj = (float)j - p;
            int i0 = i0s[l], i1 = i1s[l];
            if (i1 < i0) continue;
            int line = ewa_border_index(j, n_lines, BORDER);
#if BORDER == EWA_BORDER_TRANSPARENT
            i0 = max(i0, 0);
            i1 = min(i1, n_along - 1);
#endif
            float qj = c * dj * dj, bj = 2.f * b * dj;
            __global const SRC_T* linep = level + (line >= 0 ? line : 0) * line_stride;
            // The line's texels as runs of consecutive stored texels: one run when the line lies
            // inside the image (no modulo then).
            bool inside = line >= 0 && i0 >= 0 && i1 < n_along;
            int k = i0, dir = 1;
            if (!inside) ewa_run_start(i0, n_along, &k, &dir);
            for (int i = i0; i <= i1;) {
                int m = inside ? i1 - i0 + 1 : ewa_run_length(i, n_along, k, dir, i1 - i + 1);
                float di = (float)i - q;
                if (line >= 0 && k >= 0) {
#if FILTER == EWA_FILTER_TABLE
                    ewa_table_run(linep + k * along_stride, dir * along_stride, m, di, a, bj, qj,
                                  table, table_scale, &sum, &wsum, &low, &high, &sum_neg, &wneg);
#else
                    ewa_gauss_run(linep + k * along_stride, dir * along_stride, m, di, a, bj, qj,
                                  table, table_scale, &sum, &wsum);
#endif
                } else if (BORDER == EWA_BORDER_CONSTANT) {
                    for (int c = 0; c < m; ++c, di += 1.f) {  // the border value's weight
                        float w = ewa_table_weight(table, table_scale, EWA_FILTER_TABLE_SIZE - 1,
                                                   (a * di + bj) * di + qj);
#if FILTER == EWA_FILTER_TABLE
                        ewa_add_signed(w, border, &sum, &wsum, &low, &high, &sum_neg, &wneg);
#else
                        sum += w * border;
                        wsum += w;
#endif
                    }
                }
                i += m;
                ewa_run_next(n_along, &k, &dir);
            }
            *texels += max(i1 - i0 + 1, 0);
        }
    }
#if FILTER == EWA_FILTER_TABLE
    // The negative lobes weigh at most EWA_MAX_NEGATIVE_SHARE of the positive weight: where
    // the footprint is cut (TRANSPARENT's edge) they could otherwise cancel it and the
    // normalisation blow up. Continuous in the weights; inside an image it never binds.
    float lambda = wneg < 0.f ? fmin(1.f, -EWA_MAX_NEGATIVE_SHARE * wsum / wneg) : 1.f;
    sum += lambda * sum_neg;
    wsum += lambda * wneg;
#endif
    *acc = sum;
    *lo = low;
    *hi = high;
    return wsum;
}

// ewa_filter_level on level L at (u, v) in that level's texels, normalised by the weight:
// writes *out and returns true, or returns false when no texel had weight.
// With ANTI_RINGING (table filters) the result is clamped to the range of the texels of
// positive weight, so the negative lobes cannot overshoot an edge.
inline bool ewa_filter_normalised(__global const SRC_T* levels, const ewa_gather_args* args, int L,
                                  float u, float v, float V00, float V01, float V11, float det,
                                  float4 border, __global const float* table, float4* out,
                                  int* texels) {
    float4 acc, lo, hi;
    float wsum =
        ewa_filter_level(levels + args->level_offset[L], args->level_rows[L], args->level_cols[L],
                         args->level_step[L], u, v, V00, V01, V11, det, args->cutoff2, border,
                         table, args->table_scale, &acc, &lo, &hi, texels);
    if (!(wsum > 0.f)) return false;
    *out = acc / wsum;
#if FILTER == EWA_FILTER_TABLE && ANTI_RINGING
    *out = clamp(*out, lo, hi);  // lo <= hi: a positive sum has a positive weight
#endif
    return true;
}

// Filters level L with V given in level-0 texels^2 (pyramid path): V_L = V / 4^L minus the
// variance the pyramid already applied (Gaussian; a table filter keeps its ellipse,
// prefilter_scale 0), floored at args->level_floor.
// Writes the normalised result to *out; returns false when no texel had weight.
inline bool ewa_sample_level(__global const SRC_T* levels, const ewa_gather_args* args, int L,
                             float2 u, float V00, float V01, float V11, float4 border,
                             __global const float* table, float4* out, int* texels) {
    float scale = ldexp(1.f, -2 * L);  // 4^-L
    float prefiltered = (1.f - scale) / 3.f * args->prefilter_scale;
    float v00 = V00 * scale - prefiltered, v01 = V01 * scale, v11 = V11 * scale - prefiltered;
    // Smallest eigenvalue of the level's V, floored.
    float lmin = ewa_min_eigenvalue(v00, v01, v11);
    float lift = fmax(args->level_floor - lmin, 0.f);
    v00 += lift;
    v11 += lift;
    float inv = ldexp(1.f, -L);
    float origin = (float)args->level_origin[L];  // level texel i is stored at i + origin
    return ewa_filter_normalised(levels, args, L, u.x * inv + origin, u.y * inv + origin, v00, v01,
                                 v11, v00 * v11 - v01 * v01, border, table, out, texels);
}

// The pyramid path (DESIGN.md 5) for one pixel with source-space variance V (and |V|):
// anisotropy clamp, level choice, the two neighbouring levels blended. Writes *result and
// returns true, or returns false when no texel had weight.
inline bool ewa_sample_pyramid(__global const SRC_T* levels, const ewa_gather_args* args, float2 u,
                               float V00, float V01, float V11, float detV, float4 border,
                               __global const float* table, float4* result, int* texels) {
    float lmax = ewa_max_eigenvalue(V00, V01, V11);
    float lmin = detV / lmax;
    // Anisotropy clamp: raise lmin to lmax / A^2 (blur more, never alias), keeping the major
    // axis and its direction.
    if (lmax > args->max_aniso2 * lmin) {
        float lmin_new = lmax / args->max_aniso2;
        ewa_set_eigenvalues(&V00, &V01, &V11, lmax, lmin, lmax, lmin_new);
        lmin = lmin_new;
        detV = lmax * lmin_new;  // the clamped V's eigenvalues are lmax and lmin'
    }
    // Level where the minor axis variance is ~args->level_target texels^2.
    int top = args->num_levels - 1;
    float level = fmax(0.5f * log2(lmin / args->level_target), 0.f);
    int L0 = min((int)floor(level), top);
    float t = L0 < top ? level - (float)L0 : 0.f;
    if (L0 == top && level > (float)top) {
        // Past the top level: shrink the ellipse to the size level `top` would have
        // at its finest use; there is no coarser average to fetch.
        float shrink = exp2(2.f * ((float)top - level));
        V00 *= shrink;
        V01 *= shrink;
        V11 *= shrink;
    }
    if (level == 0.f) {
        // No minification to speak of: level 0 as it is (its blur is 0 and V >= R there, so
        // ewa_sample_level would change nothing), without the level set-up.
        return ewa_filter_normalised(levels, args, 0, u.x, u.y, V00, V01, V11, detV, border, table,
                                     result, texels);
    }
    float4 fine, coarse;
    bool has_fine =
        ewa_sample_level(levels, args, L0, u, V00, V01, V11, border, table, &fine, texels);
    bool has_coarse = t > 0.f && ewa_sample_level(levels, args, L0 + 1, u, V00, V01, V11, border,
                                                  table, &coarse, texels);
    if (has_fine && has_coarse) {
        *result = mix(fine, coarse, t);
    } else if (has_fine || has_coarse) {
        *result = has_fine ? fine : coarse;
    }
    return has_fine || has_coarse;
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

__kernel void ewa_gather(__global const SRC_T* levels, __global DST_T* dst,
                         __global const float2* map, __global int* texel_counts,
                         const ewa_gather_args args, __global const float* table) {
    int x = get_global_id(0);
    int band_y = get_global_id(1);
    if (x >= args.dst_cols || band_y >= args.band_rows) return;
    int y = args.dst_y0 + band_y;  // the row in the whole destination
    int dst_idx = args.dst_offset + band_y * args.dst_step + x * CN;
    float4 border = vload4(0, args.border);
    int texels = 0;

    // Inverse map and its Jacobian.
    float2 u;
    float4 K;
    bool have = ewa_inverse_map(&args, map, x, y, &u, &K);
#if BORDER == EWA_BORDER_TRANSPARENT
    // As cv::warpPerspective: a pixel whose source point falls outside the area the image
    // covers, [-0.5, cols - 0.5) x [-0.5, rows - 0.5), is left alone. (That also keeps the
    // normalisation well conditioned: a good part of the ellipse's weight lies inside.)
    have = have && u.x >= -0.5f && u.y >= -0.5f && u.x < (float)args.level_cols[0] - 0.5f &&
           u.y < (float)args.level_rows[0] - 0.5f;
#endif

    // Source-space variance V (DESIGN.md 3.3; the table filters' ellipse).
    float V00, V01, V11, detV;
    have = have &&
           ewa_source_variance(FILTER, K, args.sigma_h2, args.sigma_r2, &V00, &V01, &V11, &detV);

    float4 result = border;
    bool hit = false;
#if PYRAMID
    hit = have && ewa_sample_pyramid(levels, &args, u, V00, V01, V11, detV, border, table, &result,
                                     &texels);
#else
    hit = have && ewa_half_extent(args.cutoff2, V00) < EWA_COORD_LIMIT &&
          ewa_half_extent(args.cutoff2, V11) < EWA_COORD_LIMIT &&
          ewa_filter_normalised(levels, &args, 0, u.x, u.y, V00, V01, V11, detV, border, table,
                                &result, &texels);
#endif
#if COUNT_TEXELS
    texel_counts[band_y * args.dst_cols + x] = texels;
#endif
#if BORDER == EWA_BORDER_TRANSPARENT
    if (!hit) return;  // a pixel with no weight keeps what dst held
#endif
    ewa_store(dst, dst_idx, ewa_encode_colour(result));
}
