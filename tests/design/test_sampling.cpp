// Sampling and the estimators of the tolerance study against independent
// sources: the Sobol' sequence against a direct implementation of Bratley and
// Fox's algorithm from Joe and Kuo's published direction numbers, the Latin
// hypercube's strata, Saltelli's estimators on the Ishigami function against
// its analytic indices, the coverage of the bootstrap intervals over seeds,
// and the percentiles against closed forms.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <cstdint>
#include <vector>

#include "isusim/design/sampling.h"

using namespace isusim::design;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Joe and Kuo (2008), new-joe-kuo-6.21201, dimensions 2 and 3:
//   d s a m_i:  2 1 0 1,  3 2 1 1 3.  Dimension 1 has m_i = 1.
// Gray-code order: X_0 = 0, X_i = X_{i-1} xor V_c, c = the rightmost zero bit of i - 1.
std::vector<std::array<double, 3>> joe_kuo_points(int n) {
  constexpr int L = 32;
  std::array<std::array<std::uint32_t, L + 1>, 3> V{};
  for (int i = 1; i <= L; ++i) V[0][i] = 1U << (L - i);
  struct Dim {
    int s;
    unsigned a;
    std::vector<std::uint32_t> m;
  };
  const Dim dims[2] = {{1, 0, {1}}, {2, 1, {1, 3}}};
  for (int d = 0; d < 2; ++d) {
    const Dim& D = dims[d];
    auto& v = V[static_cast<std::size_t>(d + 1)];
    for (int i = 1; i <= D.s; ++i) v[i] = D.m[static_cast<std::size_t>(i - 1)] << (L - i);
    for (int i = D.s + 1; i <= L; ++i) {
      v[i] = v[i - D.s] ^ (v[i - D.s] >> D.s);
      for (int k = 1; k < D.s; ++k) v[i] ^= ((D.a >> (D.s - 1 - k)) & 1U) * v[i - k];
    }
  }
  std::vector<std::array<double, 3>> out(static_cast<std::size_t>(n));
  std::array<std::uint32_t, 3> X{};
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      int c = 1;
      for (std::uint32_t value = static_cast<std::uint32_t>(i - 1); value & 1U; value >>= 1) ++c;
      for (int d = 0; d < 3; ++d) X[static_cast<std::size_t>(d)] ^= V[static_cast<std::size_t>(d)][c];
    }
    for (int d = 0; d < 3; ++d) out[static_cast<std::size_t>(i)][static_cast<std::size_t>(d)] = X[static_cast<std::size_t>(d)] / 4294967296.0;
  }
  return out;
}

// The Ishigami function and its analytic indices (Ishigami and Homma 1990;
// Sobol' and Levitan 1999), a = 7, b = 0.1, x_i uniform on [-pi, pi].
constexpr double kA = 7.0;
constexpr double kB = 0.1;
double ishigami(const double* x) {
  return std::sin(x[0]) + kA * std::sin(x[1]) * std::sin(x[1]) + kB * std::pow(x[2], 4) * std::sin(x[0]);
}
struct Analytic {
  double S[3];
  double ST[3];
};
Analytic ishigami_indices() {
  const double pi4 = std::pow(kPi, 4);
  const double pi8 = pi4 * pi4;
  const double V1 = 0.5 * std::pow(1.0 + kB * pi4 / 5.0, 2);
  const double V2 = kA * kA / 8.0;
  const double V13 = kB * kB * pi8 * (1.0 / 18.0 - 1.0 / 50.0);
  const double V = V1 + V2 + V13;
  return {{V1 / V, V2 / V, 0.0}, {(V1 + V13) / V, V2 / V, V13 / V}};
}

SensitivityResult ishigami_study(std::size_t n, Sampling s, std::uint64_t seed, int bootstrap) {
  const SaltelliDesign d = saltelli_design(3, n, s, seed);
  std::vector<double> yA(n), yB(n);
  std::vector<std::vector<double>> yAB(3, std::vector<double>(n));
  std::vector<double> u(3), x(3);
  const auto f = [&](std::size_t block, std::size_t j) {
    d.row(block, j, u);
    for (int i = 0; i < 3; ++i) x[static_cast<std::size_t>(i)] = -kPi + 2.0 * kPi * u[static_cast<std::size_t>(i)];
    return ishigami(x.data());
  };
  for (std::size_t j = 0; j < n; ++j) {
    yA[j] = f(0, j);
    yB[j] = f(1, j);
    for (std::size_t i = 0; i < 3; ++i) yAB[i][j] = f(2 + i, j);
  }
  return saltelli_indices(yA, yB, yAB, bootstrap, 0.95, seed);
}

}  // namespace

