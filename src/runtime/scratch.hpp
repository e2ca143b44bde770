// Scratch memory for large per-call buffers on a device that works in host memory: mappings
// with transparent huge pages asked for, kept in a bounded pool between calls.
#pragma once

#include <cstddef>
#include <opencv2/core/mat.hpp>

namespace ewa {
namespace detail {

// Buffers above this many bytes are worth a mapping of the pool's. Smaller ones come from
// malloc, which serves them from its heap once one was freed (glibc's mmap threshold rises
// to 32 MiB), so repeated calls touch pages that are already there; larger ones it maps
// afresh, and the kernel faults in and zeroes them, on every call.
constexpr size_t kScratchMapFrom = size_t{32} << 20;

// A mapping of the pool's: `data` (huge page aligned, at least the bytes asked for) inside
// the mapping that begins at `base`.
struct ScratchBlock {
    void* base = nullptr;
    size_t length = 0;
    void* data = nullptr;
};

// A block of at least bytes from the pool (a kept one if one is large enough, else a new
// mapping), or an empty block when no mapping could be made. Thread-safe.
ScratchBlock takeScratch(size_t bytes);

// Gives a block back: the pool keeps it for a later takeScratch (up to 1 GiB in all, the
// oldest unmapped first), madvise(MADV_FREE)d so that under memory pressure the kernel takes
// its pages back rather than swapping them. Thread-safe (the OpenCL runtime frees buffers on
// its own threads).
void giveScratch(const ScratchBlock& block);

// An allocator for host Mats of a call (a splat's interleaved forward map): blocks of the
// pool above kScratchMapFrom bytes, OpenCV's own allocator below.
cv::MatAllocator* scratchMatAllocator();

}  // namespace detail
}  // namespace ewa
