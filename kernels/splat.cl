// Forward EWA splatting (DESIGN.md section 4), without atomics. src/splat/splat_cl.cpp runs:
//   ewa_splat_setup       one work-item per EWA_SPLAT_CHUNK source samples: each sample's
//                         footprint and pixel box, and the chunk's destination rows and cost
//   ewa_splat_accumulate  one work-item per EWA_SPLAT_BAND destination rows: every sample
//                         whose box meets the band, in sample order, summed into the band's
//                         own scratch planes, then normalised
// A pixel's sums run over its samples in sample order, whichever band or launch holds it, so
// the output is the same from run to run and with or without a plan.
// Build options, besides those of common.cl:
//   DST_T, CONVERT_DST  destination element type and its saturating conversion from float
//   MAP_KIND            EWA_MAP_HOMOGRAPHY (args.M) or EWA_MAP_REMAP (a float2 forward map)
//   SPLAT_RING          1 where the border mode adds ring samples, which count in the sums
//                       but not in the coverage (a coverage plane of its own); 0 where every
//                       sample is the source's (the coverage is the total weight)
#include "common.cl"

// A sample's footprint is stored as EWA_SPLAT_FP_COUNT arrays of one quantity each (each
// args.sample_stride long, so that the set-up stores eight samples' worth as vectors): its
// destination centre (x, y), conic (a, b, c) = V^-1 and weight |J| / (2 pi m sqrt|V|); the
// accumulation gathers them into a float8 (FP_*). Its box is four more: the pixels
// (px0, py0, columns, rows) it covers inside the destination, (0, 0, 0, 0) when none. A pixel
// (px, py) is in the box when |px - x| <= hx and |py - y| <= hy, the half sides of the
// ellipse's bounding box.
#define FP_X s0
#define FP_Y s1
#define FP_A s2
#define FP_B s3
#define FP_C s4
#define FP_W s5

// Scratch planes per band: the channels' weighted sums, the total weight, and (SPLAT_RING) the
// source's own weight.
#define EWA_SPLAT_PLANES (CN + 1 + SPLAT_RING)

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

