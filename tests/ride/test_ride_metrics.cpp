// Ride metrics against the standards and closed forms: the ISO 2631-1
// weightings against the tabulated factors (data/iso2631-1-weightings.csv:
// ISO 2631-1 Table 3 and ISO 8041-1 Annex B), the filtered sines against the
// analogue gains computed here from the standards' transfer functions (not
// from the code under test), absorbed power and VDV of sines in closed form,
// the Butterworth peak, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "isusim/core/error.h"
#include "isusim/ride/ride_metrics.h"

using namespace isusim;
using namespace isusim::ride;
using cd = std::complex<double>;

namespace {

constexpr double kTwoPi = 2.0 * M_PI;

// |H| of ISO 2631-1 Annex A written out from the standard (f in Hz): band
// limits (2nd-order Butterworth 0.4 and 100 Hz), transition f3 = f4, Q4, and
// for Wk the upward step f5, Q5, f6, Q6.
double iso_gain(bool wk, double f) {
  const cd p(0.0, kTwoPi * f);
  const double f1 = 0.4, f2 = 100.0, q = 1.0 / std::sqrt(2.0);
  const double f3 = wk ? 12.5 : 2.0, f4 = f3, Q4 = 0.63;
  cd h = 1.0 / (1.0 + std::sqrt(2.0) * kTwoPi * f1 / p + std::pow(kTwoPi * f1 / p, 2));   // high-pass
  h *= 1.0 / (1.0 + p / (q * kTwoPi * f2) + std::pow(p / (kTwoPi * f2), 2));             // low-pass
  h *= (1.0 + p / (kTwoPi * f3)) / (1.0 + p / (Q4 * kTwoPi * f4) + std::pow(p / (kTwoPi * f4), 2));
  if (wk) {
    const double f5 = 2.37, Q5 = 0.91, f6 = 3.35, Q6 = 0.91;
    h *= (1.0 + p / (Q5 * kTwoPi * f5) + std::pow(p / (kTwoPi * f5), 2)) /
         (1.0 + p / (Q6 * kTwoPi * f6) + std::pow(p / (kTwoPi * f6), 2)) * std::pow(f5 / f6, 2);
  }
  return std::abs(h);
}

// |H| of the Pradko–Lee filter, 14.5 s (s + 44) / ((s + 63)(s^2 + 24 s + 750)).
double pradko_lee_gain(double f) {
  const double w = kTwoPi * f;
  return 14.5 * w * std::hypot(44.0, w) / (std::hypot(63.0, w) * std::hypot(750.0 - w * w, 24.0 * w));
}

std::vector<double> sine(double f, double fs, double T, double A = 1.0) {
  std::vector<double> a(static_cast<std::size_t>(std::llround(T * fs)));
  for (std::size_t j = 0; j < a.size(); ++j) a[j] = A * std::sin(kTwoPi * f * static_cast<double>(j) / fs);
  return a;
}

// The amplitude of the component at f in y[j0 ..] by least squares on sin and cos.
double amplitude_at(const std::vector<double>& y, double f, double fs, std::size_t j0) {
  double ss = 0, cc = 0, sc = 0, ys = 0, yc = 0;
  for (std::size_t j = j0; j < y.size(); ++j) {
    const double t = static_cast<double>(j) / fs;
    const double s = std::sin(kTwoPi * f * t), c = std::cos(kTwoPi * f * t);
    ss += s * s;
    cc += c * c;
    sc += s * c;
    ys += y[j] * s;
    yc += y[j] * c;
  }
  const double det = ss * cc - sc * sc;
  const double a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
  return std::hypot(a, b);
}

struct TableRow {
  int band;
  double nominal_Hz;
  std::string wk3, wd3;  // ISO 2631-1 Table 3 as printed (x 1000)
  double wk_b8, wd_b3;   // ISO 8041-1 Annex B
};

std::vector<TableRow> weighting_table() {
  std::ifstream f(std::string(ISUSIM_SHARED_DATA_DIR) + "/iso2631-1-weightings.csv");
  std::vector<TableRow> rows;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("band", 0) == 0) continue;
    std::stringstream ss(line);
    std::string c[6];
    for (auto& cell : c) std::getline(ss, cell, ',');
    rows.push_back({std::stoi(c[0]), std::stod(c[1]), c[2], c[3], std::stod(c[4]), std::stod(c[5])});
  }
  return rows;
}

// Half a unit of the last printed digit of a number as printed ("79.0" -> 0.05, "121" -> 0.5).
double half_unit(const std::string& printed) {
  const auto dot = printed.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(printed.size() - dot - 1);
  return 0.5 * std::pow(10.0, -decimals);
}

// Half a unit of the 4th significant figure.
double half_unit_4sf(double v) { return 0.5 * std::pow(10.0, std::floor(std::log10(v)) - 3); }

}  // namespace

