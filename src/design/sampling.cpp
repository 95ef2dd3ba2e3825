#include "isusim/design/sampling.h"

#include <algorithm>
#include <boost/random/sobol.hpp>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numeric>

#include "isusim/core/error.h"

namespace isusim::design {

std::string_view sampling_name(Sampling s) { return s == Sampling::sobol ? "sobol" : "lhs"; }

Sampling parse_sampling(std::string_view text, std::string_view option) {
  if (text == "sobol") return Sampling::sobol;
  if (text == "lhs") return Sampling::lhs;
  throw InputError(fmt::format("{} = \"{}\": must be sobol or lhs", option, text));
}

double Random::open01() { return (static_cast<double>(bits() >> 11) + 0.5) * 0x1.0p-53; }

double Random::normal() {
  const double u1 = open01();
  const double u2 = open01();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

std::uint64_t Random::below(std::uint64_t n) {
  // The largest multiple of n that fits: draws at or above it are rejected.
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  while (true) {
    const std::uint64_t r = bits();
    if (r < limit) return r % n;
  }
}

// ---- Points of the unit cube ----

std::vector<double> sobol_points(std::size_t d, std::size_t n, std::uint64_t seed) {
  if (d == 0 || d > 3667) {
    throw InputError(fmt::format("Sobol' points in {} dimensions: must be from 1 to 3667", d));
  }
  boost::random::sobol engine(static_cast<unsigned>(d));
  std::vector<std::uint64_t> shift(d, 0);
  if (seed != 0) {
    Random r(seed);
    for (auto& s : shift) s = r.bits();
  }
  // Boost's engine starts at the sequence's second point; the first is the
  // origin, so that the first 2^m points form a (t, m, s)-net.
  std::vector<double> out(n * d);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < d; ++c) {
      const std::uint64_t v = (i == 0 ? std::uint64_t{0} : static_cast<std::uint64_t>(engine())) ^ shift[c];
      out[i * d + c] = (static_cast<double>(v >> 11) + 0.5) * 0x1.0p-53;
    }
  }
  return out;
}

std::vector<double> latin_hypercube(std::size_t d, std::size_t n, std::uint64_t seed) {
  Random r(seed);
  std::vector<double> out(n * d);
  std::vector<std::size_t> perm(n);
  for (std::size_t c = 0; c < d; ++c) {
    std::iota(perm.begin(), perm.end(), std::size_t{0});
    for (std::size_t i = n; i > 1; --i) std::swap(perm[i - 1], perm[r.below(i)]);  // Fisher-Yates
    for (std::size_t i = 0; i < n; ++i) {
      out[i * d + c] = (static_cast<double>(perm[i]) + r.open01()) / static_cast<double>(n);
    }
  }
  return out;
}

void SaltelliDesign::row(std::size_t block, std::size_t j, std::span<double> u) const {
  const double* a = &A[j * k];
  const double* b = &B[j * k];
  if (block == 1) {
    std::copy(b, b + k, u.begin());
    return;
  }
  std::copy(a, a + k, u.begin());
  if (block >= 2) u[block - 2] = b[block - 2];
}

SaltelliDesign saltelli_design(std::size_t k, std::size_t n, Sampling sampling, std::uint64_t seed) {
  SaltelliDesign d;
  d.n = n;
  d.k = k;
  const std::vector<double> p = sampling == Sampling::sobol ? sobol_points(2 * k, n, seed) : latin_hypercube(2 * k, n, seed);
  d.A.resize(n * k);
  d.B.resize(n * k);
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t i = 0; i < k; ++i) {
      d.A[j * k + i] = p[j * 2 * k + i];
      d.B[j * k + i] = p[j * 2 * k + k + i];
    }
  }
  return d;
}

// ---- Estimators ----

namespace {

struct Estimate {
  double variance = 0;
  std::vector<double> first;
  std::vector<double> total;
};

// The estimators over the rows `rows` (indices into the value arrays).
Estimate estimate(std::span<const double> yA, std::span<const double> yB, const std::vector<std::vector<double>>& yAB,
                  std::span<const std::size_t> rows) {
  const double n = static_cast<double>(rows.size());
  double mean = 0;
  for (const std::size_t j : rows) mean += yA[j] + yB[j];
  mean /= 2 * n;
  double var = 0;
  for (const std::size_t j : rows) {
    var += (yA[j] - mean) * (yA[j] - mean) + (yB[j] - mean) * (yB[j] - mean);
  }
  var /= 2 * n - 1;
  Estimate e;
  e.variance = var;
  for (const auto& yi : yAB) {
    double s = 0;
    double t = 0;
    for (const std::size_t j : rows) {
      const double d = yi[j] - yA[j];
      s += (yB[j] - mean) * d;
      t += d * d;
    }
    e.first.push_back(var > 0 ? s / n / var : 0.0);
    e.total.push_back(var > 0 ? t / (2 * n) / var : 0.0);
  }
  return e;
}

}  // namespace

