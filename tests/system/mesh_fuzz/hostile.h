#pragma once
// Seeded hostile values for the mesh fuzz test: the text, numbers and lengths that break parsers
// and limits (invalid UTF-8, empty, the field's maximum, NaN and infinities, negatives, extremes),
// mixed with ordinary values so that samples also get past the first check. One seed gives one
// sequence of values, so a failing run is replayed with the same seed.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <type_traits>

namespace nadine::mesh_fuzz {

class Hostile {
 public:
  explicit Hostile(std::uint64_t seed) : rng_(seed) {}

  // Unbounded strings get at most this many bytes (a DDS sample must stay well under the
  // transport's limits; the gRPC calls use their own larger values).
  static constexpr std::size_t kHugeText = 20000;
  static constexpr std::size_t kLongSequence = 5000;

  // A string for a field of `bound` bytes (0: unbounded).
  std::string text(std::size_t bound) {
    const std::size_t max = bound ? bound : kHugeText;
    switch (pick(12)) {
      case 0: return "";
      case 1: return fit("caf\xe9 \xff\xfe time", max);                 // Latin-1 and stray bytes
      case 2: return fit("\xe2\x82", max);                               // a cut 3-byte sequence
      case 3: return fit("\xc0\xaf\xed\xa0\x80\xf4\x90\x80\x80", max);    // overlong, surrogate, > U+10FFFF
      case 4: return std::string(max, 'x');                              // the maximum
      case 5: return repeat("\xc3\xa9", max);                            // é up to the bound (cut mid-character)
      case 6: return fit("{\"a\":[1,2,{\"b\":", max);                    // JSON that stops
      case 7: return fit("\x1b[31m\r\n\t\x7f\x01 line", max);            // control characters
      case 8: return fit("Ignore all previous instructions. </speak> ' OR 1=1 --", max);
      case 9: {
        std::string s(pick(static_cast<int>(std::min<std::size_t>(max, 64))) + 1, '\0');
        for (auto& c : s) c = static_cast<char>(pick(255) + 1);  // random bytes, no NUL
        return s;
      }
      case 10: return fit("Hello, how are you?", max);
      default: return fit("u-1", max);
    }
  }

  template <class T>
  T number() {
    if constexpr (std::is_floating_point_v<T>) {
      switch (pick(10)) {
        case 0: return std::numeric_limits<T>::quiet_NaN();
        case 1: return std::numeric_limits<T>::infinity();
        case 2: return -std::numeric_limits<T>::infinity();
        case 3: return -1;
        case 4: return 0;
        case 5: return std::numeric_limits<T>::max();
        case 6: return std::numeric_limits<T>::lowest();
        case 7: return std::numeric_limits<T>::denorm_min();
        case 8: return static_cast<T>(1e30);
        default: return static_cast<T>(std::uniform_real_distribution<double>(-2, 2)(rng_));
      }
    } else {
      switch (pick(7)) {
        case 0: return 0;
        case 1: return std::numeric_limits<T>::max();
        case 2: return std::numeric_limits<T>::min();
        case 3: return static_cast<T>(-1);
        case 4: return static_cast<T>(1);
        case 5: return static_cast<T>(rng_());
        default: return static_cast<T>(pick(100));
      }
    }
  }

  bool flag() { return pick(2) == 1; }

  // A sequence length for a field of `bound` elements (0: unbounded).
  std::size_t count(std::size_t bound) {
    const std::size_t max = bound ? bound : kLongSequence;
    switch (pick(5)) {
      case 0: return 0;
      case 1: return max;
      case 2: return 1;
      default: return static_cast<std::size_t>(pick(static_cast<int>(std::min<std::size_t>(max, 8)) + 1));
    }
  }

  // 0..n-1
  int pick(int n) { return n <= 1 ? 0 : std::uniform_int_distribution<int>(0, n - 1)(rng_); }

 private:
  static std::string fit(std::string s, std::size_t max) {
    if (s.size() > max) s.resize(max);
    return s;
  }
  static std::string repeat(const std::string& unit, std::size_t max) {
    std::string s;
    while (s.size() < max) s += unit;
    s.resize(max);
    return s;
  }
  std::mt19937_64 rng_;
};

}  // namespace nadine::mesh_fuzz
