// Forward EWA splatting (DESIGN.md section 4), without atomics. src/splat/splat_cl.cpp runs:
//   ewa_splat_setup        one work-item per source sample: its footprint, tiles it touches
//   (ewa_scan_* of sort.cl: each sample's first pair)
//   ewa_splat_emit         the sample's (tile, sample) pairs
//   (ewa_radix_* of sort.cl: pairs sorted by tile, stably, so by sample within a tile)
//   ewa_splat_tile_ranges  each tile's run of pairs
//   ewa_splat_accumulate   one work-group per tile: sums in private memory, normalised
// Every sum runs in a fixed order, so the output is the same from run to run.
// Build options, besides those of common.cl:
//   DST_T, CONVERT_DST  destination element type and its saturating conversion from float
//   MAP_KIND            EWA_MAP_HOMOGRAPHY (args.M) or EWA_MAP_REMAP (a float2 forward map)
#include "common.cl"

// A footprint: destination centre (x, y), conic (a, b, c) = V^-1, weight |J| / (2 pi m sqrt|V|)
// and the half sides (hx, hy) of its bounding box, as one float8.
#define FP_X s0
#define FP_Y s1
#define FP_A s2
#define FP_B s3
#define FP_C s4
#define FP_W s5
#define FP_HX s6
#define FP_HY s7
// A sample without a footprint (negative half sides: it touches no tile).
#define EWA_NO_FOOTPRINT ((float8)(0.f, 0.f, 0.f, 0.f, 0.f, 0.f, -1.f, -1.f))

// The forward map at source sample (u, v): destination position x and Jacobian J = dx/du.
// Returns false when the sample has no destination point (behind the camera, invalid map).
#if MAP_KIND == EWA_MAP_HOMOGRAPHY
inline bool ewa_forward_map(const ewa_splat_args* args, __global const float2* map, int i, int j,
                            float2* x, float4* J) {
    // DESIGN.md 4.2: the formulas of 3.2 with M in place of N.
    return ewa_projective_map(args->M, (float)(i - args->ring), (float)(j - args->ring), x, J);
}
#else
inline bool ewa_forward_map(const ewa_splat_args* args, __global const float2* map, int i, int j,
                            float2* x, float4* J) {
    return ewa_map_at(map, i, j, args->src_cols, args->src_rows, args->map_step, x, J);
}
#endif

// The tiles of the band a footprint's pixels fall in, (tx0, ty0, tx1, ty1), ty counted from
// the band's first row; tx1 < tx0 when none. A pixel (px, py) is the footprint's when
// |px - x| <= hx and |py - y| <= hy.
inline int4 ewa_splat_tiles(const ewa_splat_args* args, float8 fp) {
    if (!(fp.FP_HX >= 0.f)) return (int4)(0, 0, -1, -1);
    int px0 = max(ewa_ceil_int(fp.FP_X - fp.FP_HX), 0);
    int px1 = min(ewa_floor_int(fp.FP_X + fp.FP_HX), args->dst_cols - 1);
    int py0 = max(ewa_ceil_int(fp.FP_Y - fp.FP_HY), args->band_y0);
    int py1 = min(ewa_floor_int(fp.FP_Y + fp.FP_HY), args->band_y0 + args->band_rows - 1);
    if (px0 > px1 || py0 > py1) return (int4)(0, 0, -1, -1);
    return (int4)(px0, py0 - args->band_y0, px1, py1 - args->band_y0) / EWA_SPLAT_TILE;
}

inline ulong ewa_splat_tile_count(int4 t) {
    return t.z < t.x ? 0 : (ulong)((t.z - t.x + 1) * (t.w - t.y + 1));
}

// Where sample (i, j) of the extended grid takes its value from (EWA_SPLAT_BORDER_VALUE and
// EWA_SPLAT_RING_INDEX in ewa_shared.h): ring samples follow the border mode.
inline int ewa_splat_value_index(const ewa_splat_args* args, int i, int j) {
    int u = i - args->ring, v = j - args->ring;
    bool real = u >= 0 && v >= 0 && u < args->src_cols && v < args->src_rows;
    if (real) return v * args->src_step + u * CN;
#if BORDER == EWA_BORDER_CONSTANT
    return EWA_SPLAT_BORDER_VALUE;
#else
    int row = ewa_border_index(v, args->src_rows, BORDER);
    int col = ewa_border_index(u, args->src_cols, BORDER);
    return EWA_SPLAT_RING_INDEX(row * args->src_step + col * CN);
#endif
}