TEST(Weighting, AnalogueMatchesIso8041AnnexBToItsRounding) {
  const auto rows = weighting_table();
  ASSERT_EQ(rows.size(), 37u);
  for (const auto& r : rows) {
    const double f = std::pow(10.0, r.band / 10.0);  // the exact band centre
    EXPECT_NEAR(std::abs(weighting_response(Weighting::Wk, f)), r.wk_b8, half_unit_4sf(r.wk_b8) * 1.01) << f << " Hz";
    EXPECT_NEAR(std::abs(weighting_response(Weighting::Wd, f)), r.wd_b3, half_unit_4sf(r.wd_b3) * 1.01) << f << " Hz";
  }
}

TEST(Weighting, AnalogueMatchesIso2631Table3ToItsLastPrintedDigit) {
  // Table 3 is computed at the nominal band frequencies (160 Hz, not 158.5 Hz)
  // and agrees to a unit of its last digit (at 1.25 and 16 Hz the printed
  // 484 and 768 are 0.55 and 0.70 units off the filter, more than rounding;
  // everywhere else within half a unit).
  int skipped = 0;
  for (const auto& r : weighting_table()) {
    const double wk = 1000.0 * std::abs(weighting_response(Weighting::Wk, r.nominal_Hz));
    EXPECT_NEAR(wk, std::stod(r.wk3), 2.0 * half_unit(r.wk3)) << "Wk " << r.nominal_Hz << " Hz";
    if (r.nominal_Hz == 10.0) {  // printed 212, the filter and ISO 8041-1 give 201.7 (data file)
      EXPECT_NEAR(1000.0 * std::abs(weighting_response(Weighting::Wd, 10.0)), 201.7, 0.05);
      ++skipped;
      continue;
    }
    const double wd = 1000.0 * std::abs(weighting_response(Weighting::Wd, r.nominal_Hz));
    EXPECT_NEAR(wd, std::stod(r.wd3), 2.0 * half_unit(r.wd3)) << "Wd " << r.nominal_Hz << " Hz";
  }
  EXPECT_EQ(skipped, 1);
}

TEST(Weighting, FilteredSinesHaveTheAnalogueGainFrom0p5To30Hz) {
  // Within 0.5 % at every rate tried, from 200 Hz up; measured 1e-6 or less
  // (printed; docs/model.md §13).
  const double freqs[] = {0.5, 0.63, 0.8, 1.0, 1.6, 2.5, 4.0, 5.0, 6.3, 8.0, 12.5, 16.0, 20.0, 25.0, 30.0};
  for (const double fs : {200.0, 500.0, 1000.0}) {
    double worst_k = 0.0, worst_d = 0.0, worst_p = 0.0;
    for (const double f : freqs) {
      const double T = std::max(40.0, 30.0 / f);
      const std::vector<double> a = sine(f, fs, T);
      const auto j0 = static_cast<std::size_t>(T / 2 * fs);  // after the start transient
      worst_k = std::max(worst_k, std::abs(amplitude_at(weighted_acceleration(a, 1 / fs, Weighting::Wk), f, fs, j0) /
                                               iso_gain(true, f) - 1));
      worst_d = std::max(worst_d, std::abs(amplitude_at(weighted_acceleration(a, 1 / fs, Weighting::Wd), f, fs, j0) /
                                               iso_gain(false, f) - 1));
      const double y = amplitude_at(absorbed_power_output(a, 1 / fs), f, fs, j0);  // per m/s^2 amplitude
      worst_p = std::max(worst_p, std::abs(y * kFoot_m / pradko_lee_gain(f) - 1));
    }
    EXPECT_LT(worst_k, 5e-3) << fs << " Hz";
    EXPECT_LT(worst_d, 5e-3) << fs << " Hz";
    EXPECT_LT(worst_p, 5e-3) << fs << " Hz";
    EXPECT_LT(std::max({worst_k, worst_d, worst_p}), 1e-4) << fs << " Hz";  // what it is
    std::cout << "sampled at " << fs << " Hz, largest gain error 0.5-30 Hz: Wk " << worst_k << ", Wd " << worst_d
              << ", absorbed power filter " << worst_p << "\n";
  }
}

TEST(AbsorbedPower, OfASineIsTheFiltersGainSquaredTimesTheMeanSquare) {
  // A of 1 m/s^2 amplitude: P = |H(f)|^2 (A / 0.3048 ft)^2 / 2, over a whole
  // record of 100 periods or 100 s (the start transient inside it).
  for (const double f : {0.5, 1.0, 2.0, 4.0, 4.5, 6.0, 8.0, 16.0, 30.0}) {
    const double fs = 500.0, T = std::max(100.0, 100.0 / f);
    const double P = absorbed_power_W(sine(f, fs, T), 1 / fs);
    const double expected = std::pow(pradko_lee_gain(f) / kFoot_m, 2) / 2.0;
    EXPECT_NEAR(P / expected, 1.0, 5e-3) << f << " Hz";
  }
}

