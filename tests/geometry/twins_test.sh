#!/usr/bin/env bash
# Every kernel helper has a C++ twin of the same name, so kernel and reference can be read
# side by side (STYLE.md):
#  1. the "Geometry" section of kernels/common.cl and src/geometry/geometry.hpp declare the
#     same ewa_* functions in the same order;
#  2. every other inline ewa_* helper of kernels/*.cl is defined in src/geometry/ or
#     src/reference/, or is named below as kernel-only, with the reason.
# usage: twins_test.sh SOURCE_DIR
set -euo pipefail
cd "$1"

# Kernel-only helpers: how the kernels lay out work that the reference does directly.
declare -A KERNEL_ONLY=(
    [ewa_mod]="integer modulo by a float quotient; the reference uses %"
    [ewa_ceil_int]="ceil to int without PoCL's branchy scalar ceil; the reference uses std::ceil"
    [ewa_floor_int]="as ewa_ceil_int, for floor"
    [ewa_ceil_int8]="ewa_ceil_int for eight values"
    [ewa_floor_int8]="ewa_floor_int for eight values"
    [ewa_load]="CN channels of a stored texel; the reference reads cv::Mat"
    [ewa_load_float]="CN channels of a float level texel; as ewa_load"
    [ewa_store_float]="ewa_load_float's store; the reference writes cv::Mat"
    [ewa_line_intervals8]="eight lines of ewa_line_interval at once, as vectors"
    [ewa_run_start]="a line split into runs of stored texels; the reference maps each texel"
    [ewa_reflect_period]="REFLECT's period and mirror index; the reference's ewa_border_index has them inline"
    [ewa_run_next]="as ewa_run_start"
    [ewa_run_length]="as ewa_run_start"
    [ewa_gauss_run_vec]="ewa_gauss_run as vectors of consecutive texels"
    [ewa_gauss_columns]="ewa_gauss_run for eight adjacent columns at once, as vector lanes"
    [ewa_columns_start]="the start of ewa_gauss_columns' differencing"
    [ewa_gauss_edge]="ewa_gauss_columns for lines that all read one edge column (REPLICATE)"
    [ewa_gauss_edge_replay]="ewa_gauss_edge from a plan's recorded row weights; the reference keeps no record"
    [ewa_rows_of_lines]="the rows ewa_gauss_columns spans"
    [ewa_filter_weight8]="ewa_filter_weight for eight values, as vectors"
    [ewa_filter_weight]="a table filter's weight: the reference's filterWeight (src/gather/filters.cpp), computed or from the table"
    [ewa_cubic_weight]="the Keys cubic, as the reference's filterWeight for Robidoux"
    [ewa_cubic_weight8]="ewa_cubic_weight for eight values"
    [ewa_poly_weight]="Lanczos by lanczosPolynomial (src/gather/filters.cpp); the reference evaluates the filter"
    [ewa_poly_weight8]="ewa_poly_weight for eight values"
    [ewa_table_sums_init]="the table filters' vector sums, inside the reference's ewa_filter_level"
    [ewa_table_sums_add]="as ewa_table_sums_init"
    [ewa_table_sums_fold]="as ewa_table_sums_init"
    [ewa_table_columns]="ewa_table_run for eight adjacent columns at once, as vector lanes"
    [ewa_table_row]="ewa_table_run as vectors of consecutive texels"
    [ewa_any8]="any() of a lane mask without branches; the reference has no lanes"
    [ewa_columns_row]="a row of ewa_gauss_columns' eight or four lanes"
    [ewa_columns_far]="whether ewa_gauss_columns can start and end its rows at a line"
    [ewa_filter_window4]="a 4 x 4 window as vectors, a case of the reference's ewa_filter_level"
    [ewa_window4_sum]="ewa_filter_window4's sums for given weights"
    [ewa_lane_texel]="a texel of ewa_window_lanes1 and 2 (eight lanes' windows at once) from private memory"
    [ewa_filter_tall4]="ewa_filter_window4 for four columns over more rows, a case of the reference's ewa_filter_level"
    [ewa_gather_pixel]="one pixel of the kernel's band; the reference loops over pixels"
    [ewa_pyr_down_texel]="one texel of the reference's ewa_pyr_down, which loops over a level"
    [ewa_pyr_down_item]="a work-item's texels of the reference's ewa_pyr_down"
    [ewa_pyr_tap]="a texel of the level below as float; the reference's levels are float"
    [ewa_pyr_tap16]="ewa_pyr_tap as a vector of sixteen elements"
    [ewa_load_source]="a source texel as float, as the reference's level 0"
    [ewa_gather_lanes]="pixels as vector lanes; the reference takes them one by one"
    [ewa_pow2i8]="2^e from exponent bits for ewa_level_ellipse8 and the lanes' level test"
    [ewa_level_ellipse8]="ewa_sample_level's set-up for eight pixels as vectors"
    [ewa_table_lanes]="a table filter's pixels as vector lanes for the set-up; the reference takes them one by one"
    [ewa_lanes_denominator]="ewa_projective_map's denominator for eight pixels"
    [ewa_lanes_position]="ewa_projective_map's position for eight pixels, and which the vector set-up takes"
    [ewa_lanes_sky]="eight pixels beyond the horizon at once"
    [ewa_clamp_anisotropy8]="ewa_clamp_anisotropy for eight pixels"
    [ewa_table_window]="ewa_filter_level's table filter over a small window, as vector rows"
    [ewa_table_window_rows]="ewa_table_window's rows"
    [ewa_table_window_fits]="whether ewa_table_window takes an ellipse; the reference has no window path"
    [ewa_table_window_fits8]="ewa_table_window_fits for eight pixels"
    [ewa_table_window_level]="ewa_table_window with the negative lobes' bound, for ewa_filter_level and ewa_table_lanes"
    [ewa_table_window_bound]="ewa_table_window_level's test of the negative lobes' bound, shared with ewa_table_window_lanes"
    [ewa_table_window_weights]="ewa_table_window's weights into private memory, for ewa_table_window_lanes"
    [ewa_table_window_lanes]="eight lanes' ewa_table_window with shared weights, as runs of texels; the reference takes pixels one by one"
    [ewa_split_run]="a run of eight texels from two places, for ewa_window_lanes_split and ewa_table_window_lanes"
    [ewa_separable_weights]="an affine warp's 4 x 4 window weights without a cross term, for the lanes' shared windows"
    [ewa_lanes_share]="how eight lanes' windows share their weights, for the window paths of ewa_gather_lanes and ewa_table_lanes"
    [ewa_window_lanes_split]="ewa_window_lanes for an exact doubling's two sets of lanes"
    [ewa_run_texel]="which texel of a run of eight each vector element holds (ewa_window_lanes, ewa_table_window_lanes)"
    [ewa_run_parity]="which of two alternating weights each element of a run takes, as ewa_run_texel"
    [ewa_normalise]="ewa_filter_normalised's normalisation and clamp, shared with ewa_table_lanes' windows"
    [ewa_sample_levels]="ewa_sample_pyramid's levels once the level is chosen, shared with ewa_table_lanes"
    [ewa_uniform_ellipse8]="an affine warp's ellipse, planned once by setUniformEllipse (src/gather/gather_plan.cpp)"
    [ewa_window_fits8]="whether ewa_filter_window4 (or ewa_filter_tall4) applies, for eight pixels"
    [ewa_fold_level]="a level position onto the image for the window paths; the reference indexes every texel by the border"
    [ewa_fold_level8]="ewa_fold_level for eight pixels"
    [ewa_blend_levels]="ewa_sample_pyramid's blend of two levels, shared with the lanes; the reference blends inline"
    [ewa_gauss_run]="the Gaussian's loop over one run, inside the reference's ewa_filter_level"
    [ewa_table_run]="a table filter's loop over one run, as ewa_gauss_run"
    [ewa_add_signed]="a table filter's texel, signed; inside the reference's ewa_filter_level"
    [ewa_splat_value_index]="where a sample's value lies; the reference's ewa_splat_value reads it"
    [ewa_splat_store8]="eight samples' conics, weights and boxes as vectors; the reference's splatSample has them inline"
    [ewa_map_valid8]="ewa_map_valid for eight entries"
    [ewa_map_derivative8]="ewa_map_derivative for eight entries, as vectors"
    [ewa_splat_window4]="a footprint's 4 x 4 box as one vector; the reference weighs each pixel"
    [ewa_srgb_encode]="its twin is srgbEncode (src/gather/colour.cpp)"
    [ewa_gauss_run_replay]="ewa_gauss_run from a plan's recorded weights; the reference keeps no record"
    [ewa_record_index]="a work-item's place in a plan's record of the gather's calls"
    [ewa_line_terms]="a line's q terms, shared by the line path and a plan's replay; the reference evaluates q per texel"
    [ewa_block_offsets]="eight lines' offsets across, as ewa_line_terms"
    [ewa_group_terms]="eight lines' q terms, as ewa_line_terms"
    [ewa_store_windowed]="the lanes' windowed pixels stored, shared by ewa_gather_lanes and a plan's replay"
    [ewa_gauss_border_weight]="the Gaussian's weight of CONSTANT's unstored texels of a line, as vectors; the reference weighs each"
)