SensitivityResult saltelli_indices(std::span<const double> yA, std::span<const double> yB,
                                   const std::vector<std::vector<double>>& yAB, int bootstrap, double confidence,
                                   std::uint64_t seed) {
  std::vector<std::size_t> rows;
  for (std::size_t j = 0; j < yA.size(); ++j) {
    bool ok = std::isfinite(yA[j]) && std::isfinite(yB[j]);
    for (const auto& yi : yAB) ok = ok && std::isfinite(yi[j]);
    if (ok) rows.push_back(j);
  }
  SensitivityResult out;
  out.rows = rows.size();
  out.indices.resize(yAB.size());
  if (rows.size() < 2) return out;
  const Estimate e = estimate(yA, yB, yAB, rows);
  out.variance = e.variance;
  out.defined = e.variance > 0;
  // Bootstrap: the same resampled rows for every index.
  const std::size_t k = yAB.size();
  std::vector<std::vector<double>> first(k);
  std::vector<std::vector<double>> total(k);
  Random r(seed ^ 0x9E3779B97F4A7C15ULL);
  std::vector<std::size_t> resample(rows.size());
  for (int b = 0; b < bootstrap; ++b) {
    for (auto& j : resample) j = rows[r.below(rows.size())];
    const Estimate eb = estimate(yA, yB, yAB, resample);
    for (std::size_t i = 0; i < k; ++i) {
      first[i].push_back(eb.first[i]);
      total[i].push_back(eb.total[i]);
    }
  }
  const double lo = 0.5 * (1.0 - confidence);
  const double hi = 0.5 * (1.0 + confidence);
  for (std::size_t i = 0; i < k; ++i) {
    SobolIndex& s = out.indices[i];
    s.first = e.first[i];
    s.total = e.total[i];
    if (bootstrap > 0) {
      std::sort(first[i].begin(), first[i].end());
      std::sort(total[i].begin(), total[i].end());
      s.first_low = quantile_sorted(first[i], lo);
      s.first_high = quantile_sorted(first[i], hi);
      s.total_low = quantile_sorted(total[i], lo);
      s.total_high = quantile_sorted(total[i], hi);
    } else {
      s.first_low = s.first_high = s.first;
      s.total_low = s.total_high = s.total;
    }
  }
  return out;
}

double quantile_sorted(std::span<const double> sorted, double p) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = p * static_cast<double>(sorted.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(h));
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (h - static_cast<double>(i)) * (sorted[i + 1] - sorted[i]);
}

SampleStatistics describe(std::span<const double> y, int bins) {
  SampleStatistics s;
  std::vector<double> v;
  v.reserve(y.size());
  for (const double x : y) {
    if (std::isfinite(x)) v.push_back(x);
  }
  s.count = v.size();
  s.percentile_levels = {1, 5, 50, 95, 99};
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  // Two-pass mean and variance (no cancellation for a large mean).
  double sum = 0;
  for (const double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  double ss = 0;
  for (const double x : v) ss += (x - s.mean) * (x - s.mean);
  s.std_dev = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
  s.min = v.front();
  s.max = v.back();
  for (const double p : s.percentile_levels) s.percentiles.push_back(quantile_sorted(v, p / 100.0));
  const std::size_t nb = static_cast<std::size_t>(std::max(bins, 1));
  s.bin_counts.assign(nb, 0);
  for (std::size_t b = 0; b <= nb; ++b) {
    s.bin_edges.push_back(s.min + (s.max - s.min) * static_cast<double>(b) / static_cast<double>(nb));
  }
  for (const double x : v) {
    std::size_t b = s.max > s.min ? static_cast<std::size_t>((x - s.min) / (s.max - s.min) * static_cast<double>(nb)) : 0;
    s.bin_counts[std::min(b, nb - 1)] += 1;
  }
  return s;
}

}  // namespace isusim::design