// Eight samples' footprints, as ewa_gaussian_variance and ewa_half_extent compute them lane
// by lane, from their destination positions (px, py) and Jacobians J0..J3 (row-major), ok
// where the sample has a position (lanes from n on have none); stored at sample k0 on, with
// their boxes, and the boxes' rows and vector steps (rows times EWA_SPLAT_LANES-pixel pieces)
// added to *rows and *cost.
inline void ewa_splat_store8(const ewa_splat_args* args, uint k0, int n, float8 px, float8 py,
                             float8 J0, float8 J1, float8 J2, float8 J3, int8 ok,
                             __global float* fps, __global int* boxes, int2* rows, ulong* cost) {
    // Destination-space variance V = J R J^T + H (DESIGN.md 4.3).
    float s2 = args->sigma_r2, t2 = args->sigma_h2;
    float8 V00 = s2 * (J0 * J0 + J1 * J1) + t2, V01 = s2 * (J0 * J2 + J1 * J3);
    float8 V11 = s2 * (J2 * J2 + J3 * J3) + t2;
    float8 detJ = J0 * J3 - J1 * J2;
    float8 detV = s2 * s2 * detJ * detJ + t2 * (V00 + V11 - t2);
    float8 hx = sqrt(args->cutoff2 * V00), hy = sqrt(args->cutoff2 * V11);
    // A footprint wider than max_footprint is skipped (false for NaN too): its sample is
    // magnified so much that it would stall its band, and cover little.
    const float8 lane = (float8)(0.f, 1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f);
    ok &= isfinite(detV) & (2.f * hx <= args->max_footprint) & (2.f * hy <= args->max_footprint) &
          (lane < (float)n);
    float8 inv_det = 1.f / detV;
    float8 none = (float8)(0.f);
    px = select(none, px, ok);
    py = select(none, py, ok);
    hx = select(none, hx, ok);
    hy = select(none, hy, ok);
    int8 x0 = max(ewa_ceil_int8(px - hx), 0), x1 = min(ewa_floor_int8(px + hx), args->dst_cols - 1);
    int8 y0 = max(ewa_ceil_int8(py - hy), 0), y1 = min(ewa_floor_int8(py + hy), args->dst_rows - 1);
    ok &= (x0 <= x1) & (y0 <= y1);
    int8 zero = (int8)(0);
    int8 nx = select(zero, x1 - x0 + 1, ok), ny = select(zero, y1 - y0 + 1, ok);
    x0 = select(zero, x0, ok);
    y0 = select(zero, y0, ok);
    float8 q[EWA_SPLAT_FP_COUNT] = {
        px,
        py,
        select(none, V11 * inv_det, ok),
        select(none, -V01 * inv_det, ok),
        select(none, V00 * inv_det, ok),
        select(none, fabs(detJ) * args->weight_scale * rsqrt(detV), ok)};
    int8 b[4] = {x0, y0, nx, ny};
    const int stride = args->sample_stride;
    if (n == EWA_SPLAT_LANES) {
        for (int i = 0; i < EWA_SPLAT_FP_COUNT; ++i) vstore8(q[i], 0, fps + i * stride + k0);
        for (int i = 0; i < 4; ++i) vstore8(b[i], 0, boxes + i * stride + k0);
    } else {
        float qs[EWA_SPLAT_FP_COUNT][EWA_SPLAT_LANES];
        int bs[4][EWA_SPLAT_LANES];
        for (int i = 0; i < EWA_SPLAT_FP_COUNT; ++i) vstore8(q[i], 0, qs[i]);
        for (int i = 0; i < 4; ++i) vstore8(b[i], 0, bs[i]);
        for (int l = 0; l < n; ++l) {
            for (int i = 0; i < EWA_SPLAT_FP_COUNT; ++i) fps[i * stride + k0 + l] = qs[i][l];
            for (int i = 0; i < 4; ++i) boxes[i * stride + k0 + l] = bs[i][l];
        }
    }
    if (any(ok)) {
        int8 first = select((int8)(INT_MAX), y0, ok), last = select((int8)(-1), y0 + ny - 1, ok);
        int4 f4 = min(first.lo, first.hi), l4 = max(last.lo, last.hi);
        int2 f2 = min(f4.lo, f4.hi), l2 = max(l4.lo, l4.hi);
        *rows = (int2)(min(rows->x, min(f2.x, f2.y)), max(rows->y, max(l2.x, l2.y)));
        long8 steps =
            convert_long8(ny) * convert_long8((nx + (EWA_SPLAT_LANES - 1)) / EWA_SPLAT_LANES);
        long4 s4 = steps.lo + steps.hi;
        *cost += (ulong)((s4.x + s4.y) + (s4.z + s4.w));
    }
}

#if MAP_KIND == EWA_MAP_REMAP
// As ewa_map_valid, for eight entries (x, y).
inline int8 ewa_map_valid8(float8 x, float8 y) {
    return (fabs(x) < EWA_COORD_LIMIT) & (fabs(y) < EWA_COORD_LIMIT);
}

// As ewa_map_derivative for eight entries c whose neighbours prev and next (x and y
// interleaved, as the map holds them) both exist.
inline void ewa_map_derivative8(float16 prev, float16 c, float16 next, float8* dx, float8* dy) {
    int8 has_prev = ewa_map_valid8(prev.even, prev.odd);
    int8 has_next = ewa_map_valid8(next.even, next.odd);
    float16 central = 0.5f * (next - prev), forward = next - c, backward = c - prev;
    *dx = select(select(select((float8)(0.f), backward.even, has_prev), forward.even, has_next),
                 central.even, has_prev & has_next);
    *dy = select(select(select((float8)(0.f), backward.odd, has_prev), forward.odd, has_next),
                 central.odd, has_prev & has_next);
}
#endif

