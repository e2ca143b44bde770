/* Constants and argument structs shared by the OpenCL kernels and the host.
 *
 * Plain C, included by both: the kernels get it inlined at embed time
 * (cmake/EmbedKernel.cmake), the host includes it from src/. Only 4-byte
 * members (float, int), so the layout is the same on both sides; the host
 * static_asserts the sizes.
 */
#ifndef EWA_SHARED_H
#define EWA_SHARED_H

/* Border modes: the values of cv::BorderTypes, so they pass through unchanged. */
#define EWA_BORDER_CONSTANT 0
#define EWA_BORDER_REPLICATE 1
#define EWA_BORDER_REFLECT 2
#define EWA_BORDER_WRAP 3
#define EWA_BORDER_REFLECT_101 4
#define EWA_BORDER_TRANSPARENT 5

/* How the kernel gets the inverse map. */
#define EWA_MAP_HOMOGRAPHY 0
#define EWA_MAP_REMAP 1

/* Deepest pyramid the gather can address (a 2^23-texel side still fits). */
#define EWA_MAX_LEVELS 24

/* A pixel is beyond the horizon when p2 <= EWA_HORIZON_EPS * (|N20 x| + |N21 y| + |N22|):
 * relative to the terms that cancel, so that a horizon lying exactly on a row of pixel
 * centres is not decided by float rounding noise. */
#define EWA_HORIZON_EPS 1e-5f

/* Source positions beyond this many texels from the origin are treated as beyond the
 * horizon: integer texel indices stay far from overflow and float positions keep
 * sub-texel meaning at the level that samples them. */
#define EWA_COORD_LIMIT 16777216.0f

/* REPLICATE, REFLECT, REFLECT_101 and WRAP define the image everywhere: a homography's source
 * position is then computed in double and folded into a range near the image
 * (ewa_fold_position), so no position is too far to sample. REPLICATE clamps it to this many
 * texels beyond the edge, where everything a footprint narrower than that sees is the edge. */
#define EWA_REPLICATE_REACH 4194304.0
/* Positions are folded only beyond this many texels (the pyramid's coarse levels repeat with
 * the image's period only approximately, so nearer ones stay as they are); the gather maps in
 * float within it (1/128 texel), in double beyond it or where float sees no point. */
#define EWA_FOLD_FROM 65536.0f

/* Level selection: the level is chosen so that the ellipse's minor axis variance there
 * is about EWA_LEVEL_TARGET_VAR level texels^2 (minor axis sigma ~ 1 texel). */
#define EWA_LEVEL_TARGET_VAR 2.0f
/* Where the anisotropy clamp widens a footprint across (its smaller eigenvalue raised by a
 * factor rho), the level choice aims at the filter's level target / rho, but not below this
 * (or the target, where that is smaller): ewa_pyramid_level. */
#define EWA_LEVEL_TARGET_MIN 1.0f

/* The gather's filter family (build option FILTER): the Gaussian, evaluated by recurrence,
 * or a radial weight from a table of EWA_FILTER_TABLE_SIZE entries over the squared radius
 * q in [0, support^2] (linearly interpolated), plus one 0 entry past the end. */
#define EWA_FILTER_GAUSSIAN 0
#define EWA_FILTER_TABLE 1
/* Whether the pyramid path blends a pixel's two neighbouring levels by its fractional level
 * (the table filters), or filters the finer level alone (the Gaussian: its level variance
 * is what the pyramid's blur leaves of V, so either level gives the same Gaussian; the finer
 * one aliases less, and the coarser costs a second filter). */
#define EWA_BLENDS_LEVELS(filter) ((filter) != EWA_FILTER_GAUSSIAN)
#define EWA_FILTER_TABLE_SIZE 1024
/* The degree of the polynomial the kernels evaluate Lanczos's weight by (lanczosPolynomial). */
#define EWA_WEIGHT_POLY_DEGREE 11
/* A table filter's negative weights count for at most this share of its positive weight
 * (scaled down together where they would weigh more: only where a footprint is cut). */
#define EWA_MAX_NEGATIVE_SHARE 0.5f

/* Output pixels per work-item of ewa_gather: consecutive along a row, as the lanes of its
 * vector set-up. */
#define EWA_GATHER_LANES 8

/* Floats per level of ewa_gather_args.uniform_ellipse; the table filters use the first
 * EWA_UNIFORM_TABLE_FIELDS (V on level 0, |V| and the fractional level). */
#define EWA_UNIFORM_FIELDS 11
#define EWA_UNIFORM_TABLE_FIELDS 5

