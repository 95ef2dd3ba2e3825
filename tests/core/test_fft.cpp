// The FFT against the defining sum (a direct DFT), its inverse and Parseval's identity.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>
#include <stdexcept>
#include <vector>

#include "isusim/core/fft.h"

using namespace isusim;
using cd = std::complex<double>;

namespace {

std::vector<cd> direct_dft(const std::vector<cd>& x, double sign) {
  const std::size_t n = x.size();
  std::vector<cd> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    cd s = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      // j k mod n keeps the angle small and exact
      const double a = 2.0 * M_PI * static_cast<double>((j * k) % n) / static_cast<double>(n);
      s += x[j] * cd(std::cos(a), sign * std::sin(a));
    }
    out[k] = s;
  }
  return out;
}

std::vector<cd> random_signal(std::size_t n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<cd> x(n);
  for (auto& v : x) v = {u(g), u(g)};
  return x;
}

}  // namespace

TEST(Fft, MatchesTheDefiningSum) {
  for (std::size_t n : {1u, 2u, 4u, 8u, 16u, 64u, 256u}) {
    const std::vector<cd> x = random_signal(n, static_cast<unsigned>(n));
    for (const bool inverse : {false, true}) {
      std::vector<cd> y = x;
      fft(y, inverse);
      const std::vector<cd> ref = direct_dft(x, inverse ? 1.0 : -1.0);
      for (std::size_t k = 0; k < n; ++k) {
        EXPECT_NEAR(y[k].real(), ref[k].real(), 1e-12 * static_cast<double>(n)) << "n " << n << " k " << k;
        EXPECT_NEAR(y[k].imag(), ref[k].imag(), 1e-12 * static_cast<double>(n)) << "n " << n << " k " << k;
      }
    }
  }
}

TEST(Fft, InverseUndoesForwardAndParsevalHolds) {
  const std::size_t n = 1 << 14;
  const std::vector<cd> x = random_signal(n, 7);
  std::vector<cd> y = x;
  fft(y);
  double ex = 0.0, ey = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    ex += std::norm(x[k]);
    ey += std::norm(y[k]);
  }
  EXPECT_NEAR(ey / static_cast<double>(n), ex, 1e-10 * ex);  // sum |X|^2 = N sum |x|^2
  fft(y, true);
  double worst = 0.0;
  for (std::size_t j = 0; j < n; ++j) worst = std::max(worst, std::abs(y[j] / static_cast<double>(n) - x[j]));
  EXPECT_LT(worst, 1e-13);
}

TEST(Fft, RefusesLengthsThatAreNotPowersOfTwo) {
  std::vector<cd> x(12);
  EXPECT_THROW(fft(x), std::invalid_argument);
  EXPECT_EQ(next_power_of_two(0), 1u);
  EXPECT_EQ(next_power_of_two(1), 1u);
  EXPECT_EQ(next_power_of_two(5), 8u);
  EXPECT_EQ(next_power_of_two(1024), 1024u);
}
