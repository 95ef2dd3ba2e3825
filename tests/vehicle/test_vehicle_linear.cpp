// The whole chain against the frequency domain: with the units replaced by a
// linear spring and viscous damper (vehicle.unit_model = "linear"), the
// driver's acceleration RMS over a long ISO 8608 course equals the integral
// of |H(n)|^2 Gd(n) over the course's band, H the transfer function of the
// same linear system assembled here independently (masses, springs, dampers
// of hull, units and pads; the ground's contact averaging sinc(pi n L) and the
// random course's cubic-spline interpolation, the cardinal spline's response
// sinc^4(pi n dx) / (1 - 2/3 sin^2(pi n dx)) (the cubic B-spline's over its
// sampled kernel); each station's delay).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <complex>
#include <vector>

#include "isusim/config/config.h"
#include "isusim/core/conventions.h"
#include "isusim/studies/vehicle_study.h"
#include "isusim/terrain/course.h"
#include "isusim/terrain/spectrum.h"
#include "isusim/vehicle/vehicle.h"

using namespace isusim;
using cd = std::complex<double>;

namespace {

std::vector<cd> solve(std::vector<std::vector<cd>> A, std::vector<cd> b) {
  const std::size_t n = b.size();
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t p = c;
    for (std::size_t r = c + 1; r < n; ++r) {
      if (std::abs(A[r][c]) > std::abs(A[p][c])) p = r;
    }
    std::swap(A[p], A[c]);
    std::swap(b[p], b[c]);
    for (std::size_t r = c + 1; r < n; ++r) {
      const cd f = A[r][c] / A[c][c];
      for (std::size_t k = c; k < n; ++k) A[r][k] -= f * A[c][k];
      b[r] -= f * b[c];
    }
  }
  std::vector<cd> x(n);
  for (std::size_t i = n; i-- > 0;) {
    cd s = b[i];
    for (std::size_t k = i + 1; k < n; ++k) s -= A[i][k] * x[k];
    x[i] = s / A[i][i];
  }
  return x;
}

double sinc(double u) { return u == 0.0 ? 1.0 : std::sin(u) / u; }

// |a_driver / z_ground|^2 at spatial frequency n (cycles/m) and speed V.
double gain2(const VehicleConfig& c, double k, double cu, double n, double V, double dx) {
  const auto& p = c.vehicle;
  const std::size_t N = p.stations_m.size();
  const double s = p.sides;
  const double w = 2.0 * kPi * n * V;
  const cd iw(0.0, w);
  std::vector<std::vector<cd>> A(2 + N, std::vector<cd>(2 + N, 0.0));
  std::vector<cd> b(2 + N, 0.0);
  A[0][0] = -w * w * p.sprung_mass_kg;
  A[1][1] = -w * w * p.pitch_inertia_kg_m2;
  const cd ku = s * (k + iw * cu);
  const cd kp = s * (p.pad_stiffness_N_m + iw * p.pad_damping_N_s_m);
  const double sn = std::sin(kPi * n * dx);
  const double spline = std::pow(sinc(kPi * n * dx), 4) / (1.0 - 2.0 / 3.0 * sn * sn);
  const double filter = sinc(kPi * n * p.contact_length_m) * spline;
  for (std::size_t j = 0; j < N; ++j) {
    const double x = p.stations_m[j];
    const std::size_t r = 2 + j;
    // Unit between the hull point z + x theta and the wheel.
    A[0][0] += ku;
    A[0][1] += ku * x;
    A[0][r] -= ku;
    A[1][0] += ku * x;
    A[1][1] += ku * x * x;
    A[1][r] -= ku * x;
    A[r][0] -= ku;
    A[r][1] -= ku * x;
    A[r][r] += ku + kp - w * w * s * p.unsprung_mass_kg;
    // The ground under station j leads the CG's by x_j.
    b[r] = kp * filter * std::exp(cd(0.0, 2.0 * kPi * n * x));
  }
  const std::vector<cd> q = solve(A, b);
  const cd a = -w * w * (q[0] + p.driver_position_m * q[1]);
  return std::norm(a);
}

}  // namespace

TEST(VehicleLinear, DriverAccelerationRmsMatchesTheFrequencyDomain) {
  const VehicleConfig c = config::load({}, {"vehicle.unit_model=linear", "vehicle.linear_damping=12 kN s/m",
                                            "simulation.relative_tolerance=1e-5"})
                              .resolve_vehicle();
  const vehicle::VehicleModel v = vehicle::make_vehicle(c);
  terrain::CourseOptions o;
  o.length_m = 800.0;
  const double dx = o.spacing_m;
  for (const double V : {6.0, 10.0, 16.0}) {
    // One realisation: its variance over 800 m scatters by well under 1 % here.
    double var_time = 0;
    const std::vector<std::uint64_t> seeds{1};
    terrain::RoadSpectrum spectrum;
    for (const std::uint64_t seed : seeds) {
      o.seed = seed;
      const terrain::Course course = terrain::make_course("iso8608:D", o);
      spectrum = *course.spectrum;
      vehicle::SimulationResult r;
      ride_run(v, course, V, &r);
      double s2 = 0;
      for (const double a : r.driver_acceleration_m_s2) s2 += a * a;
      var_time += s2 / static_cast<double>(r.driver_acceleration_m_s2.size()) / static_cast<double>(seeds.size());
    }
    // The integral over the generated band, on a fine logarithmic grid (trapezoid in log n).
    const double lo = spectrum.band_min_cycles_per_m;
    const double hi = terrain::generated_band_max_cycles_per_m(spectrum, dx);
    const int M = 20000;
    double var_freq = 0;
    for (int i = 0; i <= M; ++i) {
      const double n = lo * std::pow(hi / lo, static_cast<double>(i) / M);
      const double f = gain2(c, v.linear_stiffness_N_m, v.linear_damping_N_s_m, n, V, dx) *
                       terrain::displacement_psd_m3(spectrum, n) * n;
      var_freq += (i == 0 || i == M ? 0.5 : 1.0) * f * std::log(hi / lo) / M;
    }
    const double rms_time = std::sqrt(var_time);
    const double rms_freq = std::sqrt(var_freq);
    std::printf("V = %g m/s: driver acceleration RMS %.5f (time) %.5f (frequency) m/s^2, ratio %.4f\n", V, rms_time,
                rms_freq, rms_time / rms_freq);
    EXPECT_NEAR(rms_time / rms_freq, 1.0, 0.03) << "V = " << V << " m/s: time " << rms_time << ", frequency "
                                                 << rms_freq;
  }
}
