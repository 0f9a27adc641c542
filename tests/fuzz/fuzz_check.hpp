#pragma once
// What the harnesses share: a check that aborts (libFuzzer and the replays treat an
// abort as a crash, so a broken invariant is a finding like a sanitizer report), and a
// reader that turns fuzz bytes into values, with the extreme doubles that matter here.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#define FUZZ_CHECK(cond, ...)                                                  \
  do {                                                                         \
    if (!(cond)) {                                                             \
      std::fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond); \
      std::fprintf(stderr, __VA_ARGS__);                                       \
      std::fputc('\n', stderr);                                                \
      std::abort();                                                            \
    }                                                                          \
  } while (0)

namespace fleet::fuzz {

/// Consumes the input front to back; past its end every value reads as zero, so a
/// short input is still a complete (if dull) sequence.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  bool empty() const { return p_ == end_; }
  std::uint8_t byte() { return p_ == end_ ? 0 : *p_++; }
  std::uint64_t bits(int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | byte();
    return v;
  }
  /// A number in [lo, hi], from 16 bits.
  double in(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(bits(2)) / 65535.0; }
  /// A coordinate: mostly within +-span (where the interesting geometry is), else one
  /// of the values that break arithmetic: far, huge, infinite, NaN, tiny, or raw bits.
  double coordinate(double span) {
    const std::uint8_t kind = byte();
    switch (kind % 16) {
      case 0: return 1e6 * in(-1.0, 1.0);
      case 1: return (kind & 16 ? -1.0 : 1.0) * 1e300;
      case 2: return (kind & 16 ? -1.0 : 1.0) * std::numeric_limits<double>::max();
      case 3: return (kind & 16 ? -1.0 : 1.0) * std::numeric_limits<double>::infinity();
      case 4: return std::numeric_limits<double>::quiet_NaN();
      case 5: return (kind & 16 ? -1.0 : 1.0) * std::numeric_limits<double>::denorm_min();
      case 6: {
        const std::uint64_t raw = bits(8);
        double d;
        std::memcpy(&d, &raw, sizeof d);
        return d;
      }
      default: return in(-span, span);
    }
  }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
};

}  // namespace fleet::fuzz
