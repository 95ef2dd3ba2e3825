// The discrete Fourier transform of a power-of-two length (iterative radix-2
// Cooley–Tukey), shared by the random terrain profiles (terrain/spectrum.h),
// their power spectral density (terrain/roughness.h) and the ride metrics,
// which apply analogue transfer functions in the frequency domain
// (ride/ride_metrics.h).
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

namespace isusim {

/// The smallest power of two >= n (1 for n <= 1).
/// @throws std::length_error if it does not fit a std::size_t.
std::size_t next_power_of_two(std::size_t n);

/// In place: X_k = sum_j x_j exp(-2 pi i j k / N) (forward), or with exp(+...)
/// (inverse, without the factor 1/N). N = data.size() must be a power of two
/// (N = 0 and N = 1 are left as they are). The twiddle factors are evaluated
/// one by one (std::cos, std::sin), never by recurrence, so the rounding error
/// grows as log N.
/// @throws std::invalid_argument if N is not a power of two.
void fft(std::vector<std::complex<double>>& data, bool inverse = false);

}  // namespace isusim
