// Sampling of the unit cube and the estimators of a tolerance study
// (docs/design.md, "isusim tolerance"): pure functions, seeded locally, no
// dependence on threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <string_view>
#include <vector>

namespace isusim::design {

enum class Sampling {
  sobol,  ///< Sobol' points (Joe-Kuo direction numbers, Boost.Random), digitally shifted by the seed
  lhs,    ///< Latin hypercube: one point per stratum 1/n of every coordinate, random within it
};
std::string_view sampling_name(Sampling s);
/// Parses "sobol" or "lhs". @throws InputError naming `option`.
Sampling parse_sampling(std::string_view text, std::string_view option);

/// std::mt19937_64 of the seed (its sequence is fixed by the C++ standard)
/// with uniform numbers formed here rather than by the standard library's
/// distributions (which differ between implementations): the same seed gives
/// the same numbers everywhere.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  std::uint64_t bits() { return engine_(); }
  /// Uniform in (0, 1), never 0 or 1.
  double open01();
  /// Uniform integer in [0, n), n >= 1 (rejection: no modulo bias).
  std::uint64_t below(std::uint64_t n);
  /// Standard normal (Box-Muller, one value per pair of uniforms).
  double normal();

 private:
  std::mt19937_64 engine_;
};

/// The first n points of the d-dimensional Sobol' sequence (row-major n x d),
/// each coordinate (k + 1/2) 2^-53 for its leading 53 bits k, strictly inside
/// (0, 1). seed = 0: the sequence itself (its first point is the origin, then
/// 1/2, ...); otherwise every coordinate's bits are XORed with a random word
/// of the seed (a digital shift, which keeps the net property).
/// @throws InputError if d is 0 or above 3667.
std::vector<double> sobol_points(std::size_t d, std::size_t n, std::uint64_t seed);

/// n points of a Latin hypercube in d dimensions (row-major n x d): in every
/// coordinate exactly one point in each interval [i/n, (i+1)/n), uniform there.
std::vector<double> latin_hypercube(std::size_t d, std::size_t n, std::uint64_t seed);

/// The sample of Saltelli's scheme: two independent n x k matrices A and B of
/// the unit cube (the first and the last k coordinates of one 2k-dimensional
/// sample) and, for each variable i, A with its column i taken from B.
struct SaltelliDesign {
  std::size_t n = 0;
  std::size_t k = 0;
  std::vector<double> A;  ///< row-major n x k
  std::vector<double> B;  ///< row-major n x k
  /// Blocks: 0 = A, 1 = B, 2 + i = A_B^(i). Fills `u` (size k) with row j of block b.
  void row(std::size_t block, std::size_t j, std::span<double> u) const;
  std::size_t blocks(bool with_sensitivity) const { return with_sensitivity ? k + 2 : 1; }
};
SaltelliDesign saltelli_design(std::size_t k, std::size_t n, Sampling sampling, std::uint64_t seed);

/// First-order and total Sobol' indices of one variable with bootstrap
/// percentile intervals.
struct SobolIndex {
  double first = 0;
  double first_low = 0;
  double first_high = 0;
  double total = 0;
  double total_low = 0;
  double total_high = 0;
};

struct SensitivityResult {
  double variance = 0;          ///< of f over the rows of A and B used
  std::size_t rows = 0;         ///< rows j where every f(A), f(B), f(A_B^(i)) is finite
  std::vector<SobolIndex> indices;
  bool defined = false;         ///< false if the variance is zero (indices are then 0)
};

/// Saltelli's estimators (Saltelli et al. 2010, Table 2, with f(B) centred):
///   V   = variance of {f(A)_j, f(B)_j},
///   S_i = (1/n) sum_j (f(B)_j - mean) (f(A_B^i)_j - f(A)_j) / V,
///   ST_i = (1/(2n)) sum_j (f(A)_j - f(A_B^i)_j)^2 / V   (Jansen),
/// over the rows whose values are all finite, and `bootstrap` resamples of
/// those rows (with replacement, seeded) for the percentile interval of
/// probability `confidence`. `yAB[i]` are the values at A_B^(i).
SensitivityResult saltelli_indices(std::span<const double> yA, std::span<const double> yB,
                                   const std::vector<std::vector<double>>& yAB, int bootstrap, double confidence,
                                   std::uint64_t seed);

/// Mean, standard deviation, percentiles and histogram of a sample.
struct SampleStatistics {
  std::size_t count = 0;  ///< finite values
  double mean = 0;
  double std_dev = 0;     ///< with n - 1
  double min = 0;
  double max = 0;
  std::vector<double> percentile_levels;  ///< 1, 5, 50, 95, 99 (%)
  std::vector<double> percentiles;        ///< linear interpolation of the order statistics (Hyndman-Fan 7)
  std::vector<double> bin_edges;          ///< bins + 1 edges from min to max
  std::vector<std::size_t> bin_counts;
};
/// Statistics of the finite values of y (NaN: a failed evaluation, left out).
SampleStatistics describe(std::span<const double> y, int bins);

/// The p-quantile (0 <= p <= 1) of sorted values, Hyndman-Fan type 7.
double quantile_sorted(std::span<const double> sorted, double p);

}  // namespace isusim::design