// EWA_SPLAT_CHUNK consecutive samples of the extended grid (row-major, args.ext_cols wide) per
// work-item, EWA_SPLAT_LANES at a time as float8 vectors, one sample per lane: a homography's
// map and Jacobian (as ewa_projective_map), and a remap's where the eight samples lie inside
// one row away from the map's edges (as ewa_map_at; elsewhere sample by sample), then their
// footprints and boxes (ewa_splat_store8) and value indices. chunk_rows gets the chunk's rows
// [first, last] (first > last when it covers none), chunk_cost its vector steps.
__kernel void ewa_splat_setup(__global const float2* map, __global float* fps, __global int* boxes,
                              __global int* value_index, __global int2* chunk_rows,
                              __global ulong* chunk_cost, uint num_samples,
                              const ewa_splat_args args) {
    uint chunk = get_global_id(0), c0 = chunk * EWA_SPLAT_CHUNK;
    if (c0 >= num_samples) return;
    uint c_end = min(c0 + EWA_SPLAT_CHUNK, num_samples);
    int2 rows = (int2)(args.dst_rows, -1);
    ulong cost = 0;
    const int8 lanes = (int8)(0, 1, 2, 3, 4, 5, 6, 7);
    // The chunk's first sample's column and row; the lanes' follow it, wrapping at most once
    // per row where rows have at least EWA_SPLAT_LANES samples.
    int i0 = (int)(c0 % (uint)args.ext_cols), j0 = (int)(c0 / (uint)args.ext_cols);
    for (uint k0 = c0; k0 < c_end; k0 += EWA_SPLAT_LANES) {
        int n = (int)min((uint)EWA_SPLAT_LANES, c_end - k0);
        int8 is, js;
        if (args.ext_cols >= EWA_SPLAT_LANES) {
            is = i0 + lanes;
            int8 wrap = is >= args.ext_cols;  // -1 where the lane is on the next row
            is = select(is, is - args.ext_cols, wrap);
            js = j0 - wrap;
            i0 += EWA_SPLAT_LANES;
            if (i0 >= args.ext_cols) {
                i0 -= args.ext_cols;
                ++j0;
            }
        } else {
            int ks[EWA_SPLAT_LANES], ii[EWA_SPLAT_LANES], jj[EWA_SPLAT_LANES];
            vstore8(convert_int8(k0 + convert_uint8(lanes)), 0, ks);
            for (int l = 0; l < EWA_SPLAT_LANES; ++l) {
                ii[l] = ks[l] % args.ext_cols;
                jj[l] = ks[l] / args.ext_cols;
            }
            is = vload8(0, ii);
            js = vload8(0, jj);
        }
#if MAP_KIND == EWA_MAP_HOMOGRAPHY
        const float* H = args.M;
        float8 x = convert_float8(is - args.ring), y = convert_float8(js - args.ring);
        float8 p2 = H[6] * x + H[7] * y + H[8];
        int8 ok = p2 > EWA_HORIZON_EPS * (fabs(H[6] * x) + fabs(H[7] * y) + fabs(H[8]));
        float8 px = (H[0] * x + H[1] * y + H[2]) / p2;
        float8 py = (H[3] * x + H[4] * y + H[5]) / p2;
        ok &= (fabs(px) < EWA_COORD_LIMIT) & (fabs(py) < EWA_COORD_LIMIT);
        float8 J0 = (H[0] - px * H[6]) / p2, J1 = (H[1] - px * H[7]) / p2;
        float8 J2 = (H[3] - py * H[6]) / p2, J3 = (H[4] - py * H[7]) / p2;
#else
        int i = is.s0, j = js.s0;
        float8 px, py, J0, J1, J2, J3;
        int8 ok;
        if (n == EWA_SPLAT_LANES && js.s7 == j && i > 0 && i + EWA_SPLAT_LANES < args.src_cols &&
            j > 0 && j + 1 < args.src_rows) {
            __global const float* m = (__global const float*)(map + j * args.map_step + i);
            float16 c = vload16(0, m);
            ewa_map_derivative8(vload16(0, m - 2), c, vload16(0, m + 2), &J0, &J2);
            ewa_map_derivative8(vload16(0, m - 2 * args.map_step), c,
                                vload16(0, m + 2 * args.map_step), &J1, &J3);
            px = c.even;
            py = c.odd;
            ok = ewa_map_valid8(px, py);
        } else {
            // Sample by sample (ewa_map_at), at the map's edges.
            float q[6][EWA_SPLAT_LANES];
            int oks[EWA_SPLAT_LANES], ii[EWA_SPLAT_LANES], jj[EWA_SPLAT_LANES];
            vstore8(is, 0, ii);
            vstore8(js, 0, jj);
            for (int l = 0; l < EWA_SPLAT_LANES; ++l) {
                float2 x = (float2)(0.f);
                float4 J = (float4)(0.f);
                oks[l] = l < n && ewa_forward_map(&args, map, ii[l], jj[l], &x, &J) ? -1 : 0;
                q[0][l] = x.x;
                q[1][l] = x.y;
                q[2][l] = J.x;
                q[3][l] = J.y;
                q[4][l] = J.z;
                q[5][l] = J.w;
            }
            px = vload8(0, q[0]);
            py = vload8(0, q[1]);
            J0 = vload8(0, q[2]);
            J1 = vload8(0, q[3]);
            J2 = vload8(0, q[4]);
            J3 = vload8(0, q[5]);
            ok = vload8(0, oks);
        }
#endif
        ewa_splat_store8(&args, k0, n, px, py, J0, J1, J2, J3, ok, fps, boxes, &rows, &cost);
        // Value indices: the source's own samples as one vector; ring samples (their border
        // mode's) one by one.
        int8 u = is - args.ring, v = js - args.ring;
        int8 real = (u >= 0) & (v >= 0) & (u < args.src_cols) & (v < args.src_rows);
        int8 e = v * args.src_step + u * CN;
        if (n == EWA_SPLAT_LANES && all(real)) {
            vstore8(e, 0, value_index + k0);
        } else {
            int ii[EWA_SPLAT_LANES], jj[EWA_SPLAT_LANES];
            vstore8(is, 0, ii);
            vstore8(js, 0, jj);
            for (int l = 0; l < n; ++l) {
                value_index[k0 + l] = ewa_splat_value_index(&args, ii[l], jj[l]);
            }
        }
    }
    chunk_rows[chunk] = rows;
    chunk_cost[chunk] = cost;
}

