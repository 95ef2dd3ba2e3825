#include "isusim/ride/ride_metrics.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "isusim/core/conventions.h"
#include "isusim/core/error.h"
#include "isusim/core/fft.h"
#include "isusim/core/units.h"

namespace isusim::ride {
namespace {

using cd = std::complex<double>;

constexpr double kSqrtHalf = 0.70710678118654752440;

// The padding: the slowest pole decays to e^-40 (4e-18) before the response
// wraps around to the start.
constexpr double kDecays = 40.0;

// (a2 s^2 + a1 s + a0) at s.
cd quadratic(double a2, double a1, double a0, cd s) { return (a2 * s + a1) * s + a0; }

void check_series(std::span<const double> x, double dt_s, std::string_view name) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw InputError(fmt::format("dt_s = {}: the sampling step must be a finite time > 0", units::format_number(dt_s)));
  }
  if (x.empty()) throw InputError(fmt::format("{}: empty: give at least one sample", name));
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) throw InputError(fmt::format("{}[{}] = {}: not a finite number", name, i, x[i]));
  }
}

// The slowest decay rate of a weighting: the high-pass band limit (w1 / (2 Q1)),
// unless a pole of the other sections is slower.
double slowest_decay(Weighting w) {
  const WeightingParameters p = weighting_parameters(w);
  double rate = 2.0 * kPi * p.f1_Hz / (2.0 * p.Q1);
  rate = std::min(rate, 2.0 * kPi * p.f4_Hz / (2.0 * p.Q4));
  if (p.upward_step) rate = std::min(rate, 2.0 * kPi * p.f6_Hz / (2.0 * p.Q6));
  return rate;
}

}  // namespace

Weighting parse_weighting(std::string_view text, std::string_view option) {
  if (text == "Wk" || text == "wk" || text == "WK") return Weighting::Wk;
  if (text == "Wd" || text == "wd" || text == "WD") return Weighting::Wd;
  throw InputError(fmt::format("{} = \"{}\": unknown frequency weighting (Wk: vertical, Wd: horizontal, ISO 2631-1)",
                               option, excerpt(text)));
}

std::string_view weighting_name(Weighting w) { return w == Weighting::Wk ? "Wk" : "Wd"; }

WeightingParameters weighting_parameters(Weighting w) {
  // ISO 2631-1:1997 Annex A; ISO 8041-1:2017 Table 3 gives the same values.
  if (w == Weighting::Wk) return {0.4, kSqrtHalf, 100.0, kSqrtHalf, 12.5, 12.5, 0.63, true, 2.37, 0.91, 3.35, 0.91, 1.0};
  return {0.4, kSqrtHalf, 100.0, kSqrtHalf, 2.0, 2.0, 0.63, false, 0.0, 1.0, 0.0, 1.0, 1.0};
}

std::complex<double> weighting_response(Weighting w, double f_Hz) {
  const WeightingParameters p = weighting_parameters(w);
  const cd s(0.0, 2.0 * kPi * f_Hz);
  const double w1 = 2.0 * kPi * p.f1_Hz, w2 = 2.0 * kPi * p.f2_Hz;
  const double w3 = 2.0 * kPi * p.f3_Hz, w4 = 2.0 * kPi * p.f4_Hz;
  const cd high_pass = s * s / quadratic(1.0, w1 / p.Q1, w1 * w1, s);
  const cd low_pass = w2 * w2 / quadratic(1.0, w2 / p.Q2, w2 * w2, s);
  const cd transition = (1.0 + s / w3) / quadratic(1.0 / (w4 * w4), 1.0 / (p.Q4 * w4), 1.0, s);
  cd h = p.K * high_pass * low_pass * transition;
  if (p.upward_step) {
    const double w5 = 2.0 * kPi * p.f5_Hz, w6 = 2.0 * kPi * p.f6_Hz;
    h *= (w5 / w6) * (w5 / w6) * quadratic(1.0 / (w5 * w5), 1.0 / (p.Q5 * w5), 1.0, s) /
         quadratic(1.0 / (w6 * w6), 1.0 / (p.Q6 * w6), 1.0, s);
  }
  return h;
}

std::complex<double> absorbed_power_response(double f_Hz) {
  const cd s(0.0, 2.0 * kPi * f_Hz);
  return 14.5 * s * (s + 44.0) / ((s + 63.0) * quadratic(1.0, 24.0, 750.0, s));
}