names() { grep -oE '^(inline )?[a-zA-Z][a-zA-Z0-9_:<> ]*[ *](ewa_[a-z0-9_]+)\(' | sed -E 's/.*(ewa_[a-z0-9_]+)\($/\1/'; }

fail=0
kernel_geometry=$(sed -n '/^\/\/ ---- Geometry/,/^\/\/ ---- End of the geometry/p' kernels/common.cl | names)
host_geometry=$(names < src/geometry/geometry.hpp)
if [ -z "$kernel_geometry" ]; then
    echo "FAIL: no Geometry section in kernels/common.cl"
    fail=1
elif [ "$kernel_geometry" != "$host_geometry" ]; then
    echo "FAIL: kernels/common.cl's geometry and src/geometry/geometry.hpp differ (name or order):"
    diff <(echo "$kernel_geometry") <(echo "$host_geometry") | sed 's/^/  /' || true
    fail=1
fi

host_defined=$(cat src/geometry/*.cpp src/reference/*.cpp | names | sort -u)
checked=0
for name in $(cat kernels/*.cl | grep -E '^inline ' | names | sort -u); do
    checked=$((checked + 1))
    if [ -n "${KERNEL_ONLY[$name]+x}" ]; then continue; fi
    if ! grep -qx "$name" <<<"$host_defined"; then
        echo "FAIL: kernel helper $name has no C++ twin in src/geometry or src/reference"
        fail=1
    fi
done
for name in "${!KERNEL_ONLY[@]}"; do
    if ! grep -qE "^inline .*[ *]$name\(" kernels/*.cl; then
        echo "FAIL: $name is listed as kernel-only but no kernel defines it"
        fail=1
    fi
done
echo "$checked kernel helpers, $(wc -l <<<"$kernel_geometry") geometry twins in order"
[ "$fail" -eq 0 ] && echo "twins: all present" || exit 1