TEST(AbsorbedPower, TheArmysSixWattsAsRmsAcceleration) {
  // The RMS vertical acceleration of a sine that absorbs 6 W, from the filter
  // (docs/model.md §13): 0.167 g at its most sensitive, 4.46 Hz (K = 0.208
  // W per (ft/s^2)^2); 0.27 g at 8 Hz, 0.34 g at 10 Hz.
  const double g = 9.80665;
  auto rms_for_6W_g = [&](double f) { return std::sqrt(6.0) / pradko_lee_gain(f) * kFoot_m / g; };
  EXPECT_NEAR(rms_for_6W_g(4.46), 0.1668, 0.0005);
  EXPECT_NEAR(rms_for_6W_g(8.0), 0.2706, 0.0005);
  EXPECT_NEAR(rms_for_6W_g(10.0), 0.3427, 0.0005);
  const double a_rms = rms_for_6W_g(4.5) * g;
  const double fs = 500.0;
  EXPECT_NEAR(absorbed_power_W(sine(4.5, fs, 100.0, a_rms * std::sqrt(2.0)), 1 / fs), 6.0, 0.03);
}

TEST(WeightedRms, OfSinesOverTheWholeRecord) {
  for (const double f : {1.0, 4.0, 6.3, 16.0, 30.0}) {
    const double fs = 500.0, T = 200.0;
    const std::vector<double> a = sine(f, fs, T, 2.0);
    EXPECT_NEAR(weighted_rms_m_s2(a, 1 / fs, Weighting::Wk) / (iso_gain(true, f) * std::sqrt(2.0)), 1.0, 5e-3) << f;
    EXPECT_NEAR(weighted_rms_m_s2(a, 1 / fs, Weighting::Wd) / (iso_gain(false, f) * std::sqrt(2.0)), 1.0, 5e-3) << f;
  }
}

TEST(Vdv, OfASineIsItsClosedForm) {
  // a_w = A |W| sin: VDV = A |W| (3 T / 8)^(1/4).
  for (const double f : {2.0, 6.3, 20.0}) {
    const double fs = 1000.0, T = 60.0, A = 1.5;
    const double expected = A * iso_gain(true, f) * std::pow(3.0 * T / 8.0, 0.25);
    EXPECT_NEAR(vdv_m_s175(sine(f, fs, T, A), 1 / fs) / expected, 1.0, 2e-3) << f;
  }
}

TEST(PeakLowpassed, IsTheButterworthGainOfASine) {
  // 1 / sqrt(1 + (f / fc)^(2n)), n = 4, fc = 30 Hz, for a sine faded in over
  // 1 s (switched on at once, its start transient would set the peak).
  for (const double f : {5.0, 20.0, 30.0, 60.0}) {
    const double fs = 2000.0;
    std::vector<double> a = sine(f, fs, 5.0);
    for (std::size_t j = 0; j < static_cast<std::size_t>(fs); ++j) a[j] *= 0.5 - 0.5 * std::cos(M_PI * j / fs);
    const double expected = 1.0 / std::sqrt(1.0 + std::pow(f / 30.0, 8));
    EXPECT_NEAR(peak_lowpassed_m_s2(a, 1 / fs), expected, 2e-3 * expected) << f;
    EXPECT_NEAR(std::abs(butterworth_lowpass_response(f, 30.0, 4)), expected, 1e-12);
  }
}

TEST(RideMetrics, RefuseBadSeries) {
  auto message = [](auto f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::vector<double> ok(100, 0.0), empty;
  std::vector<double> nan = ok;
  nan[17] = NAN;
  EXPECT_NE(message([&] { absorbed_power_W(empty, 0.001); }).find("empty"), std::string::npos);
  EXPECT_NE(message([&] { weighted_rms_m_s2(nan, 0.001); }).find("a_m_s2[17] = nan"), std::string::npos);
  EXPECT_NE(message([&] { vdv_m_s175(ok, 0.0); }).find("dt_s = 0"), std::string::npos);
  EXPECT_NE(message([&] { vdv_m_s175(ok, -1.0); }).find("dt_s"), std::string::npos);
  EXPECT_NE(message([&] { parse_weighting("Wb"); }).find("Wk"), std::string::npos);
  EXPECT_NE(message([&] { peak_lowpassed_m_s2(ok, 0.001, 30.0, 9); }).find("order 9"), std::string::npos);
  EXPECT_DOUBLE_EQ(rms(std::vector<double>{3.0, -3.0}), 3.0);
}
