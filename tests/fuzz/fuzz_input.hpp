// A small reader of fuzzer bytes (as LLVM's FuzzedDataProvider, without depending on
// clang's headers, so the regression replays also build with GCC). Past the end it yields 0.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace ewa_fuzz {

class Input {
  public:
    Input(const uint8_t* data, size_t size) : data_(data), size_(size) {}

    uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }

    // An integer in [lo, hi].
    int range(int lo, int hi) {
        uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v = (v << 8) | byte();
        return lo + static_cast<int>(v % static_cast<uint32_t>(hi - lo + 1));
    }

    // Any double, NaN and infinities included (8 raw bytes), or, for 3 values of a selector
    // byte in 4, a "reasonable" value in [-4, 4]: both the pathological and the normal case.
    double anyDouble() {
        uint8_t mode = byte();
        if (mode % 4 != 0) return (range(0, 1 << 20) / double(1 << 20)) * 8.0 - 4.0;
        uint64_t bits = 0;
        for (int i = 0; i < 8; ++i) bits = (bits << 8) | byte();
        double d;
        std::memcpy(&d, &bits, sizeof d);
        return d;
    }

    std::string rest() {
        std::string s(reinterpret_cast<const char*>(data_ + pos_), size_ - pos_);
        pos_ = size_;
        return s;
    }

  private:
    const uint8_t* data_;
    size_t size_;
    size_t pos_ = 0;
};

}  // namespace ewa_fuzz