std::complex<double> butterworth_lowpass_response(double f_Hz, double cutoff_Hz, int order) {
  if (order < 1 || order > 8) throw InputError(fmt::format("Butterworth order {}: must be from 1 to 8", order));
  if (!(cutoff_Hz > 0.0) || !std::isfinite(cutoff_Hz)) {
    throw InputError(fmt::format("low-pass cutoff = {} Hz: must be a finite frequency > 0",
                                 units::format_number(cutoff_Hz)));
  }
  // Poles on the unit circle, p_k = exp(i pi (2k + n + 1) / (2n)), in s / wc.
  const cd u(0.0, f_Hz / cutoff_Hz);
  cd den(1.0, 0.0);
  for (int k = 0; k < order; ++k) den *= u - std::polar(1.0, kPi * (2.0 * k + order + 1) / (2.0 * order));
  return 1.0 / den;
}

std::vector<double> filter_analogue(std::span<const double> x, double dt_s,
                                    const std::function<std::complex<double>(double)>& H, double slowest_decay_1_s,
                                    std::string_view name) {
  check_series(x, dt_s, name);
  const double pad_s = kDecays / slowest_decay_1_s;
  const double pad = std::ceil(pad_s / dt_s);
  if (!(pad < 1e9) || static_cast<double>(x.size()) > 1e9) {
    throw InputError(fmt::format("{}: {} samples at dt_s = {} s: the record and its {} s of settling padding are too "
                                 "many samples",
                                 name, x.size(), units::format_number(dt_s), units::format_number(pad_s)));
  }
  const std::size_t n = next_power_of_two(x.size() + static_cast<std::size_t>(pad));
  std::vector<cd> X(n, cd(0.0, 0.0));
  for (std::size_t j = 0; j < x.size(); ++j) X[j] = {x[j], 0.0};
  fft(X);
  const double df = 1.0 / (static_cast<double>(n) * dt_s);
  X[0] *= H(0.0).real();
  for (std::size_t k = 1; k < n / 2; ++k) {
    const cd h = H(static_cast<double>(k) * df);
    X[k] *= h;
    X[n - k] *= std::conj(h);
  }
  X[n / 2] *= H(static_cast<double>(n / 2) * df).real();  // the Nyquist bin stays real
  fft(X, /*inverse=*/true);
  std::vector<double> y(x.size());
  for (std::size_t j = 0; j < y.size(); ++j) y[j] = X[j].real() / static_cast<double>(n);
  return y;
}

std::vector<double> weighted_acceleration(std::span<const double> a_m_s2, double dt_s, Weighting w) {
  return filter_analogue(a_m_s2, dt_s, [w](double f) { return weighting_response(w, f); }, slowest_decay(w));
}

double rms(std::span<const double> x, std::string_view name) {
  if (x.empty()) throw InputError(fmt::format("{}: empty: give at least one sample", name));
  double sq = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) throw InputError(fmt::format("{}[{}] = {}: not a finite number", name, i, x[i]));
    sq += x[i] * x[i];
  }
  return std::sqrt(sq / static_cast<double>(x.size()));
}

double weighted_rms_m_s2(std::span<const double> a_m_s2, double dt_s, Weighting w) {
  return rms(weighted_acceleration(a_m_s2, dt_s, w), "a_w");
}

double vdv_m_s175(std::span<const double> a_m_s2, double dt_s, Weighting w) {
  const std::vector<double> aw = weighted_acceleration(a_m_s2, dt_s, w);
  double sum = 0.0;
  for (const double v : aw) sum += (v * v) * (v * v);
  return std::pow(sum * dt_s, 0.25);
}

std::vector<double> absorbed_power_output(std::span<const double> a_m_s2, double dt_s) {
  check_series(a_m_s2, dt_s, "a_m_s2");
  std::vector<double> a_ft(a_m_s2.begin(), a_m_s2.end());
  for (double& v : a_ft) v /= kFoot_m;
  // Poles -63 and -12 +- 25.3i: the slowest decays at 12 1/s.
  return filter_analogue(a_ft, dt_s, absorbed_power_response, 12.0);
}

double absorbed_power_W(std::span<const double> a_m_s2, double dt_s) {
  const double r = rms(absorbed_power_output(a_m_s2, dt_s), "y");
  return r * r;
}

double peak_lowpassed_m_s2(std::span<const double> a_m_s2, double dt_s, double cutoff_Hz, int order) {
  butterworth_lowpass_response(0.0, cutoff_Hz, order);  // checks the cutoff and order
  // The slowest Butterworth poles: wc sin(pi / (2 order)).
  const double decay = 2.0 * kPi * cutoff_Hz * std::sin(kPi / (2.0 * order));
  const std::vector<double> y = filter_analogue(
      a_m_s2, dt_s, [cutoff_Hz, order](double f) { return butterworth_lowpass_response(f, cutoff_Hz, order); },
      decay);
  double peak = 0.0;
  for (const double v : y) peak = std::max(peak, std::abs(v));
  return peak;
}

}  // namespace isusim::ride
