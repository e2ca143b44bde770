// Device-side prefix sums and a stable radix sort, for the splat's binning (DESIGN.md 4).
// No atomics: every work-item owns a block of elements and walks it in order, so the results
// are the same from run to run. Host driver: src/splat/splat_cl.cpp.
#include "ewa_shared.h"

// Exclusive prefix sum of each EWA_SCAN_BLOCK block of data[0, n), in place; block b's
// total goes to block_sums[b].
__kernel void ewa_scan_blocks(__global ulong* data, uint n, __global ulong* block_sums) {
    uint b = get_global_id(0);
    uint start = b * EWA_SCAN_BLOCK, end = min(start + EWA_SCAN_BLOCK, n);
    if (start >= n) return;
    ulong sum = 0;
    for (uint i = start; i < end; ++i) {
        ulong v = data[i];
        data[i] = sum;
        sum += v;
    }
    block_sums[b] = sum;
}

// Adds the scanned block totals to each block: the blocks' scans become one.
__kernel void ewa_scan_add(__global ulong* data, uint n, __global const ulong* block_sums) {
    uint b = get_global_id(0);
    uint start = b * EWA_SCAN_BLOCK, end = min(start + EWA_SCAN_BLOCK, n);
    if (start >= n) return;
    ulong add = block_sums[b];
    for (uint i = start; i < end; ++i) data[i] += add;
}

// One radix pass, step 1: how many keys of each block have each digit
// ((key >> shift) & (EWA_RADIX_BUCKETS - 1)), stored digit-major so that an exclusive scan
// of hist gives every (digit, block) its first output position.
__kernel void ewa_radix_histogram(__global const uint* keys, uint n, uint block_size,
                                  uint num_blocks, uint shift, __global ulong* hist) {
    uint b = get_global_id(0);
    if (b >= num_blocks) return;
    uint counts[EWA_RADIX_BUCKETS];
    for (int d = 0; d < EWA_RADIX_BUCKETS; ++d) counts[d] = 0;
    uint start = b * block_size, end = min(start + block_size, n);
    for (uint i = start; i < end; ++i) ++counts[(keys[i] >> shift) & (EWA_RADIX_BUCKETS - 1)];
    for (int d = 0; d < EWA_RADIX_BUCKETS; ++d) hist[d * num_blocks + b] = counts[d];
}

// One radix pass, step 2: each block writes its pairs, in order, at the positions the scanned
// histogram gives: stable, so earlier passes' order survives within equal digits.
__kernel void ewa_radix_scatter(__global const uint* keys_in, __global const uint* vals_in,
                                __global uint* keys_out, __global uint* vals_out, uint n,
                                uint block_size, uint num_blocks, uint shift,
                                __global const ulong* offsets) {
    uint b = get_global_id(0);
    if (b >= num_blocks) return;
    uint pos[EWA_RADIX_BUCKETS];  // < 2^32: the host caps the pair count
    for (int d = 0; d < EWA_RADIX_BUCKETS; ++d) pos[d] = (uint)offsets[d * num_blocks + b];
    uint start = b * block_size, end = min(start + block_size, n);
    for (uint i = start; i < end; ++i) {
        uint key = keys_in[i];
        uint o = pos[(key >> shift) & (EWA_RADIX_BUCKETS - 1)]++;
        keys_out[o] = key;
        vals_out[o] = vals_in[i];
    }
}