// ewa_splat_addN: adds weights w (N pixels from p, in the first scratch plane) times the
// sample's value f to the channels' planes, w to the total weight's and, for the source's own
// samples (real), to the coverage's. Eight pixels (a footprint row's vector) and four (a
// 4 x 4 box's row: four-wide loads and stores, cheaper there than eight with four of no
// weight).
#define EWA_SPLAT_ADD(N)                                                                          \
    inline void ewa_splat_add##N(__global float* p, int plane, float##N w, float4 f, bool real) { \
        vstore##N(vload##N(0, p) + w * f.x, 0, p);                                                \
        if (CN > 1) {                                                                             \
            vstore##N(vload##N(0, p + plane) + w * f.y, 0, p + plane);                            \
            vstore##N(vload##N(0, p + 2 * plane) + w * f.z, 0, p + 2 * plane);                    \
        }                                                                                         \
        if (CN > 3) vstore##N(vload##N(0, p + 3 * plane) + w * f.w, 0, p + 3 * plane);            \
        p += CN * plane;                                                                          \
        vstore##N(vload##N(0, p) + w, 0, p);                                                      \
        if (SPLAT_RING && real) vstore##N(vload##N(0, p + plane) + w, 0, p + plane);              \
    }
EWA_SPLAT_ADD(8)
EWA_SPLAT_ADD(4)
#undef EWA_SPLAT_ADD

