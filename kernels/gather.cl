// Backward EWA gathering (DESIGN.md sections 3 and 5): one work-item per output pixel.
// Build options, besides those of common.cl:
//   DST_T, CONVERT_DST  destination element type and its saturating conversion from float
//   MAP_KIND            EWA_MAP_HOMOGRAPHY or EWA_MAP_REMAP
//   PYRAMID             0: exact filter on the source (SRC_T = source type);
//                       1: levels of a float pyramid (SRC_T = float)
//   COUNT_TEXELS        1: also write the number of texels visited per pixel
//   FILTER              EWA_FILTER_GAUSSIAN or EWA_FILTER_TABLE (Robidoux, Lanczos: weights
//                       from filter_table, ellipse from K with singular values >= 1)
//   ANTI_RINGING        table filters, 1: clamp to the range of the positively weighted texels
//   LINEAR, PREMULTIPLY, ONE  the levels' colour space (pyramid.cl): undone at the store
#include "common.cl"

// The inverse map at output pixel (x, y): source position u and Jacobian K = du/dx.
// Returns false when the pixel has no source point (beyond the horizon, invalid map).
#if MAP_KIND == EWA_MAP_HOMOGRAPHY
inline bool ewa_inverse_map(const ewa_gather_args* args, __global const float2* map, int x, int y,
                            float2* u, float4* K) {
    // K = (du/dx, du/dy, dv/dx, dv/dy).
    return ewa_projective_map(args->N, (float)x, (float)y, u, K);
}
#else
inline bool ewa_inverse_map(const ewa_gather_args* args, __global const float2* map, int x, int y,
                            float2* u, float4* K) {
    return ewa_map_at(map, x, y, args->dst_cols, args->dst_rows, args->map_step, u, K);
}
#endif

// Texels between exact re-evaluations of the Gaussian in ewa_filter_level's recurrence: the
// step factor f can reach exp(r sqrt(a)) (so each texel is evaluated exactly when that could
// overflow), and long runs are re-seeded.
#define EWA_RESEED 16

// Sums w * f over the texels of one level inside the ellipse q = d^T Vinv d <= r^2, with
// Vinv = (a b; b c) from V and its determinant det (passed in: the caller knows it without
// cancellation). The Gaussian's weight is shifted to reach zero at the cut-off
// (exp(-q/2) - exp(-r^2/2)), so it is continuous there; a table filter's is table(q), its
// negative part limited to EWA_MAX_NEGATIVE_SHARE of the positive. Adds
// to *acc and returns the weight sum; *lo, *hi get the range of the texels of positive weight
// (table filters; for the anti-ringing clamp). Level texel (i, j) sits at (u, v) = (i, j) in
// the level's own units.
inline float ewa_filter_level(__global const SRC_T* level, int rows, int cols, int step, float u,
                              float v, float V00, float V01, float V11, float det, float cutoff2,
                              float w_cut, float4 border, __global const float* table,
                              float table_scale, float4* acc, float4* lo, float4* hi, int* texels) {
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
    int reseed = a_r2 < 1600.f ? EWA_RESEED : 1;  // f stays far from overflow
    float half_p = sqrt(cutoff2 * Vpp);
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
    for (int j = j0; j <= j1; ++j) {
        // The texels of line j inside the ellipse: a di^2 + 2 b dj di + c dj^2 <= r^2, with
        // di along the line and dj across.
        float dj = (float)j - p;
        // Roots di = (-b dj +- sqrt(a r^2 - dj^2 / |V|)) / a, since ac - b^2 = 1 / |V|.
        float disc = a_r2 - dj * dj * inv_det;
        if (disc < 0.f) continue;
        float centre = q - b_over_a * dj, half_w = sqrt(disc) * inv_a;
        int i0 = (int)ceil(centre - half_w), i1 = (int)floor(centre + half_w);
        int line = ewa_border_index(j, n_lines);
#if BORDER == EWA_BORDER_TRANSPARENT
        i0 = max(i0, 0);
        i1 = min(i1, n_along - 1);
#endif
        float qj = c * dj * dj, bj = 2.f * b * dj;
        bool fast = line >= 0 && i0 >= 0 && i1 < n_along;  // inside: no border logic
        __global const SRC_T* linep = level + (line >= 0 ? line : 0) * line_stride;
#if FILTER == EWA_FILTER_TABLE
        // q(i) directly (no recurrence to drift), its weight interpolated from the table.
        for (int i = i0; i <= i1; ++i) {
            float di = (float)i - q;
            float t = clamp((a * di * di + bj * di + qj) * table_scale, 0.f,
                            (float)(EWA_FILTER_TABLE_SIZE - 1));
            int k0 = (int)t;
            float w = mix(table[k0], table[k0 + 1], t - (float)k0);
            int k = fast ? i : ewa_border_index(i, n_along);
            float4 f;
            if (line >= 0 && k >= 0) {
                f = ewa_load(linep, k * along_stride);
            } else if (BORDER == EWA_BORDER_CONSTANT) {
                f = border;
            } else {
                continue;
            }
            if (w > 0.f) {
                sum += w * f;
                wsum += w;
                low = fmin(low, f);
                high = fmax(high, f);
            } else {
                sum_neg += w * f;
                wneg += w;
            }
        }
#else
        // The Gaussian along the line by recurrence, exact for exp of a quadratic:
        // q(i+1) - q(i) = a (2 di + 1) + 2 b dj, which itself grows by 2a per step, so
        // g(i+1) = g(i) f(i) and f(i+1) = f(i) exp(-a). Re-seeded every EWA_RESEED texels
        // to keep float drift negligible on long lines.
#if BORDER == EWA_BORDER_WRAP
        int k = ewa_border_index(i0, n_along) - 1;  // then stepped: no division per texel
#endif
        for (int i = i0; i <= i1;) {
            float di = (float)i - q;
            // g, f and the step factor exp(-a) from one vector exp.
            float3 gfs = exp(
                -0.5f * (float3)(a * di * di + bj * di + qj, a * (2.f * di + 1.f) + bj, 2.f * a));
            float g = gfs.x, f = gfs.y, step_f = gfs.z;
            int end = min(i1, i + reseed - 1);
            if (fast) {
                for (; i <= end; ++i) {
                    float w = fmax(g - w_cut, 0.f);
                    sum += w * ewa_load(linep, i * along_stride);
                    wsum += w;
                    g *= f;
                    f *= step_f;
                }
            } else {
                for (; i <= end; ++i) {
                    float w = fmax(g - w_cut, 0.f);
#if BORDER == EWA_BORDER_WRAP
                    if (++k == n_along) k = 0;
#else
                    int k = ewa_border_index(i, n_along);
#endif
                    if (line >= 0 && k >= 0) {
                        sum += w * ewa_load(linep, k * along_stride);
                        wsum += w;
                    } else if (BORDER == EWA_BORDER_CONSTANT) {
                        sum += w * border;
                        wsum += w;
                    }
                    g *= f;
                    f *= step_f;
                }
            }
        }
#endif
        *texels += max(i1 - i0 + 1, 0);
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
                         args->level_step[L], u, v, V00, V01, V11, det, args->cutoff2, args->w_cut,
                         border, table, args->table_scale, &acc, &lo, &hi, texels);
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
    float mean = 0.5f * (v00 + v11);
    float d = 0.5f * (v00 - v11);
    float lmin = mean - sqrt(d * d + v01 * v01);  // bounded here: no overflow
    float lift = fmax(args->level_floor - lmin, 0.f);
    v00 += lift;
    v11 += lift;
    float inv = ldexp(1.f, -L);
    float origin = (float)args->level_origin[L];  // level texel i is stored at i + origin
    return ewa_filter_normalised(levels, args, L, u.x * inv + origin, u.y * inv + origin, v00, v01,
                                 v11, v00 * v11 - v01 * v01, border, table, out, texels);
}

