#pragma once
// Reading structured values out of a fuzzer's bytes (libFuzzer's FuzzedDataProvider in spirit,
// written out so that the targets also build with g++ for the regression replay).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace cpsm::fuzz {

class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return pos_ >= size_; }
  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  /// An integer in [lo, hi].
  int range(int lo, int hi) { return lo + static_cast<int>(byte() % static_cast<unsigned>(hi - lo + 1)); }
  /// A double in [lo, hi] on a grid of 2^16 steps (with now and then an exact end or middle, so
  /// that touching and coinciding cases come up).
  double real(double lo, double hi) {
    const unsigned v = static_cast<unsigned>(byte()) << 8 | byte();
    switch (v % 61) {
      case 0: return lo;
      case 1: return hi;
      case 2: return 0.5 * (lo + hi);
      default: return lo + (hi - lo) * (v / 65535.0);
    }
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// Stops the run as a crash, with a reason a person can read in the fuzzer's log.
[[noreturn]] inline void defect(const char* what) {
  std::fprintf(stderr, "fuzz defect: %s\n", what);
  std::fflush(stderr);
  __builtin_trap();
}

}  // namespace cpsm::fuzz