// The footprint of a sample mapped to x with Jacobian J (ewa_forward_map), or none (hx < 0).
inline float8 ewa_splat_footprint(const ewa_splat_args* args, float2 x, float4 J) {
    // Destination-space variance V = J R J^T + H (DESIGN.md 4.3).
    float V00, V01, V11, detV;
    ewa_gaussian_variance(J, args->sigma_r2, args->sigma_h2, &V00, &V01, &V11, &detV);
    float detJ = J.x * J.w - J.y * J.z;
    float hx = ewa_half_extent(args->cutoff2, V00), hy = ewa_half_extent(args->cutoff2, V11);
    // A footprint wider than max_footprint is skipped (false for NaN too): its sample is
    // magnified so much that it would stall the tile, and cover little.
    if (!(isfinite(detV) && 2.f * hx <= args->max_footprint && 2.f * hy <= args->max_footprint)) {
        return EWA_NO_FOOTPRINT;
    }
    float inv_det = 1.f / detV;
    return (float8)(x.x, x.y, V11 * inv_det, -V01 * inv_det, V00 * inv_det,
                    fabs(detJ) * args->weight_scale * rsqrt(detV), hx, hy);
}

// Sample k's footprint, value index and tile count.
inline void ewa_splat_store_sample(const ewa_splat_args* args, uint k, int i, int j, float8 fp,
                                   __global float8* footprints, __global int* value_index,
                                   __global ulong* tile_counts) {
    footprints[k] = fp;
    value_index[k] = ewa_splat_value_index(args, i, j);
    tile_counts[k] = ewa_splat_tile_count(ewa_splat_tiles(args, fp));
}

// EWA_SPLAT_LANES consecutive samples of the extended grid (row-major, args.ext_cols wide)
// per work-item, from k0 = EWA_SPLAT_LANES * id on. A homography's map, Jacobian, variance
// and footprint run as float8 vectors, one sample per lane (as ewa_projective_map and
// ewa_splat_footprint, lane by lane); a remap's map is read sample by sample.
__kernel void ewa_splat_setup(__global const float2* map, __global float8* footprints,
                              __global int* value_index, __global ulong* tile_counts,
                              uint num_samples, const ewa_splat_args args) {
    uint k0 = get_global_id(0) * EWA_SPLAT_LANES;
    if (k0 >= num_samples) return;
    int n = (int)min((uint)EWA_SPLAT_LANES, num_samples - k0);
    int is[EWA_SPLAT_LANES], js[EWA_SPLAT_LANES];
    for (int l = 0; l < EWA_SPLAT_LANES; ++l) {
        uint k = min(k0 + (uint)l, num_samples - 1);
        is[l] = (int)(k % (uint)args.ext_cols);
        js[l] = (int)(k / (uint)args.ext_cols);
    }
#if MAP_KIND == EWA_MAP_HOMOGRAPHY
    const float* H = args.M;
    float8 x = convert_float8(vload8(0, is) - args.ring);
    float8 y = convert_float8(vload8(0, js) - args.ring);
    float8 p2 = H[6] * x + H[7] * y + H[8];
    int8 ok = p2 > EWA_HORIZON_EPS * (fabs(H[6] * x) + fabs(H[7] * y) + fabs(H[8]));
    float8 px = (H[0] * x + H[1] * y + H[2]) / p2;
    float8 py = (H[3] * x + H[4] * y + H[5]) / p2;
    ok &= fabs(px) < EWA_COORD_LIMIT & fabs(py) < EWA_COORD_LIMIT;
    float8 J0 = (H[0] - px * H[6]) / p2, J1 = (H[1] - px * H[7]) / p2;
    float8 J2 = (H[3] - py * H[6]) / p2, J3 = (H[4] - py * H[7]) / p2;
    float s2 = args.sigma_r2, t2 = args.sigma_h2;  // ewa_gaussian_variance(J, R, H)
    float8 V00 = s2 * (J0 * J0 + J1 * J1) + t2, V01 = s2 * (J0 * J2 + J1 * J3);
    float8 V11 = s2 * (J2 * J2 + J3 * J3) + t2;
    float8 detJ = J0 * J3 - J1 * J2;
    float8 detV = s2 * s2 * detJ * detJ + t2 * (V00 + V11 - t2);
    float8 hx = sqrt(args.cutoff2 * V00), hy = sqrt(args.cutoff2 * V11);
    ok &= isfinite(detV) & (2.f * hx <= args.max_footprint) & (2.f * hy <= args.max_footprint);
    float8 inv_det = 1.f / detV;
    float8 fa = V11 * inv_det, fb = -V01 * inv_det, fc = V00 * inv_det;
    float8 fw = fabs(detJ) * args.weight_scale * rsqrt(detV);
    float8 none = (float8)(0.f);
    // One sample per row: lane l of each quantity.
    float q[8][EWA_SPLAT_LANES];
    vstore8(select(none, px, ok), 0, q[0]);
    vstore8(select(none, py, ok), 0, q[1]);
    vstore8(select(none, fa, ok), 0, q[2]);
    vstore8(select(none, fb, ok), 0, q[3]);
    vstore8(select(none, fc, ok), 0, q[4]);
    vstore8(select(none, fw, ok), 0, q[5]);
    vstore8(select((float8)(-1.f), hx, ok), 0, q[6]);
    vstore8(select((float8)(-1.f), hy, ok), 0, q[7]);
    for (int l = 0; l < n; ++l) {
        float8 fp =
            (float8)(q[0][l], q[1][l], q[2][l], q[3][l], q[4][l], q[5][l], q[6][l], q[7][l]);
        ewa_splat_store_sample(&args, k0 + (uint)l, is[l], js[l], fp, footprints, value_index,
                               tile_counts);
    }
#else
    for (int l = 0; l < n; ++l) {
        float8 fp = EWA_NO_FOOTPRINT;
        float2 x;
        float4 J;
        if (ewa_forward_map(&args, map, is[l], js[l], &x, &J)) {
            fp = ewa_splat_footprint(&args, x, J);
        }
        ewa_splat_store_sample(&args, k0 + (uint)l, is[l], js[l], fp, footprints, value_index,
                               tile_counts);
    }
#endif
}

