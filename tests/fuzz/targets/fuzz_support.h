#pragma once
// Shared by the libFuzzer entries: cutting one input into the pieces a stream delivers, and a
// failure that libFuzzer reports as a crash (with the input saved as an artifact).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <vector>

namespace nadine::fuzz {

// A property the parser promises does not hold: print why and abort, so libFuzzer keeps the input.
[[noreturn]] inline void violated(const char* what) {
  std::fprintf(stderr, "fuzz property violated: %s\n", what);
  std::abort();
}

// Cuts `bytes` into pieces whose sizes come from `sizes` (cycled; 1..64 bytes each), the way a
// socket or a serial line hands a stream over in arbitrary reads.
inline std::vector<std::string_view> pieces(std::string_view bytes, std::string_view sizes) {
  std::vector<std::string_view> out;
  std::size_t at = 0, k = 0;
  while (at < bytes.size()) {
    std::size_t n = sizes.empty() ? bytes.size() : 1 + static_cast<unsigned char>(sizes[k++ % sizes.size()]) % 64;
    if (n > bytes.size() - at) n = bytes.size() - at;
    out.push_back(bytes.substr(at, n));
    at += n;
  }
  return out;
}

// The first `split` bytes choose the piece sizes, the rest is the stream. Small seeds stay whole.
struct Split {
  std::string_view sizes;
  std::string_view stream;
};
inline Split split_input(const std::uint8_t* data, std::size_t size) {
  std::string_view all(reinterpret_cast<const char*>(data), size);
  if (all.empty()) return {};
  const std::size_t n = static_cast<unsigned char>(all[0]) % 8;
  if (n + 1 > all.size()) return {{}, all.substr(1)};
  return {all.substr(1, n), all.substr(1 + n)};
}

}  // namespace nadine::fuzz