// A footprint whose box is at most 4 x 4 pixels (most of them, where the warp does not
// magnify): its sixteen weights as one vector, lane 4 r + i the box's pixel (i, r), then
// the rows [r0, r1) of the band (from its first row y0) that it covers added four pixels at
// a time (acc: the band's first plane at the box's first column). Whether a footprint takes
// this path depends on its box alone, so every band it meets weighs its pixels alike.
inline void ewa_splat_window4(__global float* acc, int stride, int plane, int4 box, float8 fp,
                              float4 f, bool real, int r0, int r1, int y0, float cutoff2,
                              float gauss_cut) {
    const float16 col = convert_float16(EWA_REPEAT4), row = convert_float16(EWA_SPREAD4);
    float16 dx = ((float)box.x - fp.FP_X) + col, dy = ((float)box.y - fp.FP_Y) + row;
    float16 q = (fp.FP_A * dx + 2.f * fp.FP_B * dy) * dx + fp.FP_C * dy * dy;
    int16 in = (q < cutoff2) & (col < (float)box.z);
    float16 g = exp(-0.5f * fmin(q, cutoff2)) - gauss_cut;
    float w[16];
    vstore16(select((float16)(0.f), fp.FP_W * g, in), 0, w);
    for (int r = r0; r < r1; ++r) {
        ewa_splat_add4(acc + r * stride, plane, vload4(0, w + 4 * (r + y0 - box.y)), f, real);
    }
}