// The tile counts of a later band (ewa_splat_setup counts the first).
__kernel void ewa_splat_count(__global const float8* footprints, __global ulong* tile_counts,
                              uint num_samples, const ewa_splat_args args) {
    uint k = get_global_id(0);
    if (k >= num_samples) return;
    tile_counts[k] = ewa_splat_tile_count(ewa_splat_tiles(&args, footprints[k]));
}

// Writes sample k's (tile, k) pairs from its first pair, first_pair[k] (the scanned counts).
__kernel void ewa_splat_emit(__global const float8* footprints, __global const ulong* first_pair,
                             __global uint* keys, __global uint* vals, uint num_samples,
                             const ewa_splat_args args) {
    uint k = get_global_id(0);
    if (k >= num_samples) return;
    ulong o = first_pair[k];
    if (first_pair[k + 1] == o) return;
    int4 t = ewa_splat_tiles(&args, footprints[k]);
    for (int ty = t.y; ty <= t.w; ++ty) {
        for (int tx = t.x; tx <= t.z; ++tx, ++o) {
            keys[o] = (uint)(ty * args.tiles_x + tx);
            vals[o] = k;
        }
    }
}

// ranges[tile] = [first, end) of the tile's pairs in the sorted keys (0, 0 when none: the
// host clears it first).
__kernel void ewa_splat_tile_ranges(__global const uint* keys, uint num_pairs,
                                    __global uint2* ranges) {
    uint n = get_global_id(0);
    if (n >= num_pairs) return;
    uint key = keys[n];
    if (n == 0 || keys[n - 1] != key) ranges[key].x = n;
    if (n + 1 == num_pairs || keys[n + 1] != key) ranges[key].y = n + 1;
}