// The larger eigenvalue of the symmetric (V00 V01; V01 V11); the smaller is its determinant
// divided by this, which does not cancel.
inline float ewa_max_eigenvalue(float V00, float V01, float V11) {
    float d = 0.5f * (V00 - V11);
    // sqrt(d^2 + V01^2), as hypot but cheaper; hypot only where the squares could overflow.
    float r = fmax(fabs(d), fabs(V01)) < 1e18f ? sqrt(d * d + V01 * V01) : hypot(d, V01);
    return 0.5f * (V00 + V11) + r;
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

    float detK = K.x * K.w - K.y * K.z;
#if FILTER == EWA_FILTER_TABLE
    // ImageMagick's ellipse: V = K K^T with each eigenvalue (a singular value of K, squared)
    // raised to at least 1, so the filter never gets narrower than one source texel.
    float V00 = K.x * K.x + K.y * K.y, V01 = K.x * K.z + K.y * K.w, V11 = K.z * K.z + K.w * K.w;
    float l1 = ewa_max_eigenvalue(V00, V01, V11);
    float l2 = l1 > 0.f ? detK * detK / l1 : 0.f;  // without cancellation
    float c1 = fmax(l1, 1.f), c2 = fmax(l2, 1.f);
    ewa_set_eigenvalues(&V00, &V01, &V11, l1, l2, c1, c2);
    float detV = c1 * c2;
#else
    // Source-space variance V = K H K^T + R (DESIGN.md 3.3).
    float V00 = args.sigma_h2 * (K.x * K.x + K.y * K.y) + args.sigma_r2;
    float V01 = args.sigma_h2 * (K.x * K.z + K.y * K.w);
    float V11 = args.sigma_h2 * (K.z * K.z + K.w * K.w) + args.sigma_r2;
    // |V| without cancellation: sigma_h^4 |K|^2 + sigma_h^2 sigma_r^2 |K|_F^2 + sigma_r^4.
    float detV =
        args.sigma_h2 * args.sigma_h2 * detK * detK + args.sigma_r2 * (V00 + V11 - args.sigma_r2);
#endif
    have = have && isfinite(V00 + V11 + detV);

    float4 result = border;
    bool hit = false;
#if PYRAMID
    hit = have && ewa_sample_pyramid(levels, &args, u, V00, V01, V11, detV, border, table, &result,
                                     &texels);
#else
    hit = have && sqrt(args.cutoff2 * V00) < EWA_COORD_LIMIT &&
          sqrt(args.cutoff2 * V11) < EWA_COORD_LIMIT &&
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