// One work-item per EWA_SPLAT_BAND rows of the launch's rows [band_y0, band_y0 + band_rows):
// it walks the chunks, and in those whose rows meet its band, the samples whose box does, in
// sample order, and adds each footprint row's weights EWA_SPLAT_LANES pixels at a time to its
// scratch planes (no atomics, no races: the band is the work-item's alone). A footprint row
// is evaluated at the box's columns, weight 0 outside the ellipse, so one vector serves up to
// EWA_SPLAT_LANES pixels. The planes are args.scratch_stride floats per row, padded so the
// last vector of a row stays inside.
__kernel __attribute__((reqd_work_group_size(1, 1, 1))) void ewa_splat_accumulate(
    __global const SRC_T* src, __global const float* fps, __global const int* boxes,
    __global const int* value_index, __global const int2* chunk_rows, uint num_samples,
    __global float* scratch, __global DST_T* dst, __global float* coverage, int store_coverage,
    const ewa_splat_args args) {
    int band = get_global_id(0);
    int y0 = args.band_y0 + band * EWA_SPLAT_BAND;
    int y_end = min(y0 + EWA_SPLAT_BAND, args.band_y0 + args.band_rows);
    if (y0 >= y_end) return;
    const int stride = args.scratch_stride, plane = EWA_SPLAT_BAND * stride;
    __global float* acc = scratch + (size_t)band * EWA_SPLAT_PLANES * plane;
    for (int p = 0; p < EWA_SPLAT_PLANES; ++p) {
        for (int r = 0; r < y_end - y0; ++r) {
            __global float* row = acc + p * plane + r * stride;
            for (int i = 0; i < stride; i += EWA_SPLAT_LANES) vstore8((float8)(0.f), 0, row + i);
        }
    }
    float4 border = vload4(0, args.border);
    const float8 lane = (float8)(0.f, 1.f, 2.f, 3.f, 4.f, 5.f, 6.f, 7.f);
    uint chunks = (num_samples + EWA_SPLAT_CHUNK - 1) / EWA_SPLAT_CHUNK;
    const int n = args.sample_stride;  // elements per footprint or box quantity
    for (uint c = 0; c < chunks; ++c) {
        int2 rows = chunk_rows[c];
        if (rows.y < y0 || rows.x >= y_end) continue;
        uint k_end = min((c + 1) * EWA_SPLAT_CHUNK, num_samples);
        for (uint k = c * EWA_SPLAT_CHUNK; k < k_end; ++k) {
            int box_y = boxes[n + k], box_rows = boxes[3 * n + k];
            int r0 = max(box_y, y0), r1 = min(box_y + box_rows, y_end);
            if (r0 >= r1) continue;
            int4 box = (int4)(boxes[k], box_y, boxes[2 * n + k], box_rows);
            float8 fp = (float8)(fps[k], fps[n + k], fps[2 * n + k], fps[3 * n + k], fps[4 * n + k],
                                 fps[5 * n + k], 0.f, 0.f);
            int e = value_index[k];
            float4 f =
                e == EWA_SPLAT_BORDER_VALUE
                    ? border
                    : ewa_load(src, e >= 0 ? e : EWA_SPLAT_RING_INDEX(e));  // its own inverse
            if (box.z <= 4 && box.w <= 4) {
                ewa_splat_window4(acc + box.x, stride, plane, box, fp, f, e >= 0, r0 - y0, r1 - y0,
                                  y0, args.cutoff2, args.gauss_cut);
                continue;
            }
            // The lanes' offsets from the centre at the box's first columns.
            float8 dx0 = (lane + (float)box.x) - fp.FP_X;
            for (int py = r0; py < r1; ++py) {
                float dy = (float)py - fp.FP_Y;
                float cdy2 = fp.FP_C * dy * dy, bdy2 = 2.f * fp.FP_B * dy;
                __global float* row = acc + (py - y0) * stride + box.x;
                for (int xs = 0; xs < box.z; xs += EWA_SPLAT_LANES) {
                    float8 dx = dx0 + (float)xs;
                    float8 q = (fp.FP_A * dx + bdy2) * dx + cdy2;
                    // exp(-q/2) - exp(-r^2/2) inside the ellipse and the box, 0 elsewhere. q
                    // is clamped at r^2 first: exp's subnormal results far outside the ellipse
                    // take a microcode assist each (half the kernel's time without the clamp).
                    int8 in = (q < args.cutoff2) & (lane < (float)(box.z - xs));
                    float8 g = exp(-0.5f * fmin(q, args.cutoff2)) - args.gauss_cut;
                    ewa_splat_add8(row + xs, plane, select((float8)(0.f), fp.FP_W * g, in), f,
                                   e >= 0);
                }
            }
        }
    }

    // Normalise (DESIGN.md 4.4). CONSTANT splats the border value itself, so it is gated on
    // the total weight (the silhouette fades into the border value); the other modes on the
    // source's own coverage.
    for (int py = y0; py < y_end; ++py) {
        __global const float* row = acc + (py - y0) * stride;
        int band_py = py - args.band_y0;
        for (int px = 0; px < args.dst_cols; ++px) {
            float wsum = row[CN * plane + px];
            float cov = SPLAT_RING ? row[(CN + 1) * plane + px] : wsum;
            if (store_coverage) coverage[band_py * args.dst_cols + px] = cov;
            float gate = BORDER == EWA_BORDER_CONSTANT ? wsum : cov;
            float4 out = border;
            if (gate >= args.min_coverage && wsum > 0.f) {
                float4 sum = (float4)(row[px], 0.f, 0.f, 0.f);
#if CN > 1
                sum.y = row[plane + px];
                sum.z = row[2 * plane + px];
#endif
#if CN > 3
                sum.w = row[3 * plane + px];
#endif
                out = sum / wsum;
            } else if (BORDER == EWA_BORDER_TRANSPARENT) {
                continue;
            }
            ewa_store(dst, band_py * args.dst_step + px * CN, out);
        }
    }
}