// One work-group per tile, of one work-item: it walks the tile's samples once, in order, and
// sums the tile's pixels in private memory (no atomics, no races). On a CPU device the
// tile's sums then stay in one core's cache and each footprint is read once, not once per
// row (PoCL 3.1 measured 3x faster this way than with a work-item per tile row).
__kernel __attribute__((reqd_work_group_size(1, 1, 1))) void ewa_splat_accumulate(
    __global const SRC_T* src, __global const float8* footprints, __global const int* value_index,
    __global const uint* vals, __global const uint2* ranges, __global const float* weight_table,
    __global DST_T* dst, __global float* coverage, const ewa_splat_args args) {
    int tx = get_group_id(0), ty = get_group_id(1);
    int px0 = tx * EWA_SPLAT_TILE, py0 = args.band_y0 + ty * EWA_SPLAT_TILE;
    int px_end = min(px0 + EWA_SPLAT_TILE, args.dst_cols);
    int py_end = min(py0 + EWA_SPLAT_TILE, args.band_y0 + args.band_rows);
    float4 border = vload4(0, args.border);

    float4 sum[EWA_SPLAT_TILE * EWA_SPLAT_TILE];
    float wsum[EWA_SPLAT_TILE * EWA_SPLAT_TILE], cov[EWA_SPLAT_TILE * EWA_SPLAT_TILE];
    for (int c = 0; c < EWA_SPLAT_TILE * EWA_SPLAT_TILE; ++c) {
        sum[c] = (float4)(0.f);
        wsum[c] = 0.f;
        cov[c] = 0.f;
    }
    uint2 range = ranges[ty * args.tiles_x + tx];
    for (uint n = range.x; n < range.y; ++n) {
        uint k = vals[n];
        float8 fp = footprints[k];
        int e = value_index[k];
        bool real = e >= 0;
        float4 f = e == EWA_SPLAT_BORDER_VALUE
                       ? border
                       : ewa_load(src, real ? e : EWA_SPLAT_RING_INDEX(e));  // its own inverse
        float inv_a = 1.f / fp.FP_A, b_over_a = fp.FP_B * inv_a;
        float a_r2 = fp.FP_A * args.cutoff2, inv_det = fp.FP_A * fp.FP_C - fp.FP_B * fp.FP_B;
        int row0 = max(ewa_ceil_int(fp.FP_Y - fp.FP_HY), py0);
        int row1 = min(ewa_floor_int(fp.FP_Y + fp.FP_HY), py_end - 1);
        for (int py = row0; py <= row1; ++py) {
            // The pixels of this row inside the ellipse a dx^2 + 2 b dx dy + c dy^2 <= r^2.
            float dy = (float)py - fp.FP_Y;
            int i0, i1;
            ewa_line_interval(dy, fp.FP_X, b_over_a, a_r2, inv_det, inv_a, &i0, &i1);
            i0 = max(i0, px0);
            i1 = min(i1, px_end - 1);
            float cdy2 = fp.FP_C * dy * dy, bdy2 = 2.f * fp.FP_B * dy;
            int base = (py - py0) * EWA_SPLAT_TILE - px0;
            for (int px = i0; px <= i1; ++px) {
                float dx = (float)px - fp.FP_X;
                float q = fp.FP_A * dx * dx + bdy2 * dx + cdy2;
                float w = fp.FP_W * ewa_table_weight(weight_table, args.table_scale,
                                                     EWA_SPLAT_TABLE_SIZE - 1, q);
                sum[base + px] += w * f;
                wsum[base + px] += w;
                cov[base + px] += real ? w : 0.f;
            }
        }
    }

    // Normalise (DESIGN.md 4.4). CONSTANT splats the border value itself, so it is gated on
    // the total weight (the silhouette fades into the border value); the other modes on the
    // source's own coverage.
    for (int py = py0; py < py_end; ++py) {
        for (int px = px0; px < px_end; ++px) {
            int c = (py - py0) * EWA_SPLAT_TILE + px - px0;
            int band_py = py - args.band_y0;
            coverage[band_py * args.dst_cols + px] = cov[c];
            float gate = BORDER == EWA_BORDER_CONSTANT ? wsum[c] : cov[c];
            float4 out = border;
            if (gate >= args.min_coverage && wsum[c] > 0.f) {
                out = sum[c] / wsum[c];
            } else if (BORDER == EWA_BORDER_TRANSPARENT) {
                continue;
            }
            ewa_store(dst, band_py * args.dst_step + px * CN, out);
        }
    }
}