TEST(Sobol, PointsAreJoeKuosSequence) {
  const auto ref = joe_kuo_points(256);
  const std::vector<double> p = sobol_points(3, 256, 0);
  for (std::size_t i = 0; i < 256; ++i) {
    for (std::size_t d = 0; d < 3; ++d) {
      // The reference has 32 bits; ours 53 bits of the 64-bit sequence, centred.
      EXPECT_NEAR(p[i * 3 + d], ref[i][d], 0x1.0p-32) << "point " << i << ", dimension " << d + 1;
    }
  }
  // The first points as printed by Joe and Kuo: (0,0,0), (0.5,0.5,0.5), (0.75,0.25,0.25), (0.25,0.75,0.75).
  EXPECT_NEAR(p[3 * 2 + 0], 0.75, 1e-15);
  EXPECT_NEAR(p[3 * 2 + 1], 0.25, 1e-15);
  EXPECT_NEAR(p[3 * 3 + 2], 0.75, 1e-15);
}

TEST(Sobol, ShiftedPointsKeepOnePointPerDyadicInterval) {
  // 2^m points of a (digitally shifted) Sobol' sequence: each coordinate has
  // exactly one point in each interval [k/2^m, (k+1)/2^m).
  for (const std::uint64_t seed : {0ULL, 1ULL, 12345ULL}) {
    const std::size_t n = 1024;
    const std::vector<double> p = sobol_points(6, n, seed);
    for (std::size_t d = 0; d < 6; ++d) {
      std::vector<int> hits(n, 0);
      for (std::size_t i = 0; i < n; ++i) {
        const double u = p[i * 6 + d];
        ASSERT_GT(u, 0.0);
        ASSERT_LT(u, 1.0);
        hits[static_cast<std::size_t>(u * n)] += 1;
      }
      for (std::size_t k = 0; k < n; ++k) EXPECT_EQ(hits[k], 1) << "seed " << seed << ", dimension " << d;
    }
  }
  EXPECT_NE(sobol_points(2, 4, 1), sobol_points(2, 4, 2));
}

TEST(LatinHypercube, OnePointPerStratumInEveryCoordinateAndSeeded) {
  const std::size_t n = 500;
  const std::vector<double> p = latin_hypercube(4, n, 7);
  for (std::size_t d = 0; d < 4; ++d) {
    std::vector<int> hits(n, 0);
    for (std::size_t i = 0; i < n; ++i) hits[static_cast<std::size_t>(p[i * 4 + d] * n)] += 1;
    for (std::size_t k = 0; k < n; ++k) EXPECT_EQ(hits[k], 1);
  }
  EXPECT_EQ(latin_hypercube(4, n, 7), p);
  EXPECT_NE(latin_hypercube(4, n, 8), p);
}

TEST(Random, BelowIsUniformWithinItsSamplingError) {
  Random r(3);
  const int n = 7;
  std::vector<int> counts(n, 0);
  const int draws = 70000;
  for (int i = 0; i < draws; ++i) counts[r.below(n)] += 1;
  for (const int c : counts) EXPECT_NEAR(c, draws / n, 5 * std::sqrt(draws / n));  // 5 sigma
  // Standard normal: mean 0 and variance 1 within 5 sampling errors.
  double s = 0, s2 = 0;
  for (int i = 0; i < draws; ++i) {
    const double z = r.normal();
    s += z;
    s2 += z * z;
  }
  EXPECT_NEAR(s / draws, 0.0, 5.0 / std::sqrt(draws));
  EXPECT_NEAR(s2 / draws, 1.0, 5.0 * std::sqrt(2.0 / draws));
}

