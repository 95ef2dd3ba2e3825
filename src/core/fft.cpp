#include "isusim/core/fft.h"

#include <bit>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "isusim/core/conventions.h"

namespace isusim {

std::size_t next_power_of_two(std::size_t n) {
  if (n <= 1) return 1;
  if (n > (std::size_t{1} << (8 * sizeof(std::size_t) - 1))) throw std::length_error("next_power_of_two: too large");
  return std::bit_ceil(n);
}

void fft(std::vector<std::complex<double>>& data, bool inverse) {
  const std::size_t n = data.size();
  if (n <= 1) return;
  if (!std::has_single_bit(n)) throw std::invalid_argument("fft: the length must be a power of two");

  // Bit-reversal permutation.
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; (j & bit) != 0; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(data[i], data[j]);
  }

  // Twiddles w_k = exp(-+2 pi i k / n), k < n/2, each from std::cos/std::sin.
  const double sign = inverse ? 1.0 : -1.0;
  std::vector<std::complex<double>> w(n / 2);
  for (std::size_t k = 0; k < n / 2; ++k) {
    const double a = 2.0 * kPi * static_cast<double>(k) / static_cast<double>(n);
    w[k] = {std::cos(a), sign * std::sin(a)};
  }

  // Butterflies: a stage of span `len` uses every (n / len)-th twiddle.
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t half = len / 2;
    const std::size_t stride = n / len;
    for (std::size_t start = 0; start < n; start += len) {
      for (std::size_t k = 0; k < half; ++k) {
        // t = w * x, written out: std::complex's operator* checks for
        // infinities (Annex G), which is several times slower.
        const std::complex<double> wk = w[k * stride];
        const std::complex<double> x = data[start + k + half];
        const std::complex<double> t{wk.real() * x.real() - wk.imag() * x.imag(),
                                     wk.real() * x.imag() + wk.imag() * x.real()};
        data[start + k + half] = data[start + k] - t;
        data[start + k] += t;
      }
    }
  }
}

}  // namespace isusim
