#pragma once
// In-place iterative radix-2 FFT; sizes are powers of two. Private to nadine_asr.
#include <complex>
#include <vector>

namespace nadine::asr::detail {

using Complex = std::complex<double>;

void fft(std::vector<Complex>& data, bool inverse);
std::size_t next_power_of_two(std::size_t n);

}  // namespace nadine::asr::detail