TEST(Saltelli, IshigamiIndicesMatchTheAnalyticValues) {
  const Analytic a = ishigami_indices();
  // Analytic values (a = 7, b = 0.1): S = 0.3139, 0.4424, 0; ST = 0.5576, 0.4424, 0.2437.
  EXPECT_NEAR(a.S[0], 0.3139, 1e-4);
  EXPECT_NEAR(a.ST[2], 0.2437, 1e-4);
  for (const Sampling s : {Sampling::sobol, Sampling::lhs}) {
    const SensitivityResult r = ishigami_study(8192, s, 1, 200);
    ASSERT_TRUE(r.defined);
    EXPECT_EQ(r.rows, 8192U);
    for (std::size_t i = 0; i < 3; ++i) {
      std::printf("Ishigami %s n = 8192: S%zu = %.4f (analytic %.4f), ST%zu = %.4f (analytic %.4f)\n",
                  std::string(sampling_name(s)).c_str(), i + 1, r.indices[i].first, a.S[i], i + 1, r.indices[i].total,
                  a.ST[i]);
      EXPECT_NEAR(r.indices[i].first, a.S[i], 0.02) << sampling_name(s) << " S" << i + 1;
      EXPECT_NEAR(r.indices[i].total, a.ST[i], 0.02) << sampling_name(s) << " ST" << i + 1;
      EXPECT_LE(r.indices[i].first_low, r.indices[i].first);
      EXPECT_GE(r.indices[i].first_high, r.indices[i].first);
    }
  }
}

TEST(Saltelli, BootstrapIntervalsCoverTheAnalyticIndices) {
  // 100 independent Latin hypercubes of 1000 rows: how often the 95 %
  // intervals hold the analytic value of each of the six indices.
  const Analytic a = ishigami_indices();
  int covered[6] = {0, 0, 0, 0, 0, 0};
  const int seeds = 100;
  for (int seed = 1; seed <= seeds; ++seed) {
    const SensitivityResult r = ishigami_study(1000, Sampling::lhs, static_cast<std::uint64_t>(seed), 200);
    for (std::size_t i = 0; i < 3; ++i) {
      covered[i] += r.indices[i].first_low <= a.S[i] && a.S[i] <= r.indices[i].first_high ? 1 : 0;
      covered[3 + i] += r.indices[i].total_low <= a.ST[i] && a.ST[i] <= r.indices[i].total_high ? 1 : 0;
    }
  }
  for (int k = 0; k < 6; ++k) {
    std::printf("bootstrap 95 %% interval of %s%d covers the analytic value in %d of 100\n", k < 3 ? "S" : "ST", k % 3 + 1,
                covered[k]);
    // Nominal 95; 88 is more than three binomial standard deviations (2.2) below it.
    EXPECT_GE(covered[k], 88) << (k < 3 ? "S" : "ST") << k % 3 + 1 << " covered in " << covered[k] << " of 100";
  }
}

TEST(Saltelli, RowsWithAFailedEvaluationAreLeftOut) {
  std::vector<double> yA{1, 2, 3, NAN, 5, 6}, yB{2, 1, 4, 3, 6, 5};
  std::vector<std::vector<double>> yAB{{2, 1, 4, 3, NAN, 5}};
  const SensitivityResult r = saltelli_indices(yA, yB, yAB, 10, 0.9, 1);
  EXPECT_EQ(r.rows, 4U);
}

TEST(Describe, PercentilesMeanAndStandardDeviationOfOneToHundred) {
  std::vector<double> y;
  for (int i = 100; i >= 1; --i) y.push_back(i);
  y.push_back(NAN);  // a failed evaluation: left out
  const SampleStatistics s = describe(y, 10);
  EXPECT_EQ(s.count, 100U);
  EXPECT_DOUBLE_EQ(s.mean, 50.5);
  EXPECT_NEAR(s.std_dev, std::sqrt(100.0 * 101.0 / 12.0), 1e-12);  // n (n + 1) / 12 with n - 1
  // Hyndman-Fan type 7: x_(1 + p (n - 1)).
  const double want[] = {1.99, 5.95, 50.5, 95.05, 99.01};
  for (std::size_t k = 0; k < 5; ++k) EXPECT_NEAR(s.percentiles[k], want[k], 1e-12);
  for (const auto c : s.bin_counts) EXPECT_EQ(c, 10U);
  EXPECT_DOUBLE_EQ(s.bin_edges.front(), 1.0);
  EXPECT_DOUBLE_EQ(s.bin_edges.back(), 100.0);
}
