// The scratch pool (scratch.hpp): mappings of huge pages, kept between calls. On this
// project's machines a fresh page costs a fault and zeroing at first touch, 4 KiB at a time
// (a 4096x4096 splat's 700 MB of footprints: a fifth of its time); 2 MiB pages cost 512
// times fewer faults, and a kept mapping none.
#include "runtime/scratch.hpp"

#include <sys/mman.h>

#include <cstdint>
#include <mutex>
#include <vector>

namespace ewa {
namespace detail {

namespace {

// Transparent huge pages' size on x86-64 and most other Linux targets.
constexpr size_t kHugePage = size_t{2} << 20;
// At most this much freed scratch memory is kept for later calls.
constexpr size_t kPoolCap = size_t{1} << 30;

size_t roundUp(size_t n, size_t to) { return (n + to - 1) / to * to; }

void* hugeAligned(void* p) {
    return reinterpret_cast<void*>(roundUp(reinterpret_cast<uintptr_t>(p), kHugePage));
}

class ScratchPool {
  public:
    // The smallest kept block whose data holds bytes, or an empty block.
    ScratchBlock take(size_t bytes) {
        std::lock_guard<std::mutex> lock(mutex_);
        auto best = kept_.end();
        for (auto it = kept_.begin(); it != kept_.end(); ++it) {
            if (capacity(*it) >= bytes && (best == kept_.end() || it->length < best->length)) {
                best = it;
            }
        }
        if (best == kept_.end()) return {};
        ScratchBlock b = *best;
        kept_.erase(best);
        held_ -= b.length;
        return b;
    }

    void give(const ScratchBlock& b) {
        std::vector<ScratchBlock> dropped;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (b.length > kPoolCap) {
                dropped.push_back(b);
            } else {
#ifdef MADV_FREE
                ::madvise(b.base, b.length, MADV_FREE);
#endif
                kept_.push_back(b);
                held_ += b.length;
                while (held_ > kPoolCap) {
                    dropped.push_back(kept_.front());
                    held_ -= kept_.front().length;
                    kept_.erase(kept_.begin());
                }
            }
        }
        for (const ScratchBlock& d : dropped) ::munmap(d.base, d.length);
    }

  private:
    static size_t capacity(const ScratchBlock& b) {
        return b.length - (static_cast<char*>(b.data) - static_cast<char*>(b.base));
    }

    std::mutex mutex_;
    std::vector<ScratchBlock> kept_;  // oldest first
    size_t held_ = 0;
};

// Lives until exit and beyond static destruction: buffers may be freed that late.
ScratchPool& pool() {
    static ScratchPool* p = new ScratchPool;
    return *p;
}

// A new mapping whose huge page aligned data holds bytes, huge pages asked for.
ScratchBlock mapScratch(size_t bytes) {
    const size_t span = roundUp(bytes, kHugePage);
    const size_t length = span + kHugePage;  // room to start on a huge page's boundary
    void* base =
        ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (base == MAP_FAILED) return {};
    void* data = hugeAligned(base);
#ifdef MADV_HUGEPAGE
    ::madvise(data, span, MADV_HUGEPAGE);  // a hint: without it, 4 KiB pages
#endif
    return {base, length, data};
}

class ScratchMatAllocator : public cv::MatAllocator {
  public:
    cv::UMatData* allocate(int dims, const int* sizes, int type, void* data0, size_t* step,
                           cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
        size_t total = CV_ELEM_SIZE(type);
        for (int i = dims - 1; i >= 0; --i) {
            if (step) step[i] = total;
            total *= sizes[i];
        }
        ScratchBlock block;
        if (data0 == nullptr && total > kScratchMapFrom) block = takeScratch(total);
        if (block.data == nullptr) {
            return cv::Mat::getStdAllocator()->allocate(dims, sizes, type, data0, step, flags,
                                                        usage);
        }
        auto* u = new cv::UMatData(this);
        u->data = u->origdata = static_cast<uchar*>(block.data);
        u->size = total;
        u->userdata = new ScratchBlock(block);
        return u;
    }
    bool allocate(cv::UMatData* u, cv::AccessFlag, cv::UMatUsageFlags) const override {
        return u != nullptr;
    }
    void deallocate(cv::UMatData* u) const override {
        if (u == nullptr) return;
        auto* block = static_cast<ScratchBlock*>(u->userdata);
        giveScratch(*block);
        delete block;
        delete u;
    }
};

}  // namespace

ScratchBlock takeScratch(size_t bytes) {
    ScratchBlock b = pool().take(bytes);
    return b.base != nullptr ? b : mapScratch(bytes);
}

void giveScratch(const ScratchBlock& block) { pool().give(block); }

cv::MatAllocator* scratchMatAllocator() {
    static ScratchMatAllocator* a = new ScratchMatAllocator;
    return a;
}

}  // namespace detail
}  // namespace ewa