/* Arguments of ewa_gather, passed by value as one struct. */
typedef struct {
    float N[9];            /* destination -> source homography, row-major, sign-normalised */
    float N_lo[9];         /* N - (double)(float)N: N to double precision as N + N_lo */
    float border[4];       /* border value, per channel, in the source's units */
    float sigma_r2;        /* reconstruction variance R = sigma_r^2 (texels^2) */
    float sigma_h2;        /* prefilter variance H = sigma_h^2 (pixels^2) */
    float cutoff2;         /* r^2: Mahalanobis cut-off (table filters: the support^2) */
    float max_aniso2;      /* A^2: largest allowed lmax / lmin (pyramid path) */
    float table_scale;     /* (EWA_FILTER_TABLE_SIZE - 1) / support^2: table entries per unit q */
    float prefilter_scale; /* share of the pyramid's blur taken out of V (1 or 0) */
    float level_target;    /* minor-axis variance (level texels^2) the level choice aims at */
    float level_floor;     /* smallest eigenvalue of V on a level, once its blur is removed */
    float gauss_cut;       /* exp(-cutoff2 / 2): the Gaussian's value at the cut-off */
    int dst_rows;
    int dst_cols;
    int dst_step;   /* in elements of the destination type */
    int dst_offset; /* in elements */
    int dst_y0;     /* first destination row of this launch (a band of band_rows rows) */
    int band_rows;  /* rows of this launch; dst and texel_counts hold the band only */
    int map_step;   /* remap: step of the float2 map, in float2 elements */
    int num_levels; /* 1 for the exact filter */
    /* The finest level stored (0 but for ewa::warpPerspectiveFromLevel): a pixel whose level
     * choice needs a finer one keeps the destination's value. */
    int first_level;
    int src_rows; /* the source's size (level 0 without margins) */
    int src_cols;
    int level_rows[EWA_MAX_LEVELS]; /* stored sizes, margins included */
    int level_cols[EWA_MAX_LEVELS];
    int level_step[EWA_MAX_LEVELS];   /* in elements of the source type */
    int level_offset[EWA_MAX_LEVELS]; /* in elements */
    int level_origin[EWA_MAX_LEVELS]; /* stored index of the level's texel 0 (its margin) */
    /* 1 when every pixel has the same ellipse (an affine warp on the pyramid), planned once
     * on the host. The Gaussian: the level L0 and, on it, the window's coefficients a, b2, c,
     * half-extents hx, hy, the level's V00, V01, V11, |V|, and the level's scale 2^-L0 and
     * texel origin. The table filters: V00, V01, V11 and |V| on level 0, and the fractional
     * level. */
    int uniform;
    int uniform_level;
    float uniform_ellipse[EWA_UNIFORM_FIELDS];
} ewa_gather_args;

/* Arguments of ewa_pyr_down: one level from the one below. Sizes are the stored ones; a
 * level's texel i is stored at index i + origin (its margin, src/gather/pyramid.hpp). */
typedef struct {
    float border[4];
    int src_rows, src_cols, src_step, src_offset; /* steps/offsets in floats */
    int dst_rows, dst_cols, dst_step, dst_offset;
    int src_origin, dst_origin;
} ewa_pyr_args;

/* Texels of a row per work-item of ewa_pyr_convert and ewa_pyr_down. */
#define EWA_PYR_OUT 4

/* Forward splatting (kernels/splat.cl): one work-item of ewa_splat_accumulate sums
 * EWA_SPLAT_BAND destination rows in scratch planes of its own. */
#define EWA_SPLAT_BAND 32
/* Source samples per vector of ewa_splat_setup, and destination pixels per vector of
 * ewa_splat_accumulate (the scratch planes' rows are padded by as many floats). */
#define EWA_SPLAT_LANES 8
/* Source samples per work-item of ewa_splat_setup: the accumulation skips a chunk whose
 * samples' boxes all miss its band. */
#define EWA_SPLAT_CHUNK 64
/* Footprint quantities stored per sample, in this order (kernels/splat.cl): centre x, y,
 * conic a, b, c, weight. */
#define EWA_SPLAT_FP_COUNT 6

/* What ewa_splat_setup stores per sample for the accumulation to fetch its value: an element
 * index >= 0 for the source's own samples, EWA_SPLAT_BORDER_VALUE for CONSTANT's ring, and
 * EWA_SPLAT_RING_INDEX(e) (< -1) for a ring sample that fetches element e. */
#define EWA_SPLAT_BORDER_VALUE (-1)
#define EWA_SPLAT_RING_INDEX(e) (-(e)-2)

/* Arguments of the splat kernels, passed by value as one struct. */
typedef struct {
    float M[9];          /* source -> destination homography, row-major, sign-normalised */
    float border[4];     /* border value, per channel, in the source's units */
    float sigma_r2;      /* reconstruction variance R = sigma_r^2 (texels^2) */
    float sigma_h2;      /* prefilter variance H = sigma_h^2 (pixels^2) */
    float cutoff2;       /* r^2: Mahalanobis cut-off of the footprint */
    float weight_scale;  /* 1 / (2 pi m(r)), m(r) the shifted, cut Gaussian's mass */
    float max_footprint; /* largest footprint side (pixels); larger samples are skipped */
    float min_coverage;  /* pixels below it get the border value (TRANSPARENT: untouched) */
    float gauss_cut;     /* exp(-r^2 / 2): the Gaussian's value at the cut-off */
    int src_rows;
    int src_cols;
    int src_step; /* in elements of the source type */
    int ring;     /* samples added beyond each side of the source by the border mode */
    int ext_rows; /* src_rows + 2 ring */
    int ext_cols; /* src_cols + 2 ring */
    int dst_rows;
    int dst_cols;
    int dst_step;       /* in elements of the destination type */
    int scratch_stride; /* floats per row of ewa_splat_accumulate's scratch planes */
    int sample_stride;  /* elements per footprint or box quantity: the samples, padded */
    int band_y0;        /* first destination row of this launch (dst and coverage hold them) */
    int band_rows;      /* rows of this launch */
    int map_step;       /* forward map: step of the float2 map, in float2 elements */
} ewa_splat_args;

#endif /* EWA_SHARED_H */
