// The gun's recoil force history (docs/model.md §14, "Gun firing"): the file
// reader's errors name the row; the straight lines between rows and their
// trapezoid impulse (closed forms of a triangle); a short pulse gives the hull
// the angular momentum of the impulse's moment about the CG (the
// impulse-momentum identity, h J / I, before the suspension has acted); a file
// sampling the half-sine reproduces the half-sine's response.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <string>
#include <unistd.h>

#include "isusim/config/config.h"
#include "isusim/core/conventions.h"
#include "isusim/core/error.h"
#include "isusim/vehicle/recoil.h"
#include "isusim/vehicle/simulate.h"
#include "isusim/vehicle/vehicle.h"

using namespace isusim;
using namespace isusim::vehicle;

namespace {

std::string error_of(std::string_view text) {
  try {
    (void)parse_recoil_csv(text, "f.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, std::string_view what) { return s.find(what) != std::string::npos; }

// A force history file in the test's temporary folder.
std::string write_history(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("isusim_recoil_{}", getpid());
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

SimulationResult fire(const std::vector<std::string>& sets, double duration_s) {
  const VehicleModel v = make_vehicle(config::load({}, sets).resolve_vehicle());
  Excitation ex;
  ex.firing = true;
  SimulationOptions o;
  o.duration_s = duration_s;
  o.keep_series = true;
  return simulate(v, ex, o);
}

}  // namespace

TEST(RecoilFile, BadFilesAreRejectedNamingTheRow) {
  EXPECT_TRUE(contains(error_of(""), "empty")) << error_of("");
  EXPECT_TRUE(contains(error_of("0,1\n1,2\n"), "no header")) << error_of("0,1\n1,2\n");
  EXPECT_TRUE(contains(error_of("t_s,F\n0,1\n1,2\n"), "no column F_N"));
  const std::string nan = error_of("t_s,F_N\n0,0\n0.1,nan\n0.2,0\n");
  EXPECT_TRUE(contains(nan, "row 2 (line 3)") && contains(nan, "F_N")) << nan;
  const std::string back = error_of("t_s,F_N\n0,0\n0.1,5\n0.1,0\n");
  EXPECT_TRUE(contains(back, "row 3 (line 4)") && contains(back, "does not increase")) << back;
  const std::string before = error_of("t_s,F_N\n-0.01,0\n0.1,5\n");
  EXPECT_TRUE(contains(before, "row 1 (line 2)") && contains(before, "before the shot")) << before;
  EXPECT_TRUE(contains(error_of("t_s,F_N\n0,1\n"), "at least 2"));
  EXPECT_TRUE(contains(error_of("t_s,F_N\n0,1,2\n0.1,2\n"), "row 1 (line 2): 3 cell(s)"));
}

TEST(RecoilFile, StraightLinesBetweenRowsAndTheTriangleImpulse) {
  // A triangle of peak P over [t0, t0 + T]: impulse P T / 2, the force linear on each side.
  const double P = 2.0e5;
  const double T = 0.04;
  const RecoilForce f(parse_recoil_csv(fmt::format("t_s,F_N\n0.01,0\n{},{}\n{},0\n", 0.01 + T / 2, P, 0.01 + T), "t"));
  EXPECT_NEAR(f.impulse_N_s(), P * T / 2, 1e-9 * P * T);
  EXPECT_DOUBLE_EQ(f.peak_N(), P);
  EXPECT_DOUBLE_EQ(f.end_s(), 0.01 + T);
  EXPECT_DOUBLE_EQ(f.max_step_s(), T / 2);
  EXPECT_EQ(f.at(0.0), 0.0);            // before the first row
  EXPECT_EQ(f.at(0.01 + T + 1e-9), 0.0);  // after the last
  EXPECT_NEAR(f.at(0.01 + T / 8), P / 4, 1e-9 * P);
  EXPECT_NEAR(f.at(0.01 + 3 * T / 4), P / 2, 1e-9 * P);
}

TEST(RecoilFile, AShortPulseGivesTheHullTheAngularMomentumOfItsMoment) {
  // 24 kN s in a 2 ms triangle, horizontal, 1.2 m above the CG: right after it
  // the hull turns at h J / I, the suspension having had no time to act
  // (its pitch and wheel-hop periods are 2.2 s and 70 ms).
  const std::string path = write_history("pulse.csv", "t_s,F_N\n0,0\n0.001,2.4e7\n0.002,0\n");
  const std::vector<std::string> sets{"firing.history=file", "firing.file=" + path, "ride.sample_rate=2000 Hz"};
  const VehicleModel v = make_vehicle(config::load({}, sets).resolve_vehicle());
  const double expected = 1.2 * 24000.0 / v.config.vehicle.pitch_inertia_kg_m2;  // rad/s
  const SimulationResult r = fire(sets, 0.004);
  ASSERT_GE(r.t_s.size(), 7U);
  std::size_t i = 0;
  while (i + 1 < r.t_s.size() && r.t_s[i] < 0.003 - 1e-12) ++i;  // 1 ms after the pulse
  ASSERT_NEAR(r.t_s[i], 0.003, 1e-9);
  EXPECT_NEAR(r.pitch_rate_rad_s[i], expected, 0.01 * expected) << "t = " << r.t_s[i];
  EXPECT_GT(r.energy.recoil_work_J, 0.0);
}

TEST(RecoilFile, AFileSamplingTheHalfSineGivesTheHalfSinesResponse) {
  // The default half-sine (24 kN s over 0.12 s) sampled every 1 ms: the
  // trapezoid impulse is within (pi h / T)^2 / 12 = 6e-5 of J, and the peak
  // pitch and rate within 1e-3 of the half-sine's.
  std::string text = "t_s,F_N\n";
  const double J = 24000.0;
  const double T = 0.12;
  for (int k = 0; k <= 120; ++k) {
    const double t = T * k / 120.0;
    text += fmt::format("{:.17g},{:.17g}\n", t, 0.5 * kPi * J / T * std::sin(kPi * t / T));
  }
  const std::string path = write_history("half_sine.csv", text);
  const RecoilForce sampled(read_recoil_file(path));
  EXPECT_NEAR(sampled.impulse_N_s(), J, 7e-5 * J);
  const SimulationResult a = fire({}, 1.5);
  const SimulationResult b = fire({"firing.history=file", "firing.file=" + path}, 1.5);
  const auto peak = [](const std::vector<double>& x) {
    double m = 0;
    for (const double e : x) m = std::max(m, std::fabs(e - x.front()));
    return m;
  };
  EXPECT_NEAR(peak(b.pitch_rad), peak(a.pitch_rad), 1e-3 * peak(a.pitch_rad));
  EXPECT_NEAR(peak(b.pitch_rate_rad_s), peak(a.pitch_rate_rad_s), 1e-3 * peak(a.pitch_rate_rad_s));
  EXPECT_LT(std::fabs(b.energy.relative_residual), 1e-4);
}

TEST(RecoilFile, TheImpulseAndDurationKeysDoNotApplyToAFile) {
  const std::string path = write_history("p.csv", "t_s,F_N\n0,0\n0.01,1e5\n0.02,0\n");
  try {
    (void)config::load({}, {"firing.history=file", "firing.file=" + path, "firing.impulse=20 kN s"}).resolve_vehicle();
    FAIL() << "firing.impulse was accepted with a file";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "firing.impulse")) << e.what();
  }
  try {
    (void)make_vehicle(config::load({}, {"firing.history=file", "firing.file=/nonexistent/recoil.csv"}).resolve_vehicle());
    FAIL() << "a missing file was accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "firing.file = /nonexistent/recoil.csv")) << e.what();
  }
}
